// bm, sgm and asw behind the estimator interface (see stereo_estimators.h).
//
// Inputs: left, right (a rectified pair: images OpenImageIO reads, or depthsim frame EXRs;
// stereo_input.h). Parameters (one table for the three methods; stereo_matcher.h gives
// each option's meaning and which method takes it, resolve() refuses the others):
//
// | key           | type    | default               | CLI flag        |
// |---------------|---------|-----------------------|-----------------|
// | max_disp      | integer | required, in [1, W]   | --max-disp      |
// | cost          | string  | method's              | --cost          |
// | window        | integer | bm 9, asw 21          | --window        |
// | census_window | [W, H]  | [9, 7]                | --census-window |
// | aggregation   | string  | box                   | --aggregation   |
// | sigma         | number  | window / 4            | --sigma         |
// | truncation    | number  | 40                    | --truncation    |
// | p1, p2        | integer | by cost and paths     | --p1, --p2      |
// | p2_gradient   | number  | 10                    | --p2-gradient   |
// | paths         | integer | 8                     | --paths         |
// | gamma_c       | number  | 10                    | --gamma-c       |
// | gamma_p       | number  | window / 2            | --gamma-p       |
// | subpixel      | string  | by cost               | --subpixel      |
// | refine_window | integer | sgm 13, else 0        | --refine-window |
// | refine_cost   | string  | zsad                  | --refine-cost   |
// | uniqueness    | number  | 0                     | --uniqueness    |
// | lr_mode       | string  | forward (fill: diag.) | --lr-mode       |
// | lr_tolerance  | number  | 1                     | --lr-tolerance  |
// | lr_check      | boolean | true                  | --no-lr-check   |
// | fill          | boolean | false                 | --fill          |
// | channel       | string  | raw                   | --channel       |
//
// Output: channels disparity (px, +inf unknown), confidence, valid; the sidecar records
// the method, the resolved parameters, the inputs, statistics and the SIMD level used
// ("simd": sim/simd.h; DEPTHSIM_SIMD forces it).

#include "estimators/stereo/stereo_estimators.h"

#include "estimators/stereo/disparity_error.h"
#include "estimators/stereo/stereo_input.h"
#include "estimators/stereo/stereo_matcher.h"
#include "sim/error.h"
#include "sim/param_ref.h"
#include "sim/simd.h"

#include <fmt/format.h>

#include <chrono>
#include <limits>

