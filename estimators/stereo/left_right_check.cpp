// Left-right consistency checks (see left_right_check.h).

#include "estimators/stereo/left_right_check.h"

#include "sim/error.h"
#include "sim/parallel.h"

#include <tbb/blocked_range.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numeric>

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

int left_right_check_row(float* left, const float* right, int width, double tolerance_px) {
    int removed = 0;
    for (int x = 0; x < width; ++x) {
        float& d = left[x];
        if (!std::isfinite(d)) continue;
        const int xr = static_cast<int>(std::lround(x - d));
        const bool inside = xr >= 0 && xr < width;
        const float dr = inside ? right[xr] : kInf;
        if (!(std::abs(d - dr) <= tolerance_px)) {
            d = kInf;
            ++removed;
        }
    }
    return removed;
}

int left_right_check(std::vector<float>& left, const std::vector<float>& right, int width,
                     int height, double tolerance_px) {
    int removed = 0;
    for (int y = 0; y < height; ++y) {
        const std::size_t i0 = static_cast<std::size_t>(y) * width;
        removed += left_right_check_row(left.data() + i0, right.data() + i0, width, tolerance_px);
    }
    return removed;
}

void forward_right_view_row(const int* winner, const double* cost, int width, int* right,
                            double* best) {
    std::fill(right, right + width, -1);
    std::fill(best, best + width, std::numeric_limits<double>::infinity());
    for (int x = width - 1; x >= 0; --x) {
        const int d = winner[x];
        if (d < 0 || x - d < 0) continue;
        if (cost[x] < best[x - d]) {
            best[x - d] = cost[x];
            right[x - d] = d;
        }
    }
}

std::vector<int> forward_right_view(const std::vector<int>& winner, const std::vector<double>& cost,
                                    int width, int height) {
    std::vector<int> right;
    forward_right_view(winner, cost, width, height, right);
    return right;
}

void forward_right_view(const std::vector<int>& winner, const std::vector<double>& cost, int width,
                        int height, std::vector<int>& right) {
    const std::size_t n = static_cast<std::size_t>(width) * height;
    DS_CHECK(winner.size() == n && cost.size() == n, "sizes {} {} for {}x{}", winner.size(),
             cost.size(), width, height);
    right.resize(n);
    sim::parallel_for(tbb::blocked_range<int>(0, height, 8),
                      [&](const tbb::blocked_range<int>& rows) {
                          std::vector<double> best(width);
                          for (int y = rows.begin(); y != rows.end(); ++y) {
                              const std::size_t row = static_cast<std::size_t>(y) * width;
                              forward_right_view_row(winner.data() + row, cost.data() + row, width,
                                                     right.data() + row, best.data());
                          }
                      });
}

int forward_left_right_check_row(float* left, const int* right, int width, double tolerance_px) {
    int removed = 0;
    for (int x = 0; x < width; ++x) {
        float& d = left[x];
        if (!std::isfinite(d)) continue;
        const int lo = static_cast<int>(std::floor(d)), hi = static_cast<int>(std::ceil(d));
        if (candidate_fails(right, width, x, lo, tolerance_px) &&
            candidate_fails(right, width, x, hi, tolerance_px)) {
            d = kInf;
            ++removed;
        }
    }
    return removed;
}

int forward_left_right_check(std::vector<float>& left, const std::vector<int>& right, int width,
                             int height, double tolerance_px) {
    std::vector<int> removed(static_cast<std::size_t>(height), 0);  // per row: an exact sum
    sim::parallel_for(tbb::blocked_range<int>(0, height, 16),
                      [&](const tbb::blocked_range<int>& rows) {
                          for (int y = rows.begin(); y != rows.end(); ++y) {
                              const std::size_t i0 = static_cast<std::size_t>(y) * width;
                              removed[y] = forward_left_right_check_row(
                                  left.data() + i0, right.data() + i0, width, tolerance_px);
                          }
                      });
    return std::accumulate(removed.begin(), removed.end(), 0);
}

}  // namespace depthsim::estimators::stereo
