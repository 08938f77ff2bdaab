// Reading a suite manifest (see suite.h).

#include "tools/pipeline/leaderboard/suite.h"

#include "scenes/scene_file.h"
#include "sim/error.h"
#include "sim/frame_io.h"
#include "sim/params.h"
#include "tools/pipeline/leaderboard/suite_estimator.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <regex>
#include <set>

namespace depthsim::pipeline::leaderboard {

namespace fs = std::filesystem;
namespace scoring = estimators::scoring;

namespace {

fs::path suites_dir() { return scenes::builtin_scene_path("suites/x").parent_path(); }

const nlohmann::json* find_sensor(const nlohmann::json& scene, const std::string& name) {
    if (!scene.contains("sensors") || !scene["sensors"].is_array()) return nullptr;
    for (const nlohmann::json& s : scene["sensors"]) {
        if (s.is_object() && s.value("name", std::string()) == name) return &s;
    }
    return nullptr;
}

// Reads what the leaderboard needs of the scene file: the scored sensor's type and size
// and the frame count. The full validation happens when the scene is loaded to render.
void read_scene_facts(const sim::Params& entry, SuiteScene& scene) {
    const nlohmann::json document = sim::read_json_file(scene.file.string());
    const nlohmann::json* sensor = find_sensor(document, scene.sensor);
    if (sensor == nullptr) {
        entry.fail_value("sensor", fmt::format("must name a sensor of {}", scene.file.string()));
    }
    const auto dimension = [&](const char* key) {
        if (!sensor->contains(key) || !(*sensor)[key].is_number_integer()) {
            entry.fail("sensor", fmt::format("sensor \"{}\" of {} has no integer {}", scene.sensor,
                                             scene.file.string(), key));
        }
        return (*sensor)[key].get<int>();
    };
    scene.sensor_type = sensor->value("type", std::string());
    scene.width = dimension("width");
    scene.height = dimension("height");
    scene.frames = document.contains("frames") ? document["frames"].value("count", 1) : 1;
}

scoring::MapKind parse_kind(const sim::Params& entry) {
    const std::string kind = entry.choice("kind", {"disparity", "depth", "range"});
    return kind == "disparity" ? scoring::MapKind::kDisparity
           : kind == "depth"   ? scoring::MapKind::kDepth
                               : scoring::MapKind::kRange;
}

void parse_masks(const sim::Params& entry, SuiteScene& scene) {
    const nlohmann::json& masks = entry.raw("masks");
    static const std::set<std::string> known = {"nonocc", "disc", "proj_shadow", "mpi"};
    if (!masks.is_array()) entry.fail_value("masks", "must be an array of mask names");
    for (const nlohmann::json& m : masks) {
        if (!m.is_string() || known.count(m.get<std::string>()) == 0) {
            entry.fail_value("masks", fmt::format("must hold mask names, each one of: {}",
                                                  fmt::join(known, ", ")));
        }
        scene.masks.push_back(m.get<std::string>());
    }
    scene.main_mask = entry.string("main_mask");
    if (scene.main_mask != "all" &&
        std::find(scene.masks.begin(), scene.masks.end(), scene.main_mask) == scene.masks.end()) {
        entry.fail_value("main_mask", "must be \"all\" or one of the scene's masks");
    }
}

SuiteScene parse_scene(const sim::Params& entry, const fs::path& manifest,
                       const estimators::EstimatorRegistry& registry) {
    entry.allow_only({"name", "file", "sensor", "kind", "main_mask", "masks", "estimators"});
    SuiteScene scene;
    scene.name = entry.string("name");
    if (!std::regex_match(scene.name, std::regex("[a-z0-9_]+"))) {
        entry.fail_value("name", "must be lower-case letters, digits and _");
    }
    scene.file = fs::absolute(manifest.parent_path() / entry.string("file"));
    std::error_code ec;
    if (!fs::is_regular_file(scene.file, ec)) {
        entry.fail_value("file", "must name a scene file beside the manifest");
    }
    scene.sensor = entry.string("sensor");
    read_scene_facts(entry, scene);
    scene.kind = parse_kind(entry);
    parse_masks(entry, scene);
    std::set<std::string> ids;
    for (const sim::Params& e : entry.objects("estimators")) {
        EstimatorSpec spec = parse_estimator(e, scene, registry);
        if (!ids.insert(spec.id).second) e.fail_value("id", "must be unique within the scene");
        scene.estimators.push_back(std::move(spec));
    }
    return scene;
}

}  // namespace

std::vector<std::string> builtin_suites() {
    std::vector<std::string> names;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(suites_dir(), ec)) {
        if (fs::is_regular_file(e.path() / "suite.json", ec)) {
            names.push_back(e.path().filename().string());
        }
    }
    std::sort(names.begin(), names.end());
    return names;
}

fs::path suite_manifest(const std::string& name_or_path) {
    std::error_code ec;
    if (name_or_path.find('/') != std::string::npos || name_or_path.ends_with(".json")) {
        if (!fs::is_regular_file(name_or_path, ec)) {
            throw sim::UsageError(fmt::format("--suite {}: no such suite file", name_or_path));
        }
        return fs::path(name_or_path);
    }
    const std::vector<std::string> names = builtin_suites();
    if (std::find(names.begin(), names.end(), name_or_path) == names.end()) {
        throw sim::UsageError(fmt::format(
            "--suite {}: unknown suite, expected one of: {} (or a path to a suite.json)",
            name_or_path, fmt::join(names, ", ")));
    }
    return suites_dir() / name_or_path / "suite.json";
}

Suite load_suite(const fs::path& manifest, const estimators::EstimatorRegistry& registry) {
    const std::string file = manifest.string();
    const sim::Params root = sim::Params::root(sim::read_json_file(file), file);
    root.allow_only({"name", "version", "description", "scenes"});
    Suite suite;
    suite.manifest = manifest;
    suite.name = root.string("name");
    suite.version = static_cast<int>(root.integer("version", 1, 1000000));
    suite.description = root.string("description", "");
    std::set<std::string> names;
    for (const sim::Params& entry : root.objects("scenes")) {
        SuiteScene scene = parse_scene(entry, manifest, registry);
        if (!names.insert(scene.name).second) entry.fail_value("name", "must be unique");
        suite.scenes.push_back(std::move(scene));
    }
    if (suite.scenes.empty()) root.fail("scenes", "must list at least one scene");
    root.finish();
    return suite;
}

fs::path truth_frame_path(const SuiteScene& scene, const fs::path& frames_dir, std::int64_t frame) {
    const fs::path dir = scene.sensor_type == "stereo" ? frames_dir / scene.sensor / "left"
                                                       : frames_dir / scene.sensor;
    return dir / (sim::frame_stem(frame) + ".exr");
}

}  // namespace depthsim::pipeline::leaderboard
