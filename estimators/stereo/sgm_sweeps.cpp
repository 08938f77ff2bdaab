// SGM in two line-buffered sweeps meeting in one S volume (see sgm_sweeps.h).

#include "estimators/stereo/sgm_sweeps.h"

#include "sim/error.h"

#include <sys/mman.h>
#include <tbb/cache_aligned_allocator.h>
#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <memory>
#include <thread>
#include <vector>

namespace depthsim::estimators::stereo {

namespace {

// An uninitialised buffer of `bytes` on 2 MiB pages where the kernel allows it: the S
// volume is tens of MB, and on 4 KiB pages its page faults cost as much as a good part of
// the path recursion.
struct FreeDeleter {
    void operator()(std::uint16_t* p) const { std::free(p); }
};
using HugeBuffer = std::unique_ptr<std::uint16_t[], FreeDeleter>;
HugeBuffer huge_buffer(std::size_t bytes) {
    constexpr std::size_t kHugePage = std::size_t{2} << 20;
    bytes = (bytes + kHugePage - 1) / kHugePage * kHugePage;
    void* p = std::aligned_alloc(kHugePage, bytes);
    if (p == nullptr) throw std::bad_alloc();
    madvise(p, bytes, MADV_HUGEPAGE);  // advice only: on failure, small pages
    return HugeBuffer(static_cast<std::uint16_t*>(p));
}

template <typename T>
using AlignedVector = std::vector<T, tbb::cache_aligned_allocator<T>>;

// One sweep's line buffers (see sgm_kernel.h for the slot layout), 64-byte aligned.
struct SweepBuffers {
    AlignedVector<std::int16_t> rows[2];  // previous and current row, 3 directions each
    std::vector<std::int16_t> mins[2];
    AlignedVector<std::int16_t> horiz;
    AlignedVector<std::uint16_t> cost;
    std::vector<std::int16_t> p2;
    AlignedVector<std::uint16_t> sum_row;

    // Sizes the buffers for a w-wide row of `lanes` lanes and sets their sentinels and zero
    // slots.
    void prepare(int w, int lanes) {
        const std::size_t stride = static_cast<std::size_t>(lanes) + kSgmLead;
        const std::size_t slots = 3 * static_cast<std::size_t>(w + 2);
        for (int b = 0; b < 2; ++b) {
            rows[b].assign(slots * stride + kSgmLead, kSgmPadCost);
            for (int k = 0; k < 3; ++k) {
                for (const std::size_t slot : {std::size_t{0}, static_cast<std::size_t>(w + 1)}) {
                    std::int16_t* lane0 =
                        rows[b].data() + (k * static_cast<std::size_t>(w + 2) + slot) * stride + kSgmLead;
                    std::fill(lane0, lane0 + lanes, std::int16_t{0});
                }
            }
            mins[b].assign(slots, 0);
        }
        horiz.assign(2 * stride + kSgmLead, kSgmPadCost);
        cost.resize(static_cast<std::size_t>(w) * lanes);
        p2.resize(4 * static_cast<std::size_t>(w));
        sum_row.resize(static_cast<std::size_t>(w) * lanes);
    }
};

}  // namespace

// The S volume, the per-row hand-over between the two sweeps, and the sweeps' buffers.
struct SgmScratch::Buffers {
    HugeBuffer sum;
    std::size_t sum_bytes = 0;
    std::size_t lanes = 0;
    std::size_t width = 0;
    std::unique_ptr<std::atomic<int>[]> arrivals, finished;
    int rows = 0;
    SweepBuffers sweeps[2];

    void prepare(int w, int h, int lanes_) {
        lanes = static_cast<std::size_t>(lanes_);
        width = static_cast<std::size_t>(w);
        const std::size_t bytes = width * h * lanes * sizeof(std::uint16_t);
        if (bytes > sum_bytes) {
            sum.reset();
            sum = huge_buffer(bytes);
            sum_bytes = bytes;
        }
        if (h > rows) {
            arrivals = std::make_unique<std::atomic<int>[]>(h);
            finished = std::make_unique<std::atomic<int>[]>(h);
            rows = h;
        }
        for (int y = 0; y < h; ++y) {
            arrivals[y].store(0, std::memory_order_relaxed);
            finished[y].store(0, std::memory_order_relaxed);
        }
        for (SweepBuffers& s : sweeps) s.prepare(w, lanes_);
    }

    std::uint16_t* row(int y) { return sum.get() + static_cast<std::size_t>(y) * width * lanes; }
};

SgmScratch::SgmScratch() : m_buffers(std::make_unique<Buffers>()) {}
SgmScratch::~SgmScratch() = default;

namespace {

// P2 along a step from grey level b to grey level a, as sgm.cpp's reference computes it;
// tabulated for the integer steps of 8-bit images.
class Penalty {
  public:
    explicit Penalty(const SgmParams& p) : m_params(p) {
        for (int s = 0; s < 256; ++s) m_table[s] = compute(static_cast<float>(s));
    }

    std::int16_t operator()(float a, float b) const {
        if (m_params.p2_gradient <= 0.0) return static_cast<std::int16_t>(m_params.p2);
        const float step = std::abs(a - b);
        if (step < 256.0f) {  // an integer step (8-bit images): the table (no libm call)
            const int i = static_cast<int>(step);
            if (static_cast<float>(i) == step) return m_table[i];
        }
        return compute(step);
    }

    std::int16_t constant() const { return static_cast<std::int16_t>(m_params.p2); }

  private:
    std::int16_t compute(float step) const {
        const double g = m_params.p2_gradient;
        const double p2 = std::nearbyint(m_params.p2 * g / (g + static_cast<double>(step)));
        return static_cast<std::int16_t>(std::max<double>(m_params.p1, p2));
    }

