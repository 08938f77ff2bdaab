#pragma once
// Scene files for the stereo-rig tests: JSON text loaded through the scene loader
// and the sensor registry, and a rig block whose left camera is the world frame
// (identity world_from_camera: x right, y down, z forward), so the right camera's
// centre is at (baseline, 0, 0).

#include "sensors/sensor.h"
#include "tests/support/scene_loading.h"

#include <fmt/format.h>

#include <memory>
#include <string>
#include <vector>

namespace depthsim::sensors::stereo_test {

using Loaded = testing::LoadedScene;

/// The scene file `json` with its sensors (testing::load_scene()).
inline Loaded load(const std::string& json) { return testing::load_scene(json); }

inline std::vector<SensorFrame> capture(const Loaded& l, std::uint64_t seed = 3) {
    FrameRequest request;
    request.seed = seed;
    return l.sensors.at(0)->capture(*l.scene, request);
}

/// A stereo block: w x h pixels, focal length f px, centred principal point, the
/// left camera at the world origin looking along +z, 1 sample per pixel and direct
/// light only unless `extra` has its own "render", plus `extra` keys.
inline std::string rig_block(int w, int h, double f, double baseline_m, const std::string& extra) {
    const bool own_render = extra.find("\"render\"") != std::string::npos;
    return fmt::format(
        R"({{"name": "rig", "type": "stereo", "width": {}, "height": {},
        "intrinsics": {{"fx": {}, "fy": {}, "cx": {}, "cy": {}}},
        "pose": {{"world_from_camera": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}},
        "baseline_m": {}{}{}}})",
        w, h, f, f, 0.5 * (w - 1), 0.5 * (h - 1), baseline_m,
        own_render ? "" : R"(, "render": {"samples_per_pixel": 1, "max_bounces": 1})",
        extra.empty() ? "" : ", " + extra);
}

/// A square plane of side `size_m` facing the rig at depth `z_m` (its centre at x_m).
inline std::string plane_at(double z_m, double size_m = 100.0, double x_m = 0.0,
                            const std::string& material = "") {
    return fmt::format(R"({{"shape": "plane", "size_m": [{}, {}],
        "transform": {{"translation_m": [{}, 0, {}]}}{}}})",
                       size_m, size_m, x_m, z_m,
                       material.empty() ? "" : ", \"material\": " + material);
}

/// A scene of `objects` and one sensor, lit by `lights` (default: uniform ambient light).
inline std::string scene_json(
    const std::string& objects, const std::string& sensor,
    const std::string& lights = R"({"type": "ambient", "radiance_w_m2_sr": 1})") {
    return R"({"objects": [)" + objects + R"(], "lights": [)" + lights + R"(], "sensors": [)" +
           sensor + "]}";
}

}  // namespace depthsim::sensors::stereo_test
