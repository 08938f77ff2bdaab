// WTA, sub-pixel refinement, confidence and uniqueness (see disparity_selection.h).

#include "estimators/stereo/disparity_selection.h"

#include "estimators/stereo/simd_min.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <immintrin.h>

#include <algorithm>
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
// find_winner on uint16 costs, 32 per AVX-512 register, for n <= 32 kVectors: each vector
// loaded once; lanes past n read as 0xFFFF and are out of every comparison mask (the
// minimum's first lane is found among the live lanes only, and they are left out of the
// second minimum), so the result is the same.
template <int kVectors>
__attribute__((target("avx512bw"))) Winner find_winner_avx512(const std::uint16_t* c, int n) {
    const __m512i ones = _mm512_set1_epi16(-1);
    __mmask32 live[kVectors];
    __m512i v[kVectors];
    __m512i lo = ones;
    for (int j = 0; j < kVectors; ++j) {
        const int rest = n - 32 * j;
        live[j] = rest >= 32 ? ~__mmask32{0} : rest > 0 ? (__mmask32{1} << rest) - 1 : 0;
        v[j] = live[j] != 0 ? _mm512_mask_loadu_epi16(ones, live[j], c + 32 * j) : ones;
        lo = _mm512_min_epu16(lo, v[j]);
    }
    const __m512i lowest = _mm512_set1_epi16(static_cast<short>(hmin_epu16_avx512(lo)));
    Winner w;
    for (int j = 0; j < kVectors; ++j) {
        const __mmask32 eq = _mm512_mask_cmpeq_epu16_mask(live[j], v[j], lowest);
        if (eq != 0) {
            w.best = 32 * j + __builtin_ctz(eq);
            break;
        }
    }
    // The lanes best - 1 .. best + 1 are left out of the second minimum.
    __mmask32 keep[kVectors];
    __mmask32 any = 0;
    for (int j = 0; j < kVectors; ++j) keep[j] = live[j];
    for (int t = std::max(w.best - 1, 0); t <= w.best + 1 && t < 32 * kVectors; ++t) {
        keep[t / 32] &= ~(__mmask32{1} << (t % 32));
    }
    __m512i m = ones;
    for (int j = 0; j < kVectors; ++j) {
        m = _mm512_min_epu16(m, _mm512_mask_mov_epi16(ones, keep[j], v[j]));
        any |= keep[j];
    }
    if (any != 0) w.second = static_cast<double>(hmin_epu16_avx512(m));
    return w;
}

