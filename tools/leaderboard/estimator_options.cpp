// Estimator entries of a suite manifest. Options per type (all optional unless noted):
//
// | type             | sensor            | kinds            | options                        |
// |------------------|-------------------|------------------|--------------------------------|
// | stereo           | stereo            | disparity        | method bm|asw|sgm (required), |
// |                  |                   |                  | max_disp (required, px),       |
// |                  |                   |                  | cost, window (px), fill (false)|
// | plane_sweep      | stereo            | disparity, depth | views (>= 2 rig views, the     |
// |                  |                   |                  | first the reference "left"),   |
// |                  |                   |                  | depth_min_m, depth_max_m       |
// |                  |                   |                  | (required), planes (128),      |
// |                  |                   |                  | window_radius (3), cost        |
// |                  |                   |                  | ncc|sad, max_cost (0.5)        |
// | structured_light | structured_light  | depth            | use_phase (true), use_rows     |
// |                  |                   |                  | (true)                         |
// | tof_cw           | tof_cw            | range            | min_amplitude_e (10),          |
// |                  |                   |                  | flying_pixels_m (off)          |
// | tof_pulsed       | tof_pulsed        | range            | min_signal (estimator default) |

#include "tools/leaderboard/estimator_options.h"

#include "sim/error.h"

#include <fmt/format.h>

#include <algorithm>
#include <map>
#include <regex>