namespace depthsim::estimators::stereo {

namespace fs = std::filesystem;

namespace {

constexpr std::int64_t kIntMin = std::numeric_limits<int>::min();
constexpr std::int64_t kIntMax = std::numeric_limits<int>::max();

// The enum value whose to_string() is `name` among `all`.
template <class E, std::size_t N>
E parse_enum(const std::string& name, const E (&all)[N]) {
    for (E e : all) {
        if (to_string(e) == name) return e;
    }
    return all[0];  // unreachable: the caller read `name` with Params::choice over `all`
}

constexpr MatchingCost kCosts[] = {MatchingCost::kAd, MatchingCost::kBt, MatchingCost::kSad,
                                   MatchingCost::kNcc, MatchingCost::kCensus};
constexpr Subpixel kSubpixels[] = {Subpixel::kNone, Subpixel::kParabola, Subpixel::kEquiangular};
constexpr LrMode kLrModes[] = {LrMode::kForward, LrMode::kDiagonal};

RefinementCost parse_refine_cost(const std::string& name) {
    return name == "sad"    ? RefinementCost::kSad
           : name == "ssd"  ? RefinementCost::kSsd
           : name == "zncc" ? RefinementCost::kZncc
                            : RefinementCost::kZsad;
}

std::optional<int> optional_int(const sim::Params& block, std::string_view key) {
    if (!block.has(key)) return std::nullopt;
    return static_cast<int>(block.integer(key, kIntMin, kIntMax));
}

// census_window: [W, H] of two integers.
void read_census_window(const sim::Params& block, StereoOptions& o) {
    if (!block.has("census_window")) return;
    const nlohmann::json& w = block.raw("census_window");
    if (!w.is_array() || w.size() != 2 || !w[0].is_number_integer() || !w[1].is_number_integer()) {
        block.fail_value("census_window",
                         "must be [W, H], two odd integers (WxH on the "
                         "command line)");
    }
    o.census_width = w[0].get<int>();
    o.census_height = w[1].get<int>();
}

// The keys of one method (see the tables below).
void read_bm(const sim::Params& block, StereoOptions& o) {
    o.window = optional_int(block, "window");
    read_census_window(block, o);
    o.aggregation = block.choice("aggregation", {"box", "gaussian"}, "box") == "gaussian"
                        ? Aggregation::kGaussian
                        : Aggregation::kBox;
    o.gaussian_sigma_px = block.number("sigma", 0.0, sim::Range::non_negative());
}

void read_sgm(const sim::Params& block, StereoOptions& o) {
    read_census_window(block, o);
    o.truncation = static_cast<float>(block.number("truncation", o.truncation, sim::Range::any()));
    o.p1 = optional_int(block, "p1");
    o.p2 = optional_int(block, "p2");
    o.p2_gradient = block.number("p2_gradient", o.p2_gradient, sim::Range::any());
    o.paths = optional_int(block, "paths");
}

void read_asw(const sim::Params& block, StereoOptions& o) {
    o.window = optional_int(block, "window");
    o.truncation = static_cast<float>(block.number("truncation", o.truncation, sim::Range::any()));
    o.asw_gamma_c = block.number("gamma_c", o.asw_gamma_c, sim::Range::positive());
    if (block.has("gamma_p")) o.asw_gamma_p = block.number("gamma_p", sim::Range::positive());
}

void read_finishing(const sim::Params& block, StereoOptions& o) {
    if (block.has("subpixel")) {
        o.subpixel =
            parse_enum(block.choice("subpixel", {"none", "parabola", "equiangular"}), kSubpixels);
    }
    o.refine_window = optional_int(block, "refine_window");
    if (block.has("refine_cost")) {
        o.refine_cost =
            parse_refine_cost(block.choice("refine_cost", {"sad", "ssd", "zsad", "zncc"}));
    }
    o.uniqueness = block.number("uniqueness", o.uniqueness, sim::Range::any());
    if (block.has("lr_mode")) {
        o.lr_mode = parse_enum(block.choice("lr_mode", {"forward", "diagonal"}), kLrModes);
    }
    o.lr_tolerance_px = block.number("lr_tolerance", o.lr_tolerance_px, sim::Range::any());
    o.lr_check = block.boolean("lr_check", o.lr_check);
    o.fill = block.boolean("fill", o.fill);
}

// Every option of the block for `method`, resolved (resolve()'s refusals reported at the
// block, naming the option as the command line does).
StereoOptions read_options(const sim::Params& block, StereoMethod method) {
    StereoOptions o;
    o.method = method;
    o.max_disparity = static_cast<int>(block.integer("max_disp", kIntMin, kIntMax));
    if (block.has("cost")) {
        o.cost = parse_enum(block.choice("cost", {"ad", "bt", "sad", "ncc", "census"}), kCosts);
    }
    switch (method) {
        case StereoMethod::kBm:
            read_bm(block, o);
            break;
        case StereoMethod::kSgm:
            read_sgm(block, o);
            break;
        case StereoMethod::kAsw:
            read_asw(block, o);
            break;
    }
    read_finishing(block, o);
    o.simd = sim::simd_level();  // DEPTHSIM_SIMD, else the CPU's best: refused on its own
    try {
        return resolve(o);
    } catch (const sim::UsageError& e) {
        block.fail("", e.what());
    }
}

nlohmann::json input_json(const StereoView& v) {
    nlohmann::json j = {{"path", v.path}, {"format", v.format}};
    if (!v.channel.empty()) j["channel"] = v.channel;
    if (v.metadata.is_object()) {
        for (const char* key : {"frame", "seed", "sensor_type", "intrinsics", "distortion",
                                "world_from_camera", "adc_max_dn", "rig"}) {
            if (v.metadata.contains(key)) j[key] = v.metadata[key];
        }
    }
    return j;
}

sim::Frame as_frame(const StereoResult& result) {
    sim::Frame frame(result.width, result.height);
    std::span<float> d = frame.add_float("disparity", "px",
                                         "left-view disparity, x_right = x_left - d; +inf unknown");
    std::copy(result.disparity.begin(), result.disparity.end(), d.begin());
    std::span<float> c =
        frame.add_float("confidence", "", "peak ratio 1 - best cost / second-best cost; 0 invalid");
    std::copy(result.confidence.begin(), result.confidence.end(), c.begin());
    std::span<std::uint32_t> v =
        frame.add_uint("valid", "", "1 where the disparity passed every check (filled: 0)");
    std::copy(result.valid.begin(), result.valid.end(), v.begin());
    return frame;
}

nlohmann::json sidecar(const StereoOptions& options, const StereoResult& result,
                       const StereoView& left, const StereoView& right) {
    std::size_t valid = 0;
    for (std::uint8_t v : result.valid) valid += v;
    return {{"estimate_type", "stereo_disparity"},
            {"width", result.width},
            {"height", result.height},
            {"method", to_string(options.method)},
            {"parameters", to_json(options)},
            {"simd", sim::to_string(*options.simd)},
            {"input", {{"left", input_json(left)}, {"right", input_json(right)}}},
            {"statistics",
             {{"pixels", result.disparity.size()},
              {"valid_pixels", valid},
              {"lr_rejected_pixels", result.lr_rejected},
              {"filled_pixels", result.filled}}},
            {"units", {{"disparity", "px"}}},
            {"conventions", "left reference: x_right = x_left - disparity"},
            {"program", {{"name", "depthsim"}, {"version", DEPTHSIM_VERSION}}}};
}

class StereoEstimator final : public Estimator {
  public:
    StereoEstimator(const sim::Params& block, StereoMethod method, std::string_view name)
        : m_name(name),
          m_options(read_options(block, method)),
          m_max_disp(sim::param_ref(block, "max_disp")),
          m_channel(block.string("channel", "")) {}

