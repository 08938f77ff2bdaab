// The fixed-point SAD / ZSAD refinement (see refinement_fixed_point.h).
//
// AVX2: a pixel's three window costs run over the window rows in chunks of 16 columns, one
// int16 lane per column: e = |l - r - offset| (no overflow, by the range check), widened and
// summed in pairs by pmaddwd against a 0/1 lane mask (which also drops the lanes beyond
// the window). AVX-512: 32 pixels, one per lane (refine_row_avx512). Integer sums do not
// depend on their order, so the AVX-512, AVX2 and scalar loops and any thread count give the
// same bits.

#include "estimators/stereo/refinement_fixed_point.h"

#include "estimators/stereo/simd_subpixel.h"
#include "sim/parallel.h"

#include <immintrin.h>
#include <tbb/blocked_range.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdlib>
#include <limits>

namespace depthsim::estimators::stereo {

namespace {

constexpr int kLanes = 16;

// The image in sixteenths (on a fixed grid: an offset of whole sixteenths between the views
// moves every value by exactly that), with `pad` copies of its edge columns on each side
// (rows of width + 2 pad).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
// Pixels [0, end) of a row in sixteenths, 16 at a time with AVX-512 (the same double product
// and rounding to nearest as the scalar loop); returns where the scalar loop goes on.
DEPTHSIM_TARGET_AVX512 int quantise_avx512(const float* src, int end, std::int16_t* dst) {
    const __m512d scale = _mm512_set1_pd(kFixedPointScale);
    int x = 0;
    for (; x + 16 <= end; x += 16) {
        const __m512 v = _mm512_loadu_ps(src + x);
        const __m256i low =
            _mm512_cvtpd_epi32(_mm512_mul_pd(_mm512_cvtps_pd(_mm512_castps512_ps256(v)), scale));
        const __m256i high = _mm512_cvtpd_epi32(_mm512_mul_pd(
            _mm512_cvtps_pd(_mm256_castpd_ps(_mm512_extractf64x4_pd(_mm512_castps_pd(v), 1))),
            scale));
        _mm256_storeu_si256(
            reinterpret_cast<__m256i*>(dst + x),
            _mm512_cvtepi32_epi16(_mm512_inserti64x4(_mm512_castsi256_si512(low), high, 1)));
    }
    return x;
}

// Whether all of `v` is finite, and its minimum and maximum (of the finite values), 16 at a
// time with AVX-512.
DEPTHSIM_TARGET_AVX512 bool finite_range_avx512(const std::vector<float>& v, float& lo, float& hi) {
    const std::size_t n = v.size();
    __m512 mn = _mm512_set1_ps(INFINITY), mx = _mm512_set1_ps(-INFINITY);
    __mmask16 finite = 0xffff;
    std::size_t i = 0;
    for (; i + 16 <= n; i += 16) {
        const __m512 x = _mm512_loadu_ps(v.data() + i);
        finite &= _mm512_cmp_ps_mask(_mm512_abs_ps(x), _mm512_set1_ps(INFINITY), _CMP_LT_OQ);
        mn = _mm512_min_ps(mn, x);
        mx = _mm512_max_ps(mx, x);
    }
    lo = std::min(lo, _mm512_reduce_min_ps(mn));
    hi = std::max(hi, _mm512_reduce_max_ps(mx));
    bool ok = finite == 0xffff;
    for (; i < n; ++i) {
        ok = ok && std::isfinite(v[i]);
        lo = std::min(lo, v[i]);
        hi = std::max(hi, v[i]);
    }
    return ok;
}
#pragma GCC diagnostic pop

// `avx512`: 16 pixels at a time (sim::SimdLevel::kAvx512), else the scalar loop; the same
// values.
void quantise_padded(const GreyImage& image, int pad, bool avx512, std::vector<std::int16_t>& out) {
    const int w = image.width, stride = w + 2 * pad;
    out.resize(static_cast<std::size_t>(stride) * image.height);
    sim::parallel_for(
        tbb::blocked_range<int>(0, image.height, 16), [&](const tbb::blocked_range<int>& rows) {
            for (int y = rows.begin(); y != rows.end(); ++y) {
                const float* src = image.pixels.data() + static_cast<std::size_t>(y) * w;
                std::int16_t* dst = out.data() + static_cast<std::size_t>(y) * stride + pad;
                for (int x = avx512 ? quantise_avx512(src, w, dst) : 0; x < w; ++x) {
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
    sim::parallel_for(
        tbb::blocked_range<int>(0, height, 16), [&](const tbb::blocked_range<int>& rows) {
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
                    const std::int16_t* row =
                        padded.data() + static_cast<std::size_t>(bottom + 1) * stride;
                    for (int x = 0; x < stride; ++x) columns[x] += row[x];
                }
                for (; top < y0; ++top) {
                    const std::int16_t* row =
                        padded.data() + static_cast<std::size_t>(top) * stride;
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
    int flush_lanes;     // terms whose sum fits a uint16 lane (the AVX-512 loop)
    bool zero_mean;
    Subpixel fit;
};

// What a pixel's window needs: where it starts, the offsets of the three shifts; false if
// the pixel is not refined.
struct PixelSetup {
    int k;
    // Signed: the window's left column lies in the padding, before pixel (0, 0), at the left
    // edge (an unsigned offset wrapped there, and the pointer sum overflowed: UBSan).
    std::ptrdiff_t left;   // offset of the window's top-left column in the left image
    std::ptrdiff_t right;  // likewise in the right image at shift 0
    std::int16_t offset[3];
};

inline bool setup_pixel(const FixedRow& r, int x, float d, PixelSetup& p) {
    if (!std::isfinite(d)) return false;
    // round(d), halves away from zero for d >= 0 (exact in double); d < 0 is not refined.
    p.k = static_cast<int>(std::floor(static_cast<double>(d) + 0.5));
    if (p.k < 1 || x - p.k - 1 < 0) return false;
    const std::ptrdiff_t top = std::ptrdiff_t{r.y0} * static_cast<std::ptrdiff_t>(r.stride);
    p.left = top + (x - r.radius);
    p.right = top + (x - r.radius - (p.k - 1));
    for (int s = 0; s < 3; ++s) {
        p.offset[s] =
            r.zero_mean ? offset_units(r.sum_l[x], r.sum_r[x - (p.k - 1 + s)], r.inverse_n) : 0;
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

DEPTHSIM_TARGET_AVX2 inline std::int64_t lane_sum_avx2(__m256i v) {
    alignas(32) std::int32_t lanes[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(lanes), v);
    std::int64_t sum = 0;
    for (const std::int32_t lane : lanes) sum += lane;
    return sum;
}

// One pixel's three window costs, 16 columns of a window row at a time.
DEPTHSIM_TARGET_AVX2 inline void pixel_costs_avx2(const FixedRow& r, const PixelSetup& p,
                                                  std::int64_t cost[3]) {
    const int window = 2 * r.radius + 1;
    const int last = window - kLanes * (r.chunks - 1);
    const __m256i index = _mm256_setr_epi16(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
    const __m256i one = _mm256_set1_epi16(1);
    const __m256i partial = _mm256_and_si256(
        _mm256_cmpgt_epi16(_mm256_set1_epi16(static_cast<short>(last)), index), one);
    __m256i offset[3], sum[3];
    for (int s = 0; s < 3; ++s) {
        offset[s] = _mm256_set1_epi16(p.offset[s]);
        sum[s] = _mm256_setzero_si256();
    }
    for (int c = 0; c < r.chunks; ++c) {
        const __m256i mask = c + 1 == r.chunks ? partial : one;
        // Up to `flush` rows summed in int16 lanes (no overflow, see FixedRow), then
        // widened and masked by pmaddwd.
        for (int j0 = 0; j0 < r.rows; j0 += r.flush) {
            __m256i part[3] = {_mm256_setzero_si256(), _mm256_setzero_si256(),
                               _mm256_setzero_si256()};
            const int j1 = std::min(j0 + r.flush, r.rows);
            for (int j = j0; j < j1; ++j) {
                const std::int16_t* l = r.left + p.left + j * r.stride + c * kLanes;
                const std::int16_t* q = r.right + p.right + j * r.stride + c * kLanes;
                const __m256i lv = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(l));
                for (int s = 0; s < 3; ++s) {
                    const __m256i rv = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(q - s));
                    const __m256i e =
                        _mm256_abs_epi16(_mm256_sub_epi16(_mm256_sub_epi16(lv, rv), offset[s]));
                    part[s] = _mm256_add_epi16(part[s], e);
                }
            }
            for (int s = 0; s < 3; ++s)
                sum[s] = _mm256_add_epi32(sum[s], _mm256_madd_epi16(part[s], mask));
        }
    }
    for (int s = 0; s < 3; ++s) cost[s] = lane_sum_avx2(sum[s]);
}

DEPTHSIM_TARGET_AVX2 void refine_row_avx2(const FixedRow& r, float* disparity) {
    for (int x = 0; x < r.width; ++x) {
        PixelSetup p;
        if (!setup_pixel(r, x, disparity[x], p)) continue;
        std::int64_t cost[3];
        pixel_costs_avx2(r, p, cost);
        disparity[x] = fitted(p, cost, r.fit);
    }
}

// AVX-512BW: 32 pixels at a time, one per int16 lane, each window term |l - r - offset| of
// all 32 in one vector. The left columns of the 32 windows are contiguous; the right ones
// are too but for each pixel's own shift k, so they come from a 64-lane pair of loads,
// permuted by lane t -> t + (k_max - k_t) (vpermt2w): one pass for a block whose shifts
// spread over at most kMaxSpread (blocks across larger depth steps go pixel by pixel). The
// window terms are summed in uint16 lanes (flush_lanes at a time: no overflow), then widened
// into int32 lanes (no overflow: window^2 x 2 x span < 2^31, checked by the plan). The same
// integer sums, hence the same bits, as the other loops.
constexpr int kBlock = 32;
constexpr int kMaxSpread = kBlock;  // lane index t + spread <= 2 kBlock - 1

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

// Lane t of the pair at `p`, `p` + 32 that `index` picks: t + (k_max - k_t).
DEPTHSIM_TARGET_AVX512 inline __m512i right_at(const std::int16_t* p, __m512i index) {
    return _mm512_permutex2var_epi16(_mm512_loadu_si512(p), index, _mm512_loadu_si512(p + kBlock));
}

// Adds the uint16 lane sums into the int32 ones and clears them.
DEPTHSIM_TARGET_AVX512 inline void widen(__m512i part[3], __m512i sum[3][2]) {
    for (int s = 0; s < 3; ++s) {
        sum[s][0] =
            _mm512_add_epi32(sum[s][0], _mm512_cvtepu16_epi32(_mm512_castsi512_si256(part[s])));
        sum[s][1] = _mm512_add_epi32(sum[s][1],
                                     _mm512_cvtepu16_epi32(_mm512_extracti64x4_epi64(part[s], 1)));
        part[s] = _mm512_setzero_si512();
    }
}

// A block's setup: bit t of `valid` set where pixel x0 + t is refined, its shift k and
// offsets at lane t.
struct BlockSetup {
    std::uint32_t valid = 0;
    alignas(64) std::int32_t k[kBlock];
    alignas(64) std::int16_t offset[3][kBlock];
};

// Lanes 0-7 and 8-15 of `v` as doubles.
DEPTHSIM_TARGET_AVX512 inline __m512d low_pd(__m512i v) {
    return _mm512_cvtepi32_pd(_mm512_castsi512_si256(v));
}
DEPTHSIM_TARGET_AVX512 inline __m512d high_pd(__m512i v) {
    return _mm512_cvtepi32_pd(_mm512_extracti64x4_epi64(v, 1));
}
DEPTHSIM_TARGET_AVX512 inline __m512i from_halves(__m256i low, __m256i high) {
    return _mm512_inserti64x4(_mm512_castsi256_si512(low), high, 1);
}

// k = floor(d + 0.5) in double, as setup_pixel.
DEPTHSIM_TARGET_AVX512 inline __m256i shift_of(__m256 d, __m512d half) {
    return _mm512_cvttpd_epi32(_mm512_roundscale_pd(_mm512_add_pd(_mm512_cvtps_pd(d), half),
                                                    _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC));
}

// Lanes 8 q .. 8 q + 7 of `v` as doubles.
DEPTHSIM_TARGET_AVX512 inline __m512d eight_pd(const std::int32_t* v, int q) {
    return _mm512_cvtepi32_pd(_mm256_load_si256(reinterpret_cast<const __m256i*>(v + 8 * q)));
}

// setup_pixel for the pixels x0 .. x0 + n - 1 of a block, 16 lanes at a time: its operations,
// in double where it uses double, so the same values.
DEPTHSIM_TARGET_AVX512 void setup_block(const FixedRow& r, int x0, int n, const float* disparity,
                                        BlockSetup& b) {
    b.valid = 0;
    const __m512i iota = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
    const __m512d half = _mm512_set1_pd(0.5), inverse_n = _mm512_set1_pd(r.inverse_n);
    for (int h = 0; h < 2; ++h) {
        const int first = x0 + 16 * h, count = std::clamp(n - 16 * h, 0, 16);
        const __mmask16 inside = static_cast<__mmask16>(count == 16 ? 0xffff : (1u << count) - 1);
        const __m512 d = _mm512_maskz_loadu_ps(inside, disparity + first);
        const __mmask16 finite =
            _mm512_mask_cmp_ps_mask(inside, _mm512_abs_ps(d), _mm512_set1_ps(INFINITY), _CMP_LT_OQ);
        const __m512i k = from_halves(
            shift_of(_mm512_castps512_ps256(d), half),
            shift_of(_mm256_castpd_ps(_mm512_extractf64x4_pd(_mm512_castps_pd(d), 1)), half));
        const __m512i x = _mm512_add_epi32(_mm512_set1_epi32(first), iota);
        const __m512i one = _mm512_set1_epi32(1);
        const __mmask16 valid = _mm512_mask_cmp_epi32_mask(
            _mm512_mask_cmp_epi32_mask(finite, k, one, _MM_CMPINT_NLT),
            _mm512_sub_epi32(_mm512_sub_epi32(x, k), one), _mm512_setzero_si512(), _MM_CMPINT_NLT);
        b.valid |= static_cast<std::uint32_t>(valid) << (16 * h);
        _mm512_store_si512(b.k + 16 * h, k);
        for (int s = 0; s < 3; ++s) {
            __m256i offset = _mm256_setzero_si256();
            if (r.zero_mean) {
                const __m512i sum_l = _mm512_maskz_loadu_epi32(valid, r.sum_l + first);
                const __m512i at =
                    _mm512_sub_epi32(x, _mm512_add_epi32(k, _mm512_set1_epi32(s - 1)));
                const __m512i sum_r =
                    _mm512_mask_i32gather_epi32(_mm512_setzero_si512(), valid, at, r.sum_r, 4);
                // lrint((sum_l - sum_r) / n) (offset_units): the current rounding, to nearest.
                const __m256i low = _mm512_cvtpd_epi32(
                    _mm512_mul_pd(_mm512_sub_pd(low_pd(sum_l), low_pd(sum_r)), inverse_n));
                const __m256i high = _mm512_cvtpd_epi32(
                    _mm512_mul_pd(_mm512_sub_pd(high_pd(sum_l), high_pd(sum_r)), inverse_n));
                offset = _mm512_cvtepi32_epi16(from_halves(low, high));
            }
            _mm256_store_si256(reinterpret_cast<__m256i*>(b.offset[s] + 16 * h), offset);
        }
    }
}

// fitted() for the pixels `lanes` of a block from their int32 costs, 8 lanes at a time in
// double (subpixel_offset's operations in its order: the same bits).
DEPTHSIM_TARGET_AVX512 void fit_block(const std::int32_t cost[3][kBlock], const BlockSetup& b,
                                      std::uint32_t lanes, Subpixel fit, float* disparity) {
    for (int q = 0; q < kBlock / 8; ++q) {
        const __m512d delta = subpixel_offset_avx512(eight_pd(cost[0], q), eight_pd(cost[1], q),
                                                     eight_pd(cost[2], q), fit);
        const __m256 out = _mm512_cvtpd_ps(_mm512_add_pd(eight_pd(b.k, q), delta));
        _mm256_mask_storeu_ps(disparity + 8 * q, static_cast<__mmask8>(lanes >> (8 * q)), out);
    }
}

// A block's lanes for the vector pass and the largest shift among them (`kmax`): every
// refined pixel, or where the shifts spread too far (a depth step, an outlier), those of
// [kmin, kmin + spread] or of [kmax - spread, kmax], whichever holds more; the others are
// refined here, pixel by pixel.
DEPTHSIM_TARGET_AVX512 std::uint32_t block_lanes(const FixedRow& r, int x0, const BlockSetup& b,
                                                 float* disparity, int& kmax) {
    int kmin = std::numeric_limits<int>::max();
    kmax = std::numeric_limits<int>::min();
    for (std::uint32_t v = b.valid; v != 0; v &= v - 1) {
        const int t = std::countr_zero(v);
        kmin = std::min(kmin, b.k[t]);
        kmax = std::max(kmax, b.k[t]);
    }
    if (kmax - kmin <= kMaxSpread) return b.valid;
    std::uint32_t low = 0, high = 0;
    int low_top = kmin;
    for (std::uint32_t v = b.valid; v != 0; v &= v - 1) {
        const int t = std::countr_zero(v);
        if (b.k[t] <= kmin + kMaxSpread) {
            low |= 1u << t;
            low_top = std::max(low_top, b.k[t]);
        }
        if (b.k[t] >= kmax - kMaxSpread) high |= 1u << t;
    }
    const bool take_low = std::popcount(low) >= std::popcount(high);
    const std::uint32_t lanes = take_low ? low : high;
    if (take_low) kmax = low_top;
    for (std::uint32_t v = b.valid & ~lanes; v != 0; v &= v - 1) {
        const int x = x0 + std::countr_zero(v);
        PixelSetup p;
        setup_pixel(r, x, disparity[x], p);
        std::int64_t cost[3];
        pixel_costs_avx2(r, p, cost);
        disparity[x] = fitted(p, cost, r.fit);
    }
    return lanes;
}

// The window costs of a block's `lanes` at the three shifts, kmax their largest shift: the
// terms of all 32 pixels at once, summed in uint16 lanes and widened every flush_lanes terms.
DEPTHSIM_TARGET_AVX512 void block_costs(const FixedRow& r, int x0, const BlockSetup& b,
                                        std::uint32_t lanes, int kmax,
                                        std::int32_t cost[3][kBlock]) {
    // Lane t reads right column x0 + t - radius + c - (k_t - 1) - s for window column c and
    // shift s: lane[t] of the pair loaded from `rrow` + c - s.
    alignas(64) std::int16_t lane[kBlock];
    for (int t = 0; t < kBlock; ++t) {
        lane[t] = static_cast<std::int16_t>(t + ((lanes >> t & 1u) != 0 ? kmax - b.k[t] : 0));
    }
    const __m512i index = _mm512_load_si512(lane);
    const __m512i o[3] = {_mm512_load_si512(b.offset[0]), _mm512_load_si512(b.offset[1]),
                          _mm512_load_si512(b.offset[2])};
    __m512i sum[3][2];
    __m512i part[3];
    for (int s = 0; s < 3; ++s) sum[s][0] = sum[s][1] = part[s] = _mm512_setzero_si512();
    const int window = 2 * r.radius + 1;
    int terms = 0;
    const std::ptrdiff_t left0 = x0 - r.radius;
    const std::ptrdiff_t right0 = x0 - r.radius - (kmax - 1);
    for (int j = 0; j < r.rows; ++j) {
        const std::size_t row = static_cast<std::size_t>(r.y0 + j) * r.stride;
        const std::int16_t* lrow = r.left + row + left0;
        const std::int16_t* rrow = r.right + row + right0;
        __m512i behind2 = right_at(rrow - 2, index), behind1 = right_at(rrow - 1, index);
        for (int c = 0; c < window; ++c) {
            const __m512i here = right_at(rrow + c, index);
            const __m512i lv = _mm512_loadu_si512(lrow + c);
            const __m512i rv[3] = {here, behind1, behind2};
            for (int s = 0; s < 3; ++s) {
                const __m512i e =
                    _mm512_abs_epi16(_mm512_sub_epi16(_mm512_sub_epi16(lv, rv[s]), o[s]));
                part[s] = _mm512_add_epi16(part[s], e);
            }
            behind2 = behind1;
            behind1 = here;
            if (++terms == r.flush_lanes) {
                widen(part, sum);
                terms = 0;
            }
        }
    }
    widen(part, sum);
    for (int s = 0; s < 3; ++s) {
        _mm512_store_si512(cost[s], sum[s][0]);
        _mm512_store_si512(cost[s] + 16, sum[s][1]);
    }
}

DEPTHSIM_TARGET_AVX512 void refine_row_avx512(const FixedRow& r, float* disparity) {
    BlockSetup b;
    for (int x0 = 0; x0 < r.width; x0 += kBlock) {
        const int n = std::min(kBlock, r.width - x0);
        setup_block(r, x0, n, disparity, b);
        if (b.valid == 0) continue;
        int kmax = 0;
        const std::uint32_t lanes = block_lanes(r, x0, b, disparity, kmax);
        alignas(64) std::int32_t cost[3][kBlock];
        block_costs(r, x0, b, lanes, kmax, cost);
        fit_block(cost, b, lanes, r.fit, disparity + x0);
    }
}
#pragma GCC diagnostic pop

}  // namespace

bool fixed_point_applies(const GreyImage& left, const GreyImage& right, FixedPointRange& range,
                         sim::SimdLevel level) {
    float lo = INFINITY, hi = -INFINITY;
    for (const GreyImage* image : {&left, &right}) {
        if (level == sim::SimdLevel::kAvx512) {
            if (!finite_range_avx512(image->pixels, lo, hi)) return false;
            continue;
        }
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
                                   Subpixel fit, FixedPointScratch& scratch, sim::SimdLevel level) {
    FixedPointPlan plan;
    plan.scratch = &scratch;
    plan.width = left.width;
    plan.height = left.height;
    plan.radius = window / 2;
    plan.chunks = (window + kLanes - 1) / kLanes;
    // The chunks read columns x - radius - (k + 1) >= -radius (refined pixels have x - k - 1
    // >= 0) to x - radius + 16 chunks - 1 of both images, the running sums up to w + radius;
    // the AVX-512 blocks from -radius - 31 to w + radius + 62 (see refine_row_avx512).
    plan.pad = plan.radius + std::max(kLanes * plan.chunks, 2 * kBlock);
    plan.zero_mean = zero_mean;
    plan.fit = fit;
    plan.level = level;
    quantise_padded(left, plan.pad, level == sim::SimdLevel::kAvx512, scratch.left);
    quantise_padded(right, plan.pad, level == sim::SimdLevel::kAvx512, scratch.right);
    if (zero_mean) {
        window_sums(scratch.left, plan.width, plan.height, plan.pad, plan.radius, scratch.sum_left);
        window_sums(scratch.right, plan.width, plan.height, plan.pad, plan.radius,
                    scratch.sum_right);
    }
    // Every |l - r - offset| <= 2 * span units (|offset| <= span, the mean difference).
    const int span =
        static_cast<int>(std::ceil((range.maximum - range.minimum) * kFixedPointScale)) + 1;
    plan.flush = std::max(1, 32767 / std::max(1, 2 * span));
    plan.flush_lanes = std::max(1, 65535 / std::max(1, 2 * span));
    // The AVX-512 loop's int32 lane sums hold window^2 terms of up to 2 span (always, for
    // the windows the options allow: 101^2 x 2 x 16001 < 2^31).
    const double largest = static_cast<double>(window) * window * 2.0 * span;
    if (level == sim::SimdLevel::kAvx512 && largest > 2147483647.0)
        plan.level = sim::SimdLevel::kAvx2;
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
                       plan.flush_lanes,
                       plan.zero_mean,
                       plan.fit};
    switch (plan.level) {
        case sim::SimdLevel::kScalar:
            return refine_row_scalar(row, disparity);
        case sim::SimdLevel::kAvx2:
            return refine_row_avx2(row, disparity);
        case sim::SimdLevel::kAvx512:
            return refine_row_avx512(row, disparity);
    }
}

}  // namespace depthsim::estimators::stereo
