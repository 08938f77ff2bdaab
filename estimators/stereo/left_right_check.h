#pragma once
// The left-right consistency check: a left pixel keeps its disparity d only if the right
// pixel it matches, x - d (rounded), maps back within `tolerance_px`:
// |d - d_R(round(x - d))| <= tolerance. Fails where the surface is occluded in the right view
// (and where either match is wrong).

#include <vector>

namespace depthsim::estimators::stereo {

/// Sets to +inf the left disparities (width x height, +inf = invalid) that fail the check
/// against `right` (the right view's disparities, same size); returns how many it removed.
int left_right_check(std::vector<float>& left, const std::vector<float>& right, int width,
                     int height, double tolerance_px);

}  // namespace depthsim::estimators::stereo
