#pragma once
// Loading and rendering a scene file: the library calls behind `depthsim render`, shared
// with `depthsim leaderboard` so that both write exactly the same frames.

#include "scenes/scene_file.h"
#include "sensors/sensor.h"
#include "tools/pipeline/frame_pacer.h"
#include "tools/pipeline/render_stats.h"

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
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

/// Called after each (frame, sensor) capture is written with the number written so far.
using RenderStep = std::function<void(std::int64_t done, const std::string& detail)>;

/// One capture of a run whose sensors keep their own clocks (sensors/sensor_clock.h): the
/// sensor, its frame number and the scene time it is triggered at.
struct Shot {
    double time_s = 0.0;
    std::size_t sensor = 0;
    std::int64_t frame = 0;
};

/// What render_scene() does besides rendering; none of it changes an output byte.
struct RenderOptions {
    RenderStep on_step;
    /// When set, every capture is timed into it, tracing included (render_stats.h).
    RenderStats* stats = nullptr;
    /// When set, paces the frames (frame_pacer.h; a new pacer, its schedule starting with the
    /// first frame): a frame's captures of every sensor are kept until it is due, then written.
    FramePacer* pacer = nullptr;
    /// With a pacer, called once per late frame with the warning (without "warning: ").
    std::function<void(const std::string&)> on_late;
    /// When set, every sensor renders the frames its clock triggers in [0, duration_s)
    /// instead of the frame range (--duration).
    std::optional<double> duration_s;
    /// The run's schedule() when the caller has it already (for its progress total), so
    /// that it is not computed twice; computed by render_scene() otherwise.
    const std::vector<Shot>* schedule = nullptr;
};

/// True if the run has more than the scene's one clock: --duration, or a sensor with a
/// "clock" of its own.
bool has_own_clocks(const LoadedScene& loaded, const RenderOptions& options);

/// The most frames of one sensor a --duration may schedule (as frames.count).
inline constexpr std::int64_t kMaxScheduledFrames = 100'000'000;

/// The captures of such a run in the order they are taken: by time, then by sensor. Each
/// sensor's frames [frame_begin, frame_end), or with a duration those triggered in
/// [0, duration_s) (a UsageError if that is above kMaxScheduledFrames for a sensor).
std::vector<Shot> schedule(const LoadedScene& loaded, std::int64_t frame_begin,
                           std::int64_t frame_end, std::uint64_t seed,
                           const RenderOptions& options);

/// The slowest rate --realtime paces: a frame every 1000 s.
inline constexpr double kMinRealtimeRateHz = 1e-3;
/// The scene's frames.rate_hz for --realtime; throws sim::ConfigError at /frames/rate_hz if it
/// is below kMinRealtimeRateHz.
double realtime_rate_hz(const LoadedScene& loaded);

/// Renders frames [frame_begin, frame_end) of every sensor of `loaded` (with own clocks,
/// the shots of schedule(), in order) into
/// OUT/<sensor>/[<view>/]<frame>.* with `seed`, stamping each sidecar with the seed, the
/// program, the scene file's name and hash and the instance/material tables. Returns the
/// files written per folder. Throws sim::OutputError naming a file that cannot be written,
/// and sim::Interrupted, saying where the run stopped and how to finish it, once SIGINT or
/// SIGTERM arrived under sim::InterruptHandlers (every file written is then complete).
std::map<std::string, std::vector<std::filesystem::path>> render_scene(
    LoadedScene loaded, const std::filesystem::path& out, std::int64_t frame_begin,
    std::int64_t frame_end, std::uint64_t seed, const RenderOptions& options = {});

}  // namespace depthsim::pipeline
