// undistort_lanes (sim/undistort_lanes.h): the kernel once per SIMD level.

#include "sim/undistort_lanes.h"

#include "sim/error.h"
#include "sim/simd_lanes.h"

namespace depthsim::sim {

namespace {

#define DEPTHSIM_LANES_PART "sim/undistort_level.h"
#include "sim/simd_lanes_levels.h"

}  // namespace

void undistort_lanes(SimdLevel level, const Distortion& d, const UndistortPoints& points,
                     double tolerance, double max_radius, std::span<double> x, std::span<double> y,
                     std::span<std::uint8_t> ok) {
    const std::size_t n = points.x_distorted.size();
    DS_CHECK(points.y_distorted.size() == n && points.x_guess.size() == n &&
                 points.y_guess.size() == n && x.size() == n && y.size() == n && ok.size() == n,
             "{} points with {} y, {} + {} guesses, {} + {} + {} outputs", n,
             points.y_distorted.size(), points.x_guess.size(), points.y_guess.size(), x.size(),
             y.size(), ok.size());
    if (d.is_zero()) {  // as undistort(): the distorted point is the answer
        for (std::size_t i = 0; i < n; ++i) {
            x[i] = points.x_distorted[i];
            y[i] = points.y_distorted[i];
            ok[i] = 1;
        }
        return;
    }
    require_simd_level(level);
    switch (level) {
        case SimdLevel::kScalar:
            return sse2::undistort_all(d, points, tolerance, max_radius, x.data(), y.data(),
                                       ok.data());
        case SimdLevel::kAvx2:
            return avx2::undistort_all(d, points, tolerance, max_radius, x.data(), y.data(),
                                       ok.data());
        case SimdLevel::kAvx512:
            return avx512::undistort_all(d, points, tolerance, max_radius, x.data(), y.data(),
                                         ok.data());
    }
}

}  // namespace depthsim::sim