    SgmParams m_params;
    std::int16_t m_table[256] = {};
};

class LineSweep {
  public:
    LineSweep(const SgmProblem& problem, const CostRowFn& costs, const GreyImage& left,
              const SgmParams& params, int step, PathRowKernel kernel,
              SgmScratch::Buffers& meeting, SweepBuffers& buffers)
        : m_problem(problem), m_costs(costs), m_left(left), m_penalty(params),
          m_p1(static_cast<std::int16_t>(params.p1)), m_step(step), m_kernel(kernel),
          m_meeting(meeting), m_buffers(buffers), m_lanes(static_cast<int>(meeting.lanes)),
          m_stride(static_cast<std::size_t>(m_lanes) + kSgmLead) {}

    void run(const SumRowFn& on_row) {
        const int w = m_problem.width, h = m_problem.height;
        SweepBuffers& b = m_buffers;
        int prev = 0;
        for (int iy = 0; iy < h; ++iy) {
            const int y = m_step > 0 ? iy : h - 1 - iy;
            load_costs(y, b.cost.data());
            penalties(iy, y, b.p2.data());
            const bool second = m_meeting.arrivals[y].fetch_add(1, std::memory_order_acq_rel) == 1;
            if (second) {
                while (m_meeting.finished[y].load(std::memory_order_acquire) == 0) std::this_thread::yield();
            }
            PathRow row;
            row.width = w;
            row.lanes = m_lanes;
            row.step = m_step;
            row.first_row = iy == 0;
            row.p1 = m_p1;
            row.stride = m_stride;
            row.cost = b.cost.data();
            row.p2 = b.p2.data();
            row.prev = b.rows[prev].data();
            row.cur = b.rows[1 - prev].data();
            row.prev_min = b.mins[prev].data();
            row.cur_min = b.mins[1 - prev].data();
            row.horiz = b.horiz.data();
            row.sum_in = second ? m_meeting.row(y) : nullptr;
            row.sum_out = second ? b.sum_row.data() : m_meeting.row(y);
            row.stream = false;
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
    void load_costs(int y, std::uint16_t* cost) const {
        m_costs(y, cost, static_cast<std::size_t>(m_lanes));
        for (int x = 0; x < m_problem.width; ++x) {
            std::uint16_t* c = cost + static_cast<std::size_t>(x) * m_lanes;
            std::fill(c + m_problem.disparities, c + m_lanes, static_cast<std::uint16_t>(kSgmPadCost));
        }
    }

    // P2 of the 4 steps into each pixel of row y (the iy-th of the sweep): along the row,
    // then from the previous row's x - step (1 - k), k = 0, 1, 2.
    void penalties(int iy, int y, std::int16_t* p2) const {
        const int w = m_problem.width;
        for (int x = 0; x < w; ++x) {
            std::int16_t* p = p2 + 4 * static_cast<std::size_t>(x);
            const float here = m_left.at(x, y);
            const int bx = x - m_step;
            p[0] = bx >= 0 && bx < w ? m_penalty(here, m_left.at(bx, y)) : m_penalty.constant();
            for (int k = 0; k < 3; ++k) {
                const int qx = x - m_step * (1 - k);
                const bool has = iy > 0 && qx >= 0 && qx < w;
                p[k + 1] = has ? m_penalty(here, m_left.at(qx, y - m_step)) : m_penalty.constant();
            }
        }
    }

    const SgmProblem& m_problem;
    const CostRowFn& m_costs;
    const GreyImage& m_left;
    Penalty m_penalty;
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
              SimdLevel level) {
    DS_CHECK(params.p1 >= 0 && params.p1 <= params.p2 &&
                 problem.max_cost + params.p2 <= kMaxSgmCostPlusP2,
             "P1 {} P2 {} max cost {}", params.p1, params.p2, problem.max_cost);
    DS_CHECK(problem.width > 0 && problem.height > 0 && problem.disparities > 0 &&
                 left.width == problem.width && left.height == problem.height,
             "{}x{} D {} image {}x{}", problem.width, problem.height, problem.disparities,
             left.width, left.height);
    const PathRowKernel kernel = path_row_kernel(level);
    const int lanes = (problem.disparities + kSgmLaneMultiple - 1) / kSgmLaneMultiple * kSgmLaneMultiple;
    SgmScratch local;
    SgmScratch::Buffers& buffers = (scratch != nullptr ? *scratch : local).buffers();
    buffers.prepare(problem.width, problem.height, lanes);
    LineSweep down(problem, costs, left, params, 1, kernel, buffers, buffers.sweeps[0]);
    LineSweep up(problem, costs, left, params, -1, kernel, buffers, buffers.sweeps[1]);
    tbb::parallel_invoke([&] { down.run(on_row); }, [&] { up.run(on_row); });
}

CostVolume16 sgm_aggregate_fast(const CostVolume16& cost, const GreyImage& left,
                                const SgmParams& params, SimdLevel level) {
    const int nd = cost.disparities;
    const std::uint16_t max_cost =
        cost.data.empty() ? 0 : *std::max_element(cost.data.begin(), cost.data.end());
    CostVolume16 out(cost.width, cost.height, nd);
    const CostRowFn rows = [&](int y, std::uint16_t* row, std::size_t stride) {
        for (int x = 0; x < cost.width; ++x) std::copy_n(cost.at(x, y), nd, row + x * stride);
    };
    const SumRowFn collect = [&](int y, const std::uint16_t* row, std::size_t stride) {
        for (int x = 0; x < cost.width; ++x) std::copy_n(row + x * stride, nd, out.at(x, y));
    };
    sgm_rows({cost.width, cost.height, nd, max_cost}, rows, left, params, collect, nullptr, level);
    return out;
}

}  // namespace depthsim::estimators::stereo
