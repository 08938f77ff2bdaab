// Adaptive support-weight aggregation (see adaptive_support.h).

#include "estimators/stereo/adaptive_support.h"

#include "sim/error.h"
#include "sim/parallel.h"

#include <tbb/blocked_range.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace depthsim::estimators::stereo {

namespace {

// w(p, q) for every pixel p of row y and every window offset k (row-major), 0 outside the
// image: weights[x * K + k].
void row_weights(const GreyImage& image, int y, int radius, const std::vector<float>& proximity,
                 double gamma_c, std::vector<float>& weights) {
    const int w = image.width, h = image.height;
    const int side = 2 * radius + 1;
    const std::size_t k_count = static_cast<std::size_t>(side) * side;
    weights.assign(static_cast<std::size_t>(w) * k_count, 0.0f);
    for (int x = 0; x < w; ++x) {
        const float centre = image.at(x, y);
        float* out = weights.data() + x * k_count;
        for (int j = -radius; j <= radius; ++j) {
            if (y + j < 0 || y + j >= h) continue;
            for (int i = -radius; i <= radius; ++i) {
                if (x + i < 0 || x + i >= w) continue;
                const std::size_t k = static_cast<std::size_t>(j + radius) * side + (i + radius);
                const double dc = std::abs(image.at(x + i, y + j) - centre);
                out[k] = static_cast<float>(std::exp(-dc / gamma_c)) * proximity[k];
            }
        }
    }
}

}  // namespace

CostVolume asw_aggregate(const CostVolume& cost, const GreyImage& left, const GreyImage& right,
                         const AswParams& params) {
    DS_CHECK(params.window >= 1 && params.window % 2 == 1, "window {}", params.window);
    const int w = cost.width, h = cost.height, nd = cost.disparities;
    const int radius = params.window / 2;
    const int side = params.window;
    std::vector<float> proximity(static_cast<std::size_t>(side) * side);
    for (int j = -radius; j <= radius; ++j) {
        for (int i = -radius; i <= radius; ++i) {
            proximity[static_cast<std::size_t>(j + radius) * side + (i + radius)] =
                static_cast<float>(std::exp(-std::hypot(i, j) / params.gamma_p));
        }
    }
    CostVolume out(w, h, nd);
    sim::parallel_for(tbb::blocked_range<int>(0, h, 2), [&](const tbb::blocked_range<int>& rows) {
        std::vector<float> wl, wr;
        std::vector<double> num(nd), den(nd);
        const std::size_t k_count = proximity.size();
        for (int y = rows.begin(); y != rows.end(); ++y) {
            row_weights(left, y, radius, proximity, params.gamma_c, wl);
            row_weights(right, y, radius, proximity, params.gamma_c, wr);
            for (int x = 0; x < w; ++x) {
                std::fill(num.begin(), num.end(), 0.0);
                std::fill(den.begin(), den.end(), 0.0);
                const float* pl = wl.data() + x * k_count;
                for (int j = -radius; j <= radius; ++j) {
                    if (y + j < 0 || y + j >= h) continue;
                    for (int i = -radius; i <= radius; ++i) {
                        if (x + i < 0 || x + i >= w) continue;
                        const std::size_t k =
                            static_cast<std::size_t>(j + radius) * side + (i + radius);
                        const float* e = cost.at(x + i, y + j);
                        for (int d = 0; d < nd; ++d) {
                            // The right window is centred on max(x - d, 0), like the costs.
                            const float wgt = pl[k] * wr[std::max(x - d, 0) * k_count + k];
                            num[d] += static_cast<double>(wgt) * e[d];
                            den[d] += wgt;
                        }
                    }
                }
                float* o = out.at(x, y);
                for (int d = 0; d < nd; ++d)
                    o[d] = den[d] > 0.0 ? static_cast<float>(num[d] / den[d]) : 0.0f;
            }
        }
    });
    return out;
}

}  // namespace depthsim::estimators::stereo
