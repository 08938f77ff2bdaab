// "type": "structured_light" — a camera and a projector showing a stack of patterns.
// For every pattern the camera images the scene lit by the projector and by the
// scene's own lights (ambient light is what makes structured light hard), through
// the camera's lens and EMVA 1288 pixel model. The whole stack comes from one
// path-tracing pass (sensors/structured_light/pattern_signals.h); each pattern is
// then its own exposure of the pixel model, with its own temporal noise.
//
// | key          | type   | unit | default   | range / meaning                           |
// |--------------|--------|------|-----------|-------------------------------------------|
// | name, width, height, intrinsics, distortion, pose, lens, pixel, exposure_s        |
// |              |        |      |           | as "camera" (sensors/camera/camera_sensor) |
// | render       | object |      |           | as "camera": samples_per_pixel (16),      |
// |              |        |      |           | max_bounces (3; 1 = direct light only, no |
// |              |        |      |           | interreflected pattern light), ...        |
// | projector    | object |      | required  | sensors/structured_light/projector.cpp    |
// | patterns     | array  |      | gray code | sensors/structured_light/patterns.h       |
// | ground_truth | bool   |      | true      | render the ground-truth channels          |
// | pattern_     | number | s    | exposure_s| >= exposure_s: pattern k's exposure starts |
// | period_s     |        |      |           | k * pattern_period_s after the frame's time|
// | motion       | object |      | none      | velocity_m_s, angular_velocity_deg_s: the  |
// |              |        |      |           | camera and its projector move from "pose"  |
//
// Pattern k is exposed over [t + k p, t + k p + exposure_s]. Where nothing moves the whole
// stack comes from one pass; where the scene or the sensor moves, each pattern is traced
// over its own exposure (motion blur), the projector at the exposure's middle. Ground truth
// is of the middle of the stack [t, t + (K - 1) p + exposure_s]. Other sensors see the
// projector showing pattern k during exposure k (sensors/emission.h).
//
// Channels: pattern.<k> (DN, float; k in stack order, sidecar "patterns"/"names"[k]);
// ground truth Z, range, P, N, u, v, instance, material (ground_truth_render.h),
// coc_px for a thin lens, proj.u, proj.v, mask.proj_shadow (projector_ground_truth.h).

#include "sensors/structured_light/structured_light_sensor.h"

#include "sensors/camera/camera_block.h"
#include "sensors/camera/ground_truth_render.h"
#include "sensors/emission.h"
#include "sensors/pixel/pixel_model.h"
#include "sensors/sensor_block.h"
#include "sensors/structured_light/pattern_signals.h"
#include "sensors/structured_light/patterns.h"
#include "sensors/structured_light/projector.h"
#include "sensors/structured_light/projector_ground_truth.h"
#include "sim/camera_model.h"
#include "sim/emitters.h"
#include "sim/memory_limit.h"
#include "sim/pose.h"
#include "sim/scene.h"

#include <fmt/format.h>

#include <algorithm>
#include <memory>
#include <optional>

namespace depthsim::sensors {

namespace {

// Every pattern at once (a foreign light's weights are looked up per pattern later).
constexpr std::size_t kAllPatterns = static_cast<std::size_t>(-1);

struct StructuredLightSettings : CameraBlock {
    Projector projector{};
    PatternStack patterns{};
    bool ground_truth = true;
    double pattern_period_s = 0.0;  // from one pattern's exposure start to the next's
    sim::Motion motion{};
};

class StructuredLightSensor final : public Sensor {
  public:
    StructuredLightSensor(StructuredLightSettings settings, nlohmann::json resolved)
        : m_s(std::move(settings)),
          m_model(camera_model(m_s.camera)),
          m_pixel_model(m_s.pixel, m_s.camera.width, m_s.camera.height),
          m_images(m_s.patterns.render(m_s.projector.width, m_s.projector.height)),
          m_resolved(std::move(resolved)) {
        // The projector showing white, as the sensor's own emitter: every pattern is
        // then a weighting of the same paths (pattern_signals.h).
        const std::size_t pixels =
            static_cast<std::size_t>(m_s.projector.width) * m_s.projector.height;
        m_projector_desc = std::make_unique<sim::SceneDesc>();
        m_projector_desc->lights.emplace_back(
            m_s.projector.light(m_s.camera.world_from_camera, std::vector<float>(pixels, 1.0f)));
        m_projector_emitters = std::make_unique<sim::Emitters>(*m_projector_desc);
        for (const PatternImage& image : m_images) m_pattern_values.push_back(&image.values);
    }

