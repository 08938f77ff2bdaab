// The fixed-point SAD / ZSAD refinement (see refinement_fixed_point.h).
//
// A pixel's three window costs run over the window rows in chunks of 16 columns, one int16
// lane per column: e = |l - r - offset| (no overflow, by the range check), widened and
// summed in pairs by pmaddwd against a 0/1 lane mask (which also drops the lanes beyond
// the window). Integer sums do not depend on their order, so the AVX2 and scalar loops and
// any thread count give the same bits.

#include "estimators/stereo/refinement_fixed_point.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <immintrin.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace depthsim::estimators::stereo {

namespace {

constexpr int kLanes = 16;

// The image in sixteenths (on a fixed grid: an offset of whole sixteenths between the views
// moves every value by exactly that), with `pad` copies of its edge columns on each side
// (rows of width + 2 pad).
void quantise_padded(const GreyImage& image, int pad, std::vector<std::int16_t>& out) {
    const int w = image.width, stride = w + 2 * pad;
    out.resize(static_cast<std::size_t>(stride) * image.height);
    tbb::parallel_for(tbb::blocked_range<int>(0, image.height, 16), [&](const tbb::blocked_range<int>& rows) {
        for (int y = rows.begin(); y != rows.end(); ++y) {
            const float* src = image.pixels.data() + static_cast<std::size_t>(y) * w;
            std::int16_t* dst = out.data() + static_cast<std::size_t>(y) * stride + pad;
            for (int x = 0; x < w; ++x) {
                const double units = static_cast<double>(src[x]) * kFixedPointScale;
                dst[x] = static_cast<std::int16_t>(std::lrint(units));  // ties to even
            }
            std::fill(dst - pad, dst, dst[0]);
            std::fill(dst + w, dst + w + pad, dst[w - 1]);
        }
    });
}

// The window sum at every pixel (rows clipped to the image, columns clamped): column sums
// slid down each block of rows, then a running sum along each row. Exact integers.
void window_sums(const std::vector<std::int16_t>& padded, int width, int height, int pad,
                 int radius, std::vector<std::int32_t>& out) {
    const int stride = width + 2 * pad;
    out.resize(static_cast<std::size_t>(width) * height);
    tbb::parallel_for(tbb::blocked_range<int>(0, height, 16), [&](const tbb::blocked_range<int>& rows) {
        std::vector<std::int32_t> columns(static_cast<std::size_t>(stride), 0);
        int top = 0, bottom = -1;  // the rows summed in `columns`
        for (int y = rows.begin(); y != rows.end(); ++y) {
            const int y0 = std::max(y - radius, 0), y1 = std::min(y + radius, height - 1);
            if (y0 > bottom || y1 < top) {  // the first row of the block: start afresh
                std::fill(columns.begin(), columns.end(), 0);
                top = y0;
                bottom = y0 - 1;
            }
            for (; bottom < y1; ++bottom) {
                const std::int16_t* row = padded.data() + static_cast<std::size_t>(bottom + 1) * stride;
                for (int x = 0; x < stride; ++x) columns[x] += row[x];
            }
            for (; top < y0; ++top) {
                const std::int16_t* row = padded.data() + static_cast<std::size_t>(top) * stride;
                for (int x = 0; x < stride; ++x) columns[x] -= row[x];
            }
            std::int32_t sum = 0;
            for (int i = -radius; i <= radius; ++i) sum += columns[pad + i];
            std::int32_t* dst = out.data() + static_cast<std::size_t>(y) * width;
            for (int x = 0; x < width; ++x) {
                dst[x] = sum;
                sum += columns[pad + x + radius + 1] - columns[pad + x - radius];
            }
        }
    });
}

// (sum_l - sum_r) / n rounded to the nearest integer (ties to even, as cvtsd2si in the
// default rounding mode and std::lrint): the zero-mean offset in units. A double product
// with 1 / n (exact integers below 2^31 times one rounded reciprocal) instead of a 64-bit
// division per shift.
inline std::int16_t offset_units(std::int32_t sum_l, std::int32_t sum_r, double inverse_n) {
    return static_cast<std::int16_t>(std::lrint((static_cast<double>(sum_l) - sum_r) * inverse_n));
}

// One row of the refinement.
struct FixedRow {
    const std::int16_t* left;   // padded left, pixel (0, 0) of the image
    const std::int16_t* right;  // padded right, likewise
    std::size_t stride;
    const std::int32_t* sum_l;  // row y of the window sums (zero mean only)
    const std::int32_t* sum_r;
    int width;
    int y0, rows;        // the window rows (clipped)
    int radius, chunks;  // window = 2 radius + 1 columns in `chunks` chunks of 16
    double inverse_n;    // 1 / (rows * window)
    int flush;           // rows whose |l - r - offset| sum fits an int16 lane
    bool zero_mean;
    Subpixel fit;
};

// What a pixel's window needs: where it starts, the offsets of the three shifts; false if
// the pixel is not refined.
struct PixelSetup {
    int k;
    std::size_t left;   // offset of the window's top-left column in the left image
    std::size_t right;  // likewise in the right image at shift 0
    std::int16_t offset[3];
};

inline bool setup_pixel(const FixedRow& r, int x, float d, PixelSetup& p) {
    if (!std::isfinite(d)) return false;
    // round(d), halves away from zero for d >= 0 (exact in double); d < 0 is not refined.
    p.k = static_cast<int>(std::floor(static_cast<double>(d) + 0.5));
    if (p.k < 1 || x - p.k - 1 < 0) return false;
    const std::size_t top = static_cast<std::size_t>(r.y0) * r.stride;
    p.left = top + (x - r.radius);
    p.right = top + (x - r.radius - (p.k - 1));
    for (int s = 0; s < 3; ++s) {
        p.offset[s] = r.zero_mean ? offset_units(r.sum_l[x], r.sum_r[x - (p.k - 1 + s)], r.inverse_n) : 0;
    }
    return true;
}

inline float fitted(const PixelSetup& p, const std::int64_t cost[3], Subpixel fit) {
    return static_cast<float>(p.k + subpixel_offset(static_cast<double>(cost[0]),
                                                    static_cast<double>(cost[1]),
                                                    static_cast<double>(cost[2]), fit));
}

void refine_row_scalar(const FixedRow& r, float* disparity) {
    const int window = 2 * r.radius + 1;
    for (int x = 0; x < r.width; ++x) {
        PixelSetup p;
        if (!setup_pixel(r, x, disparity[x], p)) continue;
        std::int64_t cost[3] = {0, 0, 0};
        for (int j = 0; j < r.rows; ++j) {
            const std::int16_t* l = r.left + p.left + j * r.stride;
            const std::int16_t* q = r.right + p.right + j * r.stride;
            for (int i = 0; i < window; ++i) {
                for (int s = 0; s < 3; ++s) cost[s] += std::abs(l[i] - q[i - s] - p.offset[s]);
            }
        }
        disparity[x] = fitted(p, cost, r.fit);
    }
}

__attribute__((target("avx2"))) inline std::int64_t lane_sum_avx2(__m256i v) {
    alignas(32) std::int32_t lanes[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(lanes), v);
    std::int64_t sum = 0;
    for (const std::int32_t lane : lanes) sum += lane;
    return sum;
}

__attribute__((target("avx2"))) void refine_row_avx2(const FixedRow& r, float* disparity) {
    const int window = 2 * r.radius + 1;
    const int last = window - kLanes * (r.chunks - 1);
    const __m256i index = _mm256_setr_epi16(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
    const __m256i one = _mm256_set1_epi16(1);
    const __m256i full = one;
    const __m256i partial = _mm256_and_si256(_mm256_cmpgt_epi16(_mm256_set1_epi16(static_cast<short>(last)), index), one);
    for (int x = 0; x < r.width; ++x) {
        PixelSetup p;
        if (!setup_pixel(r, x, disparity[x], p)) continue;
        __m256i offset[3], sum[3];
        for (int s = 0; s < 3; ++s) {
            offset[s] = _mm256_set1_epi16(p.offset[s]);
            sum[s] = _mm256_setzero_si256();
        }
        for (int c = 0; c < r.chunks; ++c) {
            const __m256i mask = c + 1 == r.chunks ? partial : full;
            // Up to `flush` rows summed in int16 lanes (no overflow, see FixedRow), then
            // widened and masked by pmaddwd.
            for (int j0 = 0; j0 < r.rows; j0 += r.flush) {
                __m256i part[3] = {_mm256_setzero_si256(), _mm256_setzero_si256(), _mm256_setzero_si256()};
                const int j1 = std::min(j0 + r.flush, r.rows);
                for (int j = j0; j < j1; ++j) {
                    const std::int16_t* l = r.left + p.left + j * r.stride + c * kLanes;
                    const std::int16_t* q = r.right + p.right + j * r.stride + c * kLanes;
                    const __m256i lv = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(l));
                    for (int s = 0; s < 3; ++s) {
                        const __m256i rv = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(q - s));
                        const __m256i e = _mm256_abs_epi16(_mm256_sub_epi16(_mm256_sub_epi16(lv, rv), offset[s]));
                        part[s] = _mm256_add_epi16(part[s], e);
                    }
                }
                for (int s = 0; s < 3; ++s) sum[s] = _mm256_add_epi32(sum[s], _mm256_madd_epi16(part[s], mask));
            }
        }
        const std::int64_t cost[3] = {lane_sum_avx2(sum[0]), lane_sum_avx2(sum[1]), lane_sum_avx2(sum[2])};
        disparity[x] = fitted(p, cost, r.fit);
    }
}

}  // namespace

