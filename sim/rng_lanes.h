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
// the layout of RandomSequence(key, frame, p, sample). Block 0 is all a pixel's readout
// uses: words 0 and 1 give its normal pair (z0, z1), words 2 and 3 the uniform number of the
// exact Poisson draw below the threshold.

#include "sim/rng.h"
#include "sim/simd.h"

#include <array>
#include <cstdint>
#include <span>

namespace depthsim::sim {

/// Poisson means below this are drawn exactly, by inversion (sequential search of the CDF,
/// Devroye 1986, X.3.3) of the uniform number from words 2 and 3 of the pixel's block 0, in
/// lanes (each vector searches until its last lane is done: at most about mean + 6
/// sqrt(mean) steps); at and above it, k = floor(X + 1/2) with X = mean + sqrt(mean - 5/36) z +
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
/// shot noise (exact below the threshold, the normal approximation from z0 of the pixel's
/// pair at and above it).
void poisson_lanes(SimdLevel level, const LaneStream& stream, std::uint32_t first_pixel,
                   std::span<const double> means, std::span<double> out);

/// The uniform number in [0, 1) of pixel `pixel`'s exact Poisson draw: words 2 and 3 of its
/// block 0 with 53 bits, as RandomSequence::uniform makes one from two words (for tests).
double poisson_uniform(const LaneStream& stream, std::uint32_t pixel);

}  // namespace depthsim::sim
