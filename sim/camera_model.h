#pragma once
// The pinhole camera with lens distortion: intrinsics (OpenCV's K plus skew) and
// Distortion, mapping camera-frame points to pixels and pixels to rays. Pixel and
// camera-frame conventions are those of sim/conventions.h.

#include "sim/distortion.h"
#include "sim/math.h"
#include "sim/simd.h"

#include <optional>
#include <span>
#include <vector>

namespace depthsim::sim {

/// K = [fx skew cx; 0 fy cy; 0 0 1], in pixels. OpenCV's projectPoints has no skew;
/// with skew = 0 the two agree exactly.
struct Intrinsics {
    double fx = 1.0;
    double fy = 1.0;
    double cx = 0.0;
    double cy = 0.0;
    double skew = 0.0;
};

/// Convergence target of the inverse distortion, in pixels.
inline constexpr double kUndistortTolerancePx = 1e-9;

class CameraModel {
  public:
    CameraModel(int width, int height, const Intrinsics& intrinsics, const Distortion& distortion);

    int width() const { return m_width; }
    int height() const { return m_height; }
    const Intrinsics& intrinsics() const { return m_k; }
    const Distortion& distortion() const { return m_d; }

    /// Pixel coordinates of a camera-frame point; nullopt if Z <= 0 or the point is
    /// beyond the lens's fold radius.
    std::optional<Vec2d> project(const Vec3d& p_cam) const;
    /// Unit camera-frame direction of the ray that the model maps onto pixel
    /// coordinates `uv` (converged to kUndistortTolerancePx); nullopt if no ray maps
    /// there.
    std::optional<Vec3d> ray(const Vec2d& uv) const;
    /// ray(uv[i]) for every i, with the same bits, its inverse distortion computed in SIMD
    /// lanes at `level` (sim/undistort_lanes.h): for the camera samples of a packet.
    /// `uv` holds at most kMaxBatch points.
    void rays(std::span<const Vec2d> uv, std::span<std::optional<Vec3d>> out,
              SimdLevel level) const;
    static constexpr std::size_t kMaxBatch = 64;
    /// Unit ray through the centre of every pixel, row-major (NaN where none).
    const std::vector<Vec3d>& pixel_rays() const { return m_pixel_rays; }

  private:
    // The inverse distortion at uv, started from the nearest pixel centre's ray when
    // `use_table` (the table must be complete).
    std::optional<Vec3d> solve_ray(const Vec2d& uv, bool use_table) const;
    // The distorted normalized coordinates of uv and Newton's starting point for them.
    void start_ray(const Vec2d& uv, bool use_table, double& xd, double& yd, double& gx,
                   double& gy) const;
    // undistort()'s tolerance in normalized units (kUndistortTolerancePx).
    double undistort_tolerance() const;

    int m_width;
    int m_height;
    Intrinsics m_k;
    Distortion m_d;
    double m_fold_radius;
    std::vector<Vec3d> m_pixel_rays;
};

}  // namespace depthsim::sim
