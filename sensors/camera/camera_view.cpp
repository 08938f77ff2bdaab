#include "sensors/camera/camera_view.h"

#include "sensors/camera/flow_ground_truth.h"
#include "sensors/camera/ground_truth_render.h"
#include "sim/parallel.h"

#include <string>

namespace depthsim::sensors {

CameraSettings read_camera_settings(const sim::Params& block) {
    CameraSettings s;
    static_cast<CameraBlock&>(s) = read_camera_block(block);
    s.render_image = block.boolean("image", true);
    s.ground_truth = block.boolean("ground_truth", true);
    s.fpn_maps = block.boolean("fpn_maps", false);
    if (!s.render_image && !s.ground_truth) {
        block.fail("image", "image and ground_truth cannot both be false");
    }
    return s;
}

CameraView::CameraView(CameraSettings settings)
    : m_s(std::move(settings)),
      m_model(camera_model(m_s.camera)),
      m_pixel_model(m_s.pixel, m_s.camera.width, m_s.camera.height) {}

sim::Frame CameraView::render(const sim::Scene& scene, const FrameRequest& request,
                              std::uint32_t stream, std::vector<sim::Vec3d>* points_cam,
                              const sim::Emitters* sensor_emitters) const {
    sim::Frame frame(m_s.camera.width, m_s.camera.height);
    if (m_s.render_image) add_image(scene, request, stream, sensor_emitters, frame);
    if (m_s.ground_truth && rolling(scene)) {
        const PhaseTimer timer(request.timing, CapturePhase::kGroundTruth);
        GroundTruthOptions options;
        options.which = m_s.ground_truth_channels;
        options.points_cam = points_cam;
        add_rolling_ground_truth(scene, request, options, frame);
    } else if (m_s.ground_truth) {
        const PhaseTimer timer(request.timing, CapturePhase::kGroundTruth);
        // Ground truth is of the exposure's middle: the scene and the camera then.
        const double mid_s = exposure_mid_s(request);
        const std::unique_ptr<sim::Scene> posed =
            scene.moving() && scene.time_s() != mid_s ? scene.posed(mid_s) : nullptr;
        const sim::Scene& at_mid = posed ? *posed : scene;
        GroundTruthOptions options;
        options.which = m_s.ground_truth_channels;
        std::vector<sim::Vec3d> flow_points;
        std::vector<std::uint32_t> flow_instances;
        options.points_cam = points_cam;
        if (m_s.flow) {
            if (options.points_cam == nullptr) options.points_cam = &flow_points;
            options.instances = &flow_instances;
        }
        render_ground_truth(at_mid, m_model, pose_at(mid_s), options, frame);
        if (m_s.flow) {
            add_flow_ground_truth(
                FlowInputs{at_mid, m_model, [this](double t) { return pose_at(t); }, mid_s,
                           request.frame_period_s, *options.points_cam, flow_instances},
                frame);
        }
    }
    if (m_s.ground_truth && m_s.motion_blur_mask) {
        const PhaseTimer timer(request.timing, CapturePhase::kGroundTruth);
        add_motion_blur_mask(scene, request, frame);
    }
    // The circle of confusion is a function of Z: written with it.
    if (m_s.ground_truth && m_s.lens.model == LensModel::kThinLens &&
        m_s.ground_truth_channels.has(GroundTruthChannel::kZ)) {
        add_circle_of_confusion(m_s.lens, m_s.array.pitch_m, frame);
    }
    describe(request, frame.metadata());
    return frame;
}

void CameraView::add_rolling_ground_truth(const sim::Scene& scene, const FrameRequest& request,
                                          GroundTruthOptions options, sim::Frame& frame) const {
    std::vector<sim::Vec3d> flow_points;
    std::vector<std::uint32_t> flow_instances;
    if (m_s.flow) {
        if (options.points_cam == nullptr) options.points_cam = &flow_points;
        options.instances = &flow_instances;
    }
    // Every row with the scene posed at its own time (its top-level BVH, 0.3 ms for the
    // benchmark scene), so that each row is exact. Row 0 first: it adds the channels and
    // sizes the point buffers, which the other rows, in parallel, then only fill.
    const auto row = [&](int j) {
        const double mid_s = exposure_mid_s(request) + j * row_delay_s();
        const std::unique_ptr<sim::Scene> posed = scene.moving() ? scene.posed(mid_s) : nullptr;
        const sim::Scene& at_mid = posed ? *posed : scene;
        GroundTruthOptions rows = options;
        rows.row_begin = j;
        rows.row_end = j + 1;
        render_ground_truth(at_mid, m_model, pose_at(mid_s), rows, frame);
        if (m_s.flow) {
            FlowInputs in{at_mid,
                          m_model,
                          [this](double t) { return pose_at(t); },
                          mid_s,
                          request.frame_period_s,
                          *options.points_cam,
                          flow_instances};
            in.row_begin = j;
            in.row_end = j + 1;
            add_flow_ground_truth(in, frame);
        }
    };
    row(0);
    sim::parallel_for(1, m_s.camera.height, row);
}

void CameraView::add_motion_blur_mask(const sim::Scene& scene, const FrameRequest& request,
                                      sim::Frame& frame) const {
    auto mask = frame.add_float("mask.motion_blur", "",
                                "1 where the pixel centre's ray meets more than one surface "
                                "during the exposure, else 0",
                                0.0f);
    if (!scene.moving() && !m_s.motion.moving()) return;
    constexpr int kTimes = 9;
    const double readout_s = m_s.readout_s;
    const std::unique_ptr<sim::Scene> during =
        scene.during(request.time_s, request.time_s + readout_s + m_s.image.exposure_s);
    const int width = m_s.camera.width;
    const std::vector<sim::Vec3d>& rays = m_model.pixel_rays();
    sim::parallel_for(0, m_s.camera.height, [&](int j) {
        std::vector<sim::Ray> batch;
        std::vector<sim::RayHit> hits(static_cast<std::size_t>(width) * kTimes);
        batch.reserve(hits.size());
        for (int k = 0; k < kTimes; ++k) {
            const double t =
                request.time_s + j * row_delay_s() + m_s.image.exposure_s * k / (kTimes - 1);
            const sim::Affine3d pose = pose_at(t);
            for (int i = 0; i < width; ++i) {
                const sim::Vec3d& d = rays[static_cast<std::size_t>(j) * width + i];
                // A pixel no ray maps onto traces nothing (a ray that meets nothing).
                batch.emplace_back(
                    pose.translation(),
                    d.allFinite() ? sim::Vec3d(pose.linear() * d) : sim::Vec3d(0.0, 0.0, 1.0), 0.0,
                    d.allFinite() ? sim::kInf : 0.0, t);
            }
        }
        during->tracer().intersect(batch, hits, true);
        for (int i = 0; i < width; ++i) {
            bool differ = false;
            for (int k = 1; k < kTimes && !differ; ++k) {
                differ = hits[static_cast<std::size_t>(k) * width + i].instance != hits[i].instance;
            }
            mask[static_cast<std::size_t>(j) * width + i] = differ ? 1.0f : 0.0f;
        }
    });
}

double CameraView::exposure_mid_s(const FrameRequest& request) const {
    return request.time_s + 0.5 * m_s.image.exposure_s;
}

void CameraView::add_image(const sim::Scene& scene, const FrameRequest& request,
                           std::uint32_t stream, const sim::Emitters* sensor_emitters,
                           sim::Frame& frame) const {
    const SampleKey key{request.seed, static_cast<std::uint32_t>(request.frame), stream};
    // The other sensors' emitters on during the exposure (every row's, with a rolling
    // shutter), each at the share of the exposure it is on, besides the sensor's own.
    const double readout_s = rolling(scene) ? m_s.readout_s : 0.0;
    const std::vector<sim::Light> foreign =
        foreign_lights(request.emissions, request.sensor_index, request.time_s,
                       request.time_s + readout_s + m_s.image.exposure_s);
    sim::SceneDesc lights;
    std::unique_ptr<sim::Emitters> combined;
    if (!foreign.empty()) {
        if (sensor_emitters != nullptr) lights.lights = sensor_emitters->desc().lights;
        lights.lights.insert(lights.lights.end(), foreign.begin(), foreign.end());
        combined = std::make_unique<sim::Emitters>(lights);
        sensor_emitters = combined.get();
    }
    const CameraImage image = [&] {
        const PhaseTimer timer(request.timing, CapturePhase::kRender);
        // Where something moves, every sample is taken at its own time in the exposure
        // [t, t + exposure_s]: motion blur. Otherwise the samples draw no time (the same
        // bits as a renderer without time).
        if (!scene.moving() && !m_s.motion.moving()) {
            return render_image(scene, m_model, m_s.lens, m_s.array, pose_at(request.time_s),
                                m_s.image, key, sensor_emitters);
        }
        // A rolling shutter's rows each take their own window: the scene over all of them.
        const double start_s = request.time_s;
        const Shutter shutter{start_s,   m_s.image.exposure_s,         m_s.motion, world_from_rig(),
                              m_s.mount, readout_s / m_s.camera.height};
        const std::unique_ptr<sim::Scene> during =
            scene.during(start_s, start_s + readout_s + m_s.image.exposure_s);
        return render_image(*during, m_model, m_s.lens, m_s.array, pose_at(exposure_mid_s(request)),
                            m_s.image, key, sensor_emitters, &shutter);
    }();
    const char* descriptions[sim::kBandCount] = {"radiance, red band", "radiance, green band",
                                                 "radiance, blue band",
                                                 "radiance, near-infrared band"};
    for (int b = 0; b < sim::kBandCount; ++b) {
        auto channel =
            frame.add_float(std::string(sim::kBandNames[b]), "W/(m^2 sr)", descriptions[b]);
        for (std::size_t i = 0; i < image.radiance.size(); ++i) {
            channel[i] = static_cast<float>(image.radiance[i][b]);
        }
    }
    const PhaseTimer timer(request.timing, CapturePhase::kSensorModel);
    const PixelReadout readout = m_pixel_model.read_out(image.signal_e, m_s.image.exposure_s,
                                                        {key.seed, key.frame, key.sensor});
    frame.add(sim::Channel{"raw", "DN", "digital numbers from the EMVA 1288 pixel model",
                           readout.raw_dn});
    frame.add(sim::Channel{"electrons_mean", "e-",
                           "noise-free expected electrons (signal, dark, offsets, saturation)",
                           readout.electrons_mean});
    if (m_s.fpn_maps) {
        frame.add(sim::Channel{"dsnu", "e-", "fixed dark offset per pixel (DSNU and column)",
                               m_pixel_model.dsnu_map()});
        frame.add(sim::Channel{"prnu", "", "fixed gain per pixel (PRNU, 1 = nominal)",
                               m_pixel_model.prnu_map()});
    }
}

MemoryEstimate camera_memory_estimate(const CameraSettings& s) {
    // Measured (memory_estimate.h): 98 B/px with the image alone, 126 B/px with the ground
    // truth alone, 193 B/px with both (the two peaks do not coincide; their sum is kept).
    // Both include the per-pixel ray table and the fixed-pattern maps (32 B/px).
    const auto pixels = static_cast<std::uint64_t>(s.camera.width) * s.camera.height;
    MemoryEstimate estimate;
    if (s.render_image) estimate.add("image", pixels, 100.0);
    if (s.ground_truth) estimate.add("ground truth", pixels, 130.0);
    // Flow: 9 float planes (36 B/px), the double-precision points and their instances
    // (28 B/px), not measured: counted as they are allocated.
    if (s.flow) estimate.add("flow", pixels, 64.0);
    if (s.motion_blur_mask) estimate.add("motion blur mask", pixels, 4.0);
    return estimate;
}

void CameraView::describe(const FrameRequest& request, nlohmann::json& meta) const {
    describe_camera_block("camera", m_s, m_pixel_model.max_dn(), request, meta);
    // The pose of the ground truth: at the exposure's middle.
    const double mid_s = exposure_mid_s(request);
    meta["world_from_camera"] = sim::matrix4_json(pose_at(mid_s).matrix());
    meta["time"] = {{"exposure_start_s", request.time_s},
                    {"exposure_mid_s", mid_s},
                    {"exposure_end_s", request.time_s + m_s.image.exposure_s}};
    if (m_s.readout_s > 0.0) {
        // Rolling shutter: the times above are row 0's; row j's are row_delay_s * j later.
        meta["time"]["readout_s"] = m_s.readout_s;
        meta["time"]["row_delay_s"] = row_delay_s();
    }
}

}  // namespace depthsim::sensors
