// The library calls behind `depthsim render` (see render_scene.h).

#include "tools/pipeline/render_scene.h"

#include "sensors/registry.h"
#include "sim/error.h"
#include "sim/frame_io.h"
#include "sim/interrupt.h"
#include "sim/params.h"
#include "sim/scene.h"
#include "sim/trace_clock.h"

#include <fmt/format.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>

namespace depthsim::pipeline {

namespace fs = std::filesystem;

namespace {

std::uint64_t fnv1a64(const std::string& bytes) {
    std::uint64_t hash = 0xcbf29ce484222325ull;
    for (unsigned char c : bytes) {
        hash ^= c;
        hash *= 0x100000001b3ull;
    }
    return hash;
}

std::string read_bytes(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

nlohmann::json id_table(const std::vector<std::string>& names) {
    nlohmann::json table = nlohmann::json::array();
    for (std::size_t i = 0; i < names.size(); ++i) {
        table.push_back({{"id", i + 1}, {"name", names[i]}});
    }
    return table;
}

}  // namespace

LoadedScene load_scene(const fs::path& scene_path) {
    LoadedScene loaded;
    loaded.path = scene_path;
    std::map<std::string, std::size_t> names;
    loaded.file =
        scenes::load_scene_file(scene_path, [&](const sim::Params& block, std::size_t index) {
            auto sensor = sensors::make_sensor(block);
            const auto [it, inserted] = names.emplace(sensor->name(), index);
            if (!inserted) {
                block.fail_value(
                    "name", fmt::format("must be unique (also used by /sensors/{})", it->second));
            }
            loaded.sensors.push_back(std::move(sensor));
        });
    return loaded;
}

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

// What every frame's sidecar is stamped with, besides the sensor's own metadata.
struct FrameStamp {
    std::uint64_t seed = 0;
    nlohmann::json scene_info, instances, materials;
};

// One sensor's capture of a frame, until its files are written.
struct Capture {
    const sensors::Sensor* sensor = nullptr;
    std::vector<sensors::SensorFrame> views;
    sensors::CaptureTiming timing;
    double capture_s = 0.0;
};

// Stamps and writes the files of `capture`, adding them to `written` per folder.
void write_capture(Capture& capture, std::int64_t frame, const FrameStamp& stamp,
                   const fs::path& out, std::map<std::string, std::vector<fs::path>>& written) {
    const sensors::Sensor& sensor = *capture.sensor;
    for (sensors::SensorFrame& view : capture.views) {
        nlohmann::json& meta = view.frame.metadata();
        meta["seed"] = stamp.seed;
        meta["program"] = {{"name", "depthsim"}, {"version", DEPTHSIM_VERSION}};
        meta["scene"] = stamp.scene_info;
        meta["instances"] = stamp.instances;
        meta["materials"] = stamp.materials;
        const fs::path dir =
            view.view.empty() ? out / sensor.name() : out / sensor.name() / view.view;
        for (fs::path& p : sim::write_frame_files(view.frame, dir, frame, view.suffix)) {
            written[dir.string()].push_back(std::move(p));
        }
    }
    for (fs::path& p : sensor.write_exports(capture.views, out / sensor.name(), frame)) {
        written[p.parent_path().string()].push_back(std::move(p));
    }
}

// "interrupted by SIGTERM at frame 3, sensor "tof": frames 0 to 2 are complete (7 of 12
// captures written); --frames 3:4 renders the rest". `at` says where in the frame.
std::string where_stopped(const std::string& reason, std::int64_t frame_begin, std::int64_t frame,
                          std::int64_t frame_end, const std::string& at, std::int64_t done,
                          std::int64_t total) {
    const std::string complete =
        frame == frame_begin ? "no frame is complete"
        : frame - 1 == frame_begin
            ? fmt::format("frame {} is complete", frame_begin)
            : fmt::format("frames {} to {} are complete", frame_begin, frame - 1);
    return fmt::format(
        "{} at frame {}, {}: {} ({} of {} captures written); --frames {}:{} renders the rest",
        reason, frame, at, complete, done, total, frame, frame_end);
}

// "realtime: frame 12 was 11.3 ms late: sensor "tof" took 38.2 ms (the slowest of 2, 44.6 ms
// together), 22.4 fps against the scene's 30 Hz".
std::string late_warning(std::int64_t frame, const PacedFrame& paced,
                         const std::vector<Capture>& captures, double rate_hz) {
    const Capture* slowest = &captures.front();
    double together_s = 0.0;
    for (const Capture& c : captures) {
        if (c.capture_s > slowest->capture_s) slowest = &c;
        together_s += c.capture_s;
    }
    const std::string of_all = captures.size() == 1
                                   ? ""
                                   : fmt::format(" (the slowest of {}, {} together)",
                                                 captures.size(), duration_text(together_s));
    return fmt::format(
        "realtime: frame {} was {} late: sensor \"{}\" took {}{}, {:.3g} fps against "
        "the scene's {:g} Hz",
        frame, duration_text(paced.late_s), slowest->sensor->name(),
        duration_text(slowest->capture_s), of_all, paced.fps(), rate_hz);
}

int worker_threads() {
    const auto limit =
        tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism);
    return static_cast<int>(std::min<std::size_t>(
        limit, static_cast<std::size_t>(tbb::this_task_arena::max_concurrency())));
}

// The frame loop of render_scene(), one frame at a time.
class FrameLoop {
  public:
    FrameLoop(const LoadedScene& loaded, sim::Scene& scene, const fs::path& out,
              std::int64_t frame_begin, std::int64_t frame_end, FrameStamp stamp,
              const RenderOptions& options, std::int64_t shot_count)
        : m_loaded(loaded),
          m_scene(scene),
          m_out(out),
          m_begin(frame_begin),
          m_end(frame_end),
          m_stamp(std::move(stamp)),
          m_options(options),
          m_emissions(
              sensors::gather_emissions(loaded.sensors, loaded.file.frames.rate_hz, m_stamp.seed)),
          m_total(shot_count >= 0 ? shot_count
                                  : (frame_end - frame_begin) *
                                        static_cast<std::int64_t>(loaded.sensors.size())) {
        if (RenderStats* stats = m_options.stats) {
            m_scene.set_trace_clock(&m_trace_clock);
            stats->threads = worker_threads();
            stats->frame_begin = frame_begin;
            stats->frame_end = frame_end;
            for (const auto& sensor : loaded.sensors) stats->sensors.push_back(sensor->name());
        }
    }

