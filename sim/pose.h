#pragma once
// Poses of cameras and projectors from scene-file blocks.
//
//   "pose": {"position_m": [x, y, z], "look_at_m": [x, y, z], "up": [x, y, z]}
//   "pose": {"world_from_camera": [[r00, r01, r02, tx], ..., [0, 0, 0, 1]]}
//
// `up` is the world direction that appears upward in the image (default +y). The
// camera frame is OpenCV's (sim/conventions.h): z toward look_at, y down in the
// image, x = y cross z to the right.

#include "sim/math.h"
#include "sim/params.h"

#include <optional>

namespace depthsim::sim {

/// Reads a "pose" block; `matrix_key` names its matrix form ("world_from_camera",
/// "world_from_projector"). Throws ConfigError for a degenerate look-at (target at
/// the position, up parallel to the view direction) or a matrix that is not rigid.
Affine3d read_pose(const Params& pose, const char* matrix_key = "world_from_camera");

/// world_from_camera for a camera at `position` looking at `target` with `up`
/// appearing upward; nullopt if degenerate.
std::optional<Affine3d> look_at(const Vec3d& position, const Vec3d& target, const Vec3d& up);

/// Rigid motion of a sensor: constant linear and angular velocity in the world
/// frame, the rotation about the sensor's own centre. Frame times and sub-frame
/// times (a ToF camera's sequential taps) take the pose at their own time.
struct Motion {
    Vec3d velocity_m_s{0.0, 0.0, 0.0};
    Vec3d angular_velocity_rad_s{0.0, 0.0, 0.0};
    bool moving() const {
        return velocity_m_s.squaredNorm() > 0.0 || angular_velocity_rad_s.squaredNorm() > 0.0;
    }
    /// world_from_sensor at time `t_s` for world_from_sensor `at_zero` at t = 0.
    Affine3d at(const Affine3d& at_zero, double t_s) const;
};

/// Reads an optional "motion" block: {"velocity_m_s": [..], "angular_velocity_deg_s":
/// [..]} (both default 0).
Motion read_motion(const std::optional<Params>& block);

/// A row-major 4x4 JSON array of `m` (for sidecars).
nlohmann::json matrix4_json(const Mat4d& m);

}  // namespace depthsim::sim