    std::string_view type_name() const override { return "structured_light"; }

    // Measured: 178 B/px with 4 patterns, 341 B/px with 24 (at 640 x 480): the ground
    // truth, then about 9 B/px for each pattern image (its signal in doubles and floats).
    static MemoryEstimate estimate_memory(const StructuredLightSettings& s) {
        const auto pixels = static_cast<std::uint64_t>(s.camera.width) * s.camera.height;
        MemoryEstimate estimate;
        if (s.ground_truth) estimate.add("ground truth", pixels, 130.0);
        estimate.add(fmt::format("{} pattern images", s.patterns.size()), pixels,
                     12.0 + 9.0 * static_cast<double>(s.patterns.size()));
        return estimate;
    }
    MemoryEstimate memory_estimate() const override { return estimate_memory(m_s); }
    const std::string& name() const override { return m_s.camera.name; }

    // The projector showing pattern k during pattern k's exposure.
    std::optional<SensorEmission> emission() const override {
        if (!m_s.projector.seen_by_others) return std::nullopt;
        SensorEmission e;
        e.light_at = [this](std::size_t k, double t) -> sim::Light {
            return m_s.projector.light(pose_at(t), m_images.at(k).values);
        };
        for (std::size_t k = 0; k < m_images.size(); ++k) {
            const double start = static_cast<double>(k) * m_s.pattern_period_s;
            e.frame_windows.push_back({start, start + m_s.image.exposure_s, k, 0.0, 0.0});
        }
        e.on_frames = m_s.projector.on_frames;
        return e;
    }

    std::vector<SensorFrame> capture(const sim::Scene& scene,
                                     const FrameRequest& request) const override {
        sim::Frame frame(m_s.camera.width, m_s.camera.height);
        add_patterns(scene, request, frame);
        if (m_s.ground_truth) {
            const PhaseTimer timer(request.timing, CapturePhase::kGroundTruth);
            // Of the stack's middle: the scene, the camera and the projector then.
            const double mid_s = stack_mid_s(request);
            const std::unique_ptr<sim::Scene> posed =
                scene.moving() && scene.time_s() != mid_s ? scene.posed(mid_s) : nullptr;
            const sim::Scene& at_mid = posed ? *posed : scene;
            const sim::Affine3d pose = pose_at(mid_s);
            std::vector<sim::Vec3d> points_cam;
            GroundTruthOptions options;
            options.points_cam = &points_cam;
            render_ground_truth(at_mid, m_model, pose, options, frame);
            add_projector_ground_truth(at_mid, m_s.projector, pose, points_cam, frame);
            if (m_s.lens.model == LensModel::kThinLens) {
                add_circle_of_confusion(m_s.lens, m_s.array.pitch_m, frame);
            }
        }
        describe(request, frame.metadata());
        return {SensorFrame{"", std::move(frame), ""}};
    }

  private:
    sim::Affine3d pose_at(double time_s) const {
        return m_s.motion.at(m_s.camera.world_from_camera, time_s);
    }
    double pattern_start_s(const FrameRequest& request, std::size_t k) const {
        return request.time_s + static_cast<double>(k) * m_s.pattern_period_s;
    }
    double stack_end_s(const FrameRequest& request) const {
        return pattern_start_s(request, m_images.size() - 1) + m_s.image.exposure_s;
    }
    double stack_mid_s(const FrameRequest& request) const {
        return 0.5 * (request.time_s + stack_end_s(request));
    }

    // The projector showing white at the camera pose `pose`, as the sensor's own emitter,
    // then `others`.
    struct WhiteProjector {
        sim::SceneDesc desc;
        std::unique_ptr<sim::Emitters> emitters;
    };
    std::unique_ptr<WhiteProjector> white_projector(const sim::Affine3d& pose, bool on,
                                                    std::vector<sim::Light> others = {}) const {
        auto p = std::make_unique<WhiteProjector>();
        const std::size_t pixels =
            static_cast<std::size_t>(m_s.projector.width) * m_s.projector.height;
        sim::ProjectorLight light = m_s.projector.light(pose, std::vector<float>(pixels, 1.0f));
        if (!on) light.power_w = sim::Spectrum::Zero();
        p->desc.lights.emplace_back(std::move(light));
        for (sim::Light& l : others) p->desc.lights.push_back(std::move(l));
        p->emitters = std::make_unique<sim::Emitters>(p->desc);
        return p;
    }

