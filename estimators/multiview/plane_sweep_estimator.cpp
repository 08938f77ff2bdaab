// plane_sweep behind the estimator interface (see plane_sweep_estimator.h; the sweep itself
// is plane_sweep.h, the views view_file.h).
//
// Input: views, two or more camera frames with their sidecars (in a suite: rig view names,
// the scored view first). Parameters:
//
// | key           | type        | default     | CLI flag        |
// |---------------|-------------|-------------|-----------------|
// | reference     | integer     | 0           | --reference     |
// | depth_min_m   | number      | required    | --depth-min     |
// | depth_max_m   | number      | required    | --depth-max     |
// | planes        | integer     | 128         | --planes        |
// | window_radius | integer     | 3           | --window-radius |
// | cost          | string      | ncc         | --cost          |
// | normals       | [[x, y, z]] | [[0, 0, 1]] | --normal X,Y,Z  |
// | max_cost      | number      | 0.5         | --max-cost      |
// | min_texture   | number      | 0.001       | --min-texture   |
// | channel       | string      | raw         | --channel       |
//
// Output: Z (m, +inf invalid), cost, normal_index, invalid_reason, valid.

#include "estimators/multiview/plane_sweep_estimator.h"

#include "estimators/multiview/plane_sweep.h"
#include "estimators/multiview/view_file.h"
#include "estimators/tof/range_error.h"
#include "sim/param_ref.h"

#include <fmt/format.h>

#include <chrono>

namespace depthsim::estimators {

namespace fs = std::filesystem;

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::vector<sim::Vec3d> read_normals(const sim::Params& block) {
    const nlohmann::json& list = block.raw("normals");
    std::vector<sim::Vec3d> normals;
    const std::string expected = "must be a list of normals [x, y, z] (X,Y,Z on the command line)";
    if (!list.is_array() || list.empty()) block.fail_value("normals", expected);
    for (const nlohmann::json& n : list) {
        if (!n.is_array() || n.size() != 3 || !n[0].is_number() || !n[1].is_number() ||
            !n[2].is_number()) {
            block.fail_value("normals", expected);
        }
        normals.emplace_back(n[0].get<double>(), n[1].get<double>(), n[2].get<double>());
    }
    return normals;
}

PlaneSweepOptions read_options(const sim::Params& block) {
    PlaneSweepOptions p;
    p.depth_min_m = block.number("depth_min_m", sim::Range::positive());
    p.depth_max_m = block.number("depth_max_m", sim::Range::greater_than(p.depth_min_m));
    p.planes = static_cast<int>(block.integer("planes", p.planes, 3, 4096));
    p.window_radius = static_cast<int>(block.integer("window_radius", p.window_radius, 0, 32));
    p.cost =
        block.choice("cost", {"ncc", "sad"}, "ncc") == "sad" ? SweepCost::kSad : SweepCost::kNcc;
    if (block.has("normals")) p.normals = read_normals(block);
    p.max_cost = block.number("max_cost", p.max_cost, sim::Range::positive());
    p.min_texture = block.number("min_texture", p.min_texture, sim::Range::non_negative());
    return p;
}

nlohmann::json normals_json(const std::vector<sim::Vec3d>& normals) {
    nlohmann::json j = nlohmann::json::array();
    for (const sim::Vec3d& n : normals) j.push_back({n.x(), n.y(), n.z()});
    return j;
}

sim::Frame as_frame(PlaneSweepResult result) {
    sim::Frame frame(result.width, result.height);
    std::vector<std::uint32_t> valid(result.invalid.size());
    std::size_t valid_pixels = 0;
    for (std::size_t p = 0; p < valid.size(); ++p) {
        valid[p] = result.invalid[p] == 0;
        valid_pixels += valid[p];
    }
    frame.add(sim::Channel{"Z", "m", "z-depth in the reference camera; +inf where invalid",
                           std::move(result.depth_m)});
    frame.add(sim::Channel{"cost", "", "best matching cost (1 - NCC, or SAD in image units)",
                           std::move(result.cost)});
    frame.add(sim::Channel{"normal_index", "id", "index of the winning plane normal",
                           std::move(result.normal_index)});
    frame.add(
        sim::Channel{"invalid_reason", "id",
                     "0 valid, 1 no view, 2 textureless, 3 cost too high, 4 outside the sweep",
                     std::move(result.invalid)});
    frame.add(sim::Channel{"valid", "", "1 where Z is estimated", std::move(valid)});
    frame.metadata()["statistics"] = {{"valid_pixels", valid_pixels}};
    return frame;
}

class PlaneSweepEstimator final : public Estimator {
  public:
    explicit PlaneSweepEstimator(const sim::Params& block)
        : m_options(read_options(block)),
          m_reference(static_cast<std::size_t>(block.integer("reference", 0, 0, 1 << 20))),
          m_reference_ref(sim::param_ref(block, "reference")),
          m_channel(block.string("channel", "raw")),
          m_given(block.json()) {}

    std::string_view name() const override { return "plane_sweep"; }

