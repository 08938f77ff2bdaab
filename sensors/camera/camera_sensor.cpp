// "type": "camera" — a camera with lens distortion, a pinhole or thin lens, and an
// EMVA 1288 image sensor: path-traced light becomes photo-electrons and digital
// numbers; ground truth comes from the ray through each pixel centre.
//
// | key                   | type   | unit | default  | range / meaning                           |
// |-----------------------|--------|------|----------|-------------------------------------------|
// | name                  | string |      | required | output folder; [A-Za-z0-9_.-]             |
// | width,height          | int    | px   | required | 1..32768                                  |
// | intrinsics            | object | px   | required | fx, fy > 0; cx, cy; skew (0); or hfov_deg |
// | distortion            | object |      | all 0    | OpenCV's k1 k2 p1 p2 k3 k4 k5 k6 s1..s4   |
// | pose                  | object | m    | required | position_m + look_at_m (+ up), or         |
// |                       |        |      |          | world_from_camera (4x4 row-major)         |
// | lens                  | object |      | pinhole  | sensors/camera/lens.cpp                   |
// | pixel                 | object |      | defaults | photosites (sensors/pixel/sensor_array)   |
// |                       |        |      |          | and EMVA 1288 (sensors/pixel/pixel_model) |
// | exposure_s            | number | s    | 0.01     | > 0, integration time                     |
// | render                | object |      |          | samples_per_pixel (16, 1..65536),         |
// |                       |        |      |          | max_bounces (3, 0..64), russian_roulette  |
// |                       |        |      |          | (true), pixel_filter ("box" | "point")   |
// | image                 | bool   |      | true     | render radiance, raw and electrons        |
// | ground_truth          | bool   |      | true     | render the ground-truth channels          |
// | ground_truth_channels | array  |      | all      | the ground-truth channels to render, of   |
// |                       |        |      |          | "Z" "range" "P" "N" "uv" "instance"       |
// |                       |        |      |          | "material"; needs ground_truth            |
// | fpn_maps              | bool   |      | false    | also write the dsnu and prnu maps         |
// | motion                | object |      | none     | velocity_m_s, angular_velocity_deg_s: the |
// |                       |        |      |          | pose moves from "pose" at t = 0           |
// | flow                  | bool   |      | false    | write optical and scene flow ground truth |
// |                       |        |      |          | (flow_ground_truth.h); needs ground_truth |
// | readout_s             | number | s    | 0        | >= 0, rolling shutter: row j's exposure   |
// |                       |        |      |          | starts j * readout_s / height later       |
// | motion_blur_mask      | bool   |      | false    | write mask.motion_blur; needs ground_truth|

#include "sensors/camera/camera_sensor.h"

#include "sensors/camera/camera_view.h"
#include "sensors/sensor_block.h"
#include "sim/atomic_file.h"
#include "sim/flow_io.h"
#include "sim/frame_io.h"

#include <cmath>

namespace depthsim::sensors {

namespace {

class CameraSensor final : public Sensor {
  public:
    CameraSensor(CameraSettings settings, nlohmann::json resolved)
        : m_view(std::move(settings)), m_resolved(std::move(resolved)) {}

    std::string_view type_name() const override { return "camera"; }
    const std::string& name() const override { return m_view.settings().camera.name; }

    static MemoryEstimate estimate_memory(const CameraSettings& s) {
        return camera_memory_estimate(s);
    }
    MemoryEstimate memory_estimate() const override {
        return camera_memory_estimate(m_view.settings());
    }

    std::vector<SensorFrame> capture(const sim::Scene& scene,
                                     const FrameRequest& request) const override {
        sim::Frame frame = m_view.render(scene, request, request.sensor_index);
        frame.metadata()["sensor"] = m_resolved;
        return {SensorFrame{"", std::move(frame), ""}};
    }

