#pragma once
// Range from an optical path when the emitter is beside the lens: the range d along the
// pixel's unit ray u from the camera centre, for an optical path l from an emitter at e
// (camera frame), solves d + |d u - e| = l:
//
//   d = (l^2 - |e|^2) / (2 (l - u.e)),   d d / d h = (l^2 - 2 l u.e + |e|^2) / (l - u.e)^2
//
// with h = l / 2 the half path (d = h and slope 1 for a centred emitter). Shared by every
// ToF estimator.

#include "sim/math.h"

#include <limits>

namespace depthsim::estimators::tof {

struct OffsetRange {
    double range_m = std::numeric_limits<double>::quiet_NaN();  ///< NaN: no positive d fits
    double slope = std::numeric_limits<double>::quiet_NaN();    ///< d d / d h
};

/// d and its slope for optical path `path_m` along unit ray `u`, emitter at `e`; NaN when
/// no positive range fits (l <= |e|, or l <= u.e).
OffsetRange range_from_path(double path_m, const sim::Vec3d& u, const sim::Vec3d& e);

}  // namespace depthsim::estimators::tof
