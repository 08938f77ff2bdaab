#include "sensors/camera/flow_ground_truth.h"

#include "sim/error.h"
#include "sim/parallel.h"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>

namespace depthsim::sensors {

using sim::Affine3d;
using sim::Vec3d;

namespace {

constexpr float kNaNF = std::numeric_limits<float>::quiet_NaN();

// The scene and the camera at another time.
struct Moment {
    const sim::Scene& scene;
    Affine3d world_from_camera;
    Affine3d camera_from_world;
};

// Where the pixel's point is at `m`: its world position and its image point there
// (nullopt when it does not project), and whether the camera sees it then.
struct Seen {
    Vec3d world;
    std::optional<sim::Vec2d> uv;
    bool visible = false;
};

// The first hit of the ray from the camera centre toward `world` must be the point
// itself: on its instance, at its distance to 1e-6 relative (at least 1 um). The
// re-intersected distance is exact to ~1e-12 relative and the moved point to a few
// ulps, so a surface found closer than that is an occluder only if it lies within a
// micrometre of the point, far below any scene's modelling.
bool visible_from(const Moment& m, const Vec3d& world, std::uint32_t instance) {
    const Vec3d origin = m.world_from_camera.translation();
    const Vec3d to = world - origin;
    const double distance = to.norm();
    if (!(distance > 0.0)) return false;
    const sim::Ray ray{origin, to / distance, 0.0, sim::kInf};
    const sim::RayHit hit = m.scene.tracer().intersect(ray);
    if (!hit.hit() || hit.instance != instance) return false;
    // The distance only: the ground-truth detail of the surface is enough.
    const double t = m.scene.surface(ray, hit, sim::SurfaceDetail::kGroundTruth).t;
    return std::fabs(t - distance) <= 1e-6 * std::max(distance, 1.0);
}

// The image point of `world` for a camera at camera_from_world, if it projects.
std::optional<sim::Vec2d> image_point(const sim::CameraModel& model,
                                      const Affine3d& camera_from_world, const Vec3d& world) {
    const Vec3d cam = camera_from_world * world;
    if (!(cam.z() > 0.0)) return std::nullopt;
    return model.project(cam);
}

// A pixel's surface point: its world position now and its place on its instance, as a
// point of the instance's object frame (rigid) or of one of its triangles (deforming).
struct SurfacePoint {
    Vec3d world;
    std::uint32_t instance = sim::kNoId;
    bool still = false;    // leaves it exactly where it is
    bool on_mesh = false;  // deforming: geometry, primitive, b1, b2 place it
    Vec3d object;          // rigid
    std::uint32_t geometry = 0;
    std::uint32_t primitive = 0;
    double b1 = 0.0;
    double b2 = 0.0;
};

// The place of `world`, seen from `origin` on `instance` at the scene's own time, on a
// deforming mesh: the triangle and barycentrics of the first hit toward it, if that is the
// point (to 1e-6 relative, as visible_from decides).
bool place_on_mesh(const sim::Scene& scene, const Vec3d& origin, SurfacePoint& p) {
    const Vec3d to = p.world - origin;
    const double distance = to.norm();
    if (!(distance > 0.0)) return false;
    const sim::Ray ray{origin, to / distance, 0.0, sim::kInf};
    const sim::RayHit hit = scene.tracer().intersect(ray);
    if (!hit.hit() || hit.instance != p.instance) return false;
    const sim::SurfaceHit surface = scene.surface(ray, hit);
    if (std::fabs(surface.t - distance) > 1e-6 * std::max(distance, 1.0)) return false;
    p.on_mesh = true;
    p.geometry = hit.geometry;
    p.primitive = hit.primitive;
    p.b1 = surface.barycentric.x();
    p.b2 = surface.barycentric.y();
    return true;
}

// Where the point is at `m`: moved with its instance, or the same barycentric point of the
// same triangle of a deforming mesh.
Vec3d world_at(const Moment& m, const SurfacePoint& p) {
    if (p.still) return p.world;
    if (p.on_mesh) {
        if (const auto moved = m.scene.point_on(p.instance, p.geometry, p.primitive, p.b1, p.b2)) {
            return *moved;
        }
    }
    return m.scene.world_from_object(p.instance) * p.object;
}

// The point `p` at `m`.
Seen seen_at(const Moment& m, const sim::CameraModel& model, const SurfacePoint& p) {
    Seen s;
    s.world = world_at(m, p);
    const std::uint32_t instance = p.instance;
    s.uv = image_point(model, m.camera_from_world, s.world);
    if (s.uv) {
        const double w = model.width(), h = model.height();
        const bool inside =
            s.uv->x() >= -0.5 && s.uv->x() < w - 0.5 && s.uv->y() >= -0.5 && s.uv->y() < h - 0.5;
        s.visible = inside && visible_from(m, s.world, instance);
    }
    return s;
}

struct FlowPlanes {
    std::span<float> u, v, valid;
};

// The float channel `name`, added (filled with `fill`) if the frame has none yet.
std::span<float> plane(sim::Frame& frame, const std::string& name, const char* unit,
                       const std::string& description, float fill) {
    if (frame.find(name) != nullptr) return frame.floats(name);
    return frame.add_float(name, unit, description, fill);
}

FlowPlanes add_planes(sim::Frame& frame, const char* prefix, const char* when) {
    const std::string p(prefix);
    return {plane(frame, p + ".u", "px",
                  fmt::format("optical flow to the {} frame, x (NaN: no surface)", when), kNaNF),
            plane(frame, p + ".v", "px",
                  fmt::format("optical flow to the {} frame, y (NaN: no surface)", when), kNaNF),
            plane(frame, p + ".valid", "",
                  fmt::format("1 where the point is in the image and visible in the {} "
                              "frame, else 0",
                              when),
                  0.0f)};
}

}  // namespace

void add_flow_ground_truth(const FlowInputs& in, sim::Frame& frame) {
    const int width = in.model.width();
    const std::size_t n = frame.pixel_count();
    DS_CHECK(in.points_cam.size() == n && in.instances.size() == n, "{} points for {} pixels",
             in.points_cam.size(), n);
    DS_CHECK(in.period_s > 0.0 && std::isfinite(in.period_s), "frame period {}", in.period_s);
    const double next_s = in.time_s + in.period_s;
    const double previous_s = in.time_s - in.period_s;
    // The scene at the other two times: posed again only if something in it moves.
    std::unique_ptr<sim::Scene> next_scene, previous_scene;
    if (in.scene.moving()) {
        next_scene = in.scene.posed(next_s);
        previous_scene = in.scene.posed(previous_s);
    }
    const auto moment = [&](const std::unique_ptr<sim::Scene>& scene, double t) {
        const Affine3d pose = in.pose_at(t);
        return Moment{scene ? *scene : in.scene, pose, pose.inverse()};
    };
    const Moment next = moment(next_scene, next_s);
    const Moment previous = moment(previous_scene, previous_s);
    const Affine3d world_from_camera = in.pose_at(in.time_s);
    const Affine3d camera_from_world = world_from_camera.inverse();

    const FlowPlanes forward = add_planes(frame, "flow", "next");
    const FlowPlanes backward = add_planes(frame, "flow_back", "previous");
    const auto sflow_x =
        plane(frame, "sflow.X", "m", "scene flow to the next frame, camera frame x (right)", kNaNF);
    const auto sflow_y =
        plane(frame, "sflow.Y", "m", "scene flow to the next frame, camera frame y (down)", kNaNF);
    const auto sflow_z = plane(frame, "sflow.Z", "m",
                               "scene flow to the next frame, camera frame z (forward)", kNaNF);

    const int row_end = in.row_end < 0 ? in.model.height() : in.row_end;
    DS_CHECK(in.row_begin >= 0 && in.row_begin <= row_end && row_end <= in.model.height(),
             "rows [{}, {})", in.row_begin, row_end);
    sim::parallel_for(in.row_begin, row_end, [&](int j) {
        for (int i = 0; i < width; ++i) {
            const std::size_t k = static_cast<std::size_t>(j) * width + i;
            const std::uint32_t instance = in.instances[k];
            if (instance == sim::kNoId || !in.points_cam[k].allFinite()) continue;
            SurfacePoint point;
            point.world = world_from_camera * in.points_cam[k];
            point.instance = instance;
            point.object = in.scene.object_from_world(instance) * point.world;
            const bool deforms = in.scene.deforms(instance);
            point.still = !in.scene.desc().instances[instance].moving() && !deforms;
            if (deforms) place_on_mesh(in.scene, world_from_camera.translation(), point);
            const Vec3d& world = point.world;
            // The displacement of the point's image: from where the same projection puts
            // it now (the pixel centre up to the lens model's inversion tolerance), so that
            // nothing moving gives exactly 0.
            const auto now = image_point(in.model, camera_from_world, world);
            const auto write = [&](const FlowPlanes& planes, const Seen& seen) {
                if (!seen.uv || !now) return;
                planes.u[k] = static_cast<float>(seen.uv->x() - now->x());
                planes.v[k] = static_cast<float>(seen.uv->y() - now->y());
                planes.valid[k] = seen.visible ? 1.0f : 0.0f;
            };
            const Seen ahead = seen_at(next, in.model, point);
            write(forward, ahead);
            write(backward, seen_at(previous, in.model, point));
            const Vec3d motion = world_from_camera.linear().transpose() * (ahead.world - world);
            sflow_x[k] = static_cast<float>(motion.x());
            sflow_y[k] = static_cast<float>(motion.y());
            sflow_z[k] = static_cast<float>(motion.z());
        }
    });
}

}  // namespace depthsim::sensors
