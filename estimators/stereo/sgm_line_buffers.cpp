// Line buffers, P2 and cost rows of the SGM row schedules (see sgm_line_buffers.h).

#include "estimators/stereo/sgm_line_buffers.h"

#include "sim/error.h"
#include "sim/parallel.h"

#include <immintrin.h>
#include <sys/mman.h>
#include <tbb/blocked_range.h>

#include <algorithm>
#include <cmath>
#include <new>

namespace depthsim::estimators::stereo {

HugeBuffer huge_buffer(std::size_t bytes) {
    constexpr std::size_t kHugePage = std::size_t{2} << 20;
    bytes = (bytes + kHugePage - 1) / kHugePage * kHugePage;
    void* p = std::aligned_alloc(kHugePage, bytes);
    if (p == nullptr) throw std::bad_alloc();
    madvise(p, bytes, MADV_HUGEPAGE);  // advice only: on failure, small pages
    return HugeBuffer(static_cast<std::uint16_t*>(p));
}

void SweepBuffers::prepare(int w, int lanes) {
    const std::size_t stride = static_cast<std::size_t>(lanes) + kSgmLead;
    const std::size_t slots = 3 * static_cast<std::size_t>(w + 2);
    for (int b = 0; b < 2; ++b) {
        rows[b].assign(slots * stride + kSgmLead, kSgmPadCost);
        for (int k = 0; k < 3; ++k) {
            for (const std::size_t slot : {std::size_t{0}, static_cast<std::size_t>(w + 1)}) {
                std::int16_t* lane0 = rows[b].data() +
                                      (k * static_cast<std::size_t>(w + 2) + slot) * stride +
                                      kSgmLead;
                std::fill(lane0, lane0 + lanes, std::int16_t{0});
            }
        }
        mins[b].assign(slots, 0);
    }
    horiz.assign(2 * stride + kSgmLead, kSgmPadCost);
    cost.resize(static_cast<std::size_t>(w) * lanes);
    sum_row.resize(static_cast<std::size_t>(w) * lanes);
}

void PassSlot::prepare(int w, int lanes) {
    const std::size_t stride = static_cast<std::size_t>(lanes) + kSgmLead;
    cost.resize(static_cast<std::size_t>(w) * lanes);
    sum.resize(static_cast<std::size_t>(w) * lanes);
    horiz.assign(2 * stride + kSgmLead, kSgmPadCost);
}

Penalty::Penalty(const SgmParams& p) : m_params(p) {
    for (int s = 0; s < 256; ++s) m_table[s] = compute(static_cast<float>(s));
}

std::int16_t Penalty::compute(float step) const {
    const double g = m_params.p2_gradient;
    const double p2 = std::nearbyint(m_params.p2 * g / (g + static_cast<double>(step)));
    return static_cast<std::int16_t>(std::max<double>(m_params.p1, p2));
}

void check_sgm_problem(const SgmProblem& problem, const GreyImage& left, const SgmParams& params) {
    DS_CHECK(params.p1 >= 0 && params.p1 <= params.p2 &&
                 problem.max_cost + params.p2 <= kMaxSgmCostPlusP2,
             "P1 {} P2 {} max cost {}", params.p1, params.p2, problem.max_cost);
    DS_CHECK(problem.width > 0 && problem.height > 0 && problem.disparities > 0 &&
                 left.width == problem.width && left.height == problem.height,
             "{}x{} D {} image {}x{}", problem.width, problem.height, problem.disparities,
             left.width, left.height);
}

CostVolume16 aggregate_volume(SgmSchedule schedule, const CostVolume16& cost, const GreyImage& left,
                              const SgmParams& params, sim::SimdLevel level,
                              const SgmStripeLayout& stripes) {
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
    schedule({cost.width, cost.height, nd, max_cost, stripes}, rows, left, params, collect, nullptr,
             level);
    return out;
}

void load_cost_row(const CostRowFn& costs, const SgmProblem& problem, int lanes, int y,
                   std::uint16_t* cost) {
    costs(y, cost, static_cast<std::size_t>(lanes));
    if (problem.disparities == lanes) return;
    for (int x = 0; x < problem.width; ++x) {
        std::uint16_t* c = cost + static_cast<std::size_t>(x) * lanes;
        std::fill(c + problem.disparities, c + lanes, static_cast<std::uint16_t>(kSgmPadCost));
    }
}

namespace {

// GCC 12's AVX-512 headers trip its own uninitialised-value warnings (the "undefined"
// pass-through operand of the unmasked intrinsics).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
// One plane row, out[x] = P2 between a[x] and b[x] for x in [begin, end), 8 at a time in
// double: the operations of Penalty::compute in the same order (|a - b| in float, then
// p2 g / (g + step), rounded to nearest even, at least P1), so the same bits; maxpd returns
// its second operand (P1) for a NaN step, as std::max(P1, NaN) does.
DEPTHSIM_TARGET_AVX512 void penalty_row_avx512(const float* a, const float* b, int begin, int end,
                                               const SgmParams& params, std::int16_t* out) {
    const __m512d p2g = _mm512_set1_pd(params.p2 * params.p2_gradient);
    const __m512d g = _mm512_set1_pd(params.p2_gradient);
    const __m512d p1 = _mm512_set1_pd(params.p1);
    int x = begin;
    for (; x + 8 <= end; x += 8) {
        const __m256 step = _mm256_andnot_ps(
            _mm256_set1_ps(-0.0f), _mm256_sub_ps(_mm256_loadu_ps(a + x), _mm256_loadu_ps(b + x)));
        const __m512d q = _mm512_div_pd(p2g, _mm512_add_pd(g, _mm512_cvtps_pd(step)));
        const __m512d r = _mm512_max_pd(
            _mm512_roundscale_pd(q, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC), p1);
        _mm_storeu_si128(reinterpret_cast<__m128i*>(out + x),
                         _mm256_cvtepi32_epi16(_mm512_cvtpd_epi32(r)));
    }
    const Penalty penalty(params);
    for (; x < end; ++x) out[x] = penalty(a[x], b[x]);
}
#pragma GCC diagnostic pop

void penalty_row(const Penalty& penalty, const SgmParams& params, sim::SimdLevel level,
                 const float* a, const float* b, int begin, int end, std::int16_t* out) {
    if (level == sim::SimdLevel::kAvx512) {
        penalty_row_avx512(a, b, begin, end, params, out);
        return;
    }
    for (int x = begin; x < end; ++x) out[x] = penalty(a[x], b[x]);
}

}  // namespace

void PenaltyPlanes::compute(const SgmParams& params, const GreyImage& image, sim::SimdLevel level) {
    const Penalty penalty(params);
    width = image.width;
    height = image.height;
    const std::size_t n = static_cast<std::size_t>(width + 2) * (height + 2);
    for (auto* plane : {&left, &up, &up_left, &up_right}) plane->assign(n, penalty.constant());
    if (!penalty.adaptive()) return;
    sim::parallel_for(
        tbb::blocked_range<int>(0, height, 16), [&](const tbb::blocked_range<int>& rows) {
            for (int y = rows.begin(); y != rows.end(); ++y) {
                auto* l = const_cast<std::int16_t*>(at(left, 0, y));
                auto* u = const_cast<std::int16_t*>(at(up, 0, y));
                auto* ul = const_cast<std::int16_t*>(at(up_left, 0, y));
                auto* ur = const_cast<std::int16_t*>(at(up_right, 0, y));
                const float* row = image.pixels.data() + static_cast<std::size_t>(y) * width;
                penalty_row(penalty, params, level, row, row - 1, 1, width, l);
                if (y == 0) continue;
                const float* above = row - width;
                penalty_row(penalty, params, level, row, above, 0, width, u);
                penalty_row(penalty, params, level, row, above - 1, 1, width, ul);
                penalty_row(penalty, params, level, row, above + 1, 0, width - 1, ur);
            }
        });
}

void PenaltyPlanes::rows_for(int step, int y, const std::int16_t* p2[4]) const {
    if (step > 0) {  // predecessors (x - 1, y), (x - 1, y - 1), (x, y - 1), (x + 1, y - 1)
        p2[0] = at(left, 0, y);
        p2[1] = at(up_left, 0, y);
        p2[2] = at(up, 0, y);
        p2[3] = at(up_right, 0, y);
    } else {  // (x + 1, y), (x + 1, y + 1), (x, y + 1), (x - 1, y + 1): the same pairs seen
              // from the other end
        p2[0] = at(left, 1, y);
        p2[1] = at(up_left, 1, y + 1);
        p2[2] = at(up, 0, y + 1);
        p2[3] = at(up_right, -1, y + 1);
    }
}

void SgmScratch::Buffers::prepare(int w, int h, int lanes_) {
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

SgmScratch::SgmScratch() : m_buffers(std::make_unique<Buffers>()) {}
SgmScratch::~SgmScratch() = default;

}  // namespace depthsim::estimators::stereo
