// WTA, sub-pixel refinement, confidence and uniqueness (see disparity_selection.h).

#include "estimators/stereo/disparity_selection.h"

#include "estimators/stereo/simd_min.h"
#include "estimators/stereo/simd_subpixel.h"
#include "sim/parallel.h"

#include <immintrin.h>
#include <tbb/blocked_range.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

namespace depthsim::estimators::stereo {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

}  // namespace

namespace {

// The winner (lowest cost, ties: the smaller d) among the first n costs and the lowest cost
// at least 2 disparities from it (+inf if there is none).
struct Winner {
    int best = 0;
    double second = std::numeric_limits<double>::infinity();
};

template <typename T>
Winner find_winner(const T* c, int n) {
    T lowest = c[0];
    for (int d = 1; d < n; ++d) lowest = std::min(lowest, c[d]);
    Winner w;
    while (c[w.best] != lowest) ++w.best;
    if (w.best >= 2) {
        T m = c[0];
        for (int d = 1; d < w.best - 1; ++d) m = std::min(m, c[d]);
        w.second = static_cast<double>(m);
    }
    if (w.best + 2 < n) {
        T m = c[w.best + 2];
        for (int d = w.best + 3; d < n; ++d) m = std::min(m, c[d]);
        w.second = std::min(w.second, static_cast<double>(m));
    }
    return w;
}

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
// find_winner on uint16 costs, 32 per AVX-512 register, for n <= 32 kVectors, without
// branches on the costs: each vector loaded once; lanes past n read as 0xFFFF and are out of
// every comparison mask (the minimum's first lane is found among the live lanes only, and
// they are left out of the second minimum), so the result is the same. `second` is -1 where
// find_winner's is +inf.
struct WinnerBits {
    int best = 0;
    int second = -1;
};

template <int kVectors>
DEPTHSIM_TARGET_AVX512 __attribute__((always_inline)) inline WinnerBits winner_bits_avx512(
    const std::uint16_t* c, int n) {
    static_assert(kVectors == 2 || kVectors == 4);
    const __m512i ones = _mm512_set1_epi16(-1);
    __mmask32 live[kVectors];
    __m512i v[kVectors];
    __m512i lo = ones;
    for (int j = 0; j < kVectors; ++j) {
        const int rest = n - 32 * j;
        live[j] = rest >= 32 ? ~__mmask32{0} : rest > 0 ? (__mmask32{1} << rest) - 1 : 0;
        v[j] = _mm512_mask_loadu_epi16(ones, live[j], c + 32 * j);
        lo = _mm512_min_epu16(lo, v[j]);
    }
    const __m512i lowest = _mm512_set1_epi16(static_cast<short>(hmin_epu16_avx512(lo)));
    // The first live lane at the minimum, from the masks of all vectors as 64-bit words.
    std::uint64_t eq[kVectors / 2];
    for (int j = 0; j < kVectors; j += 2) {
        eq[j / 2] =
            _mm512_mask_cmpeq_epu16_mask(live[j], v[j], lowest) |
            static_cast<std::uint64_t>(_mm512_mask_cmpeq_epu16_mask(live[j + 1], v[j + 1], lowest))
                << 32;
    }
    WinnerBits w;
    if constexpr (kVectors == 2) {
        w.best = std::countr_zero(eq[0]);
    } else {
        w.best = eq[0] != 0 ? std::countr_zero(eq[0]) : 64 + std::countr_zero(eq[1]);
    }
    // The lanes best - 1 .. best + 1 are left out of the second minimum: in vector j, the 3
    // bits from lane best - 1 - 32 j (those below lane 0 or above lane 31 dropped).
    __mmask32 any = 0;
    __m512i m = ones;
    for (int j = 0; j < kVectors; ++j) {
        const int first = w.best - 1 - 32 * j;
        const std::uint64_t near = first >= 0 ? (first < 32 ? std::uint64_t{7} << first : 0)
                                              : (first > -3 ? std::uint64_t{7} >> -first : 0);
        const __mmask32 keep = live[j] & ~static_cast<__mmask32>(near);
        m = _mm512_min_epu16(m, _mm512_mask_mov_epi16(ones, keep, v[j]));
        any |= keep;
    }
    w.second = any != 0 ? hmin_epu16_avx512(m) : -1;
    return w;
}

template <int kVectors>
DEPTHSIM_TARGET_AVX512 Winner find_winner_avx512(const std::uint16_t* c, int n) {
    const WinnerBits b = winner_bits_avx512<kVectors>(c, n);
    Winner w;
    w.best = b.best;
    if (b.second >= 0) w.second = static_cast<double>(b.second);
    return w;
}

// find_winner on uint16 costs, 32 per AVX-512 register, for any n; lanes past n read as 0xFFFF
// (never below a cost) and are out of every comparison mask, so the result is the same.
DEPTHSIM_TARGET_AVX512 Winner find_winner_avx512_any(const std::uint16_t* c, int n) {
    auto live = [n](int d0) -> __mmask32 {
        return n - d0 >= 32 ? ~__mmask32{0} : (__mmask32{1} << (n - d0)) - 1;
    };
    const __m512i ones = _mm512_set1_epi16(-1);
    __m512i lo = ones;
    for (int d0 = 0; d0 < n; d0 += 32)
        lo = _mm512_min_epu16(lo, _mm512_mask_loadu_epi16(ones, live(d0), c + d0));
    const __m512i lowest = _mm512_set1_epi16(static_cast<short>(hmin_epu16_avx512(lo)));
    Winner w;
    for (int d0 = 0; d0 < n; d0 += 32) {
        const __mmask32 eq =
            _mm512_mask_cmpeq_epu16_mask(live(d0), _mm512_loadu_si512(c + d0), lowest);
        if (eq != 0) {
            w.best = d0 + __builtin_ctz(eq);
            break;
        }
    }
    const __m512i lane =
        _mm512_set_epi16(31, 30, 29, 28, 27, 26, 25, 24, 23, 22, 21, 20, 19, 18, 17, 16, 15, 14, 13,
                         12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0);
    __m512i sec = ones;
    bool any = false;
    for (int d0 = 0; d0 < n; d0 += 32) {
        const __m512i idx = _mm512_add_epi16(lane, _mm512_set1_epi16(static_cast<short>(d0)));
        const __mmask32 near =
            _mm512_cmpge_epi16_mask(idx, _mm512_set1_epi16(static_cast<short>(w.best - 1))) &
            _mm512_cmple_epi16_mask(idx, _mm512_set1_epi16(static_cast<short>(w.best + 1)));
        const __mmask32 keep = live(d0) & ~near;
        any = any || keep != 0;
        sec = _mm512_min_epu16(sec, _mm512_mask_loadu_epi16(ones, keep, c + d0));
    }
    if (any) w.second = static_cast<double>(hmin_epu16_avx512(sec));
    return w;
}
#pragma GCC diagnostic pop

template <typename T>
Winner winner_of(const T* c, int n, sim::SimdLevel level) {
    if constexpr (std::is_same_v<T, std::uint16_t>) {
        const bool avx512 = level == sim::SimdLevel::kAvx512;
        if (avx512 && n <= 64) return find_winner_avx512<2>(c, n);
        if (avx512 && n <= 128) return find_winner_avx512<4>(c, n);
        if (avx512 && n < 32768) return find_winner_avx512_any(c, n);
    }
    return find_winner(c, n);
}

// One pixel's selection (pixel x, its n candidates): the scalar form of everything below.
template <typename T>
void select_pixel(const T* c, int n, const SelectionOptions& options, sim::SimdLevel level,
                  float& disparity, float& confidence, int* winner, double* winner_cost) {
    const Winner win = winner_of(c, n, level);
    const int best = win.best;
    const double second = win.second;
    const double cb = c[best];
    float conf = 0.0f;
    if (std::isfinite(second) && second > 0.0) conf = static_cast<float>(1.0 - cb / second);
    confidence = std::max(conf, 0.0f);
    const bool rejected = options.uniqueness > 0.0 && std::isfinite(second) &&
                          cb >= (1.0 - options.uniqueness) * second;
    if (winner != nullptr) {
        *winner = rejected ? -1 : best;
        *winner_cost = rejected ? 0.0 : cb;
    }
    if (rejected) {
        disparity = kInf;
        return;
    }
    double d = best;
    if (best > 0 && best < n - 1)
        d += subpixel_offset(c[best - 1], cb, c[best + 1], options.subpixel);
    disparity = static_cast<float>(d);
}

// select_row on uint16 costs, 32 pixels at a time: the winner searches one pixel after the
// other (block_winners), then the confidence, the uniqueness test and the fit 8 pixels at a
// time in double (eight_outputs), with select_pixel's operations in its order (the same
// bits).
constexpr int kBlock = 32;

// The winners of a block's pixels t: the integer winner, its cost, its neighbours' costs
// (0 where there is no fit), the lowest cost at least 2 from it (-1: none); bit t of `fits`
// set where the fit applies. Lanes past the row are inert (never stored).
struct BlockWinners {
    alignas(64) std::int32_t best[kBlock];
    alignas(64) std::int32_t cb[kBlock];
    alignas(64) std::int32_t cm[kBlock];
    alignas(64) std::int32_t cp[kBlock];
    alignas(64) std::int32_t second[kBlock];
    std::uint32_t fits = 0;
};

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
// The winners of pixels x0 .. x0 + n - 1 (n <= kBlock). kVectors 2 or 4: D <= 64 or 128; 0:
// any D.
template <int kVectors>
DEPTHSIM_TARGET_AVX512 __attribute__((always_inline)) inline void block_winners(
    const std::uint16_t* row, std::size_t stride, int disparities, int x0, int n, BlockWinners& b) {
    b.fits = 0;
    for (int t = 0; t < kBlock; ++t) {
        if (t >= n) {
            b.best[t] = b.cb[t] = b.cm[t] = b.cp[t] = 0;
            b.second[t] = -1;
            continue;
        }
        const int x = x0 + t;
        const std::uint16_t* c = row + static_cast<std::size_t>(x) * stride;
        const int candidates = std::min(disparities, x + 1);
        WinnerBits win;
        if constexpr (kVectors > 0) {
            win = winner_bits_avx512<kVectors>(c, candidates);
        } else {
            const Winner any = find_winner_avx512_any(c, candidates);
            win.best = any.best;
            win.second = std::isfinite(any.second) ? static_cast<int>(any.second) : -1;
        }
        b.best[t] = win.best;
        b.second[t] = win.second;
        b.cb[t] = c[win.best];
        const bool fit = win.best > 0 && win.best < candidates - 1;
        b.cm[t] = fit ? c[win.best - 1] : 0;
        b.cp[t] = fit ? c[win.best + 1] : 0;
        b.fits |= static_cast<std::uint32_t>(fit) << t;
    }
}

// Lanes 0 .. 7 of `v` as doubles.
DEPTHSIM_TARGET_AVX512 inline __m512d eight_pd(const std::int32_t* v) {
    return _mm512_cvtepi32_pd(_mm256_load_si256(reinterpret_cast<const __m256i*>(v)));
}

// select_pixel's outputs for pixels x0 + i .. x0 + i + 7 of the block (those < n), from
// their winners.
DEPTHSIM_TARGET_AVX512 __attribute__((always_inline)) inline void eight_outputs(
    const BlockWinners& b, int i, int n, const SelectionOptions& options, int x0, float* disparity,
    float* confidence, const WinnerRow& winners) {
    const __m512d one = _mm512_set1_pd(1.0);
    const __m512d keep = _mm512_set1_pd(1.0 - options.uniqueness);
    const __mmask8 inside = static_cast<__mmask8>(n - i >= 8 ? 0xff : (1u << (n - i)) - 1);
    const __m256i second_i = _mm256_load_si256(reinterpret_cast<const __m256i*>(b.second + i));
    const __mmask8 finite = _mm256_cmpge_epi32_mask(second_i, _mm256_setzero_si256());
    const __mmask8 positive = _mm256_cmpgt_epi32_mask(second_i, _mm256_setzero_si256());
    const __m512d s = _mm512_cvtepi32_pd(second_i), c0 = eight_pd(b.cb + i);
    const __m512d ratio = _mm512_maskz_sub_pd(positive, one, _mm512_maskz_div_pd(positive, c0, s));
    const __m256 conf = _mm256_max_ps(_mm512_cvtpd_ps(ratio), _mm256_setzero_ps());
    _mm256_mask_storeu_ps(confidence + x0 + i, inside, conf);
    const __mmask8 rejected =
        options.uniqueness > 0.0
            ? finite & _mm512_cmp_pd_mask(c0, _mm512_mul_pd(keep, s), _CMP_GE_OQ)
            : __mmask8{0};
    const __m512d delta = _mm512_maskz_mov_pd(
        static_cast<__mmask8>(b.fits >> i),
        subpixel_offset_avx512(eight_pd(b.cm + i), c0, eight_pd(b.cp + i), options.subpixel));
    const __m256 d = _mm512_cvtpd_ps(_mm512_add_pd(eight_pd(b.best + i), delta));
    _mm256_mask_storeu_ps(disparity + x0 + i, inside,
                          _mm256_mask_blend_ps(rejected, d, _mm256_set1_ps(kInf)));
    if (winners.winner != nullptr) {
        const __m256i best = _mm256_load_si256(reinterpret_cast<const __m256i*>(b.best + i));
        _mm256_mask_storeu_epi32(winners.winner + x0 + i, inside,
                                 _mm256_mask_blend_epi32(rejected, best, _mm256_set1_epi32(-1)));
        _mm512_mask_storeu_pd(winners.cost + x0 + i, inside,
                              _mm512_maskz_mov_pd(static_cast<__mmask8>(~rejected), c0));
    }
}

template <int kVectors>
DEPTHSIM_TARGET_AVX512 void select_row_avx512(const std::uint16_t* row, std::size_t stride,
                                              int width, int disparities,
                                              const SelectionOptions& options, float* disparity,
                                              float* confidence, const WinnerRow& winners) {
    BlockWinners b;
    for (int x0 = 0; x0 < width; x0 += kBlock) {
        const int n = std::min(kBlock, width - x0);
        block_winners<kVectors>(row, stride, disparities, x0, n, b);
        for (int i = 0; i < n; i += 8)
            eight_outputs(b, i, n, options, x0, disparity, confidence, winners);
    }
}
#pragma GCC diagnostic pop

}  // namespace

