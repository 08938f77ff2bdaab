#pragma once
// "transform" blocks of the scene file:
//
//   {"translation_m": [x, y, z], "rotation_deg": [rx, ry, rz], "scale": s or [sx, sy, sz]}
//   {"matrix": [[...4 numbers...], x4]}      row-major 4x4, last row 0 0 0 1
//
// The map is world_from_object = T * R * S, with R = Rz * Ry * Rx: the rotation
// about x is applied first, then y, then z (all about the parent's fixed axes).

#include "sim/math.h"
#include "sim/params.h"
#include "sim/trajectory.h"

#include <memory>

namespace depthsim::scenes {

/// Reads a transform block; throws ConfigError for a singular or non-affine matrix,
/// or a matrix combined with translation/rotation/scale.
sim::Affine3d read_transform(const sim::Params& block);

/// The optional "transform" key of `parent` (identity when absent).
sim::Affine3d read_optional_transform(const sim::Params& parent);

/// How an object or asset moves, from its optional keys (at most one of them):
///
///   "motion": {"velocity_m_s": [x, y, z], "angular_velocity_deg_s": [x, y, z]}
///       constant velocity from its "transform" (`rest`) at t = 0, turning about the
///       object's origin (sim/pose.h, Motion);
///   "animation": {"keyframes": [{"time_s": t, "translation_m": [..], "rotation_deg": [..],
///                 "scale": s or [..]}, ...], "interpolation": "linear" | "cubic"}
///       the object's transform at each keyframe time (the keys of a transform block,
///       strictly increasing times; not with "transform"), rotations slerped.
///
/// Null when neither is given. Throws ConfigError.
std::shared_ptr<const sim::Trajectory> read_object_trajectory(const sim::Params& parent,
                                                              const sim::Affine3d& rest);

}  // namespace depthsim::scenes
