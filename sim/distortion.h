#pragma once
// Lens distortion exactly as OpenCV's cv::projectPoints (calib3d), so calibration
// files from real cameras can be used unchanged:
//
//   x' = X/Z, y' = Y/Z, r^2 = x'^2 + y'^2
//   x'' = x' (1 + k1 r^2 + k2 r^4 + k3 r^6) / (1 + k4 r^2 + k5 r^4 + k6 r^6)
//         + 2 p1 x' y' + p2 (r^2 + 2 x'^2) + s1 r^2 + s2 r^4
//   y'' = y' (1 + k1 r^2 + k2 r^4 + k3 r^6) / (1 + k4 r^2 + k5 r^4 + k6 r^6)
//         + p1 (r^2 + 2 y'^2) + 2 p2 x' y' + s3 r^2 + s4 r^4
//
// (Brown–Conrady radial and tangential terms, OpenCV's rational k4..k6 and thin
// prism s1..s4.) Coordinates here are normalized image coordinates: x' and y'
// undistorted, x'' and y'' distorted.

#include "sim/math.h"

#include <optional>

namespace depthsim::sim {

struct Distortion {
    double k1 = 0.0, k2 = 0.0, p1 = 0.0, p2 = 0.0, k3 = 0.0;
    double k4 = 0.0, k5 = 0.0, k6 = 0.0;
    double s1 = 0.0, s2 = 0.0, s3 = 0.0, s4 = 0.0;

    bool is_zero() const;
};

/// Distorted normalized coordinates of undistorted normalized coordinates `xy`.
Vec2d distort(const Distortion& d, const Vec2d& xy);

/// distort() and its 2x2 Jacobian d(distorted)/d(undistorted).
Vec2d distort(const Distortion& d, const Vec2d& xy, Eigen::Matrix2d& jacobian);

/// Undistorted normalized coordinates whose distortion is `xy_distorted`, by damped
/// Newton iteration started at `xy_distorted`, converged until the residual is below
/// `tolerance` (normalized units). Returns nullopt if it does not converge, or if the
/// solution lies beyond `max_radius` or where the map is not locally orientation-
/// preserving (past the fold of a strongly distorted lens).
std::optional<Vec2d> undistort(const Distortion& d, const Vec2d& xy_distorted, double tolerance,
                               double max_radius = kInf);
/// undistort() started from `guess` instead (a nearby solution, for speed); the
/// same checks apply to the answer.
std::optional<Vec2d> undistort(const Distortion& d, const Vec2d& xy_distorted, double tolerance,
                               double max_radius, const Vec2d& guess);

/// The radius (normalized units) at which the radial part of the distortion stops
/// increasing with the undistorted radius (the fold), searched up to `search_limit`;
/// +inf if it increases throughout. Rays beyond it would land on pixels that a
/// smaller radius already covers.
double fold_radius(const Distortion& d, double search_limit = 4.0);

}  // namespace depthsim::sim
