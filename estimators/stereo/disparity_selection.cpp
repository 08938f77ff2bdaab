// WTA, sub-pixel refinement, confidence and uniqueness (see disparity_selection.h).

#include "estimators/stereo/disparity_selection.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace depthsim::estimators::stereo {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

}  // namespace

double subpixel_offset(double cm, double c0, double cp, Subpixel mode) {
    double delta = 0.0;
    if (mode == Subpixel::kParabola) {
        const double den = cm - 2.0 * c0 + cp;
        if (den > 0.0) delta = (cm - cp) / (2.0 * den);
    } else if (mode == Subpixel::kEquiangular) {
        const double den = std::max(cm, cp) - c0;
        if (den > 0.0) delta = (cm - cp) / (2.0 * den);
    }
    return std::clamp(delta, -0.5, 0.5);
}

template <typename T>
DisparityMap select_disparity(const Volume<T>& volume, const SelectionOptions& options) {
    const int w = volume.width, h = volume.height, nd = volume.disparities;
    DisparityMap out{w, h, std::vector<float>(static_cast<std::size_t>(w) * h, kInf),
                     std::vector<float>(static_cast<std::size_t>(w) * h, 0.0f)};
    tbb::parallel_for(tbb::blocked_range<int>(0, h, 8), [&](const tbb::blocked_range<int>& rows) {
        for (int y = rows.begin(); y != rows.end(); ++y) {
            for (int x = 0; x < w; ++x) {
                const T* c = volume.at(x, y);
                const int n = std::min(nd, x + 1);  // d <= x: the match is inside the image
                int best = 0;
                for (int d = 1; d < n; ++d) {
                    if (c[d] < c[best]) best = d;
                }
                double second = std::numeric_limits<double>::infinity();
                for (int d = 0; d < n; ++d) {
                    if (std::abs(d - best) > 1) second = std::min(second, static_cast<double>(c[d]));
                }
                const double cb = c[best];
                const std::size_t i = static_cast<std::size_t>(y) * w + x;
                float conf = 0.0f;
                if (std::isfinite(second) && second > 0.0) conf = static_cast<float>(1.0 - cb / second);
                out.confidence[i] = std::max(conf, 0.0f);
                if (options.uniqueness > 0.0 && std::isfinite(second) &&
                    cb >= (1.0 - options.uniqueness) * second) {
                    continue;
                }
                double disparity = best;
                if (best > 0 && best < n - 1) {
                    disparity += subpixel_offset(c[best - 1], cb, c[best + 1], options.subpixel);
                }
                out.disparity[i] = static_cast<float>(disparity);
            }
        }
    });
    return out;
}

template <typename T>
std::vector<float> right_view_disparity(const Volume<T>& volume, Subpixel subpixel) {
    const int w = volume.width, h = volume.height, nd = volume.disparities;
    std::vector<float> out(static_cast<std::size_t>(w) * h, kInf);
    tbb::parallel_for(tbb::blocked_range<int>(0, h, 8), [&](const tbb::blocked_range<int>& rows) {
        for (int y = rows.begin(); y != rows.end(); ++y) {
            for (int x = 0; x < w; ++x) {
                const int n = std::min(nd, w - x);
                auto cost = [&](int d) { return volume.at(x + d, y)[d]; };
                int best = 0;
                for (int d = 1; d < n; ++d) {
                    if (cost(d) < cost(best)) best = d;
                }
                double disparity = best;
                if (best > 0 && best < n - 1) {
                    disparity += subpixel_offset(cost(best - 1), cost(best), cost(best + 1), subpixel);
                }
                out[static_cast<std::size_t>(y) * w + x] = static_cast<float>(disparity);
            }
        }
    });
    return out;
}

template DisparityMap select_disparity(const Volume<float>&, const SelectionOptions&);
template DisparityMap select_disparity(const Volume<std::uint16_t>&, const SelectionOptions&);
template std::vector<float> right_view_disparity(const Volume<float>&, Subpixel);
template std::vector<float> right_view_disparity(const Volume<std::uint16_t>&, Subpixel);

}  // namespace depthsim::estimators::stereo
