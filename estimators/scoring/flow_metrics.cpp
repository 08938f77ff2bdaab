#include "estimators/scoring/flow_metrics.h"

#include "sim/error.h"

#include <algorithm>
#include <cmath>

namespace depthsim::estimators::scoring {

FlowMetrics flow_metrics(std::span<const float> u, std::span<const float> v,
                         std::span<const float> gu, std::span<const float> gv,
                         std::span<const std::uint8_t> region) {
    const std::size_t n = u.size();
    DS_CHECK(
        v.size() == n && gu.size() == n && gv.size() == n && (region.empty() || region.size() == n),
        "sizes {} {} {} {} {}", n, v.size(), gu.size(), gv.size(), region.size());
    constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;
    FlowMetrics m;
    std::size_t predicted = 0, missing = 0, r1 = 0, r3 = 0, fl = 0;
    double epe_sum = 0.0, angle_sum = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        if (!region.empty() && region[i] == 0) continue;
        const double gx = gu[i], gy = gv[i];
        if (!std::isfinite(gx) || !std::isfinite(gy)) continue;
        ++m.pixels;
        const double x = u[i], y = v[i];
        if (!std::isfinite(x) || !std::isfinite(y)) {
            ++missing;
            ++r1, ++r3, ++fl;
            continue;
        }
        ++predicted;
        const double epe = std::hypot(x - gx, y - gy);
        epe_sum += epe;
        // The angle between (x, y, 1) and (gx, gy, 1), clamped against rounding.
        const double c = (x * gx + y * gy + 1.0) /
                         (std::sqrt(x * x + y * y + 1.0) * std::sqrt(gx * gx + gy * gy + 1.0));
        angle_sum += std::acos(std::clamp(c, -1.0, 1.0)) * kRadToDeg;
        r1 += epe > 1.0;
        r3 += epe > 3.0;
        fl += epe > 3.0 && epe > 0.05 * std::hypot(gx, gy);
    }
    if (m.pixels == 0) return m;
    const double total = static_cast<double>(m.pixels);
    m.missing = static_cast<double>(missing) / total;
    m.r1 = static_cast<double>(r1) / total;
    m.r3 = static_cast<double>(r3) / total;
    m.fl = static_cast<double>(fl) / total;
    if (predicted > 0) {
        m.epe = epe_sum / static_cast<double>(predicted);
        m.angular_deg = angle_sum / static_cast<double>(predicted);
    }
    return m;
}

}  // namespace depthsim::estimators::scoring
