#pragma once
// The SGM path recursion of one image row for 4 directions at once (sgm.h has the formula),
// in int16 lanes over the disparities: scalar, AVX2 (16 lanes) and AVX-512BW (32 lanes),
// chosen at run time. All three do the same integer operations, so they give the same bits.
//
// Layout: a pixel's lanes are `lanes` (a multiple of kSgmLaneMultiple) int16 values, the D
// real disparities then padding. The padding lanes carry the cost kSgmPadCost, which keeps
// their path costs in [kSgmPadCost, kSgmPadCost + P2]: above every real path cost (<= C_max +
// P2 <= kMaxSgmCostPlusP2), so they act as the sentinel beyond d = D - 1 and never win a
// minimum, and below int16 overflow after + P1. A pixel's path vector sits in a slot of
// `stride` = kSgmLead + lanes int16, lane 0 at kSgmLead: the int16 before lane 0 is a
// sentinel (kSgmPadCost), and so is the one after the last lane (the next slot's first; a
// buffer of slots has kSgmLead more at its end). A slot whose lanes are all zero is the
// predecessor of a path entering the image: L_r = C there. Buffers of slots, cost and sum
// rows are 64-byte aligned, so every lane 0 is.

#include "sim/simd.h"

#include <cstddef>
#include <cstdint>

namespace depthsim::estimators::stereo {

/// Lane counts are multiples of this (the AVX-512 width in int16).
inline constexpr int kSgmLaneMultiple = 32;
/// The cost of a padding lane (and the sentinel before lane 0).
inline constexpr std::int16_t kSgmPadCost = 16383;
/// Where lane 0 sits in a path slot (room for the sentinel, 64-byte alignment of lane 0).
inline constexpr int kSgmLead = 32;

/// One row of one sweep (direction `step` = +1: pixels left to right, the previous row
/// above; -1: right to left, the previous row below): for every pixel x in sweep order, the 4
/// path steps from its predecessors, along the row (x - step) and from the previous row (x -
/// step (1 - k) for k = 0, 1, 2: diagonal behind, straight, diagonal ahead); or, for the
/// 1-path kernel, the step along the row only.
struct PathRow {
    int width = 0;
    int lanes = 0;
    int step = 1;
    bool first_row = false;  ///< no previous row: every predecessor there is the zero slot
    std::int16_t p1 = 0;
    std::size_t stride = 0;  ///< int16 per slot
    /// C(x, .) at cost + x * lanes (padding lanes kSgmPadCost).
    const std::uint16_t* cost = nullptr;
    /// P2 of the steps into pixel x at p2[j][x]: j = 0 along the row, j = k + 1 from the
    /// previous row's x - step (1 - k) (the 1-path kernel reads p2[0] only). Any value >= 0
    /// where the predecessor is outside the image (the path starts there: L = C).
    const std::int16_t* p2[4] = {nullptr, nullptr, nullptr, nullptr};
    /// A slot whose lanes are all zero (and readable sentinels around them).
    const std::int16_t* zero = nullptr;
    /// (4-path kernel) The previous and this row's path vectors of the 3 row-to-row
    /// directions: direction k,
    /// column x at slot k (width + 2) + x + 1; the lanes of slots 0 and width + 1 of each
    /// direction are all zero (a path entering from outside). Their minima likewise at k
    /// (width + 2) + x + 1 (0 at the zero slots).
    const std::int16_t* prev = nullptr;
    std::int16_t* cur = nullptr;
    const std::int16_t* prev_min = nullptr;
    std::int16_t* cur_min = nullptr;
    /// 2 slots of scratch for the path along the row.
    std::int16_t* horiz = nullptr;
    /// S to add (x * lanes; nullptr: none) and where the sum goes (x * lanes, modulo 2^16;
    /// it may be sum_in itself).
    const std::uint16_t* sum_in = nullptr;
    std::uint16_t* sum_out = nullptr;
    /// Store sum_out with non-temporal stores (it is not read again soon; 64-byte aligned),
    /// fenced before returning.
    bool stream = false;
};

/// Computes one row.
using PathRowKernel = void (*)(const PathRow& row);

/// The kernel of `level` (UsageError if this CPU does not run it) for `paths` = 4 (along
/// the row and the 3 from the previous row) or 1 (along the row).
PathRowKernel path_row_kernel(sim::SimdLevel level, int paths = 4);

/// The 1-path kernel on `count` rows of one width, lane count and P1 at once, none streamed:
/// on AVX-512 two rows' pixel steps interleave, so that each row's chain of minima (every
/// pixel's feeds the next) hides the other's latency. The same bits as the 1-path kernel row
/// by row.
using AlongRowsKernel = void (*)(const PathRow* rows, int count);

/// That kernel for `level` (UsageError if this CPU does not run it).
AlongRowsKernel along_rows_kernel(sim::SimdLevel level);

}  // namespace depthsim::estimators::stereo