    fs::path reference(const EstimateInputs& inputs) const override {
        const std::vector<fs::path>& views = inputs.all("views");
        if (m_reference >= views.size()) {
            m_reference_ref.fail(fmt::format("must be in [0, {}]", views.size() - 1));
        }
        return views[m_reference];
    }

    Estimate estimate(const EstimateInputs& inputs) const override {
        const fs::path ref = reference(inputs);
        std::vector<CalibratedView> views;
        for (const fs::path& v : inputs.all("views")) {
            views.push_back(read_view_file(v, m_channel).view);
        }
        const auto start = std::chrono::steady_clock::now();
        PlaneSweepResult result = plane_sweep(views, m_reference, m_options);
        Estimate e{.maps = as_frame(std::move(result)),
                   .kind = MapKind::kDepth,
                   .map_channel = "Z",
                   .valid_channel = "valid",
                   .confidence_channel = "",  // no confidence
                   .reference = ref,
                   .seconds = seconds_since(start)};
        nlohmann::json& meta = e.maps.metadata();
        meta["estimator"] = "plane_sweep";
        meta["views"] = nlohmann::json::array();
        for (const fs::path& v : inputs.all("views")) meta["views"].push_back(v.string());
        meta["reference"] = m_reference;
        meta["options"] = {{"depth_min_m", m_options.depth_min_m},
                           {"depth_max_m", m_options.depth_max_m},
                           {"planes", m_options.planes},
                           {"window_radius", m_options.window_radius},
                           {"cost", cost_name()},
                           {"normals", normals_json(m_options.normals)},
                           {"max_cost", m_options.max_cost},
                           {"channel", m_channel}};
        return e;
    }

    nlohmann::json options() const override {
        nlohmann::json j = {
            {"depth_min_m", m_options.depth_min_m}, {"depth_max_m", m_options.depth_max_m},
            {"planes", m_options.planes},           {"window_radius", m_options.window_radius},
            {"max_cost", m_options.max_cost},       {"cost", cost_name()}};
        // Options added after the first suites are recorded when the block sets them, so
        // that the records of those suites stay as they were.
        for (const char* key : {"normals", "min_texture", "reference", "channel"}) {
            if (m_given.contains(key)) j[key] = m_given[key];
        }
        return j;
    }

  private:
    std::string cost_name() const { return m_options.cost == SweepCost::kSad ? "sad" : "ncc"; }

    PlaneSweepOptions m_options;
    std::size_t m_reference;
    sim::ParamRef m_reference_ref;
    std::string m_channel;
    nlohmann::json m_given;
};

std::unique_ptr<Estimator> make(const sim::Params& block) {
    return std::make_unique<PlaneSweepEstimator>(block);
}

// Z against the reference view's ground-truth Z, when it has one.
std::optional<TruthCheck> check_truth(const EstimateInputs& /*inputs*/, const Estimate& estimate) {
    const std::string channel = estimate.maps.metadata().at("options").value("channel", "raw");
    const ViewFile ref = read_view_file(estimate.reference, channel);
    if (!ref.ground_truth_z_m) return std::nullopt;
    const tof::RangeErrorStats stats =
        tof::score_range(estimate.maps.floats("Z"), *ref.ground_truth_z_m);
    TruthCheck check{tof::to_json(stats), "ground-truth Z: " + tof::summary(stats)};
    check.sidecar["truth_channel"] = "Z";
    return check;
}

}  // namespace

const EstimatorInfo& plane_sweep_estimator() {
    using T = ParamType;
    static const EstimatorInfo info = {
        "plane_sweep",
        "Reference-view depth from N calibrated camera frames by plane sweep",
        {{"views",
          "The frames: VIEW.exr (sidecar VIEW.json), 2 or more",
          "",
          true,
          true,
          "",
          {},
          false,
          2}},
        {
            {"reference", T::kInteger, "Index of the reference view in --views", "0"},
            {"depth_min_m", T::kNumber, "Nearest plane (m, along the axis)", "", "--depth-min",
             false, true},
            {"depth_max_m", T::kNumber, "Farthest plane (m)", "", "--depth-max", false, true},
            {"planes", T::kInteger, "Planes per normal, uniform in 1/depth", "128"},
            {"window_radius", T::kInteger, "Matching window radius (px; window 2R+1 square)", "3"},
            {"cost", T::kString, "Matching cost", "ncc", {}, false, false, {"ncc", "sad"}},
            {"normals", T::kVec3List,
             "Plane normal X,Y,Z in the reference camera frame; repeat for several sweeps "
             "(default 0,0,1: fronto-parallel)",
             "", "--normal"},
            {"max_cost", T::kNumber, "Invalid above this best cost", "0.5"},
            {"min_texture", T::kNumber,
             "Invalid where the reference window's standard deviation is below this", "0.001"},
            {"channel", T::kString, "Grey channel of the frames", "raw"},
        },
        {"stereo"},
        {MapKind::kDepth, MapKind::kDisparity},
        "_plane_sweep.exr",
        &make,
        &check_truth,
    };
    return info;
}

}  // namespace depthsim::estimators
