// tof_cw and tof_pulsed behind the estimator interface (see tof_estimators.h; the
// estimators themselves are cw_tof_estimator.h and pulsed_tof_estimator.h).
//
// Input: input, a ToF frame (FRAME.exr with its sidecar); for a direct pulsed camera its
// histogram FRAME_histogram.exr. Parameters:
//
// | estimator  | key                    | type    | default            | CLI flag               |
// |------------|------------------------|---------|--------------------|------------------------|
// | tof_cw     | min_amplitude_e        | number  | 10                 | --min-amplitude        |
// | tof_cw     | max_range_m            | number  | c / (2 gcd f)      | --max-range            |
// | tof_cw     | max_residual_m         | number  | from the unwrapper | --max-residual         |
// | tof_cw     | flying_pixels_m        | number  | off                | --flying-pixels        |
// | both       | confidence_tolerance_m | number  | 0.01               | --confidence-tolerance |
// | tof_pulsed | min_signal             | number  | 10 (e- or counts)  | --min-signal           |
// | tof_pulsed | pileup_correction      | boolean | true               | --no-pileup-correction |
// | tof_pulsed | refine                 | string  | centroid           | --refine               |
// | tof_pulsed | window_bins            | integer | from the pulse     | --window               |
//
// Output: range (m, NaN where invalid), range_sigma, confidence, valid, invalid_reason and
// the estimators' other channels (cw_tof_estimator.cpp, pulsed_tof_estimator.h).

#include "estimators/tof/tof_estimators.h"

#include "estimators/tof/cw_tof_estimator.h"
#include "estimators/tof/pulsed_tof_estimator.h"
#include "estimators/tof/range_error.h"
#include "estimators/tof/tof_frame.h"

#include <chrono>

namespace depthsim::estimators::tof {

namespace fs = std::filesystem;

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

Estimate range_estimate(sim::Frame maps, const fs::path& input, double seconds) {
    return {.maps = std::move(maps),
            .kind = MapKind::kRange,
            .map_channel = "range",
            .valid_channel = "valid",
            .confidence_channel = "confidence",
            .reference = input,
            .seconds = seconds};
}

// `base` plus every key the block set that is not in `skip`: options set in a block are
// recorded; defaults of options added later are not, so older records stay valid.
nlohmann::json with_given(nlohmann::json base, const nlohmann::json& given,
                          std::initializer_list<std::string_view> skip = {}) {
    for (const auto& [key, value] : given.items()) {
        if (std::find(skip.begin(), skip.end(), key) == skip.end()) base[key] = value;
    }
    return base;
}

TofEstimatorOptions read_cw_options(const sim::Params& block) {
    TofEstimatorOptions o;
    o.min_amplitude_e =
        block.number("min_amplitude_e", o.min_amplitude_e, sim::Range::non_negative());
    o.max_range_m = block.optional_number("max_range_m", sim::Range::any());
    o.max_residual_m = block.optional_number("max_residual_m", sim::Range::any());
    o.flying_pixel_threshold_m = block.optional_number("flying_pixels_m", sim::Range::positive());
    o.confidence_tolerance_m =
        block.number("confidence_tolerance_m", o.confidence_tolerance_m, sim::Range::any());
    return o;
}

class CwEstimator final : public Estimator {
  public:
    explicit CwEstimator(const sim::Params& block)
        : m_options(read_cw_options(block)), m_given(block.json()) {}

    std::string_view name() const override { return "tof_cw"; }
    fs::path reference(const EstimateInputs& inputs) const override { return inputs.file("input"); }

    Estimate estimate(const EstimateInputs& inputs) const override {
        TofFrame frame = read_tof_frame(inputs.file("input"));
        frame.ground_truth_range_m.reset();  // the estimator never sees ground truth
        const auto start = std::chrono::steady_clock::now();
        const CwTofEstimator estimator(frame.calibration, m_options);
        sim::Frame maps = estimator.estimate(frame);
        return range_estimate(std::move(maps), inputs.file("input"), seconds_since(start));
    }

    nlohmann::json options() const override {
        return with_given({{"min_amplitude_e", m_options.min_amplitude_e}}, m_given);
    }

  private:
    TofEstimatorOptions m_options;
    nlohmann::json m_given;
};

PulsedEstimatorOptions read_pulsed_options(const sim::Params& block) {
    PulsedEstimatorOptions o;
    if (const auto s = block.optional_number("min_signal", sim::Range::non_negative())) {
        o.min_signal_e = *s;
        o.min_signal_counts = *s;
    }
    o.pileup_correction = block.boolean("pileup_correction", o.pileup_correction);
    const std::string refine =
        block.choice("refine", {"none", "parabolic", "centroid"}, "centroid");
    o.refinement = refine == "none"        ? PeakRefinement::kNone
                   : refine == "parabolic" ? PeakRefinement::kParabolic
                                           : PeakRefinement::kCentroid;
    o.half_window_bins = static_cast<int>(block.integer("window_bins", 0, 0, 1 << 20));
    o.confidence_tolerance_m =
        block.number("confidence_tolerance_m", o.confidence_tolerance_m, sim::Range::any());
    return o;
}

class PulsedEstimator final : public Estimator {
  public:
    explicit PulsedEstimator(const sim::Params& block)
        : m_options(read_pulsed_options(block)), m_given(block.json()) {}

    std::string_view name() const override { return "tof_pulsed"; }
    fs::path reference(const EstimateInputs& inputs) const override { return inputs.file("input"); }

