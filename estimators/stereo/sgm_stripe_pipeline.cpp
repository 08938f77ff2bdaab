// The pipelined rows of one single-pass stripe (see sgm_stripe_pipeline.h).

#include "estimators/stereo/sgm_stripe_pipeline.h"

#include <algorithm>

namespace depthsim::estimators::stereo {

StripePipeline::StripePipeline(const PassContext& context, const SgmStripe& stripe,
                               SweepBuffers& state, std::vector<PassSlot>& slots)
    : m_context(context),
      m_state(state),
      m_slots(slots),
      m_first(stripe.warmup),
      m_begin(stripe.begin),
      m_rows(stripe.end - stripe.warmup),
      m_costed(static_cast<std::size_t>((m_rows + 1) / 2)),
      m_selected(static_cast<std::size_t>(m_rows)) {}

void StripePipeline::run() {
    for (int q = 0; 2 * q < std::min(m_rows, kStripeRowsInFlight); ++q) {
        m_helpers.run([this, q] { try_step(Stage::kCosts, q); });
    }
    for (int i = 0; i < m_rows; ++i) {
        if (i % 2 == 0) {  // pair i / 2 takes the slots of rows i, i + 1 - kStripeRowsInFlight
            const int end = std::min(i + 2, m_rows) - kStripeRowsInFlight;
            for (int r = std::max(0, i - kStripeRowsInFlight); r < end; ++r)
                await(Stage::kSelect, r, i);
        }
        await(Stage::kCosts, i / 2, i);
        from_above(i);
        m_helpers.run([this, i] { finish_row(i); });
    }
    for (int i = std::max(0, m_rows - kStripeRowsInFlight); i < m_rows; ++i) {
        if (!try_step(Stage::kSelect, i)) step(Stage::kSelect, i).wait();
    }
    m_helpers.wait();
}

// Pair `index`'s costs or row `index`'s selection.
RowStep& StripePipeline::step(Stage stage, int index) {
    return (stage == Stage::kCosts ? m_costed : m_selected)[static_cast<std::size_t>(index)];
}

// Runs the step here unless another thread has claimed it (false then).
bool StripePipeline::try_step(Stage stage, int index) {
    RowStep& s = step(stage, index);
    if (!s.claim()) return false;
    if (stage == Stage::kCosts) {
        costs(index);
    } else {
        select(index);
    }
    s.finish();
    return true;
}

// Returns once the step is done: run here, or by another thread while this one helps with
// the steps around row `row` (the stripe's thread, at row `row` of its paths).
void StripePipeline::await(Stage stage, int index, int row) {
    if (try_step(stage, index)) return;
    const RowStep& s = step(stage, index);
    while (!s.done()) {
        if (!help(row)) s.wait();
    }
}

// Runs one pending step near row `row`, so that neither thread idles while the other has
// two queued: the selection of a row whose paths are done, or the costs of a pair whose slots
// are free. False if there is none.
bool StripePipeline::help(int row) {
    for (int r = row - 1; r >= std::max(0, row - kStripeRowsInFlight + 1); --r) {
        if (step(Stage::kSelect, r).pending() && try_step(Stage::kSelect, r)) return true;
    }
    for (int q = (row + 1) / 2; 2 * q < std::min(m_rows, row + kStripeRowsInFlight); ++q) {
        if (!slots_free(q)) break;
        if (step(Stage::kCosts, q).pending() && try_step(Stage::kCosts, q)) return true;
    }
    return false;
}

// The task after row `row`'s paths: its selection, then the costs of the pair that takes its
// slot, once both of that pair's slots are free.
void StripePipeline::finish_row(int row) {
    try_step(Stage::kSelect, row);
    const int next = (row + kStripeRowsInFlight) / 2;
    if (2 * next < m_rows && slots_free(next)) try_step(Stage::kCosts, next);
}

// Whether the slots of pair `pair` are free: the rows kStripeRowsInFlight before its rows
// are selected.
bool StripePipeline::slots_free(int pair) const {
    for (int i = 2 * pair; i < std::min(2 * pair + 2, m_rows); ++i) {
        if (i >= kStripeRowsInFlight &&
            !m_selected[static_cast<std::size_t>(i - kStripeRowsInFlight)].done())
            return false;
    }
    return true;
}

// The first stage of a pair whose slots are free: the rows' costs into their slots, and
// the paths from the right of those that are not warm-up rows (whose S is not wanted).
void StripePipeline::costs(int pair) {
    PathRow rows[2];
    int count = 0;
    for (int i = 2 * pair; i < std::min(2 * pair + 2, m_rows); ++i) {
        load_cost_row(m_context.costs, m_context.problem, m_context.lanes, m_first + i,
                      slot(i).cost.data());
        if (!warmup(i)) rows[count++] = from_right(i);
    }
    m_context.along(rows, count);
}

// Row `row`'s path from the right, along the row, written into its sum row.
PathRow StripePipeline::from_right(int row) {
    PassSlot& s = slot(row);
    PathRow r;
    r.width = m_context.problem.width;
    r.lanes = m_context.lanes;
    r.step = -1;
    r.p1 = m_context.p1;
    r.stride = m_context.stride;
    r.cost = s.cost.data();
    r.p2[0] = m_context.penalties.leftward(m_first + row);
    r.zero = m_context.zero;
    r.horiz = s.horiz.data();
    r.sum_out = s.sum.data();
    return r;
}

// The second stage: row `row`'s 4 paths from the left and above (starting at local row 0),
// added into its sum row (a warm-up row's sums are scratch).
void StripePipeline::from_above(int row) {
    PassSlot& s = slot(row);
    PathRow r;
    r.width = m_context.problem.width;
    r.lanes = m_context.lanes;
    r.step = 1;
    r.first_row = row == 0;
    r.p1 = m_context.p1;
    r.stride = m_context.stride;
    r.cost = s.cost.data();
    m_context.penalties.rows_for(1, m_first + row, r.p2);
    r.zero = m_context.zero;
    r.prev = m_state.rows[m_prev].data();
    r.cur = m_state.rows[1 - m_prev].data();
    r.prev_min = m_state.mins[m_prev].data();
    r.cur_min = m_state.mins[1 - m_prev].data();
    r.horiz = m_state.horiz.data();
    r.sum_in = warmup(row) ? nullptr : s.sum.data();
    r.sum_out = s.sum.data();
    m_context.from_above(r);
    m_prev = 1 - m_prev;
}

// The third stage: row `row`'s S to on_row (not a warm-up row's).
void StripePipeline::select(int row) {
    if (!warmup(row)) {
        m_context.on_row(m_first + row, slot(row).sum.data(),
                         static_cast<std::size_t>(m_context.lanes));
    }
}

}  // namespace depthsim::estimators::stereo