    // One light of another sensor seen during the stack, and for each pattern the share of
    // that pattern's exposure it is on.
    struct ForeignLight {
        std::size_t emitter = 0;
        std::size_t light = 0;
        std::vector<double> weight;  // per pattern
    };
    std::vector<ForeignLight> foreign_lights_of(const FrameRequest& request) const {
        std::vector<ForeignLight> out;
        if (request.emissions == nullptr) return out;
        const EmissionSet& set = *request.emissions;
        for (std::size_t e :
             set.others_on(request.sensor_index, request.time_s, stack_end_s(request))) {
            const std::size_t first = out.size();
            for (std::size_t k = 0; k < m_images.size(); ++k) {
                const double start = pattern_start_s(request, k);
                for (const EmissionWindow& w :
                     set.windows(e, start, start + m_s.image.exposure_s)) {
                    auto it =
                        std::find_if(out.begin() + static_cast<std::ptrdiff_t>(first), out.end(),
                                     [&](const ForeignLight& f) { return f.light == w.light; });
                    if (it == out.end()) {
                        out.push_back({e, w.light, std::vector<double>(m_images.size(), 0.0)});
                        it = out.end() - 1;
                    }
                    it->weight[k] += (w.end_s - w.start_s) / m_s.image.exposure_s;
                }
            }
        }
        return out;
    }

    // The expected electrons of every pattern: one pass for the stack where nothing moves;
    // else each pattern over its own exposure, the projector at its middle. Other sensors'
    // lights add for the share of each pattern's exposure they are on.
    std::vector<std::vector<double>> pattern_electrons(const sim::Scene& scene,
                                                       const FrameRequest& request,
                                                       const SampleKey& key) const {
        const std::vector<ForeignLight> foreign = foreign_lights_of(request);
        // On the frames its projector is off the camera sees the scene without it.
        const bool on = m_s.projector.on_frames.selects(request.frame);
        const auto lights_at = [&](double t, std::size_t pattern) {
            std::vector<sim::Light> lights;
            std::vector<std::size_t> which;
            for (std::size_t f = 0; f < foreign.size(); ++f) {
                if (pattern != kAllPatterns && !(foreign[f].weight[pattern] > 0.0)) continue;
                lights.push_back(request.emissions->emitter(foreign[f].emitter)
                                     .emission.light_at(foreign[f].light, t));
                which.push_back(f);
            }
            return std::pair(std::move(lights), std::move(which));
        };
        const auto add_foreign = [&](const PatternSignals& signals,
                                     const std::vector<std::size_t>& which, std::size_t pattern,
                                     std::vector<double>& signal) {
            for (std::size_t n = 0; n < which.size(); ++n) {
                const double w = foreign[which[n]].weight[pattern];
                for (std::size_t i = 0; i < signal.size(); ++i) {
                    signal[i] += w * signals.foreign_e[n][i];
                }
            }
        };
        if (!scene.moving() && !m_s.motion.moving()) {
            if (foreign.empty() && on) {
                return render_pattern_signals(scene, m_model, m_s.lens, m_s.array,
                                              m_s.camera.world_from_camera, m_s.image, key,
                                              *m_projector_emitters, m_pattern_values)
                    .signal_e;
            }
            auto [lights, which] = lights_at(stack_mid_s(request), kAllPatterns);
            const auto emitters =
                white_projector(m_s.camera.world_from_camera, on, std::move(lights));
            PatternSignals signals = render_pattern_signals(
                scene, m_model, m_s.lens, m_s.array, m_s.camera.world_from_camera, m_s.image, key,
                *emitters->emitters, m_pattern_values);
            for (std::size_t k = 0; k < m_images.size(); ++k) {
                add_foreign(signals, which, k, signals.signal_e[k]);
            }
            return std::move(signals.signal_e);
        }
        std::vector<std::vector<double>> out;
        for (std::size_t k = 0; k < m_images.size(); ++k) {
            const double start_s = pattern_start_s(request, k);
            const double mid_s = start_s + 0.5 * m_s.image.exposure_s;
            const Shutter shutter{start_s, m_s.image.exposure_s, m_s.motion,
                                  m_s.camera.world_from_camera};
            const std::unique_ptr<sim::Scene> during =
                scene.during(start_s, start_s + m_s.image.exposure_s);
            auto [lights, which] = lights_at(mid_s, k);
            const auto projector = white_projector(pose_at(mid_s), on, std::move(lights));
            PatternSignals one = render_pattern_signals(
                *during, m_model, m_s.lens, m_s.array, pose_at(mid_s), m_s.image, key,
                *projector->emitters, {m_pattern_values[k]}, &shutter);
            add_foreign(one, which, k, one.signal_e.front());
            out.push_back(std::move(one.signal_e.front()));
        }
        return out;
    }

