// The lane kernels of rng_lanes.h over arrays, one function per SIMD level.

#include "sim/rng_lanes.h"

#include "sim/error.h"
#include "sim/simd_lanes.h"

#include <algorithm>

namespace depthsim::sim {

namespace {

#define DEPTHSIM_LANES_PART "sim/rng_lanes_level.h"
#include "sim/simd_lanes_levels.h"

}  // namespace

void philox4x32_lanes(SimdLevel level, std::span<const std::array<std::uint32_t, 4>> counters,
                      const RngKey& key, std::span<std::array<std::uint32_t, 4>> out) {
    DS_CHECK(counters.size() == out.size(), "{} counters, {} outputs", counters.size(), out.size());
    require_simd_level(level);
    switch (level) {
        case SimdLevel::kScalar:
            return sse2::philox(counters, key, out);
        case SimdLevel::kAvx2:
            return avx2::philox(counters, key, out);
        case SimdLevel::kAvx512:
            return avx512::philox(counters, key, out);
    }
}

void normal_pairs_lanes(SimdLevel level, const LaneStream& stream, std::uint32_t first_pixel,
                        std::span<float> z0, std::span<float> z1) {
    DS_CHECK(z0.size() == z1.size(), "{} and {} deviates", z0.size(), z1.size());
    require_simd_level(level);
    switch (level) {
        case SimdLevel::kScalar:
            return sse2::normal_pairs(stream, first_pixel, z0, z1);
        case SimdLevel::kAvx2:
            return avx2::normal_pairs(stream, first_pixel, z0, z1);
        case SimdLevel::kAvx512:
            return avx512::normal_pairs(stream, first_pixel, z0, z1);
    }
}

void poisson_lanes(SimdLevel level, const LaneStream& stream, std::uint32_t first_pixel,
                   std::span<const double> means, std::span<double> out) {
    DS_CHECK(means.size() == out.size(), "{} means, {} outputs", means.size(), out.size());
    require_simd_level(level);
    switch (level) {
        case SimdLevel::kScalar:
            return sse2::poisson_array(stream, first_pixel, means, out);
        case SimdLevel::kAvx2:
            return avx2::poisson_array(stream, first_pixel, means, out);
        case SimdLevel::kAvx512:
            return avx512::poisson_array(stream, first_pixel, means, out);
    }
}

double poisson_uniform(const LaneStream& stream, std::uint32_t pixel) {
    RandomSequence rng(stream.key, stream.frame, pixel, stream.sample);
    rng.skip_to(2);  // words 0 and 1 are the normal pair's
    return rng.uniform();
}

}  // namespace depthsim::sim