    // With flow: OUT/<sensor>/flow/<frame>.flo (to the next frame) and <frame>_back.flo
    // (to the previous), Middlebury's format, and <frame>_kitti_occ.png and
    // <frame>_kitti_noc.png, KITTI's (valid where the flow is known, and where the point is
    // also visible in the next frame). All four or none.
    std::vector<std::filesystem::path> write_exports(const std::vector<SensorFrame>& frames,
                                                     const std::filesystem::path& sensor_dir,
                                                     std::int64_t frame) const override {
        if (!m_view.settings().flow) return {};
        const sim::Frame& f = frames.at(0).frame;
        const std::filesystem::path dir = sensor_dir / "flow";
        const std::string stem = sim::frame_stem(frame);
        std::vector<std::unique_ptr<sim::AtomicFile>> files;
        const auto next = [&](const std::string& name) -> const std::filesystem::path& {
            files.push_back(std::make_unique<sim::AtomicFile>(dir / name));
            return files.back()->temp_path();
        };
        sim::write_flo(next(stem + ".flo"), f.width(), f.height(), f.floats("flow.u"),
                       f.floats("flow.v"));
        sim::write_flo(next(stem + "_back.flo"), f.width(), f.height(), f.floats("flow_back.u"),
                       f.floats("flow_back.v"));
        const auto u = f.floats("flow.u");
        std::vector<float> known(f.pixel_count());
        for (std::size_t i = 0; i < known.size(); ++i) known[i] = std::isnan(u[i]) ? 0.0f : 1.0f;
        sim::write_png(
            next(stem + "_kitti_occ.png"), f.width(), f.height(), 3,
            std::span<const std::uint16_t>(sim::kitti_flow_samples(u, f.floats("flow.v"), known)));
        sim::write_png(next(stem + "_kitti_noc.png"), f.width(), f.height(), 3,
                       std::span<const std::uint16_t>(
                           sim::kitti_flow_samples(u, f.floats("flow.v"), f.floats("flow.valid"))));
        sim::commit_all(files);
        std::vector<std::filesystem::path> written;
        for (const auto& file : files) written.push_back(file->path());
        return written;
    }

  private:
    CameraView m_view;
    nlohmann::json m_resolved;
};

// The camera's "ground_truth_channels": a non-empty array of distinct group names
// (ground_truth_render.h); all of them when absent (not recorded then, so that the
// sidecars of scenes without the key stay as they were).
GroundTruthChannels read_ground_truth_channels(const sim::Params& block, bool ground_truth) {
    constexpr std::string_view kKey = "ground_truth_channels";
    if (!block.has(kKey)) return GroundTruthChannels::all();
    nlohmann::json all = nlohmann::json::array();
    for (std::string_view name : kGroundTruthChannelNames) all.push_back(name);
    if (!ground_truth) block.fail(kKey, "needs \"ground_truth\": true");
    const std::string expected = "must be a non-empty array of distinct names from " + all.dump();
    const nlohmann::json& value = block.raw(kKey);
    if (!value.is_array() || value.empty()) block.fail_value(kKey, expected);
    GroundTruthChannels which = GroundTruthChannels::none();
    for (const nlohmann::json& item : value) {
        const std::optional<GroundTruthChannel> c =
            item.is_string() ? ground_truth_channel(item.get<std::string>()) : std::nullopt;
        if (!c) block.fail(kKey, expected + ", got " + item.dump());
        if (which.has(*c)) block.fail(kKey, expected + ", got " + item.dump() + " twice");
        which.add(*c);
    }
    return which;
}

}  // namespace

std::unique_ptr<Sensor> make_camera_sensor(const sim::Params& block) {
    CameraSettings settings = read_camera_settings(block);
    settings.ground_truth_channels = read_ground_truth_channels(block, settings.ground_truth);
    settings.motion = sim::read_motion(block.optional_object("motion"));
    settings.flow = block.boolean("flow", false);
    if (settings.flow && !settings.ground_truth) block.fail("flow", "needs \"ground_truth\": true");
    settings.readout_s = block.number("readout_s", 0.0, sim::Range::non_negative());
    settings.motion_blur_mask = block.boolean("motion_blur_mask", false);
    if (settings.motion_blur_mask && !settings.ground_truth) {
        block.fail("motion_blur_mask", "needs \"ground_truth\": true");
    }
    return build_sensor<CameraSensor>(block, std::move(settings));
}

}  // namespace depthsim::sensors
