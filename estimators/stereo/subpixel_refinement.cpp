// Sub-pixel refinement on window costs of the images (see subpixel_refinement.h).
//
// Both images are copied once with their edge columns repeated (so the window's clamped
// columns need no test) and their window means tabulated once per pixel. A pixel's three
// window costs then run over the window rows in chunks of 16 columns, 16 float lanes (one
// AVX-512 register, two AVX2 ones, or a scalar loop, chosen at run time) per chunk, the
// lanes beyond the window's last column left out; the 16 lane sums are added in a fixed
// tree at the end. Every variant does the same IEEE operations per lane in the same order
// (and the library is compiled without FMA contraction, see estimators/CMakeLists.txt), so
// they give the same bits.

#include "estimators/stereo/subpixel_refinement.h"

#include "sim/error.h"
#include "sim/parallel.h"

#include <immintrin.h>
#include <tbb/blocked_range.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace depthsim::estimators::stereo {

namespace {

// Columns per chunk (the lanes).
constexpr int kLanes = 16;

// The image with `pad` copies of its first and last column on each side, rows of
// `stride` = width + 2 pad.
void pad_columns(const GreyImage& image, int pad, std::vector<float>& out) {
    const int w = image.width, stride = w + 2 * pad;
    out.resize(static_cast<std::size_t>(stride) * image.height);
    sim::parallel_for(
        tbb::blocked_range<int>(0, image.height, 16), [&](const tbb::blocked_range<int>& rows) {
            for (int y = rows.begin(); y != rows.end(); ++y) {
                const float* src = image.pixels.data() + static_cast<std::size_t>(y) * w;
                float* dst = out.data() + static_cast<std::size_t>(y) * stride;
                std::fill(dst, dst + pad, src[0]);
                std::copy(src, src + w, dst + pad);
                std::fill(dst + pad + w, dst + stride, src[w - 1]);
            }
        });
}

// The window mean at every pixel (rows clipped to the image, columns clamped), from the
// padded image: per row, fresh column sums over the window rows, then a running sum along
// the row (double; each row on its own, so the bits do not depend on the threads).
void window_means(const std::vector<float>& padded, int width, int height, int pad, int radius,
                  std::vector<float>& out) {
    const int stride = width + 2 * pad;
    out.resize(static_cast<std::size_t>(width) * height);
    sim::parallel_for(
        tbb::blocked_range<int>(0, height, 8), [&](const tbb::blocked_range<int>& rows) {
            std::vector<double> columns(static_cast<std::size_t>(stride));
            for (int y = rows.begin(); y != rows.end(); ++y) {
                const int y0 = std::max(y - radius, 0), y1 = std::min(y + radius, height - 1);
                std::fill(columns.begin(), columns.end(), 0.0);
                for (int j = y0; j <= y1; ++j) {
                    const float* row = padded.data() + static_cast<std::size_t>(j) * stride;
                    for (int x = 0; x < stride; ++x) columns[x] += row[x];
                }
                const double n = (y1 - y0 + 1) * (2.0 * radius + 1);
                // columns[pad + x + i] is column clamp(x + i) for |i| <= radius <= pad.
                double sum = 0.0;
                for (int i = -radius; i <= radius; ++i) sum += columns[pad + i];
                float* mean = out.data() + static_cast<std::size_t>(y) * width;
                for (int x = 0; x < width; ++x) {
                    mean[x] = static_cast<float>(sum / n);
                    sum += columns[pad + x + radius + 1] - columns[pad + x - radius];
                }
            }
        });
}

// One pixel's window sums at the three shifts, reduced over the lanes: sum[s] (|l - r|, |l -
// r - (m_l - m_r)|, (l - r)^2 or the zero-mean product l' r'); for ZNCC also sum_rr[s] =
// sum r'^2 and sum_ll = sum l'^2.
struct PixelSums {
    float sum[3];
    float sum_rr[3];
    float sum_ll;
};

// Where the window of one pixel is: `left` at its top-left column (x - radius, y0), `right`
// at the same place in the right image for shift 0 (column x - radius - (k - 1)); shift s
// reads right - s. `chunks` chunks of 16 columns per row, the last with `last` columns in
// the window (1 .. 16).
struct PixelWindow {
    const float* left;
    const float* right;
    std::size_t stride;
    int rows;
    int chunks;
    int last;
    float mean_l;
    float mean_r[3];
};

// The reference order of the lane sums (16 -> 8 -> 4 -> 2 -> 1): lane i + lane i + h.
inline float lane_sum(float* v) {
    for (int h = kLanes / 2; h >= 1; h /= 2) {
        for (int i = 0; i < h; ++i) v[i] += v[i + h];
    }
    return v[0];
}

template <RefinementCost kCost>
PixelSums sums_scalar(const PixelWindow& win) {
    float sum[3][kLanes] = {}, sum_rr[3][kLanes] = {}, sum_ll[kLanes] = {};
    float offset[3];
    for (int s = 0; s < 3; ++s) offset[s] = win.mean_l - win.mean_r[s];
    for (int j = 0; j < win.rows; ++j) {
        for (int c = 0; c < win.chunks; ++c) {
            const int valid = c + 1 == win.chunks ? win.last : kLanes;
            const float* l = win.left + j * win.stride + c * kLanes;
            for (int s = 0; s < 3; ++s) {
                const float* r = win.right + j * win.stride + c * kLanes - s;
                for (int i = 0; i < valid; ++i) {
                    if constexpr (kCost == RefinementCost::kSad) {
                        sum[s][i] += std::abs(l[i] - r[i]);
                    } else if constexpr (kCost == RefinementCost::kZsad) {
                        sum[s][i] += std::abs((l[i] - r[i]) - offset[s]);
                    } else if constexpr (kCost == RefinementCost::kSsd) {
                        const float e = l[i] - r[i];
                        sum[s][i] += e * e;
                    } else {
                        const float lz = l[i] - win.mean_l, rz = r[i] - win.mean_r[s];
                        sum[s][i] += lz * rz;
                        sum_rr[s][i] += rz * rz;
                    }
                }
            }
            if constexpr (kCost == RefinementCost::kZncc) {
                for (int i = 0; i < valid; ++i) {
                    const float lz = l[i] - win.mean_l;
                    sum_ll[i] += lz * lz;
                }
            }
        }
    }
    PixelSums out{};
    for (int s = 0; s < 3; ++s) {
        out.sum[s] = lane_sum(sum[s]);
        out.sum_rr[s] = lane_sum(sum_rr[s]);
    }
    out.sum_ll = lane_sum(sum_ll);
    return out;
}

DEPTHSIM_TARGET_AVX2 inline float lane_sum_avx2(__m256 lo, __m256 hi) {
    const __m256 v8 = _mm256_add_ps(lo, hi);
    const __m128 v4 = _mm_add_ps(_mm256_castps256_ps128(v8), _mm256_extractf128_ps(v8, 1));
    const __m128 v2 = _mm_add_ps(v4, _mm_movehl_ps(v4, v4));
    const __m128 v1 = _mm_add_ss(v2, _mm_shuffle_ps(v2, v2, 1));
    return _mm_cvtss_f32(v1);
}

// The lanes lo (0 .. 7) and hi (8 .. 15) of a chunk with `valid` lanes in the window: all
// bits set, or zero (AND gives +0, which leaves a sum unchanged, as the scalar's skip).
DEPTHSIM_TARGET_AVX2 inline void lane_masks(int valid, __m256& lo, __m256& hi) {
    const __m256i index = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    lo = _mm256_castsi256_ps(_mm256_cmpgt_epi32(_mm256_set1_epi32(valid), index));
    hi = _mm256_castsi256_ps(_mm256_cmpgt_epi32(_mm256_set1_epi32(valid - 8), index));
}

template <RefinementCost kCost>
DEPTHSIM_TARGET_AVX2 PixelSums sums_avx2(const PixelWindow& win) {
    __m256 sum[3][2], sum_rr[3][2], sum_ll[2], offset[3], mean_r[3];
    const __m256 sign = _mm256_set1_ps(-0.0f), mean_l = _mm256_set1_ps(win.mean_l);
    for (int s = 0; s < 3; ++s) {
        offset[s] = _mm256_set1_ps(win.mean_l - win.mean_r[s]);
        mean_r[s] = _mm256_set1_ps(win.mean_r[s]);
        for (int h = 0; h < 2; ++h) sum[s][h] = sum_rr[s][h] = _mm256_setzero_ps();
    }
    sum_ll[0] = sum_ll[1] = _mm256_setzero_ps();
    __m256 full[2], last[2];
    lane_masks(kLanes, full[0], full[1]);
    lane_masks(win.last, last[0], last[1]);
    for (int j = 0; j < win.rows; ++j) {
        for (int c = 0; c < win.chunks; ++c) {
            const __m256* mask = c + 1 == win.chunks ? last : full;
            const float* l = win.left + j * win.stride + c * kLanes;
            for (int h = 0; h < 2; ++h) {
                const __m256 lv = _mm256_loadu_ps(l + 8 * h);
                for (int s = 0; s < 3; ++s) {
                    const __m256 rv =
                        _mm256_loadu_ps(win.right + j * win.stride + c * kLanes - s + 8 * h);
                    __m256 v;
                    if constexpr (kCost == RefinementCost::kSad) {
                        v = _mm256_andnot_ps(sign, _mm256_sub_ps(lv, rv));
                    } else if constexpr (kCost == RefinementCost::kZsad) {
                        v = _mm256_andnot_ps(sign, _mm256_sub_ps(_mm256_sub_ps(lv, rv), offset[s]));
                    } else if constexpr (kCost == RefinementCost::kSsd) {
                        const __m256 e = _mm256_sub_ps(lv, rv);
                        v = _mm256_mul_ps(e, e);
                    } else {
                        const __m256 lz = _mm256_sub_ps(lv, mean_l),
                                     rz = _mm256_sub_ps(rv, mean_r[s]);
                        v = _mm256_mul_ps(lz, rz);
                        sum_rr[s][h] = _mm256_add_ps(sum_rr[s][h],
                                                     _mm256_and_ps(mask[h], _mm256_mul_ps(rz, rz)));
                    }
                    sum[s][h] = _mm256_add_ps(sum[s][h], _mm256_and_ps(mask[h], v));
                }
                if constexpr (kCost == RefinementCost::kZncc) {
                    const __m256 lz = _mm256_sub_ps(lv, mean_l);
                    sum_ll[h] =
                        _mm256_add_ps(sum_ll[h], _mm256_and_ps(mask[h], _mm256_mul_ps(lz, lz)));
                }
            }
        }
    }
    PixelSums out{};
    for (int s = 0; s < 3; ++s) {
        out.sum[s] = lane_sum_avx2(sum[s][0], sum[s][1]);
        out.sum_rr[s] = lane_sum_avx2(sum_rr[s][0], sum_rr[s][1]);
    }
    out.sum_ll = lane_sum_avx2(sum_ll[0], sum_ll[1]);
    return out;
}

// GCC 12's AVX-512 headers trip its own uninitialised-value warnings (the "undefined"
// pass-through operand of the unmasked intrinsics).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
DEPTHSIM_TARGET_AVX512 inline float lane_sum_avx512(__m512 v) {
    return lane_sum_avx2(_mm512_castps512_ps256(v),
                         _mm256_castpd_ps(_mm512_extractf64x4_pd(_mm512_castps_pd(v), 1)));
}

template <RefinementCost kCost>
DEPTHSIM_TARGET_AVX512 PixelSums sums_avx512(const PixelWindow& win) {
    __m512 sum[3], sum_rr[3], offset[3], mean_r[3];
    __m512 sum_ll = _mm512_setzero_ps();
    const __m512 mean_l = _mm512_set1_ps(win.mean_l);
    for (int s = 0; s < 3; ++s) {
        offset[s] = _mm512_set1_ps(win.mean_l - win.mean_r[s]);
        mean_r[s] = _mm512_set1_ps(win.mean_r[s]);
        sum[s] = sum_rr[s] = _mm512_setzero_ps();
    }
    const auto last = static_cast<__mmask16>((1u << win.last) - 1u);
    for (int j = 0; j < win.rows; ++j) {
        for (int c = 0; c < win.chunks; ++c) {
            const __mmask16 m = c + 1 == win.chunks ? last : static_cast<__mmask16>(0xFFFF);
            const float* l = win.left + j * win.stride + c * kLanes;
            const __m512 lv = _mm512_loadu_ps(l);
            // The three shifts read right columns q - 2 .. q + 15 (q: lane 0 at shift 0): one
            // load from q - 2, and a second only if the chunk's lanes reach past q + 13; the
            // shifted lanes come from valignd (lane i of shift s is column q - s + i).
            const float* q = win.right + j * win.stride + c * kLanes;
            const __m512 r0 = _mm512_loadu_ps(q - 2);
            const bool next = c + 1 < win.chunks || win.last > kLanes - 2;
            const __m512i r1 = _mm512_castps_si512(next ? _mm512_loadu_ps(q + kLanes - 2) : r0);
            const __m512i r0i = _mm512_castps_si512(r0);
            const __m512 shifted[3] = {_mm512_castsi512_ps(_mm512_alignr_epi32(r1, r0i, 2)),
                                       _mm512_castsi512_ps(_mm512_alignr_epi32(r1, r0i, 1)), r0};
            for (int s = 0; s < 3; ++s) {
                const __m512 rv = shifted[s];
                __m512 v;
                if constexpr (kCost == RefinementCost::kSad) {
                    v = _mm512_abs_ps(_mm512_sub_ps(lv, rv));
                } else if constexpr (kCost == RefinementCost::kZsad) {
                    v = _mm512_abs_ps(_mm512_sub_ps(_mm512_sub_ps(lv, rv), offset[s]));
                } else if constexpr (kCost == RefinementCost::kSsd) {
                    const __m512 e = _mm512_sub_ps(lv, rv);
                    v = _mm512_mul_ps(e, e);
                } else {
                    const __m512 lz = _mm512_sub_ps(lv, mean_l), rz = _mm512_sub_ps(rv, mean_r[s]);
                    v = _mm512_mul_ps(lz, rz);
                    sum_rr[s] = _mm512_mask_add_ps(sum_rr[s], m, sum_rr[s], _mm512_mul_ps(rz, rz));
                }
                sum[s] = _mm512_mask_add_ps(sum[s], m, sum[s], v);
            }
            if constexpr (kCost == RefinementCost::kZncc) {
                const __m512 lz = _mm512_sub_ps(lv, mean_l);
                sum_ll = _mm512_mask_add_ps(sum_ll, m, sum_ll, _mm512_mul_ps(lz, lz));
            }
        }
    }
    PixelSums out{};
    for (int s = 0; s < 3; ++s) {
        out.sum[s] = lane_sum_avx512(sum[s]);
        out.sum_rr[s] = lane_sum_avx512(sum_rr[s]);
    }
    out.sum_ll = lane_sum_avx512(sum_ll);
    return out;
}
#pragma GCC diagnostic pop

template <RefinementCost kCost>
using SumsFn = PixelSums (*)(const PixelWindow&);

template <RefinementCost kCost>
SumsFn<kCost> sums_of(sim::SimdLevel level) {
    switch (level) {
        case sim::SimdLevel::kAvx512:
            return sums_avx512<kCost>;
        case sim::SimdLevel::kAvx2:
            return sums_avx2<kCost>;
        case sim::SimdLevel::kScalar:
            break;
    }
    return sums_scalar<kCost>;
}

// One row of the refinement: every finite disparity of row y refined in place.
struct RowJob {
    const float* left;    // padded left, pixel (0, 0) of the image
    const float* right;   // padded right, likewise
    std::size_t stride;   // of the padded images
    const float* mean_l;  // row y of the left window means
    const float* mean_r;  // row y of the right window means
    int width;
    int y0, rows;        // the window rows (clipped)
    int radius, chunks;  // window = 2 radius + 1 columns in `chunks` chunks of 16
};

template <RefinementCost kCost>
void refine_row(const RowJob& job, float* disparity, Subpixel fit, SumsFn<kCost> sums) {
    constexpr bool kZeroMean = kCost == RefinementCost::kZsad || kCost == RefinementCost::kZncc;
    const int window = 2 * job.radius + 1;
    PixelWindow win{};
    win.stride = job.stride;
    win.rows = job.rows;
    win.chunks = job.chunks;
    win.last = window - kLanes * (job.chunks - 1);
    const std::size_t top = static_cast<std::size_t>(job.y0) * job.stride;
    for (int x = 0; x < job.width; ++x) {
        float& d = disparity[x];
        if (!std::isfinite(d)) continue;
        const int k = static_cast<int>(std::lround(d));
        if (k < 1 || x - k - 1 < 0) continue;
        // Shift s = 0, 1, 2 compares left column x + i with right column x + i - (k - 1 + s).
        win.left = job.left + top + (x - job.radius);
        win.right = job.right + top + (x - job.radius - (k - 1));
        win.mean_l = kZeroMean ? job.mean_l[x] : 0.0f;
        for (int s = 0; s < 3; ++s) win.mean_r[s] = kZeroMean ? job.mean_r[x - (k - 1 + s)] : 0.0f;
        const PixelSums p = sums(win);
        double cost[3];
        for (int s = 0; s < 3; ++s) {
            if constexpr (kCost == RefinementCost::kZncc) {
                const double den = std::sqrt(static_cast<double>(p.sum_ll) * p.sum_rr[s]);
                cost[s] =
                    den > 0.0 ? 1.0 - p.sum[s] / den : 1.0;  // 0 (same up to gain, offset) .. 2
            } else {
                cost[s] = p.sum[s];
            }
        }
        d = static_cast<float>(k + subpixel_offset(cost[0], cost[1], cost[2], fit));
    }
}

template <RefinementCost kCost>
void refine_rows(const RowJob& job, float* disparity, Subpixel fit, sim::SimdLevel level) {
    refine_row<kCost>(job, disparity, fit, sums_of<kCost>(level));
}

}  // namespace

