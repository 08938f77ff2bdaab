#include "estimators/structured_light/triangulation.h"

#include <cmath>

namespace depthsim::estimators::structured_light {

namespace {

constexpr int kMaxSheetIterations = 20;
constexpr double kRowTolerancePx = 1e-6;

}  // namespace

Triangulator::Triangulator(const SlCalibration& calibration)
    : m_cal(calibration),
      m_rotation(calibration.camera_from_projector.linear()),
      m_centre(calibration.camera_from_projector.translation()),
      m_projector_from_camera(calibration.camera_from_projector.inverse()) {}

std::optional<Triangulated> Triangulator::from_column(const sim::Vec3d& ray_cam,
                                                      double u_px) const {
    double v = m_cal.projector.intrinsics().cy;
    for (int iteration = 0; iteration < kMaxSheetIterations; ++iteration) {
        const std::optional<sim::Vec3d> r1 = m_cal.projector.ray({u_px, v - 0.5});
        const std::optional<sim::Vec3d> r2 = m_cal.projector.ray({u_px, v + 0.5});
        if (!r1 || !r2) return std::nullopt;
        const sim::Vec3d normal = m_rotation * r1->cross(*r2);
        const double denominator = normal.dot(ray_cam);
        if (std::abs(denominator) < 1e-12 * normal.norm()) return std::nullopt;
        const double t = normal.dot(m_centre) / denominator;
        if (!(t > 0.0)) return std::nullopt;
        const sim::Vec3d point = t * ray_cam;
        const sim::Vec3d in_projector = m_projector_from_camera * point;
        if (!(in_projector.z() > 0.0)) return std::nullopt;
        const std::optional<sim::Vec2d> uv = m_cal.projector.project(in_projector);
        if (!uv) return std::nullopt;
        const bool converged = std::abs(uv->y() - v) < kRowTolerancePx;
        v = uv->y();
        if (converged) return Triangulated{point, 0.0};
    }
    return std::nullopt;
}

std::optional<Triangulated> Triangulator::from_pixel(const sim::Vec3d& ray_cam, double u_px,
                                                     double v_px) const {
    const std::optional<sim::Vec3d> r = m_cal.projector.ray({u_px, v_px});
    if (!r) return std::nullopt;
    // Closest points of x = s d1 and x = c + t d2 (both directions unit length).
    const sim::Vec3d& d1 = ray_cam;
    const sim::Vec3d d2 = m_rotation * *r;
    const sim::Vec3d w0 = -m_centre;
    const double b = d1.dot(d2);
    const double d = d1.dot(w0);
    const double e = d2.dot(w0);
    const double denominator = 1.0 - b * b;
    if (denominator < 1e-12) return std::nullopt;
    const double s = (b * e - d) / denominator;
    const double t = (e - b * d) / denominator;
    if (!(s > 0.0) || !(t > 0.0)) return std::nullopt;
    const sim::Vec3d p1 = s * d1;
    const sim::Vec3d p2 = m_centre + t * d2;
    return Triangulated{p1, (p1 - p2).norm()};
}

}  // namespace depthsim::estimators::structured_light
