#pragma once
// Fixed-size math types shared by every part of depthsim. All geometry is double
// precision; Embree sees float copies only (see sim/ray_tracer.h).

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>
#include <limits>

namespace depthsim::sim {

using Vec2d = Eigen::Vector2d;
using Vec3d = Eigen::Vector3d;
using Vec4d = Eigen::Vector4d;
using Vec2f = Eigen::Vector2f;
using Vec3f = Eigen::Vector3f;
using Vec4f = Eigen::Vector4f;
using Mat3d = Eigen::Matrix3d;
using Mat4d = Eigen::Matrix4d;
/// An affine map between two frames, named `a_from_b` where it is stored.
using Affine3d = Eigen::Affine3d;

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kSpeedOfLight = 299792458.0;  // m/s (exact, SI)
inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr float kInfF = std::numeric_limits<float>::infinity();
inline constexpr float kNaNF = std::numeric_limits<float>::quiet_NaN();

/// Degrees to radians (degrees appear only at the scene-file boundary).
constexpr double radians(double deg) { return deg * (kPi / 180.0); }

/// Transforms a normal by the inverse transpose of the linear part of `a_from_b`.
inline Vec3d transform_normal(const Affine3d& a_from_b, const Vec3d& n_b) {
    return a_from_b.linear().inverse().transpose() * n_b;
}

}  // namespace depthsim::sim
