// The library calls behind `depthsim render` (see render_scene.h).

#include "tools/pipeline/render_scene.h"

#include "sensors/registry.h"
#include "sim/frame_io.h"
#include "sim/interrupt.h"
#include "sim/params.h"
#include "sim/scene.h"

#include <fmt/format.h>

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

// What every frame's sidecar is stamped with, besides the sensor's own metadata.
struct FrameStamp {
    std::uint64_t seed = 0;
    nlohmann::json scene_info, instances, materials;
};

// Captures one frame of `sensor` and writes its files, adding them to `written` per folder.
void render_capture(const sim::Scene& scene, const sensors::Sensor& sensor,
                    const sensors::FrameRequest& request, const FrameStamp& stamp,
                    const fs::path& out, std::map<std::string, std::vector<fs::path>>& written) {
    std::vector<sensors::SensorFrame> views = sensor.capture(scene, request);
    for (sensors::SensorFrame& view : views) {
        nlohmann::json& meta = view.frame.metadata();
        meta["seed"] = stamp.seed;
        meta["program"] = {{"name", "depthsim"}, {"version", DEPTHSIM_VERSION}};
        meta["scene"] = stamp.scene_info;
        meta["instances"] = stamp.instances;
        meta["materials"] = stamp.materials;
        const fs::path dir =
            view.view.empty() ? out / sensor.name() : out / sensor.name() / view.view;
        for (fs::path& p : sim::write_frame_files(view.frame, dir, request.frame, view.suffix)) {
            written[dir.string()].push_back(std::move(p));
        }
    }
    for (fs::path& p : sensor.write_exports(views, out / sensor.name(), request.frame)) {
        written[p.parent_path().string()].push_back(std::move(p));
    }
}

// "interrupted by SIGTERM at frame 3, sensor "tof": frames 0 to 2 are complete (7 of 12
// captures written); --frames 3:4 renders the rest".
std::string where_stopped(const std::string& reason, std::int64_t frame_begin, std::int64_t frame,
                          std::int64_t frame_end, const std::string& sensor, std::int64_t done,
                          std::int64_t total) {
    const std::string complete =
        frame == frame_begin ? "no frame is complete"
        : frame - 1 == frame_begin
            ? fmt::format("frame {} is complete", frame_begin)
            : fmt::format("frames {} to {} are complete", frame_begin, frame - 1);
    return fmt::format(
        "{} at frame {}, sensor \"{}\": {} ({} of {} captures written); --frames {}:{} renders "
        "the rest",
        reason, frame, sensor, complete, done, total, frame, frame_end);
}

}  // namespace

std::map<std::string, std::vector<fs::path>> render_scene(LoadedScene loaded, const fs::path& out,
                                                          std::int64_t frame_begin,
                                                          std::int64_t frame_end,
                                                          std::uint64_t seed,
                                                          const RenderStep& on_step) {
    FrameStamp stamp;
    stamp.seed = seed;
    stamp.instances = id_table(loaded.file.instance_names());
    stamp.materials = id_table(loaded.file.material_names());
    stamp.scene_info = {{"file", loaded.path.filename().string()},
                        {"fnv1a64", fmt::format("{:016x}", fnv1a64(read_bytes(loaded.path)))}};
    const double rate_hz = loaded.file.frames.rate_hz;
    const sim::Scene scene(std::move(loaded.file.world));
    const auto total = (frame_end - frame_begin) * static_cast<std::int64_t>(loaded.sensors.size());
    std::int64_t done = 0;
    std::map<std::string, std::vector<fs::path>> written;  // folder -> files
    for (std::int64_t f = frame_begin; f < frame_end; ++f) {
        for (std::size_t s = 0; s < loaded.sensors.size(); ++s) {
            const sensors::Sensor& sensor = *loaded.sensors[s];
            sensors::FrameRequest request;
            request.frame = f;
            request.time_s = static_cast<double>(f) / rate_hz;
            request.seed = seed;
            request.sensor_index = static_cast<std::uint32_t>(s);
            try {
                sim::check_interrupt();
                render_capture(scene, sensor, request, stamp, out, written);
            } catch (const sim::Interrupted& e) {
                throw sim::Interrupted(
                    e.signal(),
                    where_stopped(e.what(), frame_begin, f, frame_end, sensor.name(), done, total));
            }
            if (on_step) on_step(++done, fmt::format("frame {} {}", f, sensor.name()));
        }
    }
    return written;
}

}  // namespace depthsim::pipeline
