#pragma once
// The counter-based random numbers of sim/rng.h in SIMD lanes, one pixel a lane, for the
// per-pixel noise of a whole image: Philox4x32-10 (the same words as sim::philox4x32),
// standard normal pairs by Box–Muller, and Poisson deviates — exact below
// kPoissonExactBelow, a corrected normal approximation at and above it. Every level of
// sim/simd.h gives the same bits (sim/simd_lanes.h says why). The kernels are templates in
// sim/rng_lanes_kernels.h, for the pixel model to build on (sensors/pixel/pixel_kernel.cpp);
// the functions below run them over arrays, for tests.
//
// The stream of one readout of pixel p: block b is philox4x32((p, sample, frame, b), key),
// the layout of RandomSequence(key, frame, p, sample). Block 0's words 0 and 1 give the
// pixel's normal pair (z0, z1); blocks 1.. are the exact Poisson sampler's, used only where
// the mean is below the threshold (how many it takes varies).

#include "sim/rng.h"
#include "sim/simd.h"

#include <array>
#include <cstdint>
#include <span>

namespace depthsim::sim {

/// Poisson means below this are drawn exactly (RandomSequence::poisson: inversion below 10,
/// PTRS above); at and above it, k = floor(X + 1/2) with X = mean + sqrt(mean - 5/36) z +
/// (z^2 - 1) / 6 for a standard normal z: the normal approximation with the Cornish–Fisher
/// skewness term, its variance reduced so that k keeps the Poisson mean and variance (the
/// rounding adds 1/12, the skewness term 1/18). Its Kolmogorov distance from the Poisson
/// distribution is 2.8e-4 at the threshold and falls as 1/mean (1.3e-4 at 64, 6.4e-5 at 128);
/// the plain normal approximation's is 1.2e-2 at 32 and falls as 1/sqrt(mean).
inline constexpr double kPoissonExactBelow = 32.0;

/// The noise stream of one readout (sample) of a frame: pixel p's blocks are
/// philox4x32((p, sample, frame, b), key).
struct LaneStream {
    RngKey key;
    std::uint32_t frame = 0;
    std::uint32_t sample = 0;
};

/// philox4x32(counters[i], key) for every i, computed in lanes at `level` (for tests).
void philox4x32_lanes(SimdLevel level, std::span<const std::array<std::uint32_t, 4>> counters,
                      const RngKey& key, std::span<std::array<std::uint32_t, 4>> out);

/// The normal pair of pixels first_pixel + i (Box–Muller on words 0 and 1 of block 0).
void normal_pairs_lanes(SimdLevel level, const LaneStream& stream, std::uint32_t first_pixel,
                        std::span<float> z0, std::span<float> z1);

/// Poisson deviates with means[i] for pixels first_pixel + i, drawn as the pixel model draws
/// shot noise (the normal approximation from z0 of the pixel's pair; exact below the
/// threshold).
void poisson_lanes(SimdLevel level, const LaneStream& stream, std::uint32_t first_pixel,
                   std::span<const double> means, std::span<double> out);

/// The exact draw of pixel `pixel` with a mean below the threshold (0 where the mean is
/// not positive): RandomSequence(key, frame, pixel, sample) from block 1, poisson(mean).
double poisson_exact_draw(const LaneStream& stream, std::uint32_t pixel, double mean);

/// k[i] = poisson_exact_draw(stream, first_pixel + i, mean[i]) for the i < n whose mean is
/// below the threshold (or NaN); the other k[i] are left as they are. Out of line, so that
/// the lane kernels stay small where every mean is above it.
void poisson_exact_lanes(const LaneStream& stream, std::uint32_t first_pixel, const double* mean,
                         double* k, int n);

}  // namespace depthsim::sim
