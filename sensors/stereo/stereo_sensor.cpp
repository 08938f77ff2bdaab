// "type": "stereo" — a rig of two or more identical cameras sharing one camera
// block (every key of "camera": sensors/camera/camera_sensor.cpp), `pose` being
// the left camera's. View k sits at k * baseline_m along the left camera's +x;
// views are named left, right, cam2, cam3, … and written to OUT/<rig>/<view>/.
// Pairs: left with right, and view k >= 1 with view k - 1 (its left neighbour).
//
// | key                | type   | unit | default  | range / meaning                          |
// |--------------------|--------|------|----------|------------------------------------------|
// | baseline_m         | number | m    | required | > 0, centre spacing of adjacent views    |
// | cameras            | int    |      | 2        | 2..16 views                              |
// | right_rotation_deg | [3]    | deg  | 0 0 0    | right camera's rotation in the left      |
// |                    |        |      |          | camera frame, Rz Ry Rx (a verged rig)    |
// | disc               | object |      |          | gap_px (2, > 0), width_px (9, odd 1..99) |
// | middlebury         | bool   |      | false    | also write OUT/<rig>/middlebury/<frame>/ |
// | middlebury_image   | string |      | "raw"    | raw (grey DN) or radiance (sRGB)         |
// | projector          | object |      | none     | active stereo: a projector carried by    |
// |                    |        |      |          | the rig, posed relative to the left      |
// |                    |        |      |          | camera (sensors/structured_light/        |
// |                    |        |      |          | projector.cpp); every view sees it       |
// | patterns           | array  |      | required | with a projector: a stack of exactly one |
// |                    |        |      | with it  | pattern, e.g. [{"type": "dots"}]         |
// | motion             | object |      | none     | velocity_m_s, angular_velocity_deg_s: the|
// |                    |        |      |          | rig moves from "pose" (rotating about the|
// |                    |        |      |          | left camera's centre), its projector too |
//
// A rig is rectified when it has no rotation and zero distortion (the default);
// only then are `disparity` and `mask.disc` written, and Middlebury needs it.
// Randomness: view k draws from stream sensor_index + 65536 k and its fixed-pattern
// noise from serial_number + k, so views have independent noise.

#include "sensors/stereo/stereo_sensor.h"

#include "sensors/camera/camera_view.h"
#include "sensors/sensor_block.h"
#include "sensors/stereo/middlebury_export.h"
#include "sensors/stereo/stereo_masks.h"
#include "sensors/structured_light/patterns.h"
#include "sensors/structured_light/projector.h"
#include "sim/emitters.h"
#include "sim/frame_io.h"
#include "sim/pose.h"

#include <fmt/format.h>

#include <cmath>
#include <memory>
#include <optional>
#include <string>

namespace depthsim::sensors {

namespace {

using sim::Range;
using sim::Vec3d;

struct RigSettings {
    double baseline_m = 0.0;
    int cameras = 2;
    Vec3d right_rotation_deg = Vec3d::Zero();
    double disc_gap_px = 2.0;
    int disc_width_px = 9;
    bool middlebury = false;
    MiddleburyImage middlebury_image = MiddleburyImage::kRaw;
    bool rectified = true;
    std::optional<Projector> projector;  // active stereo
    std::optional<PatternStack> patterns;
};

std::string view_name(int k) {
    return k == 0 ? "left" : k == 1 ? "right" : fmt::format("cam{}", k);
}

int pair_of(int k) { return k == 0 ? 1 : k - 1; }

sim::Affine3d left_from_view(const RigSettings& rig, int k) {
    sim::Affine3d t = sim::Affine3d::Identity();
    t.translation() = Vec3d(k * rig.baseline_m, 0.0, 0.0);
    if (k == 1) {
        const Vec3d r = rig.right_rotation_deg;
        t.linear() = (Eigen::AngleAxisd(sim::radians(r.z()), Vec3d::UnitZ()) *
                      Eigen::AngleAxisd(sim::radians(r.y()), Vec3d::UnitY()) *
                      Eigen::AngleAxisd(sim::radians(r.x()), Vec3d::UnitX()))
                         .toRotationMatrix();
    }
    return t;
}

class StereoSensor final : public Sensor {
  public:
    StereoSensor(const CameraSettings& camera, RigSettings rig, nlohmann::json resolved)
        : m_name(camera.camera.name), m_rig(std::move(rig)), m_resolved(std::move(resolved)) {
        for (int k = 0; k < m_rig.cameras; ++k) {
            CameraSettings s = camera;
            s.camera.world_from_camera = camera.camera.world_from_camera * left_from_view(m_rig, k);
            s.mount = left_from_view(m_rig, k);
            s.pixel.serial_number = camera.pixel.serial_number + static_cast<std::uint64_t>(k);
            m_views.emplace_back(std::move(s));
        }
        if (m_rig.projector) {
            // The rig's own projector, posed from the left camera; one pattern.
            m_pattern = m_rig.patterns->render(m_rig.projector->width, m_rig.projector->height)
                            .at(0)
                            .values;
            m_projector = projector_at(camera.camera.world_from_camera);
        }
    }