    ~FrameLoop() { m_scene.set_trace_clock(nullptr); }
    FrameLoop(const FrameLoop&) = delete;
    FrameLoop& operator=(const FrameLoop&) = delete;

    std::map<std::string, std::vector<fs::path>> run(const std::vector<Shot>* shots) {
        const Clock::time_point start = Clock::now();
        if (shots != nullptr) {
            run_shots(*shots);
        } else {
            for (std::int64_t f = m_begin; f < m_end; ++f) render_frame(f);
        }
        if (RenderStats* stats = m_options.stats) {
            stats->elapsed_s = seconds_since(start);
            if (m_options.pacer) stats->pace = m_options.pacer->summary();
        }
        return std::move(m_written);
    }

  private:
    // The scene at frame f's time: the loaded scene itself unless something in it moves.
    const sim::Scene& scene_at(std::int64_t f) { return scene_at_time(frame_time_s(f)); }

    const sim::Scene& scene_at_time(double time_s) {
        if (!m_scene.moving()) return m_scene;
        if (!m_posed || m_posed->time_s() != time_s) {
            m_posed = m_scene.posed(time_s);
            if (m_options.stats) m_posed->set_trace_clock(&m_trace_clock);
        }
        return *m_posed;
    }

    // The captures of sensors with clocks of their own, one at a time in time order.
    void run_shots(const std::vector<Shot>& shots) {
        for (const Shot& shot : shots) {
            const sensors::Sensor& sensor = *m_loaded.sensors[shot.sensor];
            const double rate_hz = sensor.clock().rate(m_loaded.file.frames.rate_hz);
            Capture capture;
            try {
                capture = capture_at(scene_at_time(shot.time_s), shot.frame, shot.sensor,
                                     shot.time_s, 1.0 / rate_hz);
            } catch (const sim::Interrupted& e) {
                throw sim::Interrupted(
                    e.signal(),
                    fmt::format("{} at frame {} of sensor \"{}\" (t = {:g} s): {} of {} "
                                "captures written, each complete",
                                e.what(), shot.frame, sensor.name(), shot.time_s, m_done,
                                shots.size()));
            }
            finish(capture, shot.frame);
        }
    }

