// Left-right consistency check (see left_right_check.h).

#include "estimators/stereo/left_right_check.h"

#include <cmath>
#include <limits>

namespace depthsim::estimators::stereo {

int left_right_check(std::vector<float>& left, const std::vector<float>& right, int width,
                     int height, double tolerance_px) {
    int removed = 0;
    for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
            float& d = left[static_cast<std::size_t>(y) * width + x];
            if (!std::isfinite(d)) continue;
            const int xr = static_cast<int>(std::lround(x - d));
            const bool inside = xr >= 0 && xr < width;
            const float dr = inside ? right[static_cast<std::size_t>(y) * width + xr]
                                    : std::numeric_limits<float>::infinity();
            if (!(std::abs(d - dr) <= tolerance_px)) {
                d = std::numeric_limits<float>::infinity();
                ++removed;
            }
        }
    }
    return removed;
}

}  // namespace depthsim::estimators::stereo