    // The rig's projector with the left camera at `world_from_left`.
    struct ProjectorEmitters {
        sim::SceneDesc desc;
        std::unique_ptr<sim::Emitters> emitters;
    };
    std::unique_ptr<ProjectorEmitters> projector_at(const sim::Affine3d& world_from_left) const {
        auto p = std::make_unique<ProjectorEmitters>();
        p->desc.lights.emplace_back(m_rig.projector->light(world_from_left, m_pattern));
        p->emitters = std::make_unique<sim::Emitters>(p->desc);
        return p;
    }

    std::string_view type_name() const override { return "stereo"; }

    // The rig's projector, on during the views' exposure.
    std::optional<SensorEmission> emission() const override {
        if (!m_rig.projector || !m_rig.projector->seen_by_others) return std::nullopt;
        SensorEmission e;
        e.light_at = [this](std::size_t, double t) -> sim::Light {
            return m_rig.projector->light(m_views[0].pose_at(t), m_pattern);
        };
        e.frame_windows.push_back({0.0, m_views[0].settings().image.exposure_s, 0, 0.0, 0.0});
        e.on_frames = m_rig.projector->on_frames;
        return e;
    }

    // The views render one after the other: the first's working buffers, then only the
    // frames each later view keeps (measured: 193 B/px for one default view, 282 B/px
    // for two, so a later view holds about 0.45 of a camera's estimate).
    static MemoryEstimate estimate_memory(const CameraSettings& camera, const RigSettings& rig) {
        MemoryEstimate estimate;
        const MemoryEstimate view = camera_memory_estimate(camera);
        estimate.add(view, view_name(0) + " view ");
        for (int k = 1; k < rig.cameras; ++k) {
            for (const MemoryEstimate::Part& p : view.parts) {
                estimate.parts.push_back({view_name(k) + " view " + p.what,
                                          static_cast<std::uint64_t>(0.45 * double(p.bytes))});
            }
        }
        return estimate;
    }
    MemoryEstimate memory_estimate() const override {
        return estimate_memory(m_views[0].settings(), m_rig);
    }
    const std::string& name() const override { return m_name; }

    std::vector<SensorFrame> capture(const sim::Scene& scene,
                                     const FrameRequest& request) const override {
        const int n = m_rig.cameras;
        const bool truth = m_views[0].settings().ground_truth;
        // The views' ground truth is of the exposure's middle (CameraView): so are the
        // masks traced from one view to the other, and a moving rig's projector is there.
        const double mid_s = request.time_s + 0.5 * m_views[0].settings().image.exposure_s;
        std::unique_ptr<ProjectorEmitters> moved;
        if (m_projector && m_views[0].settings().motion.moving()) {
            moved = projector_at(m_views[0].pose_at(mid_s));
        }
        const sim::Emitters* projector = moved         ? moved->emitters.get()
                                         : m_projector ? m_projector->emitters.get()
                                                       : nullptr;
        std::vector<std::vector<Vec3d>> points(n);
        std::vector<SensorFrame> out;
        for (int k = 0; k < n; ++k) {
            const std::uint32_t stream =
                request.sensor_index + 65536u * static_cast<std::uint32_t>(k);
            out.push_back(
                {view_name(k),
                 m_views[k].render(scene, request, stream, truth ? &points[k] : nullptr, projector),
                 ""});
        }
        const std::unique_ptr<sim::Scene> posed =
            truth && scene.moving() && scene.time_s() != mid_s ? scene.posed(mid_s) : nullptr;
        for (int k = 0; k < n; ++k) {
            sim::Frame& frame = out[k].frame;
            if (truth) {
                const PhaseTimer timer(request.timing, CapturePhase::kGroundTruth);
                add_stereo_truth(posed ? *posed : scene, k, mid_s, points[k], frame);
            }
            describe(k, mid_s, frame.metadata());
        }
        return out;
    }

    std::vector<std::filesystem::path> write_exports(const std::vector<SensorFrame>& frames,
                                                     const std::filesystem::path& sensor_dir,
                                                     std::int64_t frame) const override {
        if (!m_rig.middlebury) return {};
        const CameraSettings& s = m_views[0].settings();
        MiddleburyPair pair;
        pair.left = &frames.at(0).frame;
        pair.right = &frames.at(1).frame;
        pair.cam0 = s.camera.intrinsics;
        pair.cam1 = m_views[1].settings().camera.intrinsics;
        pair.baseline_m = m_rig.baseline_m;
        pair.adc_max_dn = m_views[0].max_dn();
        pair.image = m_rig.middlebury_image;
        return write_middlebury(sensor_dir / "middlebury" / sim::frame_stem(frame), pair);
    }