namespace depthsim::tools::leaderboard {

namespace scoring = estimators::scoring;
namespace stereo = estimators::stereo;

namespace {

struct TypeInfo {
    EstimatorType type;
    const char* name;
    const char* sensor_type;
    std::vector<scoring::MapKind> kinds;
};

const std::vector<TypeInfo>& type_table() {
    static const std::vector<TypeInfo> table = {
        {EstimatorType::kStereo, "stereo", "stereo", {scoring::MapKind::kDisparity}},
        {EstimatorType::kPlaneSweep,
         "plane_sweep",
         "stereo",
         {scoring::MapKind::kDisparity, scoring::MapKind::kDepth}},
        {EstimatorType::kStructuredLight,
         "structured_light",
         "structured_light",
         {scoring::MapKind::kDepth}},
        {EstimatorType::kTofCw, "tof_cw", "tof_cw", {scoring::MapKind::kRange}},
        {EstimatorType::kTofPulsed, "tof_pulsed", "tof_pulsed", {scoring::MapKind::kRange}},
    };
    return table;
}

void parse_stereo(const sim::Params& o, const SuiteScene& scene, EstimatorSpec& spec) {
    static const std::map<std::string, stereo::StereoMethod> methods = {
        {"bm", stereo::StereoMethod::kBm},
        {"asw", stereo::StereoMethod::kAsw},
        {"sgm", stereo::StereoMethod::kSgm}};
    static const std::map<std::string, stereo::MatchingCost> costs = {
        {"ad", stereo::MatchingCost::kAd},
        {"bt", stereo::MatchingCost::kBt},
        {"sad", stereo::MatchingCost::kSad},
        {"ncc", stereo::MatchingCost::kNcc},
        {"census", stereo::MatchingCost::kCensus}};
    stereo::StereoOptions s;
    s.method = methods.at(o.choice("method", {"bm", "asw", "sgm"}));
    s.max_disparity = static_cast<int>(o.integer("max_disp", 1, scene.width));
    if (o.has("cost")) s.cost = costs.at(o.choice("cost", {"ad", "bt", "sad", "ncc", "census"}));
    if (o.has("window")) s.window = static_cast<int>(o.integer("window", 1, 255));
    s.fill = o.boolean("fill", false);
    try {
        spec.stereo = stereo::resolve(s);
    } catch (const sim::UsageError& e) {
        o.fail("", e.what());
    }
    spec.options = stereo::to_json(spec.stereo);
}

void parse_plane_sweep(const sim::Params& o, EstimatorSpec& spec) {
    const nlohmann::json& views = o.raw("views");
    if (!views.is_array() || views.size() < 2) {
        o.fail_value("views", "must be an array of at least 2 rig view names");
    }
    for (const nlohmann::json& v : views) {
        if (!v.is_string()) o.fail_value("views", "must be an array of rig view names");
        spec.sweep_views.push_back(v.get<std::string>());
    }
    if (spec.sweep_views.front() != "left") {
        o.fail_value("views", "must start with \"left\", the scored reference view");
    }
    estimators::PlaneSweepOptions& p = spec.sweep;
    p.depth_min_m = o.number("depth_min_m", sim::Range::positive());
    p.depth_max_m = o.number("depth_max_m", sim::Range::greater_than(p.depth_min_m));
    p.planes = static_cast<int>(o.integer("planes", 128, 3, 4096));
    p.window_radius = static_cast<int>(o.integer("window_radius", 3, 1, 32));
    p.cost = o.choice("cost", {"ncc", "sad"}, "ncc") == "sad" ? estimators::SweepCost::kSad
                                                              : estimators::SweepCost::kNcc;
    p.max_cost = o.number("max_cost", p.max_cost, sim::Range::positive());
    spec.options = {{"views", spec.sweep_views},
                    {"depth_min_m", p.depth_min_m},
                    {"depth_max_m", p.depth_max_m},
                    {"planes", p.planes},
                    {"window_radius", p.window_radius},
                    {"max_cost", p.max_cost},
                    {"cost", p.cost == estimators::SweepCost::kSad ? "sad" : "ncc"}};
}

void parse_options(const sim::Params& o, const SuiteScene& scene, EstimatorSpec& spec) {
    switch (spec.type) {
        case EstimatorType::kStereo:
            parse_stereo(o, scene, spec);
            break;
        case EstimatorType::kPlaneSweep:
            parse_plane_sweep(o, spec);
            break;
        case EstimatorType::kStructuredLight:
            spec.structured_light.use_phase = o.boolean("use_phase", true);
            spec.structured_light.use_rows = o.boolean("use_rows", true);
            spec.options = {{"use_phase", spec.structured_light.use_phase},
                            {"use_rows", spec.structured_light.use_rows}};
            break;
        case EstimatorType::kTofCw:
            spec.tof_cw.min_amplitude_e = o.number("min_amplitude_e", spec.tof_cw.min_amplitude_e,
                                                   sim::Range::non_negative());
            spec.tof_cw.flying_pixel_threshold_m =
                o.optional_number("flying_pixels_m", sim::Range::positive());
            spec.options = {{"min_amplitude_e", spec.tof_cw.min_amplitude_e}};
            if (spec.tof_cw.flying_pixel_threshold_m) {
                spec.options["flying_pixels_m"] = *spec.tof_cw.flying_pixel_threshold_m;
            }
            break;
        case EstimatorType::kTofPulsed:
            if (const auto s = o.optional_number("min_signal", sim::Range::non_negative())) {
                spec.tof_pulsed.min_signal_e = *s;
                spec.tof_pulsed.min_signal_counts = *s;
            }
            spec.options = {{"min_signal_e", spec.tof_pulsed.min_signal_e},
                            {"min_signal_counts", spec.tof_pulsed.min_signal_counts}};
            break;
    }
}

}  // namespace

std::string to_string(EstimatorType type) {
    for (const TypeInfo& t : type_table()) {
        if (t.type == type) return t.name;
    }
    return "?";
}

EstimatorSpec parse_estimator(const sim::Params& block, const SuiteScene& scene) {
    block.allow_only({"id", "type", "options"});
    EstimatorSpec spec;
    spec.id = block.string("id");
    if (!std::regex_match(spec.id, std::regex("[a-z0-9_]+"))) {
        block.fail_value("id", "must be lower-case letters, digits and _");
    }
    const std::string type =
        block.choice("type", {"stereo", "plane_sweep", "structured_light", "tof_cw", "tof_pulsed"});
    const auto info = std::find_if(type_table().begin(), type_table().end(),
                                   [&](const TypeInfo& t) { return t.name == type; });
    spec.type = info->type;
    if (scene.sensor_type != info->sensor_type) {
        block.fail_value("type", fmt::format("needs a {} sensor, and sensor \"{}\" is {}",
                                             info->sensor_type, scene.sensor, scene.sensor_type));
    }
    if (std::find(info->kinds.begin(), info->kinds.end(), scene.kind) == info->kinds.end()) {
        block.fail_value("type", fmt::format("cannot be scored as {} (the scene's kind)",
                                             scoring::to_string(scene.kind)));
    }
    parse_options(block.object("options"), scene, spec);
    return spec;
}

}  // namespace depthsim::tools::leaderboard
