// The flying-pixel filter (rule in flying_pixels.h).
//
// | option                    | CLI             | type | unit | default | range |
// |---------------------------|-----------------|------|------|---------|-------|
// | flying_pixel_threshold_m  | --flying-pixels | num  | m    | off     | > 0   |
//
// Mixed pixels are usually removed by a local test of this kind (e.g. the angle-based
// "jump edge" filter of S. May et al., "Three-dimensional mapping with time-of-flight
// cameras", J. Field Robotics 26(11), 2009). This one compares with the 3x3 median, and
// adds the "between lo and hi" condition so that a thin object in front of a wall is not
// taken for a mixed pixel.

#include "estimators/tof/flying_pixels.h"

#include "sim/error.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace depthsim::estimators::tof {

namespace {

bool is_flying(std::span<const double> range_m, std::span<const std::uint8_t> valid, int width,
               int height, int x, int y, double threshold_m) {
    const double r = range_m[static_cast<std::size_t>(y) * width + x];
    std::array<double, 9> values{};
    std::size_t count = 0;
    double lo = r;
    double hi = r;
    bool first = true;
    for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
            const int nx = x + dx;
            const int ny = y + dy;
            if ((dx == 0 && dy == 0) || nx < 0 || ny < 0 || nx >= width || ny >= height) continue;
            const std::size_t q = static_cast<std::size_t>(ny) * width + nx;
            if (valid[q] == 0) continue;
            values[count++] = range_m[q];
            lo = first ? range_m[q] : std::min(lo, range_m[q]);
            hi = first ? range_m[q] : std::max(hi, range_m[q]);
            first = false;
        }
    }
    if (count < 2) return false;
    values[count++] = r;
    // The median of an even count is the lower middle value: either middle value lies
    // on one of the two surfaces at an edge, which is what the test compares against.
    const auto middle = values.begin() + static_cast<std::ptrdiff_t>((count - 1) / 2);
    std::nth_element(values.begin(), middle, values.begin() + static_cast<std::ptrdiff_t>(count));
    const double median = *middle;
    return std::abs(r - median) > threshold_m && r > lo + threshold_m && r < hi - threshold_m;
}

}  // namespace

std::vector<std::uint8_t> find_flying_pixels(std::span<const double> range_m,
                                             std::span<const std::uint8_t> valid, int width,
                                             int height, double threshold_m) {
    const std::size_t n = static_cast<std::size_t>(width) * height;
    DS_CHECK(range_m.size() == n && valid.size() == n, "{} ranges, {} flags for {} x {}",
             range_m.size(), valid.size(), width, height);
    DS_CHECK(threshold_m > 0.0, "threshold {}", threshold_m);
    std::vector<std::uint8_t> flying(n, 0);
    for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
            const std::size_t p = static_cast<std::size_t>(y) * width + x;
            if (valid[p] != 0 && is_flying(range_m, valid, width, height, x, y, threshold_m)) {
                flying[p] = 1;
            }
        }
    }
    return flying;
}

}  // namespace depthsim::estimators::tof