// find_winner on uint16 costs, 32 per AVX-512 register, for any n; lanes past n read as 0xFFFF (never
// below a cost) and are out of every comparison mask, so the result is the same.
__attribute__((target("avx512bw"))) Winner find_winner_avx512_any(const std::uint16_t* c, int n) {
    auto live = [n](int d0) -> __mmask32 {
        return n - d0 >= 32 ? ~__mmask32{0} : (__mmask32{1} << (n - d0)) - 1;
    };
    const __m512i ones = _mm512_set1_epi16(-1);
    __m512i lo = ones;
    for (int d0 = 0; d0 < n; d0 += 32) lo = _mm512_min_epu16(lo, _mm512_mask_loadu_epi16(ones, live(d0), c + d0));
    const __m512i lowest = _mm512_set1_epi16(static_cast<short>(hmin_epu16_avx512(lo)));
    Winner w;
    for (int d0 = 0; d0 < n; d0 += 32) {
        const __mmask32 eq = _mm512_mask_cmpeq_epu16_mask(live(d0), _mm512_loadu_si512(c + d0), lowest);
        if (eq != 0) {
            w.best = d0 + __builtin_ctz(eq);
            break;
        }
    }
    const __m512i lane = _mm512_set_epi16(31, 30, 29, 28, 27, 26, 25, 24, 23, 22, 21, 20, 19, 18, 17, 16,
                                          15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0);
    __m512i sec = ones;
    bool any = false;
    for (int d0 = 0; d0 < n; d0 += 32) {
        const __m512i idx = _mm512_add_epi16(lane, _mm512_set1_epi16(static_cast<short>(d0)));
        const __mmask32 near = _mm512_cmpge_epi16_mask(idx, _mm512_set1_epi16(static_cast<short>(w.best - 1))) &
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
Winner winner(const T* c, int n) {
    if constexpr (std::is_same_v<T, std::uint16_t>) {
        static const bool avx512 = __builtin_cpu_supports("avx512bw");
        if (avx512 && n <= 64) return find_winner_avx512<2>(c, n);
        if (avx512 && n <= 128) return find_winner_avx512<4>(c, n);
        if (avx512 && n < 32768) return find_winner_avx512_any(c, n);
    }
    return find_winner(c, n);
}

}  // namespace

template <typename T>
void select_row(const T* row, std::size_t stride, int width, int disparities,
                const SelectionOptions& options, float* disparity, float* confidence) {
    for (int x = 0; x < width; ++x) {
        const T* c = row + static_cast<std::size_t>(x) * stride;
        const int n = std::min(disparities, x + 1);  // d <= x: the match is inside the image
        const Winner win = winner(c, n);
        const int best = win.best;
        const double second = win.second;
        const double cb = c[best];
        float conf = 0.0f;
        if (std::isfinite(second) && second > 0.0) conf = static_cast<float>(1.0 - cb / second);
        confidence[x] = std::max(conf, 0.0f);
        disparity[x] = kInf;
        if (options.uniqueness > 0.0 && std::isfinite(second) &&
            cb >= (1.0 - options.uniqueness) * second) {
            continue;
        }
        double d = best;
        if (best > 0 && best < n - 1) {
            d += subpixel_offset(c[best - 1], cb, c[best + 1], options.subpixel);
        }
        disparity[x] = static_cast<float>(d);
    }
}

template <typename T>
void right_view_row(const T* row, std::size_t stride, int width, int disparities,
                    Subpixel subpixel, float* disparity) {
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
DisparityMap select_disparity(const Volume<T>& volume, const SelectionOptions& options) {
    const int w = volume.width, h = volume.height, nd = volume.disparities;
    DisparityMap out{w, h, std::vector<float>(static_cast<std::size_t>(w) * h, kInf),
                     std::vector<float>(static_cast<std::size_t>(w) * h, 0.0f)};
    tbb::parallel_for(tbb::blocked_range<int>(0, h, 8), [&](const tbb::blocked_range<int>& rows) {
        for (int y = rows.begin(); y != rows.end(); ++y) {
            const std::size_t i = static_cast<std::size_t>(y) * w;
            select_row(volume.at(0, y), static_cast<std::size_t>(nd), w, nd, options,
                       out.disparity.data() + i, out.confidence.data() + i);
        }
    });
    return out;
}

template <typename T>
std::vector<float> right_view_disparity(const Volume<T>& volume, Subpixel subpixel) {
    const int w = volume.width, h = volume.height, nd = volume.disparities;
    std::vector<float> out(static_cast<std::size_t>(w) * h, kInf);
    tbb::parallel_for(tbb::blocked_range<int>(0, h, 8), [&](const tbb::blocked_range<int>& rows) {
        for (int y = rows.begin(); y != rows.end(); ++y) {
            right_view_row(volume.at(0, y), static_cast<std::size_t>(nd), w, nd, subpixel,
                           out.data() + static_cast<std::size_t>(y) * w);
        }
    });
    return out;
}

template void select_row(const float*, std::size_t, int, int, const SelectionOptions&, float*,
                         float*);
template void select_row(const std::uint16_t*, std::size_t, int, int, const SelectionOptions&,
                         float*, float*);
template void right_view_row(const float*, std::size_t, int, int, Subpixel, float*);
template void right_view_row(const std::uint16_t*, std::size_t, int, int, Subpixel, float*);
template DisparityMap select_disparity(const Volume<float>&, const SelectionOptions&);
template DisparityMap select_disparity(const Volume<std::uint16_t>&, const SelectionOptions&);
template std::vector<float> right_view_disparity(const Volume<float>&, Subpixel);
template std::vector<float> right_view_disparity(const Volume<std::uint16_t>&, Subpixel);

}  // namespace depthsim::estimators::stereo
