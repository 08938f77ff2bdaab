// The 5-path single pass (see sgm_single_pass.h).

#include "estimators/stereo/sgm_single_pass.h"

#include "estimators/stereo/sgm_line_buffers.h"

#include <tbb/task_group.h>

#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

namespace depthsim::estimators::stereo {

namespace {

// Rows in flight (slots): each holds a cost and a sum row (w x lanes x 2 bytes each).
constexpr int kRowsInFlight = 8;

// A step of one row that whichever thread gets there first runs, once: 0 pending, 1
// running, 2 done.
using Claim = std::atomic<int>;

template <typename Fn>
bool run_once(Claim& claim, const Fn& fn) {
    int expected = 0;
    if (!claim.compare_exchange_strong(expected, 1, std::memory_order_acq_rel)) return false;
    fn();
    claim.store(2, std::memory_order_release);
    return true;
}

// Runs the step here, or waits for the thread that claimed it (which never waits itself).
template <typename Fn>
void ensure(Claim& claim, const Fn& fn) {
    if (run_once(claim, fn)) return;
    wait_until([&] { return claim.load(std::memory_order_acquire) == 2; });
}

}  // namespace

void sgm_rows_single_pass(const SgmProblem& problem, const CostRowFn& costs,
                          const GreyImage& left, const SgmParams& params, const SumRowFn& on_row,
                          SgmScratch* scratch, SimdLevel level) {
    check_sgm_problem(problem, left, params);
    const int w = problem.width, h = problem.height;
    const int lanes = sgm_lanes(problem.disparities);
    const std::size_t stride = static_cast<std::size_t>(lanes) + kSgmLead;
    const PathRowKernel along = path_row_kernel(level, 1), from_above = path_row_kernel(level, 4);
    const auto p1 = static_cast<std::int16_t>(params.p1);

    SgmScratch local;
    SgmScratch::Buffers& buffers = (scratch != nullptr ? *scratch : local).buffers();
    SweepBuffers& state = buffers.sweeps[0];  // the paths from above: previous and current row
    state.prepare(w, lanes);
    buffers.penalties.compute(params, left);
    buffers.slots.resize(kRowsInFlight);
    for (PassSlot& slot : buffers.slots) slot.prepare(w, lanes);
    // Lanes 0 .. lanes - 1 zero between sentinels: the predecessor of a path entering.
    AlignedVector<std::int16_t> zero(2 * kSgmLead + static_cast<std::size_t>(lanes), kSgmPadCost);
    std::fill(zero.begin() + kSgmLead, zero.begin() + kSgmLead + lanes, std::int16_t{0});
    std::vector<Claim> costed(static_cast<std::size_t>(h)), selected(static_cast<std::size_t>(h));

    // Row y lives in slot y % kRowsInFlight from its costs until on_row has seen it.
    auto slot = [&](int y) -> PassSlot& { return buffers.slots[static_cast<std::size_t>(y % kRowsInFlight)]; };
    // Stage 1: the row's costs and its right-to-left path into its sum row. Its slot must be
    // free: row y - kRowsInFlight selected (ensured by every caller).
    auto cost_row = [&](int y) {
        PassSlot& s = slot(y);
        load_cost_row(costs, problem, lanes, y, s.cost.data());
        PathRow row;
        row.width = w;
        row.lanes = lanes;
        row.step = -1;
        row.p1 = p1;
        row.stride = stride;
        row.cost = s.cost.data();
        row.p2[0] = buffers.penalties.leftward(y);
        row.zero = zero.data();
        row.horiz = s.horiz.data();
        row.sum_out = s.sum.data();
        along(row);
    };
    auto select_row = [&](int y) { on_row(y, slot(y).sum.data(), static_cast<std::size_t>(lanes)); };
    // Stage 3 of row y, then stage 1 of the row that takes its slot.
    auto finish_row = [&](int y) {
        run_once(selected[y], [&] { select_row(y); });
        const int next = y + kRowsInFlight;
        if (next < h && selected[y].load(std::memory_order_acquire) == 2) {
            run_once(costed[next], [&] { cost_row(next); });
        }
    };

    // This thread runs stage 2, the paths from the left and above, row after row (their line
    // buffers stay in its cache); stages 1 and 3 go to tasks that other threads may take,
    // and this thread runs any of them still pending when it needs them. Nothing waits for
    // a step that no thread has started, so one thread works too, and the bits are the same.
    tbb::task_group helpers;
    for (int y = 0; y < std::min(h, kRowsInFlight); ++y) {
        helpers.run([&, y] { run_once(costed[y], [&] { cost_row(y); }); });
    }
    // While a step it needs is running elsewhere, this thread takes a pending one nearby:
    // the selection of a row whose paths it has done, or the costs of a row whose slot is
    // free, so neither thread idles while the other has two steps queued.
    auto help = [&](int y) {
        for (int r = y - 1; r >= std::max(0, y - kRowsInFlight + 1); --r) {
            if (selected[r].load(std::memory_order_relaxed) == 0 && run_once(selected[r], [&] { select_row(r); })) return true;
        }
        for (int r = y + 1; r < std::min(h, y + kRowsInFlight); ++r) {
            if (r >= kRowsInFlight && selected[r - kRowsInFlight].load(std::memory_order_acquire) != 2) break;
            if (costed[r].load(std::memory_order_relaxed) == 0 && run_once(costed[r], [&] { cost_row(r); })) return true;
        }
        return false;
    };
    auto ensure_helping = [&](Claim& claim, int y, const auto& fn) {
        if (run_once(claim, fn)) return;
        while (claim.load(std::memory_order_acquire) != 2) {
            if (!help(y)) wait_until([&] { return claim.load(std::memory_order_acquire) == 2; });
        }
    };
    int prev = 0;
    for (int y = 0; y < h; ++y) {
        if (y >= kRowsInFlight) {
            ensure_helping(selected[y - kRowsInFlight], y, [&] { select_row(y - kRowsInFlight); });
        }
        ensure_helping(costed[y], y, [&] { cost_row(y); });
        PassSlot& s = slot(y);
        PathRow row;
        row.width = w;
        row.lanes = lanes;
        row.step = 1;
        row.first_row = y == 0;
        row.p1 = p1;
        row.stride = stride;
        row.cost = s.cost.data();
        buffers.penalties.rows_for(1, y, row.p2);
        row.zero = zero.data();
        row.prev = state.rows[prev].data();
        row.cur = state.rows[1 - prev].data();
        row.prev_min = state.mins[prev].data();
        row.cur_min = state.mins[1 - prev].data();
        row.horiz = state.horiz.data();
        row.sum_in = s.sum.data();
        row.sum_out = s.sum.data();
        from_above(row);
        prev = 1 - prev;
        helpers.run([&, y] { finish_row(y); });
    }
    for (int y = std::max(0, h - kRowsInFlight); y < h; ++y) ensure(selected[y], [&] { select_row(y); });
    helpers.wait();
}

CostVolume16 sgm_aggregate_single_pass(const CostVolume16& cost, const GreyImage& left,
                                       const SgmParams& params, SimdLevel level) {
    return aggregate_volume(sgm_rows_single_pass, cost, left, params, level);
}

}  // namespace depthsim::estimators::stereo
