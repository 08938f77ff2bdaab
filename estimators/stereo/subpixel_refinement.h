#pragma once
// Sub-pixel refinement of integer disparities on the images themselves, for methods whose
// aggregated costs are too coarse for a curve fit: SGM's census costs are integer Hamming
// distances smoothed by the path penalties, and a parabola through them locks onto whole
// pixels (measured on a textured fronto-parallel plane: mean error 0.17 px at a quarter
// pixel, 0.22 px at 3/8). Here the cost at d* - 1, d*, d* + 1 is the window SAD (or SSD) of
// the two images, and the fit of disparity_selection.h is applied to it; on the same
// plane SAD with the equiangular fit is within 0.06 px (Shimizu and Okutomi 2005: the
// equiangular line suits L1 costs, the parabola suits L2 costs).

#include "estimators/stereo/cost_volume.h"
#include "estimators/stereo/disparity_selection.h"

#include <vector>

namespace depthsim::estimators::stereo {

/// The window cost used for refinement.
enum class RefinementCost { kSad, kSsd };

/// Replaces each finite disparity d (px; its integer part round(d) is the winner) by
/// round(d) + delta, delta from the `fit` through the window x window (odd) `cost` of
/// left(x, y) against right(x - k, y) at k = round(d) - 1, round(d), round(d) + 1, clamped
/// to +/- 0.5; unchanged where k - 1 < 0 or x - k - 1 leaves the image. Rows in parallel,
/// each pixel a pure function of the images.
void refine_on_images(std::vector<float>& disparity, const GreyImage& left,
                      const GreyImage& right, int window, RefinementCost cost, Subpixel fit);

}  // namespace depthsim::estimators::stereo