    Estimate estimate(const EstimateInputs& inputs) const override {
        const FrameFile file = read_frame_file(inputs.file("input"));
        const auto start = std::chrono::steady_clock::now();
        sim::Frame maps = estimate_pulsed(file.frame, file.metadata, file.metadata_name, m_options);
        return range_estimate(std::move(maps), inputs.file("input"), seconds_since(start));
    }

    nlohmann::json options() const override {
        return with_given({{"min_signal_e", m_options.min_signal_e},
                           {"min_signal_counts", m_options.min_signal_counts}},
                          m_given, {"min_signal"});
    }

  private:
    PulsedEstimatorOptions m_options;
    nlohmann::json m_given;
};

std::unique_ptr<Estimator> make_cw(const sim::Params& block) {
    return std::make_unique<CwEstimator>(block);
}
std::unique_ptr<Estimator> make_pulsed(const sim::Params& block) {
    return std::make_unique<PulsedEstimator>(block);
}

std::optional<std::vector<float>> float_channel(const sim::Frame& frame, const char* name) {
    const sim::Channel* c = frame.find(name);
    if (c == nullptr || c->type() != sim::ChannelType::kFloat32) return std::nullopt;
    const auto values = frame.floats(name);
    return std::vector<float>(values.begin(), values.end());
}

// The ground-truth range of a ToF input: its own `range` channel, or for a direct-ToF
// histogram (FRAME_histogram.exr) that of FRAME.exr beside it, when there.
std::optional<std::vector<float>> truth_range(const fs::path& input) {
    const sim::Frame frame = read_frame_file(input).frame;
    if (auto own = float_channel(frame, "range")) return own;
    const std::string stem = input.stem().string();
    const std::string suffix = "_histogram";
    if (!stem.ends_with(suffix) || stem.size() == suffix.size()) return std::nullopt;
    const fs::path main =
        input.parent_path() / (stem.substr(0, stem.size() - suffix.size()) + ".exr");
    std::error_code ec;
    if (!fs::exists(main, ec)) return std::nullopt;
    const sim::Frame beside = read_frame_file(main).frame;
    if (beside.width() != frame.width() || beside.height() != frame.height()) return std::nullopt;
    return float_channel(beside, "range");
}

std::optional<TruthCheck> check_truth(const EstimateInputs& inputs, const Estimate& estimate) {
    const std::optional<std::vector<float>> truth = truth_range(inputs.file("input"));
    if (!truth) return std::nullopt;
    const RangeErrorStats stats = score_range(estimate.maps.floats("range"), *truth);
    TruthCheck check{to_json(stats), "ground-truth range: " + summary(stats)};
    check.sidecar["truth_channel"] = "range";
    return check;
}

const ParamSpec kConfidenceTolerance = {"confidence_tolerance_m", ParamType::kNumber,
                                        "Confidence = probability that |error| <= this (m)", "0.01",
                                        "--confidence-tolerance"};

}  // namespace

const EstimatorInfo& tof_cw_estimator() {
    using T = ParamType;
    static const EstimatorInfo info = {
        "tof_cw",
        "Range of a CW-ToF frame: least-squares demodulation, multi-frequency unwrapping",
        {{"input", "The frame: FRAME.exr (sidecar FRAME.json)", "i"}},
        {
            {"min_amplitude_e", T::kNumber, "Invalid below this amplitude at any frequency (e-)",
             "10", "--min-amplitude"},
            {"max_range_m", T::kNumber,
             "Largest half path unwrapped (m; default: the unambiguous range c/(2 gcd f))", "",
             "--max-range"},
            {"max_residual_m", T::kNumber,
             "Invalid if the frequencies disagree by more (m; default: a quarter of the "
             "smallest wrong-unwrapping separation)",
             "", "--max-residual"},
            {"flying_pixels_m", T::kNumber,
             "Remove mixed pixels between surfaces more than 2 T apart (m; default: off)", "",
             "--flying-pixels"},
            kConfidenceTolerance,
        },
        {"tof_cw"},
        {MapKind::kRange},
        "_tof_estimate.exr",
        &make_cw,
        &check_truth,
    };
    return info;
}

const EstimatorInfo& tof_pulsed_estimator() {
    using T = ParamType;
    static const EstimatorInfo info = {
        "tof_pulsed",
        "Range of a pulsed-ToF frame: gate ratio (gated) or histogram peak (direct, SPAD)",
        {{"input",
          "The frame: FRAME.exr (gated) or FRAME_histogram.exr (direct)",
          "i",
          true,
          false,
          "",
          {"_histogram"}}},
        {
            kConfidenceTolerance,
            {"min_signal", T::kNumber,
             "Invalid below this signal (gated: e- in the gate pair, default 10; direct: "
             "counts above background in the peak, default 10)",
             "10"},
            {"pileup_correction", T::kBoolean, "Direct: skip Coates' pile-up correction", "true",
             "--no-pileup-correction", true},
            {"refine",
             T::kString,
             "Direct: sub-bin peak refinement",
             "centroid",
             {},
             false,
             false,
             {"none", "parabolic", "centroid"}},
            {"window_bins", T::kInteger,
             "Direct: centroid half window in bins (default: from the "
             "pulse)",
             "", "--window"},
        },
        {"tof_pulsed"},
        {MapKind::kRange},
        "_tof_estimate.exr",
        &make_pulsed,
        &check_truth,
    };
    return info;
}

const EstimatorFamily& tof_family() {
    static const EstimatorFamily family = {
        "tof", "Range of a ToF frame", {"tof_cw", "tof_pulsed"}, "", "", "input"};
    return family;
}

}  // namespace depthsim::estimators::tof