template <typename T>
void select_row(const T* row, std::size_t stride, int width, int disparities,
                const SelectionOptions& options, sim::SimdLevel level, float* disparity,
                float* confidence, const WinnerRow& winners) {
    if constexpr (std::is_same_v<T, std::uint16_t>) {
        if (level == sim::SimdLevel::kAvx512 && disparities < 32768) {
            const auto run = disparities <= 64    ? &select_row_avx512<2>
                             : disparities <= 128 ? &select_row_avx512<4>
                                                  : &select_row_avx512<0>;
            run(row, stride, width, disparities, options, disparity, confidence, winners);
            return;
        }
    }
    for (int x = 0; x < width; ++x) {
        const T* c = row + static_cast<std::size_t>(x) * stride;
        const int n = std::min(disparities, x + 1);  // d <= x: the match is inside the image
        select_pixel(c, n, options, level, disparity[x], confidence[x],
                     winners.winner != nullptr ? winners.winner + x : nullptr,
                     winners.cost != nullptr ? winners.cost + x : nullptr);
    }
}

template <typename T>
void right_view_row(const T* row, std::size_t stride, int width, int disparities, Subpixel subpixel,
                    float* disparity) {
    // Left pixel x at disparity d is a candidate of right pixel x - d. Visiting the left
    // pixels in order gives each right pixel its candidates in increasing d, so a strict <
    // keeps the smaller d on ties; the running minima are stored at w - 1 - (x - d), which is
    // unit-stride in d, so the update vectorises.
    std::vector<T> lowest(static_cast<std::size_t>(width), std::numeric_limits<T>::max());
    std::vector<std::int32_t> best(static_cast<std::size_t>(width), 0);
    for (int x = 0; x < width; ++x) {
        const T* c = row + static_cast<std::size_t>(x) * stride;
        T* lo = lowest.data() + (width - 1 - x);
        std::int32_t* bd = best.data() + (width - 1 - x);
        const int n = std::min(disparities, x + 1);
        for (int d = 0; d < n; ++d) {
            const bool better = c[d] < lo[d];
            lo[d] = better ? c[d] : lo[d];
            bd[d] = better ? d : bd[d];
        }
    }
    for (int x = 0; x < width; ++x) {
        const int n = std::min(disparities, width - x);
        const int b = best[static_cast<std::size_t>(width - 1 - x)];
        auto cost = [&](int d) { return row[static_cast<std::size_t>(x + d) * stride + d]; };
        double d = b;
        if (b > 0 && b < n - 1) d += subpixel_offset(cost(b - 1), cost(b), cost(b + 1), subpixel);
        disparity[x] = static_cast<float>(d);
    }
}

