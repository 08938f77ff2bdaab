#include "sensors/structured_light/projector_ground_truth.h"

#include "sim/error.h"
#include "sim/parallel.h"

#include <tbb/blocked_range.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace depthsim::sensors {

using sim::Vec3d;

namespace {

constexpr float kNaNF = std::numeric_limits<float>::quiet_NaN();

// The offset of a visibility ray's origin off the surface, as the path tracer's
// (1e-5 relative to the point's magnitude, at least 1e-5 m): above Embree's float
// self-intersection error.
double ray_offset(const Vec3d& p) { return 1e-5 * std::max(1.0, p.cwiseAbs().maxCoeff()); }

}  // namespace

void add_projector_ground_truth(const sim::Scene& scene, const Projector& projector,
                                const sim::Affine3d& world_from_camera,
                                const std::vector<Vec3d>& points_cam, sim::Frame& frame) {
    DS_CHECK(points_cam.size() == frame.pixel_count(), "{} points for {} pixels", points_cam.size(),
             frame.pixel_count());
    const auto nx = frame.floats("N.X");
    const auto ny = frame.floats("N.Y");
    const auto nz = frame.floats("N.Z");
    auto u = frame.add_float("proj.u", "px", "projector column the surface point maps to", kNaNF);
    auto v = frame.add_float("proj.v", "px", "projector row the surface point maps to", kNaNF);
    auto shadow = frame.add_float("mask.proj_shadow", "",
                                  "1 = not lit by the projector (shadowed, facing away, outside "
                                  "its image or no surface), 0 = lit",
                                  1.0f);
    const sim::Affine3d projector_from_camera = projector.camera_from_projector.inverse();
    const Vec3d centre_cam = projector.camera_from_projector.translation();
    const sim::CameraModel& lens = *projector.lens;
    const auto pixel_range = [&](std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end; ++i) {
            const Vec3d& p = points_cam[i];
            if (!p.allFinite()) continue;
            const auto uv = lens.project(projector_from_camera * p);
            // Inside the image: pixel (i, j) covers [i - 0.5, i + 0.5) x [j - 0.5, j + 0.5).
            if (!uv || !(uv->x() >= -0.5 && uv->x() < lens.width() - 0.5 && uv->y() >= -0.5 &&
                         uv->y() < lens.height() - 0.5)) {
                continue;
            }
            u[i] = static_cast<float>(uv->x());
            v[i] = static_cast<float>(uv->y());
            const Vec3d n(nx[i], ny[i], nz[i]);
            const Vec3d to = centre_cam - p;
            const double distance = to.norm();
            if (!(n.dot(to) > 0.0) || !(distance > 0.0)) continue;  // facing away
            // The visibility ray in the world, from just off the surface (on the side
            // facing the camera and the projector) to just short of the centre.
            const Vec3d p_world = world_from_camera * p;
            const Vec3d dir = world_from_camera.linear() * (to / distance);
            const double offset = ray_offset(p_world);
            const Vec3d origin = p_world + offset * (world_from_camera.linear() * n);
            const sim::Ray ray{origin, dir, 0.0, distance - 2.0 * offset};
            if (ray.t_max > 0.0 && !scene.occluded(ray)) shadow[i] = 0.0f;
        }
    };
    // Every pixel is independent: the result does not depend on the split.
    sim::parallel_for(
        tbb::blocked_range<std::size_t>(0, frame.pixel_count(), 4096),
        [&](const tbb::blocked_range<std::size_t>& r) { pixel_range(r.begin(), r.end()); });
}

}  // namespace depthsim::sensors
