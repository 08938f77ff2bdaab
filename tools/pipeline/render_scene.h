#pragma once
// Loading and rendering a scene file: the library calls behind `depthsim render`, shared
// with `depthsim leaderboard` so that both write exactly the same frames.

#include "scenes/scene_file.h"
#include "sensors/sensor.h"

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace depthsim::pipeline {

/// A scene file read and validated together with every sensor it declares.
struct LoadedScene {
    std::filesystem::path path;
    scenes::SceneFile file;
    std::vector<std::unique_ptr<sensors::Sensor>> sensors;
};

/// Reads `scene_path` and builds its sensors (names must be unique); throws
/// sim::ConfigError naming the file and JSON path. Nothing is written.
LoadedScene load_scene(const std::filesystem::path& scene_path);

/// Called after each (frame, sensor) capture with the number of captures done so far.
using RenderStep = std::function<void(std::int64_t done, const std::string& detail)>;

/// Renders frames [frame_begin, frame_end) of every sensor of `loaded` into
/// OUT/<sensor>/[<view>/]<frame>.* with `seed`, stamping each sidecar with the seed, the
/// program, the scene file's name and hash and the instance/material tables. Returns the
/// files written per folder. Throws sim::OutputError naming a file that cannot be written,
/// and sim::Interrupted, saying where the run stopped and how to finish it, once SIGINT or
/// SIGTERM arrived under sim::InterruptHandlers (every file written is then complete).
std::map<std::string, std::vector<std::filesystem::path>> render_scene(
    LoadedScene loaded, const std::filesystem::path& out, std::int64_t frame_begin,
    std::int64_t frame_end, std::uint64_t seed, const RenderStep& on_step = {});

}  // namespace depthsim::pipeline
