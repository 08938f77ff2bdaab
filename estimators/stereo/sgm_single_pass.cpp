// The 5-path single pass (see sgm_single_pass.h).

#include "estimators/stereo/sgm_single_pass.h"

#include "estimators/stereo/sgm_line_buffers.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <thread>
#include <vector>

namespace depthsim::estimators::stereo {

namespace {

// Rows in flight (slots) of a stripe: each holds a cost and a sum row (w x lanes x 2 bytes
// each).
constexpr int kRowsInFlight = 8;
static_assert(kRowsInFlight % 2 == 0, "stage 1 runs on pairs of rows");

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

// What every stripe of one call shares (read only).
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
    const std::int16_t* zero;  // a zero slot between sentinels
};

// One stripe: rows [stripe.warmup, stripe.end), the paths from above starting at its first
// row, S rows from stripe.begin handed to on_row. Local row i is image row warmup + i.
void run_stripe(const PassContext& c, const SgmStripe& stripe, SweepBuffers& state,
                std::vector<PassSlot>& slots) {
    const int w = c.problem.width, y0 = stripe.warmup, n = stripe.end - stripe.warmup;
    const int pairs = (n + 1) / 2;
    // Stage 1 runs on pairs of rows (2 q, 2 q + 1): their right-to-left paths together.
    std::vector<Claim> costed(static_cast<std::size_t>(pairs)),
        selected(static_cast<std::size_t>(n));
    // Local row i lives in slot i % kRowsInFlight from its costs until on_row has seen it.
    auto slot = [&](int i) -> PassSlot& {
        return slots[static_cast<std::size_t>(i % kRowsInFlight)];
    };
    // A warm-up row (above the stripe's own rows) only carries the paths from above on: its
    // S is not wanted, so neither is its right-to-left path.
    auto warmup = [&](int i) { return y0 + i < stripe.begin; };
    // Whether pair q's slots are free: rows 2 q - kRowsInFlight and the next selected.
    auto slots_free = [&](int q) {
        for (int i = 2 * q; i < std::min(2 * q + 2, n); ++i) {
            if (i >= kRowsInFlight &&
                selected[i - kRowsInFlight].load(std::memory_order_acquire) != 2)
                return false;
        }
        return true;
    };
    // Stage 1: the pair's costs and their right-to-left paths into their sum rows. Its slots
    // must be free (ensured by every caller).
    auto cost_pair = [&](int q) {
        PathRow rows[2];
        int count = 0;
        for (int i = 2 * q; i < std::min(2 * q + 2, n); ++i) {
            PassSlot& s = slot(i);
            load_cost_row(c.costs, c.problem, c.lanes, y0 + i, s.cost.data());
            if (warmup(i)) continue;
            PathRow& row = rows[count++];
            row.width = w;
            row.lanes = c.lanes;
            row.step = -1;
            row.p1 = c.p1;
            row.stride = c.stride;
            row.cost = s.cost.data();
            row.p2[0] = c.penalties.leftward(y0 + i);
            row.zero = c.zero;
            row.horiz = s.horiz.data();
            row.sum_out = s.sum.data();
        }
        c.along(rows, count);
    };
    auto select_row = [&](int i) {
        if (!warmup(i)) c.on_row(y0 + i, slot(i).sum.data(), static_cast<std::size_t>(c.lanes));
    };
    // Stage 3 of row i, then stage 1 of the pair that takes its slot, once both its slots
    // are free.
    auto finish_row = [&](int i) {
        run_once(selected[i], [&] { select_row(i); });
        const int next = (i + kRowsInFlight) / 2;
        if (2 * next < n && slots_free(next)) run_once(costed[next], [&] { cost_pair(next); });
    };

    // This thread runs stage 2, the paths from the left and above, row after row (their line
    // buffers stay in its cache); stages 1 and 3 go to tasks that other threads may take,
    // and this thread runs any of them still pending when it needs them. Nothing waits for
    // a step that no thread has started, so one thread works too, and the bits are the same.
    tbb::task_group helpers;
    for (int q = 0; 2 * q < std::min(n, kRowsInFlight); ++q) {
        helpers.run([&, q] { run_once(costed[q], [&] { cost_pair(q); }); });
    }
    // While a step it needs is running elsewhere, this thread takes a pending one nearby:
    // the selection of a row whose paths it has done, or the costs of a pair whose slots are
    // free, so neither thread idles while the other has two steps queued.
    auto help = [&](int i) {
        for (int r = i - 1; r >= std::max(0, i - kRowsInFlight + 1); --r) {
            if (selected[r].load(std::memory_order_relaxed) == 0 &&
                run_once(selected[r], [&] { select_row(r); }))
                return true;
        }
        for (int q = (i + 1) / 2; 2 * q < std::min(n, i + kRowsInFlight); ++q) {
            if (!slots_free(q)) break;
            if (costed[q].load(std::memory_order_relaxed) == 0 &&
                run_once(costed[q], [&] { cost_pair(q); }))
                return true;
        }
        return false;
    };
    auto ensure_helping = [&](Claim& claim, int i, const auto& fn) {
        if (run_once(claim, fn)) return;
        while (claim.load(std::memory_order_acquire) != 2) {
            if (!help(i)) wait_until([&] { return claim.load(std::memory_order_acquire) == 2; });
        }
    };
    int prev = 0;
    for (int i = 0; i < n; ++i) {
        if (i % 2 == 0) {  // pair i / 2's slots: rows i and i + 1 - kRowsInFlight selected
            for (int r = i - kRowsInFlight; r < std::min(i + 2, n) - kRowsInFlight; ++r) {
                if (r >= 0) ensure_helping(selected[r], i, [&] { select_row(r); });
            }
        }
        ensure_helping(costed[i / 2], i, [&] { cost_pair(i / 2); });
        PassSlot& s = slot(i);
        PathRow row;
        row.width = w;
        row.lanes = c.lanes;
        row.step = 1;
        row.first_row = i == 0;
        row.p1 = c.p1;
        row.stride = c.stride;
        row.cost = s.cost.data();
        c.penalties.rows_for(1, y0 + i, row.p2);
        row.zero = c.zero;
        row.prev = state.rows[prev].data();
        row.cur = state.rows[1 - prev].data();
        row.prev_min = state.mins[prev].data();
        row.cur_min = state.mins[1 - prev].data();
        row.horiz = state.horiz.data();
        row.sum_in = warmup(i) ? nullptr : s.sum.data();
        row.sum_out = s.sum.data();
        c.from_above(row);
        prev = 1 - prev;
        helpers.run([&, i] { finish_row(i); });
    }
    for (int i = std::max(0, n - kRowsInFlight); i < n; ++i)
        ensure(selected[i], [&] { select_row(i); });
    helpers.wait();
}

}  // namespace

