#pragma once
// Pixel and window matching costs on grey images (left reference, see cost_volume.h).
// Where x - d falls left of the right image, its first column is used (the disparity
// selection never picks such a d, see disparity_selection.h). Rows run in parallel; each
// cost is a pure function of the images, so the thread count does not change a bit.

#include "estimators/stereo/cost_volume.h"

namespace depthsim::estimators::stereo {

/// Absolute difference |L(x, y) - R(x - d, y)|, truncated at `truncation` grey levels.
CostVolume absolute_difference(const GreyImage& left, const GreyImage& right, int disparities,
                               float truncation);

/// Birchfield and Tomasi's sampling-insensitive dissimilarity ("A pixel dissimilarity
/// measure that is insensitive to image sampling", PAMI 1998): the smaller of the distances
/// of each pixel to the linearly interpolated interval of the other image's pixel
/// (x -/+ 1/2), truncated at `truncation` grey levels.
CostVolume birchfield_tomasi(const GreyImage& left, const GreyImage& right, int disparities,
                             float truncation);

/// Zero-mean normalised cross-correlation over a window x window square (odd), as the cost
/// 1 - NCC in [0, 2]. A window with no variance in either image (textureless) has cost 1
/// at every disparity. Windows are clipped at the image border.
CostVolume ncc_cost(const GreyImage& left, const GreyImage& right, int disparities, int window);

}  // namespace depthsim::estimators::stereo