void RefinementPlan::prepare(const GreyImage& left, const GreyImage& right, int window,
                             RefinementCost cost, Subpixel fit, RefinementScratch& scratch,
                             sim::SimdLevel level) {
    sim::require_simd_level(level);
    DS_CHECK(
        window >= 1 && window % 2 == 1 && left.width == right.width && left.height == right.height,
        "window {} images {}x{} {}x{}", window, left.width, left.height, right.width, right.height);
    m_scratch = &scratch;
    m_cost = cost;
    m_fit = fit;
    m_level = level;
    m_width = left.width;
    m_height = left.height;
    m_radius = window / 2;
    FixedPointRange range;
    m_fixed = (cost == RefinementCost::kSad || cost == RefinementCost::kZsad) &&
              fixed_point_applies(left, right, range, level);
    if (m_fixed) {
        m_fixed_plan = prepare_fixed_point(
            left, right, range, window, cost == RefinementCost::kZsad, fit, scratch.fixed, level);
        return;
    }
    m_chunks = (window + kLanes - 1) / kLanes;
    // The chunks read columns x - radius - (k + 1) >= -radius (refined pixels have x - k - 1
    // >= 0) to x - radius + 16 chunks - 1 of both images, the running means up to w + radius.
    m_pad = m_radius + kLanes * m_chunks;
    pad_columns(left, m_pad, scratch.left);
    pad_columns(right, m_pad, scratch.right);
    if (cost == RefinementCost::kZsad || cost == RefinementCost::kZncc) {
        window_means(scratch.left, m_width, m_height, m_pad, m_radius, scratch.mean_left);
        window_means(scratch.right, m_width, m_height, m_pad, m_radius, scratch.mean_right);
    }
}