    double frame_time_s(std::int64_t f) const {
        return static_cast<double>(f) / m_loaded.file.frames.rate_hz;
    }

    void render_frame(std::int64_t f) {
        const sim::Scene& scene = scene_at(f);
        std::vector<Capture> held;  // with a pacer: the frame's captures until it is due
        for (std::size_t s = 0; s < m_loaded.sensors.size(); ++s) {
            Capture capture = capture_sensor(scene, f, s);
            if (m_options.pacer) {
                held.push_back(std::move(capture));
            } else {
                finish(capture, f);
            }
        }
        if (!m_options.pacer) return;
        const PacedFrame paced = release(f);
        if (paced.late() && m_options.on_late) {
            m_options.on_late(late_warning(f, paced, held, m_options.pacer->summary().rate_hz));
        }
        if (m_options.stats) m_options.stats->paced.push_back(paced);
        for (Capture& capture : held) finish(capture, f);
    }

    Capture capture_sensor(const sim::Scene& scene, std::int64_t f, std::size_t s) {
        try {
            return capture_at(scene, f, s, frame_time_s(f), 1.0 / m_loaded.file.frames.rate_hz);
        } catch (const sim::Interrupted& e) {
            throw sim::Interrupted(
                e.signal(), where_stopped(e.what(), m_begin, f, m_end,
                                          fmt::format("sensor \"{}\"", m_loaded.sensors[s]->name()),
                                          m_done, m_total));
        }
    }

    // Sensor s's frame f at `time_s`, the next one `period_s` later.
    Capture capture_at(const sim::Scene& scene, std::int64_t f, std::size_t s, double time_s,
                       double period_s) {
        Capture capture;
        capture.sensor = m_loaded.sensors[s].get();
        sensors::FrameRequest request;
        request.frame = f;
        request.time_s = time_s;
        request.frame_period_s = period_s;
        request.seed = m_stamp.seed;
        request.sensor_index = static_cast<std::uint32_t>(s);
        request.emissions = &m_emissions;
        if (m_options.stats) {
            capture.timing.trace = &m_trace_clock;
            request.timing = &capture.timing;
        }
        sim::check_interrupt();
        const Clock::time_point t0 = Clock::now();
        capture.views = capture.sensor->capture(scene, request);
        capture.capture_s = seconds_since(t0);
        return capture;
    }

    PacedFrame release(std::int64_t f) {
        try {
            return m_options.pacer->release();
        } catch (const sim::Interrupted& e) {
            throw sim::Interrupted(
                e.signal(), where_stopped(e.what(), m_begin, f, m_end, "waiting until it is due",
                                          m_done, m_total));
        }
    }

    // Writes a capture's files and records its time.
    void finish(Capture& capture, std::int64_t f) {
        const Clock::time_point t0 = Clock::now();
        write_capture(capture, f, m_stamp, m_out, m_written);
        if (RenderStats* stats = m_options.stats) {
            CaptureStats c =
                split_capture(capture.timing, capture.capture_s, seconds_since(t0), stats->threads);
            c.frame = f;
            c.sensor = capture.sensor->name();
            stats->captures.push_back(std::move(c));
        }
        capture.views.clear();
        ++m_done;
        if (m_options.on_step) {
            m_options.on_step(m_done, fmt::format("frame {} {}", f, capture.sensor->name()));
        }
    }

    const LoadedScene& m_loaded;
    sim::Scene& m_scene;
    const fs::path& m_out;
    const std::int64_t m_begin, m_end;
    const FrameStamp m_stamp;
    const RenderOptions& m_options;
    // Every sensor's light, seen by the others (built from m_stamp, declared before it).
    const sensors::EmissionSet m_emissions;
    const std::int64_t m_total;
    std::int64_t m_done = 0;
    sim::TraceClock m_trace_clock;
    std::unique_ptr<sim::Scene> m_posed;  // the scene at the current frame's time, if it moves
    std::map<std::string, std::vector<fs::path>> m_written;  // folder -> files
};

}  // namespace