std::vector<SgmStripe> sgm_stripes(int height, const SgmStripeLayout& layout) {
    const int warmup = std::max(0, layout.warmup_rows);
    const int count = layout.stripe_rows <= 0
                          ? 1
                          : std::max(1, static_cast<int>(std::lround(static_cast<double>(height) /
                                                                     layout.stripe_rows)));
    // A warm-up row costs about half an own row (no right-to-left path, no selection), so
    // stripe 0, which has none, owns that much more: equal work per stripe.
    const double share = (height + 0.5 * warmup * (count - 1)) / count;
    if (count == 1 || share - 0.5 * warmup < 1.0) return {{0, 0, height}};
    std::vector<SgmStripe> stripes;
    int begin = 0;
    for (int k = 0; k < count; ++k) {
        const int end = k + 1 == count
                            ? height
                            : static_cast<int>(std::lround(share + k * (share - 0.5 * warmup)));
        stripes.push_back({k == 0 ? 0 : std::max(0, begin - warmup), begin, end});
        begin = end;
    }
    return stripes;
}

void sgm_rows_single_pass(const SgmProblem& problem, const CostRowFn& costs, const GreyImage& left,
                          const SgmParams& params, const SumRowFn& on_row, SgmScratch* scratch,
                          sim::SimdLevel level) {
    check_sgm_problem(problem, left, params);
    const int w = problem.width;
    const int lanes = sgm_lanes(problem.disparities);
    SgmScratch local;
    SgmScratch::Buffers& buffers = (scratch != nullptr ? *scratch : local).buffers();
    buffers.penalties.compute(params, left, level);
    // Lanes 0 .. lanes - 1 zero between sentinels: the predecessor of a path entering.
    AlignedVector<std::int16_t> zero(2 * kSgmLead + static_cast<std::size_t>(lanes), kSgmPadCost);
    std::fill(zero.begin() + kSgmLead, zero.begin() + kSgmLead + lanes, std::int16_t{0});
    const PassContext context{problem,
                              costs,
                              on_row,
                              buffers.penalties,
                              along_rows_kernel(level),
                              path_row_kernel(level, 4),
                              lanes,
                              static_cast<std::size_t>(lanes) + kSgmLead,
                              static_cast<std::int16_t>(params.p1),
                              zero.data()};
    const std::vector<SgmStripe> stripes = sgm_stripes(problem.height, problem.stripes);
    buffers.stripes.resize(stripes.size());
    for (SgmScratch::Buffers::StripeBuffers& s : buffers.stripes) {
        s.state.prepare(w, lanes);
        s.slots.resize(kRowsInFlight);
        for (PassSlot& slot : s.slots) slot.prepare(w, lanes);
    }
    // The stripes are fixed by the image's height, not by the thread count: the same bits on
    // any number of threads.
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, stripes.size(), 1),
        [&](const tbb::blocked_range<std::size_t>& r) {
            for (std::size_t k = r.begin(); k != r.end(); ++k) {
                run_stripe(context, stripes[k], buffers.stripes[k].state, buffers.stripes[k].slots);
            }
        },
        tbb::simple_partitioner());
}

CostVolume16 sgm_aggregate_single_pass(const CostVolume16& cost, const GreyImage& left,
                                       const SgmParams& params, sim::SimdLevel level,
                                       const SgmStripeLayout& stripes) {
    return aggregate_volume(sgm_rows_single_pass, cost, left, params, level, stripes);
}

}  // namespace depthsim::estimators::stereo
