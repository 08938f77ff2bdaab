// Sub-pixel refinement on window costs of the images (see subpixel_refinement.h).

#include "estimators/stereo/subpixel_refinement.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace depthsim::estimators::stereo {

namespace {

// The window cost of left pixel (x, y) against right pixel (x - k, y), window clipped so that
// both stay inside their images.
double window_cost(const GreyImage& left, const GreyImage& right, int x, int y, int k, int radius,
                   RefinementCost cost) {
    double sum = 0.0;
    for (int j = std::max(y - radius, 0); j <= std::min(y + radius, left.height - 1); ++j) {
        for (int i = -radius; i <= radius; ++i) {
            const int xl = std::clamp(x + i, 0, left.width - 1);
            const int xr = std::clamp(x + i - k, 0, right.width - 1);
            const double e = left.at(xl, j) - right.at(xr, j);
            sum += cost == RefinementCost::kSad ? std::abs(e) : e * e;
        }
    }
    return sum;
}

}  // namespace

void refine_on_images(std::vector<float>& disparity, const GreyImage& left,
                      const GreyImage& right, int window, RefinementCost cost, Subpixel fit) {
    const int w = left.width, h = left.height, radius = window / 2;
    tbb::parallel_for(tbb::blocked_range<int>(0, h, 8), [&](const tbb::blocked_range<int>& rows) {
        for (int y = rows.begin(); y != rows.end(); ++y) {
            for (int x = 0; x < w; ++x) {
                float& d = disparity[static_cast<std::size_t>(y) * w + x];
                if (!std::isfinite(d)) continue;
                const int k = static_cast<int>(std::lround(d));
                if (k < 1 || x - k - 1 < 0) continue;
                const double cm = window_cost(left, right, x, y, k - 1, radius, cost);
                const double c0 = window_cost(left, right, x, y, k, radius, cost);
                const double cp = window_cost(left, right, x, y, k + 1, radius, cost);
                d = static_cast<float>(k + subpixel_offset(cm, c0, cp, fit));
            }
        }
    });
}

}  // namespace depthsim::estimators::stereo