  private:
    void add_stereo_truth(const sim::Scene& scene, int k, double mid_s,
                          const std::vector<Vec3d>& points, sim::Frame& frame) const {
        const CameraView& view = m_views[k];
        const CameraView& other = m_views[pair_of(k)];
        const int w = frame.width(), h = frame.height();
        if (m_rig.rectified) {
            std::vector<float> d =
                rectified_disparity(points, view.settings().camera.intrinsics.fx, m_rig.baseline_m);
            std::vector<float> disc =
                discontinuity_mask(d, w, h, m_rig.disc_gap_px, m_rig.disc_width_px);
            frame.add(sim::Channel{"disparity", "px",
                                   k == 0 ? "rectified disparity f b / Z: x_pair = x - d"
                                          : "rectified disparity f b / Z: x_pair = x + d",
                                   std::move(d)});
            frame.add(sim::Channel{"mask.disc", "",
                                   "1 = near a depth discontinuity (Middlebury's definition)",
                                   std::move(disc)});
        }
        frame.add(sim::Channel{
            "mask.nonocc", "",
            "1 = the surface point is also visible in the pair view (visibility ray, image bounds)",
            visibility_mask(scene, points, view.pose_at(mid_s), other.model(),
                            other.pose_at(mid_s))});
    }

    void describe(int k, double mid_s, nlohmann::json& meta) const {
        meta["sensor_type"] = "stereo";
        nlohmann::json views = nlohmann::json::array();
        for (int v = 0; v < m_rig.cameras; ++v) views.push_back(view_name(v));
        nlohmann::json rig = {
            {"view", view_name(k)},
            {"views", views},
            {"baseline_m", m_rig.baseline_m},
            {"rectified", m_rig.rectified},
            {"pair_view", view_name(pair_of(k))},
            {"view_index", k},
            {"left_from_view", sim::matrix4_json(left_from_view(m_rig, k).matrix())},
            {"disc", {{"gap_px", m_rig.disc_gap_px}, {"width_px", m_rig.disc_width_px}}}};
        if (m_rig.rectified) {
            rig["focal_length_px"] = m_views[k].settings().camera.intrinsics.fx;
            rig["doffs_px"] = m_views[pair_of(k)].settings().camera.intrinsics.cx -
                              m_views[k].settings().camera.intrinsics.cx;
        }
        meta["rig"] = rig;
        if (m_rig.projector) {
            meta["projector"] = m_rig.projector->to_json(m_views[0].pose_at(mid_s));
            meta["patterns"] = m_rig.patterns->to_json();
        }
        meta["sensor"] = m_resolved;
    }

    std::string m_name;
    RigSettings m_rig;
    std::vector<CameraView> m_views;
    std::vector<float> m_pattern;                    // the projector's one pattern
    std::unique_ptr<ProjectorEmitters> m_projector;  // at the rig's pose at t = 0
    nlohmann::json m_resolved;
};

RigSettings read_rig(const sim::Params& block, const CameraSettings& camera) {
    RigSettings rig;
    rig.baseline_m = block.number("baseline_m", Range::positive());
    rig.cameras = static_cast<int>(block.integer("cameras", 2, 2, 16));
    rig.right_rotation_deg =
        block.vec3("right_rotation_deg", Vec3d::Zero(), Range::closed(-180.0, 180.0));
    if (const auto disc = block.optional_object("disc")) {
        rig.disc_gap_px = disc->number("gap_px", 2.0, Range::positive());
        rig.disc_width_px = static_cast<int>(disc->integer("width_px", 9, 1, 99));
        if (rig.disc_width_px % 2 == 0) disc->fail_value("width_px", "must be odd");
        disc->finish();
    } else {
        block.record("disc", {{"gap_px", rig.disc_gap_px}, {"width_px", rig.disc_width_px}});
    }
    rig.rectified = rig.right_rotation_deg.isZero(0.0) && camera.camera.distortion.is_zero();
    rig.middlebury = block.boolean("middlebury", false);
    if (block.has("middlebury_image") && !rig.middlebury) {
        block.fail("middlebury_image", "only with \"middlebury\": true");
    }
    rig.middlebury_image = block.choice("middlebury_image", {"raw", "radiance"}, "raw") == "raw"
                               ? MiddleburyImage::kRaw
                               : MiddleburyImage::kRadiance;
    if (block.has("projector")) {
        rig.projector = read_projector(block.object("projector"));
        if (!block.has("patterns")) {
            block.fail("patterns",
                       "is required with a projector: one pattern, e.g. [{\"type\": \"dots\"}]");
        }
        rig.patterns = read_pattern_stack(block, rig.projector->width, rig.projector->height);
        if (rig.patterns->size() != 1) {
            block.fail("patterns", "a stereo rig's projector shows exactly one pattern");
        }
    } else if (block.has("patterns")) {
        block.fail("patterns", "only with a \"projector\"");
    }
    if (rig.middlebury) {
        if (!rig.rectified) {
            block.fail("middlebury",
                       "needs a rectified rig (zero distortion, no right_rotation_deg)");
        }
        if (!camera.render_image || !camera.ground_truth) {
            block.fail("middlebury", "needs \"image\" and \"ground_truth\" true");
        }
    }
    return rig;
}

}  // namespace

std::unique_ptr<Sensor> make_stereo_sensor(const sim::Params& block) {
    CameraSettings camera = read_camera_settings(block);
    camera.motion = sim::read_motion(block.optional_object("motion"));
    RigSettings rig = read_rig(block, camera);
    return build_sensor<StereoSensor>(block, camera, std::move(rig));
}

}  // namespace depthsim::sensors
