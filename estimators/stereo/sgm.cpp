// Semi-global matching, 8 paths in two sweeps (see sgm.h).
//
// Each path cost vector is stored with one sentinel on each side (index 0 and D + 1, set to
// kSentinel), so the d - 1 and d + 1 neighbours need no branch and the loop over d vectorises
// into 16-bit SIMD (SSE2 on the x86-64 baseline: pminsw, paddw).

#include "estimators/stereo/sgm.h"

#include "sim/error.h"
#include "sim/parallel.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace depthsim::estimators::stereo {

namespace {

// Larger than any path cost (<= kMaxSgmCostPlusP2), and sentinel + P1 fits int16.
constexpr std::int16_t kSentinel = 16383;

// L_r(p, .) from L_r(p - r, .) (`prev`, with sentinels, minimum `prev_min`) into `out` (with
// sentinels); adds it to `sum`; returns min_d L_r(p, d).
inline std::int16_t path_step(const std::int16_t* __restrict prev, std::int16_t prev_min,
                              const std::uint16_t* __restrict cost, std::int16_t* __restrict out,
                              std::uint16_t* __restrict sum, int nd, std::int16_t p1,
                              std::int16_t p2) {
    const auto jump = static_cast<std::int16_t>(prev_min + p2);
    std::int16_t best = kSentinel;
    for (int d = 0; d < nd; ++d) {
        const std::int16_t side = static_cast<std::int16_t>(std::min(prev[d], prev[d + 2]) + p1);
        const std::int16_t m = std::min(std::min(prev[d + 1], side), jump);
        const auto v = static_cast<std::int16_t>(cost[d] + m - prev_min);
        out[d + 1] = v;
        best = std::min(best, v);
        sum[d] = static_cast<std::uint16_t>(sum[d] + v);
    }
    return best;
}

class Sweep {
  public:
    Sweep(const CostVolume16& cost, const GreyImage& left, const SgmParams& params, int step)
        : m_cost(cost),
          m_left(left),
          m_params(params),
          m_step(step),
          m_nd(cost.disparities),
          m_stride(cost.disparities + 2) {}

    // The 4 directions whose predecessors lie on the previous row (in sweep order) or to the
    // left (right, for the backward sweep), summed into `sum`.
    void run(CostVolume16& sum) const {
        const int w = m_cost.width, h = m_cost.height;
        // Row buffers for the 3 row directions (diagonal behind, straight, diagonal ahead),
        // with one spare pixel on each side that stays all zero: a path entering the image
        // starts with L_r = C (prev = 0, min 0).
        const std::size_t row_size = static_cast<std::size_t>(w + 2) * m_stride;
        std::vector<std::int16_t> prev_rows(3 * row_size, 0), cur_rows(3 * row_size, 0);
        std::vector<std::int16_t> prev_min(3 * (w + 2), 0), cur_min(3 * (w + 2), 0);
        std::vector<std::int16_t> horiz_prev(m_stride, 0), horiz_cur(m_stride, 0);
        const std::vector<std::int16_t> zero(m_stride, 0);
        set_sentinels(prev_rows);
        set_sentinels(cur_rows);
        set_sentinels(horiz_prev);
        set_sentinels(horiz_cur);
        const int y0 = m_step > 0 ? 0 : h - 1;
        const int x0 = m_step > 0 ? 0 : w - 1;
        for (int iy = 0; iy < h; ++iy) {
            const int y = y0 + m_step * iy;
            std::int16_t horiz_min = 0;
            for (int ix = 0; ix < w; ++ix) {
                const int x = x0 + m_step * ix;
                const std::uint16_t* c = m_cost.at(x, y);
                std::uint16_t* s = sum.at(x, y);
                const std::int16_t p1 = static_cast<std::int16_t>(m_params.p1);
                // Along the row: predecessor (x - step, y).
                const bool has_x = ix > 0;
                const std::int16_t* hp = has_x ? horiz_prev.data() : zero.data();
                horiz_min = path_step(hp, has_x ? horiz_min : 0, c, horiz_cur.data(), s, m_nd, p1,
                                      penalty(x, y, x - m_step, y, has_x));
                std::swap(horiz_prev, horiz_cur);
                // From the previous row: predecessors (x - step k, y - step), k = 1, 0, -1.
                for (int k = 0; k < 3; ++k) {
                    const int px = x - m_step * (1 - k);
                    const bool has = iy > 0 && px >= 0 && px < w;
                    const std::size_t slot = static_cast<std::size_t>(k) * (w + 2);
                    const std::int16_t* pp = prev_rows.data() + k * row_size +
                                             static_cast<std::size_t>(px + 1) * m_stride;
                    const std::int16_t pm = has ? prev_min[slot + px + 1] : 0;
                    std::int16_t* out =
                        cur_rows.data() + k * row_size + static_cast<std::size_t>(x + 1) * m_stride;
                    cur_min[slot + x + 1] = path_step(has ? pp : zero.data(), pm, c, out, s, m_nd,
                                                      p1, penalty(x, y, px, y - m_step, has));
                }
            }
            std::swap(prev_rows, cur_rows);
            std::swap(prev_min, cur_min);
        }
    }

  private:
    void set_sentinels(std::vector<std::int16_t>& buffer) const {
        for (std::size_t i = 0; i < buffer.size(); i += m_stride) {
            buffer[i] = kSentinel;
            buffer[i + m_stride - 1] = kSentinel;
        }
    }

    // P2 for the step from (qx, qy) to (x, y).
    std::int16_t penalty(int x, int y, int qx, int qy, bool has) const {
        if (m_params.p2_gradient <= 0.0 || !has) return static_cast<std::int16_t>(m_params.p2);
        const double g = m_params.p2_gradient;
        const double step = std::abs(m_left.at(x, y) - m_left.at(qx, qy));
        const double p2 = std::nearbyint(m_params.p2 * g / (g + step));
        return static_cast<std::int16_t>(std::max<double>(m_params.p1, p2));
    }

    const CostVolume16& m_cost;
    const GreyImage& m_left;
    const SgmParams& m_params;
    int m_step;
    int m_nd;
    int m_stride;
};

}  // namespace

CostVolume16 sgm_aggregate(const CostVolume16& cost, const GreyImage& left,
                           const SgmParams& params) {
    const std::uint16_t max_cost =
        cost.data.empty() ? 0 : *std::max_element(cost.data.begin(), cost.data.end());
    DS_CHECK(params.p1 >= 0 && params.p1 <= params.p2 && max_cost + params.p2 <= kMaxSgmCostPlusP2,
             "P1 {} P2 {} max cost {}", params.p1, params.p2, max_cost);
    CostVolume16 forward(cost.width, cost.height, cost.disparities);
    CostVolume16 backward(cost.width, cost.height, cost.disparities);
    sim::parallel_invoke([&] { Sweep(cost, left, params, 1).run(forward); },
                         [&] { Sweep(cost, left, params, -1).run(backward); });
    for (std::size_t i = 0; i < forward.data.size(); ++i) {
        forward.data[i] = static_cast<std::uint16_t>(forward.data[i] + backward.data[i]);
    }
    return forward;
}

}  // namespace depthsim::estimators::stereo