bool fixed_point_applies(const GreyImage& left, const GreyImage& right, FixedPointRange& range) {
    float lo = INFINITY, hi = -INFINITY;
    for (const GreyImage* image : {&left, &right}) {
        for (const float v : image->pixels) {
            if (!std::isfinite(v)) return false;
            lo = std::min(lo, v);
            hi = std::max(hi, v);
        }
    }
    range = {lo, hi};
    return hi - lo <= kFixedPointRange && lo >= -kFixedPointLimit && hi <= kFixedPointLimit;
}

FixedPointPlan prepare_fixed_point(const GreyImage& left, const GreyImage& right,
                                   const FixedPointRange& range, int window, bool zero_mean,
                                   Subpixel fit, FixedPointScratch& scratch, SimdLevel level) {
    FixedPointPlan plan;
    plan.scratch = &scratch;
    plan.width = left.width;
    plan.height = left.height;
    plan.radius = window / 2;
    plan.chunks = (window + kLanes - 1) / kLanes;
    // The chunks read columns x - radius - (k + 1) >= -radius (refined pixels have x - k - 1
    // >= 0) to x - radius + 16 chunks - 1 of both images, the running sums up to w + radius.
    plan.pad = plan.radius + kLanes * plan.chunks;
    plan.zero_mean = zero_mean;
    plan.fit = fit;
    plan.level = level;
    quantise_padded(left, plan.pad, scratch.left);
    quantise_padded(right, plan.pad, scratch.right);
    if (zero_mean) {
        window_sums(scratch.left, plan.width, plan.height, plan.pad, plan.radius, scratch.sum_left);
        window_sums(scratch.right, plan.width, plan.height, plan.pad, plan.radius, scratch.sum_right);
    }
    // Every |l - r - offset| <= 2 * span units (|offset| <= span, the mean difference).
    const int span = static_cast<int>(std::ceil((range.maximum - range.minimum) * kFixedPointScale)) + 1;
    plan.flush = std::max(1, 32767 / std::max(1, 2 * span));
    return plan;
}

void refine_fixed_point_row(const FixedPointPlan& plan, int y, float* disparity) {
    const FixedPointScratch& scratch = *plan.scratch;
    const int w = plan.width, h = plan.height, radius = plan.radius;
    const int y0 = std::max(y - radius, 0), y1 = std::min(y + radius, h - 1);
    const std::size_t i0 = static_cast<std::size_t>(y) * w;
    const FixedRow row{scratch.left.data() + plan.pad,
                       scratch.right.data() + plan.pad,
                       static_cast<std::size_t>(w) + 2 * plan.pad,
                       plan.zero_mean ? scratch.sum_left.data() + i0 : nullptr,
                       plan.zero_mean ? scratch.sum_right.data() + i0 : nullptr,
                       w,
                       y0,
                       y1 - y0 + 1,
                       radius,
                       plan.chunks,
                       1.0 / ((y1 - y0 + 1) * (2.0 * radius + 1)),
                       plan.flush,
                       plan.zero_mean,
                       plan.fit};
    if (plan.level == SimdLevel::kScalar) {
        refine_row_scalar(row, disparity);
    } else {
        refine_row_avx2(row, disparity);
    }
}

}  // namespace depthsim::estimators::stereo
