#pragma once
// What the SGM row schedules (sgm_sweeps.h: two sweeps; sgm_single_pass.h: one pass) share:
// the line buffers of a sweep, the P2 of a step, a cost row with its padding lanes, and
// SgmScratch's buffers. Internal to estimators/stereo.

#include "estimators/stereo/sgm_kernel.h"
#include "estimators/stereo/sgm_sweeps.h"

#include <immintrin.h>
#include <tbb/cache_aligned_allocator.h>

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <thread>
#include <vector>

namespace depthsim::estimators::stereo {

/// Waits until `done()`: a short busy wait first (the other thread is usually a few
/// microseconds from it; a yield is a system call, costly in a virtual machine), then
/// yielding.
template <typename Done>
void wait_until(const Done& done) {
    for (int i = 0; i < 4096; ++i) {
        if (done()) return;
        _mm_pause();
    }
    while (!done()) std::this_thread::yield();
}

template <typename T>
using AlignedVector = std::vector<T, tbb::cache_aligned_allocator<T>>;

struct FreeDeleter {
    void operator()(std::uint16_t* p) const { std::free(p); }
};
using HugeBuffer = std::unique_ptr<std::uint16_t[], FreeDeleter>;

/// An uninitialised buffer of `bytes` on 2 MiB pages where the kernel allows it: the S
/// volume is tens of MB, and on 4 KiB pages its page faults cost as much as a good part of
/// the path recursion.
HugeBuffer huge_buffer(std::size_t bytes);

/// One sweep's line buffers (see sgm_kernel.h for the slot layout), 64-byte aligned.
struct SweepBuffers {
    AlignedVector<std::int16_t> rows[2];  ///< previous and current row, 3 directions each
    std::vector<std::int16_t> mins[2];
    AlignedVector<std::int16_t> horiz;
    AlignedVector<std::uint16_t> cost;
    AlignedVector<std::uint16_t> sum_row;

    /// Sizes the buffers for a w-wide row of `lanes` lanes and sets their sentinels and zero
    /// slots.
    void prepare(int w, int lanes);
};

/// One row in flight in the single pass: its costs, the scratch of the right-to-left path
/// and the row's sums.
struct PassSlot {
    AlignedVector<std::uint16_t> cost, sum;
    AlignedVector<std::int16_t> horiz;

    void prepare(int w, int lanes);
};

/// P2 along a step from grey level b to grey level a, as sgm.cpp's reference computes it;
/// tabulated for the integer steps of 8-bit images.
class Penalty {
  public:
    explicit Penalty(const SgmParams& p);

    std::int16_t operator()(float a, float b) const {
        if (m_params.p2_gradient <= 0.0) return static_cast<std::int16_t>(m_params.p2);
        const float step = a > b ? a - b : b - a;
        if (step < 256.0f) {  // an integer step (8-bit images): the table (no libm call)
            const int i = static_cast<int>(step);
            if (static_cast<float>(i) == step) return m_table[i];
        }
        return compute(step);
    }

    std::int16_t constant() const { return static_cast<std::int16_t>(m_params.p2); }
    bool adaptive() const { return m_params.p2_gradient > 0.0; }

  private:
    std::int16_t compute(float step) const;

    SgmParams m_params;
    std::int16_t m_table[256] = {};
};

/// The requirements of both row schedules (InternalError otherwise): max_cost + P2 <=
/// kMaxSgmCostPlusP2, 0 <= P1 <= P2, a non-empty problem of the image's size.
void check_sgm_problem(const SgmProblem& problem, const GreyImage& left, const SgmParams& params);

/// The lanes of D disparities: D rounded up to kSgmLaneMultiple.
inline int sgm_lanes(int disparities) {
    return (disparities + kSgmLaneMultiple - 1) / kSgmLaneMultiple * kSgmLaneMultiple;
}

/// A row schedule (sgm_rows or sgm_rows_single_pass).
using SgmSchedule = void (*)(const SgmProblem&, const CostRowFn&, const GreyImage&,
                             const SgmParams&, const SumRowFn&, SgmScratch*, sim::SimdLevel);

/// `schedule` on a stored cost volume, collected into the S volume (for tests).
CostVolume16 aggregate_volume(SgmSchedule schedule, const CostVolume16& cost, const GreyImage& left,
                              const SgmParams& params, sim::SimdLevel level,
                              const SgmStripeLayout& stripes = {});

/// Row y's costs into `cost` (x * lanes), the padding lanes set to kSgmPadCost.
void load_cost_row(const CostRowFn& costs, const SgmProblem& problem, int lanes, int y,
                   std::uint16_t* cost);

/// P2 of every step between neighbours, once per frame for every sweep (P2 depends on
/// |I(p) - I(q)| only, so a pair's value serves both directions): planes of (w + 2) x (h +
/// 2) with a margin of constant P2 all round (steps from outside, whose value is not used).
struct PenaltyPlanes {
    int width = 0;
    int height = 0;
    /// Between (x, y) and (x - 1, y), (x, y - 1), (x - 1, y - 1), (x + 1, y - 1).
    std::vector<std::int16_t> left, up, up_left, up_right;

    /// Fills the planes for `image`; the same values on every `level` (AVX-512: 8 steps at a
    /// time in double).
    void compute(const SgmParams& params, const GreyImage& image, sim::SimdLevel level);

    /// Pointer to (x, y) of `plane` (x in [-1, w], y in [-1, h]).
    const std::int16_t* at(const std::vector<std::int16_t>& plane, int x, int y) const {
        return plane.data() + static_cast<std::size_t>(y + 1) * (width + 2) + (x + 1);
    }

    /// The PathRow p2 row pointers of row y for a sweep in direction `step` (4 paths: along
    /// the row, then from the previous row's x - step (1 - k)), or the right-to-left path
    /// along the row (p2[0]).
    void rows_for(int step, int y, const std::int16_t* p2[4]) const;
    const std::int16_t* leftward(int y) const { return at(left, 1, y); }
};

/// The S volume, the per-row hand-over between the two sweeps, the sweeps' buffers, and the
/// single pass's stripes.
struct SgmScratch::Buffers {
    HugeBuffer sum;
    std::size_t sum_bytes = 0;
    std::size_t lanes = 0;
    std::size_t width = 0;
    std::unique_ptr<std::atomic<int>[]> arrivals, finished;
    int rows = 0;
    SweepBuffers sweeps[2];
    /// The single pass's line buffers and rows in flight, one set per stripe.
    struct StripeBuffers {
        SweepBuffers state;
        std::vector<PassSlot> slots;
    };
    std::vector<StripeBuffers> stripes;
    PenaltyPlanes penalties;

    /// Sizes everything for the two sweeps.
    void prepare(int w, int h, int lanes_);

    std::uint16_t* row(int y) { return sum.get() + static_cast<std::size_t>(y) * width * lanes; }
};

}  // namespace depthsim::estimators::stereo
