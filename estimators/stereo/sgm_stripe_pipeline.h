#pragma once
// The rows of one stripe of the single pass (sgm_single_pass.h), pipelined. Internal to
// estimators/stereo.
//
// Each row goes through three stages, at most kStripeRowsInFlight rows between the first
// and the last (each holds a slot: a cost and a sum row):
//   costs   on pairs of rows (2 q, 2 q + 1): their costs, and their paths from the right
//           into their sum rows (the two rows' dependency chains interleave, see
//           AlongRowsKernel); a warm-up row needs its costs only;
//   paths   row after row, in order, always on the thread that runs the stripe (whose cache
//           keeps the line buffers): the 4 paths from the left and above, added into the
//           row's sums;
//   select  on_row with the row's S, which frees its slot.
// Each row's costs (per pair) and selection are a RowStep: a task that an idle thread may
// take, which the stripe's thread runs itself when it needs it and no thread has started it,
// and helps around while another thread runs it. No step waits for one that no thread has
// started, so one thread suffices; integer sums, so which thread ran a step changes no bit.

#include "estimators/stereo/sgm_line_buffers.h"
#include "estimators/stereo/sgm_single_pass.h"
#include "sim/parallel.h"

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace depthsim::estimators::stereo {

/// Rows in flight in a stripe (its slots: a cost and a sum row of w x lanes x 2 bytes each);
/// even, as the costs run on pairs of rows.
inline constexpr int kStripeRowsInFlight = 8;
static_assert(kStripeRowsInFlight % 2 == 0, "the costs run on pairs of rows");

/// What every stripe of one call shares (read only).
struct PassContext {
    const SgmProblem& problem;
    const CostRowFn& costs;
    const SumRowFn& on_row;
    const PenaltyPlanes& penalties;
    AlongRowsKernel along;
    PathRowKernel from_above;
    int lanes;
    std::size_t stride;
    std::int16_t p1;
    const std::int16_t* zero;  ///< a zero slot between sentinels
};

/// A step of one row that whichever thread gets to it first runs, once.
class RowStep {
  public:
    /// True for the one caller that is to run the step (and then call finish()).
    bool claim() {
        int expected = kPending;
        return m_state.compare_exchange_strong(expected, kRunning, std::memory_order_acq_rel);
    }
    /// Publishes the step's results to the threads that see done().
    void finish() { m_state.store(kDone, std::memory_order_release); }
    /// No thread has claimed it (a hint: it may be claimed the next moment).
    bool pending() const { return m_state.load(std::memory_order_relaxed) == kPending; }
    bool done() const { return m_state.load(std::memory_order_acquire) == kDone; }
    /// Waits until another thread has finished it.
    void wait() const {
        wait_until([this] { return done(); });
    }

  private:
    static constexpr int kPending = 0, kRunning = 1, kDone = 2;
    std::atomic<int> m_state{kPending};
};

/// One stripe's rows [stripe.warmup, stripe.end) through the three stages; local row i is
/// image row stripe.warmup + i, and the S rows from stripe.begin go to on_row.
class StripePipeline {
  public:
    /// `state` holds the paths from above (line buffers), `slots` the kStripeRowsInFlight
    /// rows in flight; both prepared for the problem's width and lanes.
    StripePipeline(const PassContext& context, const SgmStripe& stripe, SweepBuffers& state,
                   std::vector<PassSlot>& slots);

    /// Runs every row on this thread and on tasks; returns when on_row has seen the last.
    void run();

  private:
    enum class Stage { kCosts, kSelect };

    RowStep& step(Stage stage, int index);
    bool try_step(Stage stage, int index);
    void await(Stage stage, int index, int row);
    bool help(int row);
    void finish_row(int row);

    void costs(int pair);
    PathRow from_right(int row);
    void from_above(int row);
    void select(int row);

    bool warmup(int row) const { return m_first + row < m_begin; }
    PassSlot& slot(int row) { return m_slots[static_cast<std::size_t>(row % kStripeRowsInFlight)]; }
    bool slots_free(int pair) const;

    const PassContext& m_context;
    SweepBuffers& m_state;
    std::vector<PassSlot>& m_slots;
    int m_first;                      // image row of local row 0
    int m_begin;                      // image row of the stripe's first S row
    int m_rows;                       // local rows
    int m_prev = 0;                   // which of m_state.rows holds the previous row's paths
    std::vector<RowStep> m_costed;    // per pair of rows
    std::vector<RowStep> m_selected;  // per row
    sim::TaskGroup m_helpers;
};

}  // namespace depthsim::estimators::stereo
