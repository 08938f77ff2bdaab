// AD, Birchfield-Tomasi and NCC costs (see matching_cost.h).

#include "estimators/stereo/matching_cost.h"

#include "estimators/stereo/aggregation.h"
#include "sim/parallel.h"

#include <tbb/blocked_range.h>

#include <algorithm>
#include <cmath>

namespace depthsim::estimators::stereo {

namespace {

template <typename F>
void for_rows(int height, F&& row) {
    sim::parallel_for(tbb::blocked_range<int>(0, height, 4), [&](const tbb::blocked_range<int>& r) {
        for (int y = r.begin(); y != r.end(); ++y) row(y);
    });
}

// The lower and upper ends of the interval spanned by the linear interpolation of a row
// around each pixel, x - 1/2 .. x + 1/2 (BT's I^- and I^+).
void interval(const GreyImage& image, std::vector<float>& lo, std::vector<float>& hi) {
    lo.resize(image.pixels.size());
    hi.resize(image.pixels.size());
    for (int y = 0; y < image.height; ++y) {
        for (int x = 0; x < image.width; ++x) {
            const float c = image.at(x, y);
            const float l = 0.5f * (c + image.at(std::max(x - 1, 0), y));
            const float r = 0.5f * (c + image.at(std::min(x + 1, image.width - 1), y));
            const std::size_t i = static_cast<std::size_t>(y) * image.width + x;
            lo[i] = std::min({c, l, r});
            hi[i] = std::max({c, l, r});
        }
    }
}

}  // namespace

CostVolume absolute_difference(const GreyImage& left, const GreyImage& right, int disparities,
                               float truncation) {
    CostVolume out(left.width, left.height, disparities);
    for_rows(left.height, [&](int y) {
        for (int x = 0; x < left.width; ++x) {
            float* c = out.at(x, y);
            const float l = left.at(x, y);
            for (int d = 0; d < disparities; ++d) {
                c[d] = std::min(std::abs(l - right.at(std::max(x - d, 0), y)), truncation);
            }
        }
    });
    return out;
}

CostVolume birchfield_tomasi(const GreyImage& left, const GreyImage& right, int disparities,
                             float truncation) {
    std::vector<float> l_lo, l_hi, r_lo, r_hi;
    interval(left, l_lo, l_hi);
    interval(right, r_lo, r_hi);
    CostVolume out(left.width, left.height, disparities);
    for_rows(left.height, [&](int y) {
        const std::size_t row = static_cast<std::size_t>(y) * left.width;
        for (int x = 0; x < left.width; ++x) {
            float* c = out.at(x, y);
            const float l = left.pixels[row + x];
            for (int d = 0; d < disparities; ++d) {
                const std::size_t xr = row + std::max(x - d, 0);
                const float r = right.pixels[xr];
                const float d_lr = std::max({0.0f, l - r_hi[xr], r_lo[xr] - l});
                const float d_rl = std::max({0.0f, r - l_hi[row + x], l_lo[row + x] - r});
                c[d] = std::min({d_lr, d_rl, truncation});
            }
        }
    });
    return out;
}

CostVolume ncc_cost(const GreyImage& left, const GreyImage& right, int disparities, int window) {
    // Window means of L, L^2, and per disparity of R, R^2 and L R (box means over the
    // clipped window); NCC = cov / sqrt(var_L var_R).
    const int w = left.width;
    const int h = left.height;
    CostVolume moments(w, h, 5 * disparities);
    for_rows(h, [&](int y) {
        for (int x = 0; x < w; ++x) {
            float* m = moments.at(x, y);
            const float l = left.at(x, y);
            for (int d = 0; d < disparities; ++d) {
                const float r = right.at(std::max(x - d, 0), y);
                m[d] = l;
                m[disparities + d] = l * l;
                m[2 * disparities + d] = r;
                m[3 * disparities + d] = r * r;
                m[4 * disparities + d] = l * r;
            }
        }
    });
    moments = box_aggregate(moments, window);
    CostVolume out(w, h, disparities);
    // Variances below this (grey levels^2) count as no texture: a window of constant grey
    // with 8-bit rounding noise stays below it.
    constexpr double kMinVariance = 1e-2;
    for_rows(h, [&](int y) {
        for (int x = 0; x < w; ++x) {
            const float* m = moments.at(x, y);
            float* c = out.at(x, y);
            for (int d = 0; d < disparities; ++d) {
                const double ml = m[d], mr = m[2 * disparities + d];
                const double vl = m[disparities + d] - ml * ml;
                const double vr = m[3 * disparities + d] - mr * mr;
                const double cov = m[4 * disparities + d] - ml * mr;
                if (vl < kMinVariance || vr < kMinVariance) {
                    c[d] = 1.0f;
                } else {
                    c[d] =
                        static_cast<float>(1.0 - std::clamp(cov / std::sqrt(vl * vr), -1.0, 1.0));
                }
            }
        }
    });
    return out;
}

}  // namespace depthsim::estimators::stereo
