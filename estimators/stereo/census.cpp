// Census transform and Hamming costs (see census.h).

#include "estimators/stereo/census.h"

#include "sim/error.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <bit>

namespace depthsim::estimators::stereo {

std::vector<std::uint64_t> census_transform(const GreyImage& image, int window_width,
                                            int window_height) {
    DS_CHECK(window_width % 2 == 1 && window_height % 2 == 1 &&
                 window_width * window_height - 1 <= kMaxCensusBits,
             "census window {}x{}", window_width, window_height);
    const int w = image.width, h = image.height;
    const int rx = window_width / 2, ry = window_height / 2;
    std::vector<std::uint64_t> out(static_cast<std::size_t>(w) * h);
    tbb::parallel_for(tbb::blocked_range<int>(0, h, 8), [&](const tbb::blocked_range<int>& rows) {
        for (int y = rows.begin(); y != rows.end(); ++y) {
            for (int x = 0; x < w; ++x) {
                const float centre = image.at(x, y);
                std::uint64_t bits = 0;
                for (int j = -ry; j <= ry; ++j) {
                    const int yy = std::clamp(y + j, 0, h - 1);
                    for (int i = -rx; i <= rx; ++i) {
                        if (i == 0 && j == 0) continue;
                        const int xx = std::clamp(x + i, 0, w - 1);
                        bits = (bits << 1) | (image.at(xx, yy) < centre ? 1u : 0u);
                    }
                }
                out[static_cast<std::size_t>(y) * w + x] = bits;
            }
        }
    });
    return out;
}

CostVolume16 census_cost(const GreyImage& left, const GreyImage& right, int disparities,
                         int window_width, int window_height) {
    const std::vector<std::uint64_t> cl = census_transform(left, window_width, window_height);
    const std::vector<std::uint64_t> cr = census_transform(right, window_width, window_height);
    const int w = left.width;
    CostVolume16 out(w, left.height, disparities);
    tbb::parallel_for(tbb::blocked_range<int>(0, left.height, 8),
                      [&](const tbb::blocked_range<int>& rows) {
        for (int y = rows.begin(); y != rows.end(); ++y) {
            const std::uint64_t* l = cl.data() + static_cast<std::size_t>(y) * w;
            const std::uint64_t* r = cr.data() + static_cast<std::size_t>(y) * w;
            for (int x = 0; x < w; ++x) {
                std::uint16_t* c = out.at(x, y);
                const int direct = std::min(disparities, x + 1);
                for (int d = 0; d < direct; ++d) {
                    c[d] = static_cast<std::uint16_t>(std::popcount(l[x] ^ r[x - d]));
                }
                const auto edge = static_cast<std::uint16_t>(std::popcount(l[x] ^ r[0]));
                for (int d = direct; d < disparities; ++d) c[d] = edge;
            }
        }
    });
    return out;
}

}  // namespace depthsim::estimators::stereo
