// SGM in two line-buffered sweeps meeting in one S volume (see sgm_sweeps.h).

#include "estimators/stereo/sgm_sweeps.h"

#include "estimators/stereo/sgm_line_buffers.h"
#include "sim/parallel.h"

#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

namespace depthsim::estimators::stereo {

namespace {

class LineSweep {
  public:
    LineSweep(const SgmProblem& problem, const CostRowFn& costs, const SgmParams& params, int step,
              PathRowKernel kernel, SgmScratch::Buffers& meeting, SweepBuffers& buffers)
        : m_problem(problem),
          m_costs(costs),
          m_p1(static_cast<std::int16_t>(params.p1)),
          m_step(step),
          m_kernel(kernel),
          m_meeting(meeting),
          m_buffers(buffers),
          m_lanes(static_cast<int>(meeting.lanes)),
          m_stride(static_cast<std::size_t>(m_lanes) + kSgmLead) {}

    void run(const SumRowFn& on_row) {
        const int w = m_problem.width, h = m_problem.height;
        SweepBuffers& b = m_buffers;
        int prev = 0;
        for (int iy = 0; iy < h; ++iy) {
            const int y = m_step > 0 ? iy : h - 1 - iy;
            load_cost_row(m_costs, m_problem, m_lanes, y, b.cost.data());
            const bool second = m_meeting.arrivals[y].fetch_add(1, std::memory_order_acq_rel) == 1;
            if (second) {
                wait_until(
                    [&] { return m_meeting.finished[y].load(std::memory_order_acquire) != 0; });
            }
            PathRow row;
            row.width = w;
            row.lanes = m_lanes;
            row.step = m_step;
            row.first_row = iy == 0;
            row.p1 = m_p1;
            row.stride = m_stride;
            row.cost = b.cost.data();
            m_meeting.penalties.rows_for(m_step, y, row.p2);
            row.prev = b.rows[prev].data();
            row.cur = b.rows[1 - prev].data();
            row.prev_min = b.mins[prev].data();
            row.cur_min = b.mins[1 - prev].data();
            row.horiz = b.horiz.data();
            row.zero = b.rows[prev].data();  // slot 0 of direction 0: all-zero lanes
            row.sum_in = second ? m_meeting.row(y) : nullptr;
            row.sum_out = second ? b.sum_row.data() : m_meeting.row(y);
            row.stream = !second;
            m_kernel(row);
            prev = 1 - prev;
            if (second) {
                on_row(y, b.sum_row.data(), m_meeting.lanes);
            } else {
                m_meeting.finished[y].store(1, std::memory_order_release);
            }
        }
    }

  private:
    const SgmProblem& m_problem;
    const CostRowFn& m_costs;
    std::int16_t m_p1;
    int m_step;
    PathRowKernel m_kernel;
    SgmScratch::Buffers& m_meeting;
    SweepBuffers& m_buffers;
    int m_lanes;
    std::size_t m_stride;
};

}  // namespace

void sgm_rows(const SgmProblem& problem, const CostRowFn& costs, const GreyImage& left,
              const SgmParams& params, const SumRowFn& on_row, SgmScratch* scratch,
              sim::SimdLevel level) {
    check_sgm_problem(problem, left, params);
    const PathRowKernel kernel = path_row_kernel(level);
    const int lanes = sgm_lanes(problem.disparities);
    SgmScratch local;
    SgmScratch::Buffers& buffers = (scratch != nullptr ? *scratch : local).buffers();
    buffers.prepare(problem.width, problem.height, lanes);
    buffers.penalties.compute(params, left, level);
    LineSweep down(problem, costs, params, 1, kernel, buffers, buffers.sweeps[0]);
    LineSweep up(problem, costs, params, -1, kernel, buffers, buffers.sweeps[1]);
    sim::parallel_invoke([&] { down.run(on_row); }, [&] { up.run(on_row); });
}

CostVolume16 sgm_aggregate_fast(const CostVolume16& cost, const GreyImage& left,
                                const SgmParams& params, sim::SimdLevel level) {
    return aggregate_volume(sgm_rows, cost, left, params, level);
}

}  // namespace depthsim::estimators::stereo
