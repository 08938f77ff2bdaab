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
void select_row(const T* row, std::size_t stride, int width, int disparities,
                const SelectionOptions& options, float* disparity, float* confidence) {
    for (int x = 0; x < width; ++x) {
        const T* c = row + static_cast<std::size_t>(x) * stride;
        const int n = std::min(disparities, x + 1);  // d <= x: the match is inside the image
        T lowest = c[0];
        for (int d = 1; d < n; ++d) lowest = std::min(lowest, c[d]);
        int best = 0;
        while (c[best] != lowest) ++best;  // ties: the smaller d
        // The lowest cost at least 2 disparities from the winner, as two min reductions.
        double second = std::numeric_limits<double>::infinity();
        if (best >= 2) {
            T m = c[0];
            for (int d = 1; d < best - 1; ++d) m = std::min(m, c[d]);
            second = static_cast<double>(m);
        }
        if (best + 2 < n) {
            T m = c[best + 2];
            for (int d = best + 3; d < n; ++d) m = std::min(m, c[d]);
            second = std::min(second, static_cast<double>(m));
        }
        const double cb = c[best];
        float conf = 0.0f;
        if (std::isfinite(second) && second > 0.0) conf = static_cast<float>(1.0 - cb / second);
        confidence[x] = std::max(conf, 0.0f);
        disparity[x] = kInf;
        if (options.uniqueness > 0.0 && std::isfinite(second) &&
            cb >= (1.0 - options.uniqueness) * second) {
            continue;
        }
        double d = best;
        if (best > 0 && best < n - 1) {
            d += subpixel_offset(c[best - 1], cb, c[best + 1], options.subpixel);
        }
        disparity[x] = static_cast<float>(d);
    }
}

template <typename T>
void right_view_row(const T* row, std::size_t stride, int width, int disparities,
                    Subpixel subpixel, float* disparity) {
    // Left pixel x at disparity d is a candidate of right pixel x - d. Visiting the left
    // pixels in order gives each right pixel its candidates in increasing d, so a strict <
    // keeps the smaller d on ties; the running minima are stored at w - 1 - (x - d), which is
    // unit-stride in d, so the update vectorises.
    std::vector<T> lowest(static_cast<std::size_t>(width), std::numeric_limits<T>::max());
    std::vector<std::int32_t> best(static_cast<std::size_t>(width), 0);
    for (int x = 0; x < width; ++x) {
        const T* c = row + static_cast<std::size_t>(x) * stride;
        T* lo = lowest.data() + (width - 1 - x);
        std::int32_t* bd = best.data() + (width - 1 - x);
        const int n = std::min(disparities, x + 1);
        for (int d = 0; d < n; ++d) {
            const bool better = c[d] < lo[d];
            lo[d] = better ? c[d] : lo[d];
            bd[d] = better ? d : bd[d];
        }
    }
    for (int x = 0; x < width; ++x) {
        const int n = std::min(disparities, width - x);
        const int b = best[static_cast<std::size_t>(width - 1 - x)];
        auto cost = [&](int d) { return row[static_cast<std::size_t>(x + d) * stride + d]; };
        double d = b;
        if (b > 0 && b < n - 1) d += subpixel_offset(cost(b - 1), cost(b), cost(b + 1), subpixel);
        disparity[x] = static_cast<float>(d);
    }
}

template <typename T>
DisparityMap select_disparity(const Volume<T>& volume, const SelectionOptions& options) {
    const int w = volume.width, h = volume.height, nd = volume.disparities;
    DisparityMap out{w, h, std::vector<float>(static_cast<std::size_t>(w) * h, kInf),
                     std::vector<float>(static_cast<std::size_t>(w) * h, 0.0f)};
    tbb::parallel_for(tbb::blocked_range<int>(0, h, 8), [&](const tbb::blocked_range<int>& rows) {
        for (int y = rows.begin(); y != rows.end(); ++y) {
            const std::size_t i = static_cast<std::size_t>(y) * w;
            select_row(volume.at(0, y), static_cast<std::size_t>(nd), w, nd, options,
                       out.disparity.data() + i, out.confidence.data() + i);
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
            right_view_row(volume.at(0, y), static_cast<std::size_t>(nd), w, nd, subpixel,
                           out.data() + static_cast<std::size_t>(y) * w);
        }
    });
    return out;
}

template void select_row(const float*, std::size_t, int, int, const SelectionOptions&, float*,
                         float*);
template void select_row(const std::uint16_t*, std::size_t, int, int, const SelectionOptions&,
                         float*, float*);
template void right_view_row(const float*, std::size_t, int, int, Subpixel, float*);
template void right_view_row(const std::uint16_t*, std::size_t, int, int, Subpixel, float*);
template DisparityMap select_disparity(const Volume<float>&, const SelectionOptions&);
template DisparityMap select_disparity(const Volume<std::uint16_t>&, const SelectionOptions&);
template std::vector<float> right_view_disparity(const Volume<float>&, Subpixel);
template std::vector<float> right_view_disparity(const Volume<std::uint16_t>&, Subpixel);

}  // namespace depthsim::estimators::stereo
