#pragma once
// Filling invalid disparities (occlusions, failed checks), after Hirschmueller 2008 (4.3)
// and Rhemann et al. ("Fast cost-volume filtering for visual correspondence and beyond",
// CVPR 2011): each invalid pixel takes the smaller (background) of the nearest valid
// disparities to its left and right on the scanline (occluded pixels belong to the surface
// behind), then a weighted median over a window, with bilateral weights
// exp(-|I(p) - I(q)| / sigma_grey - |p - q| / sigma_px) from the reference image, replaces
// each filled value to remove the streaks. Valid pixels are not changed.

#include "estimators/stereo/cost_volume.h"

#include <vector>

namespace depthsim::estimators::stereo {

/// Fill parameters.
struct FillOptions {
    int median_radius_px = 4;  ///< the weighted median's window is (2 r + 1)^2
    double sigma_grey = 10.0;  ///< grey levels
    double sigma_px = 4.0;     ///< pixels
};

/// Fills every +inf pixel of `disparity` (width x height of `image`). A row with no valid
/// pixel takes the nearest filled row; an image with no valid pixel at all is left as it is.
void fill_occlusions(std::vector<float>& disparity, const GreyImage& image,
                     const FillOptions& options);

}  // namespace depthsim::estimators::stereo
