#pragma once
// The SGM path recursion of one pixel for 4 directions at once (sgm.h has the formula), in
// int16 lanes over the disparities: scalar, AVX2 (16 lanes) and AVX-512BW (32 lanes), chosen
// at run time. All three do the same integer operations, so they give the same bits.
//
// Layout: a pixel's lanes are `lanes` (a multiple of kSgmLaneMultiple) int16 values, the D
// real disparities then padding. The padding lanes carry the cost kSgmPadCost, which keeps
// their path costs in [kSgmPadCost, kSgmPadCost + P2]: above every real path cost (<= C_max +
// P2 <= kMaxSgmCostPlusP2), so they act as the sentinel beyond d = D - 1 and never win a
// minimum, and below int16 overflow after + P1. Each path vector has one more int16 before
// lane 0 (a sentinel, >= kSgmPadCost, or 0 with all the vector for a path that starts) and
// one after the last lane, read and never used.

#include <cstdint>
#include <vector>

namespace depthsim::estimators::stereo {

/// The instruction sets of the path kernel.
enum class SimdLevel { kScalar, kAvx2, kAvx512 };

/// Lane counts are multiples of this (the AVX-512 width in int16).
inline constexpr int kSgmLaneMultiple = 32;
/// The cost of a padding lane (and the sentinel before lane 0).
inline constexpr std::int16_t kSgmPadCost = 16383;

/// The best level this CPU runs.
SimdLevel best_simd_level();
/// Every level this CPU runs, kScalar first.
std::vector<SimdLevel> supported_simd_levels();

/// One pixel's step along 4 paths: L_k(p, .) from L_k(p - r_k, .) for k = 0 .. 3.
struct PathPixel {
    const std::int16_t* prev[4];  ///< L_k(p - r_k, lane 0); [-1] and [lanes] readable
    std::int16_t prev_min[4];     ///< min over lanes of prev[k]
    std::int16_t p2[4];           ///< P2 of the step along path k
    std::int16_t* out[4];         ///< L_k(p, lane 0) is written here (`lanes` values)
    std::int16_t out_min[4];      ///< set: min over lanes of out[k]
};

/// Computes the 4 steps of `px` on the costs `cost` (`lanes` values, padding lanes
/// kSgmPadCost) with penalty P1 `p1`, and stores sum_k L_k into `sum` (accumulate false) or
/// adds it (accumulate true), modulo 2^16.
using PathKernel = void (*)(PathPixel& px, const std::uint16_t* cost, std::uint16_t* sum,
                            int lanes, std::int16_t p1, bool accumulate);

/// The kernel of `level` (InternalError if this CPU does not run it).
PathKernel path_kernel(SimdLevel level);

}  // namespace depthsim::estimators::stereo
