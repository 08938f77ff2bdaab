// Background propagation and weighted median filling (see occlusion_fill.h).

#include "estimators/stereo/occlusion_fill.h"

#include "sim/parallel.h"

#include <tbb/blocked_range.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace depthsim::estimators::stereo {

namespace {

// Background propagation along one row; returns whether the row had a valid pixel.
bool fill_row(float* row, int width) {
    constexpr float kInf = std::numeric_limits<float>::infinity();
    std::vector<float> from_left(width, kInf), from_right(width, kInf);
    float last = kInf;
    for (int x = 0; x < width; ++x) {
        if (std::isfinite(row[x])) last = row[x];
        from_left[x] = last;
    }
    last = kInf;
    for (int x = width - 1; x >= 0; --x) {
        if (std::isfinite(row[x])) last = row[x];
        from_right[x] = last;
    }
    if (!std::isfinite(from_left[width - 1]) && !std::isfinite(from_right[0])) return false;
    for (int x = 0; x < width; ++x) {
        if (!std::isfinite(row[x])) row[x] = std::min(from_left[x], from_right[x]);
    }
    return true;
}

float weighted_median(std::vector<std::pair<float, float>>& samples) {
    std::sort(samples.begin(), samples.end());
    double total = 0.0;
    for (const auto& s : samples) total += s.second;
    double acc = 0.0;
    for (const auto& s : samples) {
        acc += s.second;
        if (acc >= 0.5 * total) return s.first;
    }
    return samples.back().first;
}

}  // namespace

void fill_occlusions(std::vector<float>& disparity, const GreyImage& image,
                     const FillOptions& options) {
    const int w = image.width, h = image.height;
    std::vector<std::uint8_t> filled(disparity.size(), 0);
    std::vector<int> good_rows;
    for (std::size_t i = 0; i < disparity.size(); ++i) filled[i] = !std::isfinite(disparity[i]);
    for (int y = 0; y < h; ++y) {
        if (fill_row(disparity.data() + static_cast<std::size_t>(y) * w, w)) good_rows.push_back(y);
    }
    if (good_rows.empty()) return;
    for (int y = 0; y < h; ++y) {
        const auto it = std::lower_bound(good_rows.begin(), good_rows.end(), y);
        if (it != good_rows.end() && *it == y) continue;
        // The nearest good row (the upper one on a tie).
        int src = it == good_rows.end() ? good_rows.back() : *it;
        if (it != good_rows.begin() && (it == good_rows.end() || y - *(it - 1) <= *it - y)) {
            src = *(it - 1);
        }
        std::copy_n(disparity.begin() + static_cast<std::ptrdiff_t>(src) * w, w,
                    disparity.begin() + static_cast<std::ptrdiff_t>(y) * w);
    }
    const std::vector<float> propagated = disparity;
    const int r = options.median_radius_px;
    sim::parallel_for(tbb::blocked_range<int>(0, h, 8), [&](const tbb::blocked_range<int>& rows) {
        std::vector<std::pair<float, float>> samples;
        for (int y = rows.begin(); y != rows.end(); ++y) {
            for (int x = 0; x < w; ++x) {
                const std::size_t i = static_cast<std::size_t>(y) * w + x;
                if (!filled[i]) continue;
                samples.clear();
                for (int j = std::max(y - r, 0); j <= std::min(y + r, h - 1); ++j) {
                    for (int k = std::max(x - r, 0); k <= std::min(x + r, w - 1); ++k) {
                        const double dg = std::abs(image.at(k, j) - image.at(x, y));
                        const double dp = std::hypot(k - x, j - y);
                        const double wt =
                            std::exp(-dg / options.sigma_grey - dp / options.sigma_px);
                        samples.emplace_back(propagated[static_cast<std::size_t>(j) * w + k],
                                             static_cast<float>(wt));
                    }
                }
                disparity[i] = weighted_median(samples);
            }
        }
    });
}

}  // namespace depthsim::estimators::stereo
