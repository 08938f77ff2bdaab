// The flying-pixel filter (rule in flying_pixels.h).
//
// | option                    | CLI             | type | unit | default | range |
// |---------------------------|-----------------|------|------|---------|-------|
// | flying_pixel_threshold_m  | --flying-pixels | num  | m    | off     | > 0   |
//
// Mixed pixels are usually removed by a local jump test of this kind (e.g. the jump-edge
// filter of S. May et al., "Three-dimensional mapping with time-of-flight cameras",
// J. Field Robotics 26(11), 2009, which compares the viewing angle of neighbouring
// points). Requiring a jump to a nearer and to a farther neighbour on the same line keeps
// thin objects in front of a wall, which a one-sided jump test removes.

#include "estimators/tof/flying_pixels.h"

#include "sim/error.h"

#include <algorithm>
#include <array>

namespace depthsim::estimators::tof {

namespace {

// Offsets (dx, dy) of one neighbour per line; the opposite one is (-dx, -dy).
constexpr std::array<std::array<int, 2>, 4> kLines = {{{1, 0}, {0, 1}, {1, 1}, {1, -1}}};

bool is_flying(std::span<const double> range_m, std::span<const std::uint8_t> valid, int width,
               int height, int x, int y, double threshold_m) {
    const auto index = [width](int i, int j) { return static_cast<std::size_t>(j) * width + i; };
    const auto inside = [&](int i, int j) { return i >= 0 && j >= 0 && i < width && j < height; };
    const double r = range_m[index(x, y)];
    for (const auto& [dx, dy] : kLines) {
        if (!inside(x + dx, y + dy) || !inside(x - dx, y - dy)) continue;
        const std::size_t a = index(x + dx, y + dy);
        const std::size_t b = index(x - dx, y - dy);
        if (valid[a] == 0 || valid[b] == 0) continue;
        const double lo = std::min(range_m[a], range_m[b]);
        const double hi = std::max(range_m[a], range_m[b]);
        if (r > lo + threshold_m && r < hi - threshold_m) return true;
    }
    return false;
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
