// Box and Gaussian cost aggregation (see aggregation.h).

#include "estimators/stereo/aggregation.h"

#include "sim/error.h"
#include "sim/parallel.h"

#include <tbb/blocked_range.h>

#include <algorithm>
#include <cmath>

namespace depthsim::estimators::stereo {

namespace {

// One pass along x (step = D between neighbours) or y (step = width * D): out = sum_k w_k
// in[p + (k - r) step] / sum of the in-image w_k, per disparity.
void pass(const CostVolume& in, CostVolume& out, const std::vector<float>& weights, bool along_x) {
    const int radius = static_cast<int>(weights.size()) / 2;
    const int w = in.width, h = in.height, nd = in.disparities;
    sim::parallel_for(tbb::blocked_range<int>(0, h, 4), [&](const tbb::blocked_range<int>& rows) {
        std::vector<float> acc(nd);
        for (int y = rows.begin(); y != rows.end(); ++y) {
            for (int x = 0; x < w; ++x) {
                std::fill(acc.begin(), acc.end(), 0.0f);
                float norm = 0.0f;
                for (int k = -radius; k <= radius; ++k) {
                    const int xx = along_x ? x + k : x;
                    const int yy = along_x ? y : y + k;
                    if (xx < 0 || xx >= w || yy < 0 || yy >= h) continue;
                    const float wk = weights[k + radius];
                    norm += wk;
                    const float* c = in.at(xx, yy);
                    for (int d = 0; d < nd; ++d) acc[d] += wk * c[d];
                }
                float* o = out.at(x, y);
                const float inv = 1.0f / norm;
                for (int d = 0; d < nd; ++d) o[d] = acc[d] * inv;
            }
        }
    });
}

}  // namespace

CostVolume separable_aggregate(const CostVolume& volume, const std::vector<float>& weights) {
    DS_CHECK(weights.size() % 2 == 1, "weights {}", weights.size());
    if (weights.size() == 1) return volume;
    CostVolume tmp(volume.width, volume.height, volume.disparities);
    pass(volume, tmp, weights, true);
    CostVolume out(volume.width, volume.height, volume.disparities);
    pass(tmp, out, weights, false);
    return out;
}

CostVolume box_aggregate(const CostVolume& volume, int window) {
    DS_CHECK(window >= 1 && window % 2 == 1, "window {}", window);
    return separable_aggregate(volume, std::vector<float>(window, 1.0f));
}

CostVolume gaussian_aggregate(const CostVolume& volume, int window, double sigma_px) {
    DS_CHECK(window >= 1 && window % 2 == 1 && sigma_px > 0.0, "window {} sigma {}", window,
             sigma_px);
    std::vector<float> weights(window);
    const int radius = window / 2;
    for (int k = -radius; k <= radius; ++k) {
        weights[k + radius] = static_cast<float>(std::exp(-k * k / (2.0 * sigma_px * sigma_px)));
    }
    return separable_aggregate(volume, weights);
}

}  // namespace depthsim::estimators::stereo
