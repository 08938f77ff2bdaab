#pragma once
// Cost aggregation over a square window with fixed weights: box (the mean, i.e. SAD / SHD
// divided by the window area) and Gaussian. Windows are clipped at the image border and
// the weights renormalised, so a border pixel's cost stays on the scale of the others.
// Separable: a horizontal then a vertical pass, each a pure function of its input rows, so
// the result does not depend on the thread count.

#include "estimators/stereo/cost_volume.h"

#include <vector>

namespace depthsim::estimators::stereo {

/// The mean of each disparity's cost over the window x window square (odd, >= 1).
CostVolume box_aggregate(const CostVolume& volume, int window);

/// The Gaussian-weighted mean, weights exp(-r^2 / (2 sigma^2)) for |r| <= window / 2 on each
/// axis; sigma in pixels (> 0).
CostVolume gaussian_aggregate(const CostVolume& volume, int window, double sigma_px);

/// The separable filter behind both: weights[k] for offsets k - radius, k = 0 .. 2 radius.
CostVolume separable_aggregate(const CostVolume& volume, const std::vector<float>& weights);

}  // namespace depthsim::estimators::stereo
