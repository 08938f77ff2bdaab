#pragma once
// Pyramidal Lucas–Kanade optical flow, in Bouguet's formulation ("Pyramidal implementation
// of the Lucas Kanade feature tracker", Intel, 2000): a Gaussian pyramid of both images
// (the 5-tap [1 4 6 4 1] / 16 kernel, then every other pixel); from the coarsest level down,
// at each point an iterative Gauss–Newton solve of the window's brightness constancy with
// bilinear sub-pixel warps of the second image, the spatial gradient matrix G of the first
// image's window held fixed; the guess carried to the next level doubled. A point whose G
// has a smallest eigenvalue below `min_eigenvalue` (per window pixel, grey levels squared
// per pixel squared) is not trackable at that level: its flow is unknown (NaN).

#include "estimators/stereo/cost_volume.h"

#include <vector>

namespace depthsim::estimators::flow {

using stereo::GreyImage;

struct LucasKanadeOptions {
    int window_radius = 7;     // the window is (2 r + 1)^2 pixels
    int levels = 3;            // pyramid levels above the image (0: the image alone)
    int iterations = 20;       // Gauss–Newton steps per level at most
    double epsilon_px = 0.01;  // stop when a step is shorter
    double min_eigenvalue = 1e-2;
};

/// A flow field: (u, v) per pixel of the first image, row-major; NaN where unknown.
struct FlowField {
    int width = 0;
    int height = 0;
    std::vector<float> u, v;
};

/// Dense flow from `first` to `second` (the same size) at every pixel. Thread-safe; uses
/// TBB; every pixel is a pure function of the images.
FlowField lucas_kanade_dense(const GreyImage& first, const GreyImage& second,
                             const LucasKanadeOptions& options = {});

}  // namespace depthsim::estimators::flow