void RefinementPlan::refine_row(int y, float* disparity) const {
    if (m_fixed) {
        refine_fixed_point_row(m_fixed_plan, y, disparity);
        return;
    }
    const bool zero_mean = m_cost == RefinementCost::kZsad || m_cost == RefinementCost::kZncc;
    const int y0 = std::max(y - m_radius, 0), y1 = std::min(y + m_radius, m_height - 1);
    const std::size_t i0 = static_cast<std::size_t>(y) * m_width;
    const RefinementScratch& b = *m_scratch;
    const RowJob job{b.left.data() + m_pad,
                     b.right.data() + m_pad,
                     static_cast<std::size_t>(m_width) + 2 * m_pad,
                     zero_mean ? b.mean_left.data() + i0 : nullptr,
                     zero_mean ? b.mean_right.data() + i0 : nullptr,
                     m_width,
                     y0,
                     y1 - y0 + 1,
                     m_radius,
                     m_chunks};
    switch (m_cost) {
        case RefinementCost::kSad:
            refine_rows<RefinementCost::kSad>(job, disparity, m_fit, m_level);
            break;
        case RefinementCost::kSsd:
            refine_rows<RefinementCost::kSsd>(job, disparity, m_fit, m_level);
            break;
        case RefinementCost::kZsad:
            refine_rows<RefinementCost::kZsad>(job, disparity, m_fit, m_level);
            break;
        case RefinementCost::kZncc:
            refine_rows<RefinementCost::kZncc>(job, disparity, m_fit, m_level);
            break;
    }
}

void refine_on_images(std::vector<float>& disparity, const GreyImage& left, const GreyImage& right,
                      int window, RefinementCost cost, Subpixel fit, sim::SimdLevel level,
                      RefinementScratch* scratch) {
    RefinementScratch local;
    RefinementPlan plan;
    plan.prepare(left, right, window, cost, fit, scratch != nullptr ? *scratch : local, level);
    const int w = left.width;
    sim::parallel_for(
        tbb::blocked_range<int>(0, left.height, 8), [&](const tbb::blocked_range<int>& rows) {
            for (int y = rows.begin(); y != rows.end(); ++y) {
                plan.refine_row(y, disparity.data() + static_cast<std::size_t>(y) * w);
            }
        });
}

std::string to_string(RefinementCost cost) {
    switch (cost) {
        case RefinementCost::kSad:
            return "sad";
        case RefinementCost::kSsd:
            return "ssd";
        case RefinementCost::kZsad:
            return "zsad";
        case RefinementCost::kZncc:
            return "zncc";
    }
    return "?";
}

}  // namespace depthsim::estimators::stereo