    std::string_view name() const override { return m_name; }

    fs::path reference(const EstimateInputs& inputs) const override { return inputs.file("left"); }

    void check_image_size(int width, int /*height*/) const override {
        if (m_options.max_disparity < 1 || m_options.max_disparity > width) {
            m_max_disp.fail(fmt::format("must be in [1, {}] (the image width)", width));
        }
    }

    Estimate estimate(const EstimateInputs& inputs) const override {
        StereoView left = read_stereo_view(inputs.file("left"), m_channel);
        StereoView right = read_stereo_view(inputs.file("right"), m_channel);
        if (left.image.width != right.image.width || left.image.height != right.image.height) {
            throw sim::ConfigError(
                right.path, "",
                fmt::format("is {} x {}, the left view {} is {} x {}; a rectified pair has one "
                            "size",
                            right.image.width, right.image.height, left.path, left.image.width,
                            left.image.height));
        }
        scale_to_grey(left, right);
        check_image_size(left.image.width, left.image.height);
        const auto start = std::chrono::steady_clock::now();
        const StereoResult result = match_stereo(left.image, right.image, m_options);
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        Estimate e{.maps = as_frame(result),
                   .kind = MapKind::kDisparity,
                   .map_channel = "disparity",
                   .valid_channel = "valid",
                   .confidence_channel = "confidence",
                   .reference = inputs.file("left"),
                   .seconds = seconds};
        e.maps.metadata() = sidecar(m_options, result, left, right);
        return e;
    }

    nlohmann::json options() const override { return to_json(m_options); }