double realtime_rate_hz(const LoadedScene& loaded) {
    const double rate_hz = loaded.file.frames.rate_hz;
    if (!(rate_hz >= kMinRealtimeRateHz)) {
        throw sim::ConfigError(loaded.path.string(), "/frames/rate_hz",
                               fmt::format("--realtime needs at least {:g} Hz (a frame every "
                                           "{:g} s), got {:g}",
                                           kMinRealtimeRateHz, 1.0 / kMinRealtimeRateHz, rate_hz));
    }
    return rate_hz;
}

std::map<std::string, std::vector<fs::path>> render_scene(LoadedScene loaded, const fs::path& out,
                                                          std::int64_t frame_begin,
                                                          std::int64_t frame_end,
                                                          std::uint64_t seed,
                                                          const RenderOptions& options) {
    FrameStamp stamp;
    stamp.seed = seed;
    stamp.instances = id_table(loaded.file.instance_names());
    stamp.materials = id_table(loaded.file.material_names());
    stamp.scene_info = {{"file", loaded.path.filename().string()},
                        {"fnv1a64", fmt::format("{:016x}", fnv1a64(read_bytes(loaded.path)))}};
    std::vector<Shot> computed;
    const std::vector<Shot>* shots = nullptr;
    if (has_own_clocks(loaded, options)) {
        DS_CHECK(options.pacer == nullptr, "--realtime with own clocks");
        if (options.schedule == nullptr) {
            computed = schedule(loaded, frame_begin, frame_end, seed, options);
        }
        shots = options.schedule != nullptr ? options.schedule : &computed;
    }
    sim::Scene scene(std::move(loaded.file.world));
    FrameLoop loop(loaded, scene, out, frame_begin, frame_end, std::move(stamp), options,
                   shots != nullptr ? static_cast<std::int64_t>(shots->size()) : -1);
    return loop.run(shots);
}

bool has_own_clocks(const LoadedScene& loaded, const RenderOptions& options) {
    if (options.duration_s) return true;
    return std::any_of(loaded.sensors.begin(), loaded.sensors.end(),
                       [](const auto& s) { return !s->clock().is_scene_clock(); });
}

std::vector<Shot> schedule(const LoadedScene& loaded, std::int64_t frame_begin,
                           std::int64_t frame_end, std::uint64_t seed,
                           const RenderOptions& options) {
    std::vector<Shot> shots;
    const double scene_rate = loaded.file.frames.rate_hz;
    for (std::size_t s = 0; s < loaded.sensors.size(); ++s) {
        const sensors::SensorClock& clock = loaded.sensors[s]->clock();
        const auto index = static_cast<std::uint32_t>(s);
        if (!options.duration_s) {
            for (std::int64_t f = frame_begin; f < frame_end; ++f) {
                shots.push_back({clock.frame_time_s(f, scene_rate, seed, index), s, f});
            }
            continue;
        }
        // The frames whose trigger may fall in [0, duration): up to 8 jitter deviations
        // past the end (a normal deviate beyond 8 sigma does not occur in double).
        const double rate = clock.rate(scene_rate);
        const double slack = 8.0 * clock.trigger_jitter_s;
        const double last = (*options.duration_s + slack - clock.time_offset_s) * rate;
        const double first = (-slack - clock.time_offset_s) * rate;
        // As many frames as a scene's frames.count may hold, per sensor.
        if (last - std::max(0.0, first) > static_cast<double>(kMaxScheduledFrames)) {
            throw sim::UsageError(fmt::format(
                "--duration {:g} s gives sensor \"{}\" about {:.3g} frames at {:g} Hz; at most "
                "{} frames per sensor",
                *options.duration_s, loaded.sensors[s]->name(), last - std::max(0.0, first), rate,
                kMaxScheduledFrames));
        }
        for (auto f = static_cast<std::int64_t>(std::max(0.0, std::floor(first)));
             static_cast<double>(f) <= last; ++f) {
            const double t = clock.frame_time_s(f, scene_rate, seed, index);
            if (t >= 0.0 && t < *options.duration_s) shots.push_back({t, s, f});
        }
    }
    std::stable_sort(shots.begin(), shots.end(), [](const Shot& a, const Shot& b) {
        return a.time_s != b.time_s ? a.time_s < b.time_s : a.sensor < b.sensor;
    });
    return shots;
}

}  // namespace depthsim::pipeline
