#include "sim/camera_model.h"

#include "sim/error.h"
#include "sim/parallel.h"
#include "sim/undistort_lanes.h"

#include <tbb/blocked_range.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

namespace depthsim::sim {

CameraModel::CameraModel(int width, int height, const Intrinsics& k, const Distortion& d)
    : m_width(width), m_height(height), m_k(k), m_d(d), m_fold_radius(fold_radius(d)) {
    DS_CHECK(width > 0 && height > 0 && k.fx > 0.0 && k.fy > 0.0, "{}x{} fx={} fy={}", width,
             height, k.fx, k.fy);
    m_pixel_rays.resize(static_cast<std::size_t>(width) * height);
    // Rows are independent; each pixel's ray is a pure function of its index.
    sim::parallel_for(tbb::blocked_range<int>(0, height), [&](const tbb::blocked_range<int>& r) {
        for (int j = r.begin(); j < r.end(); ++j) {
            for (int i = 0; i < width; ++i) {
                const auto dir = solve_ray(Vec2d(i, j), false);
                m_pixel_rays[static_cast<std::size_t>(j) * width + i] =
                    dir ? *dir : Vec3d::Constant(std::numeric_limits<double>::quiet_NaN());
            }
        }
    });
}

std::optional<Vec2d> CameraModel::project(const Vec3d& p) const {
    if (!(p.z() > 0.0)) return std::nullopt;
    const Vec2d xy(p.x() / p.z(), p.y() / p.z());
    if (xy.norm() > m_fold_radius) return std::nullopt;
    const Vec2d xd = distort(m_d, xy);
    return Vec2d(m_k.fx * xd.x() + m_k.skew * xd.y() + m_k.cx, m_k.fy * xd.y() + m_k.cy);
}

std::optional<Vec3d> CameraModel::ray(const Vec2d& uv) const { return solve_ray(uv, true); }

std::optional<Vec3d> CameraModel::solve_ray(const Vec2d& uv, bool use_table) const {
    double xd, yd, gx, gy;
    start_ray(uv, use_table, xd, yd, gx, gy);
    const auto xy =
        undistort(m_d, Vec2d(xd, yd), undistort_tolerance(), m_fold_radius, Vec2d(gx, gy));
    if (!xy) return std::nullopt;
    return Vec3d(xy->x(), xy->y(), 1.0).normalized();
}

double CameraModel::undistort_tolerance() const {
    // A residual of tol in normalized units is tol * f in pixels.
    return kUndistortTolerancePx / std::max(m_k.fx, m_k.fy);
}

void CameraModel::start_ray(const Vec2d& uv, bool use_table, double& xd, double& yd, double& gx,
                            double& gy) const {
    yd = (uv.y() - m_k.cy) / m_k.fy;
    xd = (uv.x() - m_k.cx - m_k.skew * yd) / m_k.fx;
    // Inside the image, start Newton from the solution at the nearest pixel centre
    // (already in the table): one or two steps instead of three or four.
    gx = xd;
    gy = yd;
    if (use_table) {
        const double i = std::clamp(std::floor(uv.x() + 0.5), 0.0, m_width - 1.0);
        const double j = std::clamp(std::floor(uv.y() + 0.5), 0.0, m_height - 1.0);
        const Vec3d& r =
            m_pixel_rays[static_cast<std::size_t>(j) * m_width + static_cast<std::size_t>(i)];
        if (r.allFinite()) {
            gx = r.x() / r.z();
            gy = r.y() / r.z();
        }
    }
}

void CameraModel::rays(std::span<const Vec2d> uv, std::span<std::optional<Vec3d>> out,
                       SimdLevel level) const {
    const std::size_t n = uv.size();
    DS_CHECK(n <= kMaxBatch && out.size() == n, "{} points, {} outputs", n, out.size());
    std::array<double, kMaxBatch> xd, yd, gx, gy, x, y;
    std::array<std::uint8_t, kMaxBatch> ok;
    for (std::size_t k = 0; k < n; ++k) start_ray(uv[k], true, xd[k], yd[k], gx[k], gy[k]);
    undistort_lanes(level, m_d,
                    {std::span(xd).first(n), std::span(yd).first(n), std::span(gx).first(n),
                     std::span(gy).first(n)},
                    undistort_tolerance(), m_fold_radius, std::span(x).first(n),
                    std::span(y).first(n), std::span(ok).first(n));
    for (std::size_t k = 0; k < n; ++k) {
        if (ok[k]) {
            out[k] = Vec3d(x[k], y[k], 1.0).normalized();
        } else {
            out[k].reset();
        }
    }
}

}  // namespace depthsim::sim