template <typename T>
DisparityMap select_disparity(const Volume<T>& volume, const SelectionOptions& options,
                              sim::SimdLevel level) {
    const int w = volume.width, h = volume.height, nd = volume.disparities;
    DisparityMap out{w, h, std::vector<float>(static_cast<std::size_t>(w) * h, kInf),
                     std::vector<float>(static_cast<std::size_t>(w) * h, 0.0f)};
    sim::parallel_for(tbb::blocked_range<int>(0, h, 8), [&](const tbb::blocked_range<int>& rows) {
        for (int y = rows.begin(); y != rows.end(); ++y) {
            const std::size_t i = static_cast<std::size_t>(y) * w;
            select_row(volume.at(0, y), static_cast<std::size_t>(nd), w, nd, options, level,
                       out.disparity.data() + i, out.confidence.data() + i);
        }
    });
    return out;
}

template <typename T>
std::vector<float> right_view_disparity(const Volume<T>& volume, Subpixel subpixel) {
    const int w = volume.width, h = volume.height, nd = volume.disparities;
    std::vector<float> out(static_cast<std::size_t>(w) * h, kInf);
    sim::parallel_for(tbb::blocked_range<int>(0, h, 8), [&](const tbb::blocked_range<int>& rows) {
        for (int y = rows.begin(); y != rows.end(); ++y) {
            right_view_row(volume.at(0, y), static_cast<std::size_t>(nd), w, nd, subpixel,
                           out.data() + static_cast<std::size_t>(y) * w);
        }
    });
    return out;
}

template void select_row(const float*, std::size_t, int, int, const SelectionOptions&,
                         sim::SimdLevel, float*, float*, const WinnerRow&);
template void select_row(const std::uint16_t*, std::size_t, int, int, const SelectionOptions&,
                         sim::SimdLevel, float*, float*, const WinnerRow&);
template void right_view_row(const float*, std::size_t, int, int, Subpixel, float*);
template void right_view_row(const std::uint16_t*, std::size_t, int, int, Subpixel, float*);
template DisparityMap select_disparity(const Volume<float>&, const SelectionOptions&,
                                       sim::SimdLevel);
template DisparityMap select_disparity(const Volume<std::uint16_t>&, const SelectionOptions&,
                                       sim::SimdLevel);
template std::vector<float> right_view_disparity(const Volume<float>&, Subpixel);
template std::vector<float> right_view_disparity(const Volume<std::uint16_t>&, Subpixel);

}  // namespace depthsim::estimators::stereo
