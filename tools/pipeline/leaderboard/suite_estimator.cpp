// Suite estimator entries through the registry (see suite_estimator.h).

#include "tools/pipeline/leaderboard/suite_estimator.h"

#include "sim/error.h"
#include "sim/frame_io.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <regex>

namespace depthsim::pipeline::leaderboard {

namespace fs = std::filesystem;
using estimators::EstimatorInfo;
using estimators::MapKind;

namespace {

// The estimator the entry's type names: a registry name, or a family's member.
const EstimatorInfo& chosen_estimator(const sim::Params& block, const sim::Params& options,
                                      const SuiteScene& scene,
                                      const estimators::EstimatorRegistry& registry) {
    const std::string type = block.string("type");
    if (const EstimatorInfo* info = registry.find(type)) return *info;
    const estimators::EstimatorFamily* family = registry.find_family(type);
    if (family == nullptr) {
        std::vector<std::string> names;
        for (const EstimatorInfo* e : registry.estimators()) names.emplace_back(e->name);
        for (const auto& f : registry.families()) names.emplace_back(f.name);
        block.fail_value("type",
                         fmt::format("must be an estimator or family: {}", fmt::join(names, ", ")));
    }
    if (!family->selector.empty()) return registry.member_by_selector(*family, options);
    if (const EstimatorInfo* info = registry.member_for_sensor(*family, scene.sensor_type)) {
        return *info;
    }
    block.fail_value("type", fmt::format("has no estimator for sensor \"{}\" ({})", scene.sensor,
                                         scene.sensor_type));
}

void check_fits_scene(const sim::Params& block, const EstimatorInfo& info,
                      const SuiteScene& scene) {
    const auto& types = info.sensor_types;
    if (std::find(types.begin(), types.end(), scene.sensor_type) == types.end()) {
        block.fail_value("type", fmt::format("needs a {} sensor, and sensor \"{}\" is {}",
                                             types.front(), scene.sensor, scene.sensor_type));
    }
    if (std::find(info.kinds.begin(), info.kinds.end(), scene.kind) == info.kinds.end()) {
        block.fail_value("type", fmt::format("cannot be scored as {} (the scene's kind)",
                                             estimators::to_string(scene.kind)));
    }
}

// The rig views the options name for each input ("views": ["left", "right"]).
void read_views(const sim::Params& options, const EstimatorInfo& info, EstimatorSpec& spec) {
    for (const estimators::InputSpec& in : info.inputs) {
        const std::string name(in.name);
        if (in.suites_omit || !options.has(name)) continue;
        const nlohmann::json& v = options.raw(name);
        std::vector<std::string> views;
        if (!in.many && v.is_string()) views.push_back(v.get<std::string>());
        if (in.many && v.is_array()) {
            for (const nlohmann::json& e : v) {
                if (!e.is_string()) views.clear();
                if (!e.is_string()) break;
                views.push_back(e.get<std::string>());
            }
        }
        if (views.empty() || views.size() < (in.many ? in.min_files : 1)) {
            options.fail_value(name, in.many ? fmt::format("must be an array of at least {} rig "
                                                           "view names",
                                                           in.min_files)
                                             : "must be the name of a rig view");
        }
        spec.views[name] = std::move(views);
        spec.options[name] = v;
    }
}

// The first of <stem><suffix>.exr (suffix from `prefer`) and <stem>.exr that exists.
fs::path frame_file(const fs::path& dir, std::int64_t frame, const estimators::InputSpec& in) {
    const std::string stem = sim::frame_stem(frame);
    std::error_code ec;
    for (std::string_view suffix : in.prefer_suffixes) {
        const fs::path p = dir / (stem + std::string(suffix) + ".exr");
        if (fs::exists(p, ec)) return p;
    }
    return dir / (stem + ".exr");
}

// The estimate must be of the view the scene is scored on (its pixels are scored).
void check_reference(const sim::Params& options, const EstimatorSpec& spec,
                     const SuiteScene& scene) {
    const fs::path ref = spec.estimator->reference(suite_inputs(spec, scene, "", 0));
    const fs::path scored = truth_frame_path(scene, "", 0);
    if (ref != scored) {
        options.fail("", fmt::format("must make the estimate of the scored view {}, not of {}",
                                     scored.generic_string(), ref.generic_string()));
    }
}

// Depth -> disparity for a rectified rig: d = f b / Z; an invalid depth stays invalid
// (NaN) rather than becoming the disparity 0 of a point at infinity.
void depth_to_disparity(std::vector<float>& values, const fs::path& reference) {
    fs::path sidecar = reference;
    sidecar.replace_extension(".json");
    const nlohmann::json meta = sim::read_json_file(sidecar.string());
    const nlohmann::json& rig = meta.value("rig", nlohmann::json::object());
    if (!rig.contains("focal_length_px") || !rig.contains("baseline_m")) {
        throw sim::ConfigError(sidecar.string(), "/rig",
                               "must hold focal_length_px and baseline_m (a rectified rig) to "
                               "convert depth to disparity");
    }
    const double fb = rig["focal_length_px"].get<double>() * rig["baseline_m"].get<double>();
    for (float& v : values) {
        v = std::isfinite(v) && v > 0.0f ? static_cast<float>(fb / v)
                                         : std::numeric_limits<float>::quiet_NaN();
    }
}

}  // namespace

EstimatorSpec parse_estimator(const sim::Params& block, const SuiteScene& scene,
                              const estimators::EstimatorRegistry& registry) {
    block.allow_only({"id", "type", "options"});
    EstimatorSpec spec;
    spec.id = block.string("id");
    if (!std::regex_match(spec.id, std::regex("[a-z0-9_]+"))) {
        block.fail_value("id", "must be lower-case letters, digits and _");
    }
    spec.type = block.string("type");
    const sim::Params options = block.object("options");
    spec.info = &chosen_estimator(block, options, scene, registry);
    check_fits_scene(block, *spec.info, scene);
    read_views(options, *spec.info, spec);
    spec.estimator = spec.info->make(options);
    spec.estimator->check_image_size(scene.width, scene.height);
    check_reference(options, spec, scene);
    nlohmann::json recorded = spec.estimator->options();
    for (const auto& [key, value] : spec.options.items()) recorded[key] = value;
    spec.options = std::move(recorded);
    return spec;
}

estimators::EstimateInputs suite_inputs(const EstimatorSpec& spec, const SuiteScene& scene,
                                        const fs::path& frames_dir, std::int64_t frame) {
    const bool rig = scene.sensor_type == "stereo";  // a rig writes one folder per view
    estimators::EstimateInputs inputs;
    for (const estimators::InputSpec& in : spec.info->inputs) {
        if (in.suites_omit) continue;
        const std::string name(in.name);
        const auto given = spec.views.find(name);
        const std::vector<std::string> views =
            given != spec.views.end() ? given->second
                                      : std::vector<std::string>{rig ? std::string(in.view) : ""};
        for (const std::string& view : views) {
            const fs::path dir = frames_dir / scene.sensor / view;
            inputs.files[name].push_back(
                frame_file(view.empty() ? frames_dir / scene.sensor : dir, frame, in));
        }
    }
    return inputs;
}

Prediction run_estimator(const EstimatorSpec& spec, const SuiteScene& scene,
                         const fs::path& frames_dir, std::int64_t frame) {
    const estimators::EstimateInputs inputs = suite_inputs(spec, scene, frames_dir, frame);
    const estimators::Estimate e = spec.estimator->estimate(inputs);
    const auto map = e.maps.floats(e.map_channel);
    Prediction p{e.maps.width(), e.maps.height(), std::vector<float>(map.begin(), map.end()),
                 e.seconds};
    if (e.kind == scene.kind) return p;
    DS_CHECK(e.kind == MapKind::kDepth && scene.kind == MapKind::kDisparity,
             "no conversion of {} to {}", estimators::to_string(e.kind),
             estimators::to_string(scene.kind));
    depth_to_disparity(p.values, e.reference);
    return p;
}

}  // namespace depthsim::pipeline::leaderboard
