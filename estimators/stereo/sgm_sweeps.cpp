// SGM in two line-buffered sweeps meeting in one S volume (see sgm_sweeps.h).

#include "estimators/stereo/sgm_sweeps.h"

#include "sim/error.h"

#include <sys/mman.h>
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

// Path vectors start this many int16 into their slot (room for the sentinel before lane 0,
// and 32-byte alignment of lane 0).
constexpr int kLead = 16;

// An uninitialised buffer of `count` uint16 on 2 MiB pages where the kernel allows it: the S
// volume is tens of MB written once, and on 4 KiB pages its page faults cost as much as a
// good part of the path recursion.
struct FreeDeleter {
    void operator()(std::uint16_t* p) const { std::free(p); }
};
std::unique_ptr<std::uint16_t[], FreeDeleter> huge_buffer(std::size_t count) {
    constexpr std::size_t kHugePage = std::size_t{2} << 20;
    const std::size_t bytes = (count * sizeof(std::uint16_t) + kHugePage - 1) / kHugePage * kHugePage;
    void* p = std::aligned_alloc(kHugePage, bytes);
    if (p == nullptr) throw std::bad_alloc();
    madvise(p, bytes, MADV_HUGEPAGE);  // advice only: on failure, small pages
    return std::unique_ptr<std::uint16_t[], FreeDeleter>(static_cast<std::uint16_t*>(p));
}

// The S volume and the per-row hand-over between the two sweeps.
struct Meeting {
    std::size_t lanes = 0;
    std::size_t width = 0;
    std::unique_ptr<std::uint16_t[], FreeDeleter> sum;  // height x width x lanes, written before read
    std::vector<std::atomic<int>> arrivals;
    std::vector<std::atomic<int>> finished;

    Meeting(int w, int h, int lanes_)
        : lanes(static_cast<std::size_t>(lanes_)), width(static_cast<std::size_t>(w)),
          sum(huge_buffer(static_cast<std::size_t>(w) * h * lanes_)), arrivals(h), finished(h) {}

    std::uint16_t* row(int y) { return sum.get() + static_cast<std::size_t>(y) * width * lanes; }
};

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
              const SgmParams& params, int step, PathKernel kernel, Meeting& meeting)
        : m_problem(problem), m_costs(costs), m_left(left), m_penalty(params),
          m_p1(static_cast<std::int16_t>(params.p1)), m_step(step), m_kernel(kernel),
          m_meeting(meeting), m_lanes(static_cast<int>(meeting.lanes)),
          m_stride(static_cast<std::size_t>(m_lanes) + 2 * kLead) {}

    void run(const SumRowFn& on_row) {
        const int w = m_problem.width, h = m_problem.height;
        const std::size_t row_size = static_cast<std::size_t>(w) * m_stride;
        // Every int16 outside the lanes written below is a sentinel; the zero vector is the
        // predecessor of a path entering the image (L_r = C there).
        std::vector<std::int16_t> prev_rows(3 * row_size, kSgmPadCost), cur_rows(3 * row_size, kSgmPadCost);
        std::vector<std::int16_t> prev_min(3 * static_cast<std::size_t>(w), 0), cur_min(prev_min);
        std::vector<std::int16_t> horiz(2 * m_stride, kSgmPadCost), zero(m_stride, 0);
        std::vector<std::uint16_t> cost(static_cast<std::size_t>(w) * m_lanes);
        std::vector<std::int16_t> p2(4 * static_cast<std::size_t>(w));
        for (int iy = 0; iy < h; ++iy) {
            const int y = m_step > 0 ? iy : h - 1 - iy;
            load_costs(y, cost.data());
            penalties(iy, y, p2.data());
            const bool second = m_meeting.arrivals[y].fetch_add(1, std::memory_order_acq_rel) == 1;
            if (second) {
                while (m_meeting.finished[y].load(std::memory_order_acquire) == 0) std::this_thread::yield();
            }
            std::uint16_t* sum = m_meeting.row(y);
            std::int16_t* hp = horiz.data() + kLead;
            std::int16_t* hc = horiz.data() + m_stride + kLead;
            std::int16_t hmin = 0;
            for (int ix = 0; ix < w; ++ix) {
                const int x = m_step > 0 ? ix : w - 1 - ix;
                PathPixel px{};
                px.prev[0] = ix > 0 ? hp : zero.data() + kLead;
                px.prev_min[0] = ix > 0 ? hmin : 0;
                px.p2[0] = p2[4 * static_cast<std::size_t>(x)];
                px.out[0] = hc;
                for (int k = 0; k < 3; ++k) {
                    // Predecessor (x - step (1 - k), y - step): diagonal behind, above, ahead.
                    const int qx = x - m_step * (1 - k);
                    const bool has = iy > 0 && qx >= 0 && qx < w;
                    const std::size_t slot = static_cast<std::size_t>(k) * w;
                    px.prev[k + 1] = has ? prev_rows.data() + k * row_size + qx * m_stride + kLead
                                         : zero.data() + kLead;
                    px.prev_min[k + 1] = has ? prev_min[slot + qx] : 0;
                    px.p2[k + 1] = p2[4 * static_cast<std::size_t>(x) + k + 1];
                    px.out[k + 1] = cur_rows.data() + k * row_size + x * m_stride + kLead;
                }
                m_kernel(px, cost.data() + static_cast<std::size_t>(x) * m_lanes,
                         sum + static_cast<std::size_t>(x) * m_lanes, m_lanes, m_p1, second);
                hmin = px.out_min[0];
                std::swap(hp, hc);
                for (int k = 0; k < 3; ++k) cur_min[static_cast<std::size_t>(k) * w + x] = px.out_min[k + 1];
            }
            std::swap(prev_rows, cur_rows);
            std::swap(prev_min, cur_min);
            if (second) {
                on_row(y, sum, m_meeting.lanes);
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
    PathKernel m_kernel;
    Meeting& m_meeting;
    int m_lanes;
    std::size_t m_stride;
};

}  // namespace

void sgm_rows(const SgmProblem& problem, const CostRowFn& costs, const GreyImage& left,
              const SgmParams& params, const SumRowFn& on_row, SimdLevel level) {
    DS_CHECK(params.p1 >= 0 && params.p1 <= params.p2 &&
                 problem.max_cost + params.p2 <= kMaxSgmCostPlusP2,
             "P1 {} P2 {} max cost {}", params.p1, params.p2, problem.max_cost);
    DS_CHECK(problem.width > 0 && problem.height > 0 && problem.disparities > 0 &&
                 left.width == problem.width && left.height == problem.height,
             "{}x{} D {} image {}x{}", problem.width, problem.height, problem.disparities,
             left.width, left.height);
    const PathKernel kernel = path_kernel(level);
    const int lanes = (problem.disparities + kSgmLaneMultiple - 1) / kSgmLaneMultiple * kSgmLaneMultiple;
    Meeting meeting(problem.width, problem.height, lanes);
    LineSweep down(problem, costs, left, params, 1, kernel, meeting);
    LineSweep up(problem, costs, left, params, -1, kernel, meeting);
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
    sgm_rows({cost.width, cost.height, nd, max_cost}, rows, left, params, collect, level);
    return out;
}

}  // namespace depthsim::estimators::stereo
