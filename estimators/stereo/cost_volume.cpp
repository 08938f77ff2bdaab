// Conversions between float and integer cost volumes (see cost_volume.h).

#include "estimators/stereo/cost_volume.h"

#include <algorithm>
#include <cmath>

namespace depthsim::estimators::stereo {

CostVolume to_float(const CostVolume16& volume) {
    CostVolume out(volume.width, volume.height, volume.disparities);
    std::transform(volume.data.begin(), volume.data.end(), out.data.begin(),
                   [](std::uint16_t c) { return static_cast<float>(c); });
    return out;
}

CostVolume16 quantise(const CostVolume& volume, float scale, std::uint16_t max_cost) {
    CostVolume16 out(volume.width, volume.height, volume.disparities);
    const float hi = static_cast<float>(max_cost);
    std::transform(volume.data.begin(), volume.data.end(), out.data.begin(), [&](float c) {
        return static_cast<std::uint16_t>(std::clamp(std::nearbyint(c * scale), 0.0f, hi));
    });
    return out;
}

}  // namespace depthsim::estimators::stereo
