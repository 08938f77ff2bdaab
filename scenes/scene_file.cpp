#include "scenes/scene_file.h"

#include "scenes/object_blocks.h"
#include "sim/error.h"

#include <fmt/format.h>

#include <limits>

namespace depthsim::scenes {

namespace fs = std::filesystem;

std::vector<std::string> SceneFile::instance_names() const {
    std::vector<std::string> out;
    for (const sim::Instance& i : world.instances) out.push_back(i.name);
    return out;
}

std::vector<std::string> SceneFile::material_names() const {
    std::vector<std::string> out;
    for (const sim::Material& m : world.materials) out.push_back(m.name);
    return out;
}

fs::path builtin_scene_path(const std::string& name) {
    return fs::path(DEPTHSIM_BUILTIN_SCENES_DIR) / (name + ".json");
}

SceneFile load_scene_file(const fs::path& path, const SensorBlockHandler& on_sensor) {
    SceneFile scene;
    scene.path = path;
    const std::string file = path.string();
    const sim::Params root = sim::Params::root(sim::read_json_file(file), file);
    root.allow_only(
        {"$schema", "description", "seed", "frames", "assets", "objects", "lights", "sensors"});
    if (root.has("$schema")) root.string("$schema");
    if (root.has("description")) root.string("description");
    scene.seed = static_cast<std::uint64_t>(
        root.integer("seed", 0, 0, std::numeric_limits<std::int64_t>::max()));
    if (const auto frames = root.optional_object("frames")) {
        scene.frames.count = frames->integer("count", 1, 1, 100'000'000);
        scene.frames.rate_hz = frames->number("rate_hz", 30.0, sim::Range::positive());
        frames->finish();
    } else {
        root.record("frames", {{"count", 1}, {"rate_hz", 30.0}});
    }

    const fs::path scene_dir = path.parent_path();
    const std::vector<sim::Params> assets = root.objects("assets");
    for (std::size_t i = 0; i < assets.size(); ++i) {
        read_asset(assets[i], i, scene_dir, scene.world, scene.warnings);
    }
    const std::vector<sim::Params> objects = root.objects("objects");
    for (std::size_t i = 0; i < objects.size(); ++i) read_object(objects[i], i, scene.world);
    for (const sim::Params& light : root.objects("lights")) read_light(light, scene.world);

    if (!root.has("sensors")) root.fail("sensors", "is required (an array of sensor objects)");
    const std::vector<sim::Params> sensors = root.objects("sensors");
    if (sensors.empty()) root.fail("sensors", "must list at least one sensor");
    for (std::size_t i = 0; i < sensors.size(); ++i) on_sensor(sensors[i], i);

    root.finish();
    scene.resolved = root.resolved();
    return scene;
}

}  // namespace depthsim::scenes