  private:
    std::string_view m_name;
    StereoOptions m_options;
    sim::ParamRef m_max_disp;
    std::string m_channel;
};

// bad-0.5/1/2/4 and the average error against the left view's `disparity` over its
// `mask.nonocc` (all pixels without one), when the left view is a frame that has them.
std::optional<TruthCheck> check_truth(const EstimateInputs& inputs, const Estimate& estimate) {
    const std::string channel =
        estimate.maps.metadata().at("input").at("left").value("channel", "");
    const StereoView left = read_stereo_view(inputs.file("left"), channel);
    if (!left.truth_disparity) return std::nullopt;
    const std::vector<float> none;
    const std::vector<float>& mask = left.truth_nonocc ? *left.truth_nonocc : none;
    const DisparityErrorStats stats =
        score_disparity(estimate.maps.floats("disparity"), *left.truth_disparity, mask);
    TruthCheck check;
    check.sidecar = to_json(stats);
    check.sidecar["truth_channel"] = "disparity";
    check.sidecar["mask_channel"] = left.truth_nonocc ? "mask.nonocc" : "none (all pixels)";
    check.summary = fmt::format("ground-truth disparity on {}: {}",
                                left.truth_nonocc ? "mask.nonocc" : "all pixels", summary(stats));
    return check;
}

const std::vector<InputSpec>& stereo_inputs() {
    static const std::vector<InputSpec> inputs = {
        {"left", "Left (reference) view: image or FRAME.exr", "l", true, false, "left"},
        {"right", "Right view, the same size", "r", true, false, "right"},
    };
    return inputs;
}

using T = ParamType;

// The keys every method takes.
std::vector<ParamSpec> common_params() {
    return {
        {"max_disp",
         T::kInteger,
         "Disparities 0 .. N-1 are searched (at most the image width)",
         "",
         {},
         false,
         true},
        {"subpixel",
         T::kString,
         "none, parabola or equiangular (default: equiangular; ncc: parabola)",
         "",
         {},
         false,
         false,
         {"none", "parabola", "equiangular"}},
        {"refine_window", T::kInteger,
         "Sub-pixel fit on the images' window cost, odd px; 0: on the aggregated costs "
         "(default: sgm 13, else 0)",
         ""},
        {"refine_cost",
         T::kString,
         "Window cost of that fit: sad, ssd, zsad (zero-mean SAD, default) or zncc "
         "(gain-invariant; fitted with a parabola)",
         "",
         {},
         false,
         false,
         {"sad", "ssd", "zsad", "zncc"}},
        {"uniqueness", T::kNumber, "Invalid unless best <= (1 - U) second best", "0"},
        {"lr_mode",
         T::kString,
         "Right view of the left-right check: forward (the left winners mapped across, as "
         "OpenCV's SGBM; the default) or diagonal (its own WTA; the default with --fill)",
         "",
         {},
         false,
         false,
         {"forward", "diagonal"}},
        {"lr_tolerance", T::kNumber, "Left-right check tolerance, px", "1"},
        {"lr_check", T::kBoolean, "Skip the left-right check", "true", "--no-lr-check", true},
        {"fill", T::kBoolean, "Fill invalid pixels (background propagation + weighted median)",
         "false"},
        {"channel", T::kString, "EXR channel to match (default raw)", ""},
    };
}

const ParamSpec kCensusWindow = {"census_window", T::kSize, "Census window WxH, odd, W*H-1 <= 64",
                                 "9x7"};
const ParamSpec kTruncation = {"truncation", T::kNumber, "AD/BT truncation, grey levels", "40"};

std::vector<ParamSpec> with_common(std::vector<ParamSpec> own) {
    std::vector<ParamSpec> all = common_params();
    all.insert(all.begin() + 1, own.begin(), own.end());
    return all;
}

std::vector<ParamSpec> bm_params() {
    return with_common({
        {"cost",
         T::kString,
         "sad, ncc or census (default sad)",
         "sad",
         {},
         false,
         false,
         {"sad", "ncc", "census"}},
        {"window", T::kInteger, "Matching window, odd px", "9"},
        {"aggregation",
         T::kString,
         "box or gaussian",
         "box",
         {},
         false,
         false,
         {"box", "gaussian"}},
        {"sigma", T::kNumber, "Gaussian sigma, px (default window / 4)", ""},
        kCensusWindow,
    });
}

std::vector<ParamSpec> sgm_params() {
    return with_common({
        {"cost",
         T::kString,
         "census, bt or ad (default census)",
         "census",
         {},
         false,
         false,
         {"census", "bt", "ad"}},
        kCensusWindow,
        kTruncation,
        {"paths", T::kInteger, "8 (two sweeps) or 5 (one pass from the top, no S volume)", "8"},
        {"p1", T::kInteger, "P1 (census 8, with --paths 5 16; ad/bt 4)", ""},
        {"p2", T::kInteger, "P2 (census 96, with --paths 5 160; ad/bt 48)", ""},
        {"p2_gradient", T::kNumber, "P2 G / (G + |dI|) along paths, grey levels (0: constant P2)",
         "10"},
    });
}

std::vector<ParamSpec> asw_params() {
    return with_common({
        {"cost", T::kString, "bt or ad (default bt)", "bt", {}, false, false, {"bt", "ad"}},
        {"window", T::kInteger, "Support window, odd px", "21"},
        kTruncation,
        {"gamma_c", T::kNumber, "Colour gamma, grey levels", "10"},
        {"gamma_p", T::kNumber, "Proximity gamma, px (default window / 2)", ""},
    });
}

std::unique_ptr<Estimator> make_bm(const sim::Params& block) {
    return std::make_unique<StereoEstimator>(block, StereoMethod::kBm, "bm");
}
std::unique_ptr<Estimator> make_sgm(const sim::Params& block) {
    return std::make_unique<StereoEstimator>(block, StereoMethod::kSgm, "sgm");
}
std::unique_ptr<Estimator> make_asw(const sim::Params& block) {
    return std::make_unique<StereoEstimator>(block, StereoMethod::kAsw, "asw");
}

EstimatorInfo stereo_info(std::string_view name, std::string_view description,
                          std::vector<ParamSpec> params, EstimatorFactory factory) {
    return {name,        description,           stereo_inputs(),  std::move(params),
            {"stereo"},  {MapKind::kDisparity}, "_disparity.pfm", factory,
            &check_truth};
}

}  // namespace

const EstimatorInfo& bm_estimator() {
    static const EstimatorInfo info =
        stereo_info("bm", "Block matching of a rectified pair: SAD, NCC or census over a window",
                    bm_params(), &make_bm);
    return info;
}

const EstimatorInfo& sgm_estimator() {
    static const EstimatorInfo info =
        stereo_info("sgm", "Semi-global matching of a rectified pair (census, 8 or 5 paths)",
                    sgm_params(), &make_sgm);
    return info;
}

const EstimatorInfo& asw_estimator() {
    static const EstimatorInfo info =
        stereo_info("asw", "Adaptive support weights of a rectified pair (Yoon and Kweon 2006)",
                    asw_params(), &make_asw);
    return info;
}

const EstimatorFamily& stereo_family() {
    static const EstimatorFamily family = {
        "stereo", "Disparity of a rectified pair", {"bm", "sgm", "asw"}, "method", "sgm", ""};
    return family;
}

}  // namespace depthsim::estimators::stereo
