#pragma once
// The scene file: JSON describing the world (glTF assets, procedural objects,
// lights) and the sensors. Format: docs/scene-file.md, schema in
// scenes/scene.schema.json. Sensor blocks are not interpreted here: each is handed,
// with its location, to a callback (tools/pipeline passes them to sensors::make_sensor).

#include "sim/params.h"
#include "sim/scene_desc.h"

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace depthsim::scenes {

/// The top-level "frames" block: how many frames the scene has and their rate.
struct FrameTiming {
    std::int64_t count = 1;
    double rate_hz = 30.0;
};

struct SceneFile {
    std::filesystem::path path;
    std::uint64_t seed = 0;
    FrameTiming frames;
    sim::SceneDesc world;
    std::vector<std::string> warnings;  // e.g. glTF features rendered approximately
    nlohmann::json resolved;            // the whole file with defaults filled in
    /// Display names of instances and materials, index-aligned with `world`.
    std::vector<std::string> instance_names() const;
    std::vector<std::string> material_names() const;
};

/// Called once per element of "sensors", in order, with its block.
using SensorBlockHandler = std::function<void(const sim::Params& block, std::size_t index)>;

/// Reads and validates a scene file and every asset it names. Throws ConfigError
/// ("scene.json: /objects/2/radius_m: must be > 0, got -1") for any bad input,
/// including errors the handler throws; nothing is rendered or written.
SceneFile load_scene_file(const std::filesystem::path& path, const SensorBlockHandler& on_sensor);

/// Path of a built-in scene (scenes/builtin/<name>.json).
std::filesystem::path builtin_scene_path(const std::string& name = "default");

}  // namespace depthsim::scenes
