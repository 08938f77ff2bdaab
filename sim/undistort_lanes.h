#pragma once
// The inverse lens distortion of sim/distortion.h for many points at once, in SIMD lanes:
// for the camera samples of a packet (sim/camera_model.h, CameraModel::rays). Each lane runs
// undistort()'s damped Newton iteration operation for operation, so every point gets the
// bits undistort() gives it, on every level of sim/simd.h (tests/sim/undistort_lanes_test.cpp).

#include "sim/distortion.h"
#include "sim/simd.h"

#include <cstdint>
#include <span>

namespace depthsim::sim {

/// The points to undistort and their starting guesses, one array element per point.
struct UndistortPoints {
    std::span<const double> x_distorted;
    std::span<const double> y_distorted;
    std::span<const double> x_guess;
    std::span<const double> y_guess;
};

/// What undistort(d, (x_distorted[i], y_distorted[i]), tolerance, max_radius, (x_guess[i],
/// y_guess[i])) gives for every i: ok[i] = 1 and the solution in (x[i], y[i]), or ok[i] = 0
/// where it gives nullopt (x[i], y[i] then hold the last iterate). Computed at `level`.
void undistort_lanes(SimdLevel level, const Distortion& d, const UndistortPoints& points,
                     double tolerance, double max_radius, std::span<double> x, std::span<double> y,
                     std::span<std::uint8_t> ok);

}  // namespace depthsim::sim
