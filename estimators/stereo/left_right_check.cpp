// Left-right consistency checks (see left_right_check.h).

#include "estimators/stereo/left_right_check.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <cstddef>
#include <limits>
#include <numeric>

#include "sim/error.h"

namespace depthsim::estimators::stereo {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// Whether candidate disparity c of left pixel x fails against the right row.
bool candidate_fails(const int* right_row, int width, int x, int c, double tolerance_px) {
    const int xr = x - c;
    if (xr < 0 || xr >= width || right_row[xr] < 0) return false;
    return std::abs(right_row[xr] - c) > tolerance_px;
}

}  // namespace

int left_right_check(std::vector<float>& left, const std::vector<float>& right, int width,
                     int height, double tolerance_px) {
    int removed = 0;
    for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
            float& d = left[static_cast<std::size_t>(y) * width + x];
            if (!std::isfinite(d)) continue;
            const int xr = static_cast<int>(std::lround(x - d));
            const bool inside = xr >= 0 && xr < width;
            const float dr = inside ? right[static_cast<std::size_t>(y) * width + xr] : kInf;
            if (!(std::abs(d - dr) <= tolerance_px)) {
                d = kInf;
                ++removed;
            }
        }
    }
    return removed;
}

std::vector<int> forward_right_view(const std::vector<int>& winner, const std::vector<double>& cost,
                                    int width, int height) {
    std::vector<int> right;
    forward_right_view(winner, cost, width, height, right);
    return right;
}

void forward_right_view(const std::vector<int>& winner, const std::vector<double>& cost,
                        int width, int height, std::vector<int>& right) {
    const std::size_t n = static_cast<std::size_t>(width) * height;
    DS_CHECK(winner.size() == n && cost.size() == n, "sizes {} {} for {}x{}", winner.size(),
             cost.size(), width, height);
    right.assign(n, -1);
    tbb::parallel_for(
        tbb::blocked_range<int>(0, height, 8), [&](const tbb::blocked_range<int>& rows) {
            std::vector<double> best(width);
            for (int y = rows.begin(); y != rows.end(); ++y) {
                const std::size_t row = static_cast<std::size_t>(y) * width;
                std::fill(best.begin(), best.end(), std::numeric_limits<double>::infinity());
                for (int x = width - 1; x >= 0; --x) {
                    const int d = winner[row + x];
                    if (d < 0 || x - d < 0) continue;
                    if (cost[row + x] < best[x - d]) {
                        best[x - d] = cost[row + x];
                        right[row + x - d] = d;
                    }
                }
            }
        });
}

int forward_left_right_check(std::vector<float>& left, const std::vector<int>& right, int width,
                             int height, double tolerance_px) {
    std::vector<int> removed(static_cast<std::size_t>(height), 0);  // per row: an exact sum
    tbb::parallel_for(tbb::blocked_range<int>(0, height, 16), [&](const tbb::blocked_range<int>& rows) {
        for (int y = rows.begin(); y != rows.end(); ++y) {
            const int* right_row = right.data() + static_cast<std::size_t>(y) * width;
            for (int x = 0; x < width; ++x) {
                float& d = left[static_cast<std::size_t>(y) * width + x];
                if (!std::isfinite(d)) continue;
                const int lo = static_cast<int>(std::floor(d)), hi = static_cast<int>(std::ceil(d));
                if (candidate_fails(right_row, width, x, lo, tolerance_px) &&
                    candidate_fails(right_row, width, x, hi, tolerance_px)) {
                    d = kInf;
                    ++removed[y];
                }
            }
        }
    });
    return std::accumulate(removed.begin(), removed.end(), 0);
}

}  // namespace depthsim::estimators::stereo