    void add_patterns(const sim::Scene& scene, const FrameRequest& request,
                      sim::Frame& frame) const {
        const SampleKey key{request.seed, static_cast<std::uint32_t>(request.frame),
                            request.sensor_index};
        const std::vector<std::vector<double>> signal_e = [&] {
            const PhaseTimer timer(request.timing, CapturePhase::kRender);
            return pattern_electrons(scene, request, key);
        }();
        const PhaseTimer timer(request.timing, CapturePhase::kSensorModel);
        for (std::size_t k = 0; k < m_images.size(); ++k) {
            // Each pattern is its own exposure: its own temporal noise (readout k).
            const PixelReadout readout = m_pixel_model.read_out(
                signal_e[k], m_s.image.exposure_s,
                {key.seed, key.frame, key.sensor, static_cast<std::uint32_t>(k)});
            auto channel = frame.add_float(
                fmt::format("pattern.{}", k), "DN",
                fmt::format("camera image of pattern \"{}\" (EMVA 1288 pixel model)",
                            m_images[k].name));
            for (std::size_t i = 0; i < channel.size(); ++i) {
                channel[i] = static_cast<float>(readout.raw_dn[i]);
            }
        }
    }

    // The camera keys (camera_block.h), then the projector's and the pattern stack's.
    void describe(const FrameRequest& request, nlohmann::json& meta) const {
        describe_camera_block("structured_light", m_s, m_pixel_model.max_dn(), request, meta);
        const double mid_s = stack_mid_s(request);
        meta["world_from_camera"] = sim::matrix4_json(pose_at(mid_s).matrix());
        meta["units"]["power"] = "W";
        meta["pattern_period_s"] = m_s.pattern_period_s;
        // Pattern k is exposed from exposure_start_s + k pattern_period_s; ground truth and
        // the poses are of the stack's middle.
        meta["time"] = {{"exposure_start_s", request.time_s},
                        {"exposure_mid_s", mid_s},
                        {"exposure_end_s", stack_end_s(request)}};
        meta["projector"] = m_s.projector.to_json(pose_at(mid_s));
        meta["patterns"] = m_s.patterns.to_json();
        meta["sensor"] = m_resolved;
    }

    StructuredLightSettings m_s;
    sim::CameraModel m_model;
    PixelModel m_pixel_model;
    std::vector<PatternImage> m_images;
    std::vector<const std::vector<float>*> m_pattern_values;
    std::unique_ptr<sim::SceneDesc> m_projector_desc;  // owns the light m_projector_emitters uses
    std::unique_ptr<sim::Emitters> m_projector_emitters;
    nlohmann::json m_resolved;
};

}  // namespace

std::unique_ptr<Sensor> make_structured_light_sensor(const sim::Params& block) {
    StructuredLightSettings s{read_camera_block(block)};
    s.projector = read_projector(block.object("projector"));
    s.patterns = read_pattern_stack(block, s.projector.width, s.projector.height);
    s.ground_truth = block.boolean("ground_truth", true);
    s.pattern_period_s = block.number("pattern_period_s", s.image.exposure_s,
                                      sim::Range::at_least(s.image.exposure_s));
    s.motion = sim::read_motion(block.optional_object("motion"));
    // The pattern images are rendered at the projector's resolution when the sensor is
    // built: 4 bytes a pixel each, plus the projector's white image.
    const auto projector_pixels =
        static_cast<std::uint64_t>(s.projector.width) * s.projector.height;
    sim::check_memory_estimate(projector_pixels * 4 * (s.patterns.size() + 1),
                               fmt::format("{} projector images of {} x {} px", s.patterns.size(),
                                           s.projector.width, s.projector.height),
                               block.file(), block.path() + "/projector");
    return build_sensor<StructuredLightSensor>(block, std::move(s));
}

}  // namespace depthsim::sensors
