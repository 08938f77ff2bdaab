// The 4-path SGM row step in scalar, AVX2 and AVX-512BW code (see sgm_kernel.h).
//
// Per lane d and path k (no term overflows int16, see sgm_kernel.h):
//   m = min(prev[d], min(prev[d - 1], prev[d + 1]) + P1, prev_min + P2)
//   L = cost[d] + m - prev_min
// Path costs are >= 0 (m >= prev_min), so the unsigned horizontal minimum (SSE4.1
// phminposuw) is the signed one. The row loop is the same in the three (pixel_refs and
// store_mins); only the lane loop differs. Every vector the SIMD kernels load or store is
// aligned to its width (sgm_kernel.h) except the shifted neighbour loads.

#include "estimators/stereo/sgm_kernel.h"

#include "estimators/stereo/simd_min.h"
#include "sim/error.h"

#include <immintrin.h>

#include <algorithm>

namespace depthsim::estimators::stereo {

namespace {

// What the lane loop of pixel number ix (in sweep order) reads and writes.
struct PixelRefs {
    int x;
    const std::int16_t* prev[4];
    std::int16_t prev_min[4];
    std::int16_t jump[4];  // prev_min + P2
    std::int16_t* out[4];
    const std::uint16_t* cost;
    const std::uint16_t* sum_in;
    std::uint16_t* sum_out;
};

// `horiz` (the path along the row) alternates between its two scratch slots; the
// predecessor of the row's first pixel is `zero` (all-zero lanes: the path starts there).
template <int kPaths>
inline PixelRefs pixel_refs(const PathRow& r, int ix, std::int16_t horiz_min) {
    PixelRefs p;
    const int w = r.width;
    const std::size_t per_direction = static_cast<std::size_t>(w + 2);
    p.x = r.step > 0 ? ix : w - 1 - ix;
    const std::size_t lanes = static_cast<std::size_t>(r.lanes);
    p.cost = r.cost + p.x * lanes;
    p.sum_in = r.sum_in != nullptr ? r.sum_in + p.x * lanes : nullptr;
    p.sum_out = r.sum_out + p.x * lanes;
    const std::int16_t* zero = r.zero + kSgmLead;
    std::int16_t* h0 = r.horiz + kSgmLead;
    std::int16_t* h1 = h0 + r.stride;
    p.prev[0] = ix == 0 ? zero : (ix % 2 == 1 ? h0 : h1);
    p.out[0] = ix % 2 == 0 ? h0 : h1;
    p.prev_min[0] = ix == 0 ? 0 : horiz_min;
    p.jump[0] = static_cast<std::int16_t>(p.prev_min[0] + r.p2[0][p.x]);
    for (int k = 0; k < kPaths - 1; ++k) {
        // Predecessor column qx = x - step (1 - k), in [-1, w]: slot qx + 1 (0 and w + 1 are
        // the zero slots).
        const int slot = r.first_row ? 0 : p.x - r.step * (1 - k) + 1;
        const std::size_t base = k * per_direction;
        p.prev[k + 1] = r.prev + (base + slot) * r.stride + kSgmLead;
        p.prev_min[k + 1] = r.prev_min[base + slot];
        p.jump[k + 1] = static_cast<std::int16_t>(p.prev_min[k + 1] + r.p2[k + 1][p.x]);
        p.out[k + 1] = r.cur + (base + p.x + 1) * r.stride + kSgmLead;
    }
    return p;
}

// Stores the minima of the row-to-row paths; returns the one along the row.
template <int kPaths>
inline std::int16_t store_mins(const PathRow& r, const PixelRefs& p, const std::int16_t best[4]) {
    const std::size_t per_direction = static_cast<std::size_t>(r.width + 2);
    for (int k = 0; k < kPaths - 1; ++k) r.cur_min[k * per_direction + p.x + 1] = best[k + 1];
    return best[0];
}

template <int kPaths>
void path_row_scalar(const PathRow& r) {
    std::int16_t horiz_min = 0;
    for (int ix = 0; ix < r.width; ++ix) {
        const PixelRefs p = pixel_refs<kPaths>(r, ix, horiz_min);
        std::int16_t best[4] = {kSgmPadCost, kSgmPadCost, kSgmPadCost, kSgmPadCost};
        for (int d = 0; d < r.lanes; ++d) {
            unsigned total = p.sum_in != nullptr ? p.sum_in[d] : 0u;
            for (int k = 0; k < kPaths; ++k) {
                const std::int16_t* q = p.prev[k] + d;
                const int side = std::min(q[-1], q[1]) + r.p1;
                const int m = std::min({static_cast<int>(q[0]), side, static_cast<int>(p.jump[k])});
                const auto v = static_cast<std::int16_t>(static_cast<std::int16_t>(p.cost[d]) + m -
                                                         p.prev_min[k]);
                p.out[k][d] = v;
                best[k] = std::min(best[k], v);
                total += static_cast<std::uint16_t>(v);
            }
            p.sum_out[d] = static_cast<std::uint16_t>(total);
        }
        horiz_min = store_mins<kPaths>(r, p, best);
    }
}

// The neighbours of vector v in a path vector: lo[i] = lane i - 1 (lane 15 of `before` for
// i = 0), hi[i] = lane i + 1 (lane 0 of `after` for i = 15), built in registers.
DEPTHSIM_TARGET_AVX2 inline __m256i lanes_down_avx2(__m256i before, __m256i v) {
    return _mm256_alignr_epi8(v, _mm256_permute2x128_si256(before, v, 0x21), 14);
}
DEPTHSIM_TARGET_AVX2 inline __m256i lanes_up_avx2(__m256i v, __m256i after) {
    return _mm256_alignr_epi8(_mm256_permute2x128_si256(v, after, 0x21), v, 2);
}

template <int kPaths>
DEPTHSIM_TARGET_AVX2 void path_row_avx2(const PathRow& r) {
    const __m256i vp1 = _mm256_set1_epi16(r.p1);
    const __m256i sentinel = _mm256_set1_epi16(kSgmPadCost);
    std::int16_t horiz_min = 0;
    for (int ix = 0; ix < r.width; ++ix) {
        const PixelRefs p = pixel_refs<kPaths>(r, ix, horiz_min);
        __m256i pm[4], jump[4], best[4];
        for (int k = 0; k < 4; ++k) {
            pm[k] = _mm256_set1_epi16(p.prev_min[k]);
            jump[k] = _mm256_set1_epi16(p.jump[k]);
            best[k] = sentinel;
        }
        // The path along the row reads the vector the previous pixel has just stored: whole,
        // aligned vectors (which the store forwards), the lane shifts in registers.
        const auto* hp = reinterpret_cast<const __m256i*>(p.prev[0]);
        __m256i before = sentinel, mid = _mm256_load_si256(hp);
        for (int d = 0, j = 0; d < r.lanes; d += 16, ++j) {
            const __m256i c = _mm256_load_si256(reinterpret_cast<const __m256i*>(p.cost + d));
            __m256i total = p.sum_in != nullptr
                                ? _mm256_load_si256(reinterpret_cast<const __m256i*>(p.sum_in + d))
                                : _mm256_setzero_si256();
            const __m256i after = d + 16 < r.lanes ? _mm256_load_si256(hp + j + 1) : sentinel;
            for (int k = 0; k < kPaths; ++k) {
                const std::int16_t* q = p.prev[k] + d;
                __m256i lo, centre, hi;
                if (k == 0) {
                    lo = lanes_down_avx2(before, mid);
                    centre = mid;
                    hi = lanes_up_avx2(mid, after);
                } else {
                    lo = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(q - 1));
                    centre = _mm256_load_si256(reinterpret_cast<const __m256i*>(q));
                    hi = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(q + 1));
                }
                const __m256i side = _mm256_add_epi16(_mm256_min_epi16(lo, hi), vp1);
                const __m256i m = _mm256_min_epi16(_mm256_min_epi16(centre, side), jump[k]);
                const __m256i v = _mm256_sub_epi16(_mm256_add_epi16(c, m), pm[k]);
                _mm256_store_si256(reinterpret_cast<__m256i*>(p.out[k] + d), v);
                best[k] = _mm256_min_epi16(best[k], v);
                total = _mm256_add_epi16(total, v);
            }
            before = mid;
            mid = after;
            auto* out = reinterpret_cast<__m256i*>(p.sum_out + d);
            if (r.stream) {
                _mm256_stream_si256(out, total);
            } else {
                _mm256_store_si256(out, total);
            }
        }
        std::int16_t mins[4];
        for (int k = 0; k < kPaths; ++k)
            mins[k] = static_cast<std::int16_t>(hmin_epu16_avx2(best[k]));
        horiz_min = store_mins<kPaths>(r, p, mins);
    }
    if (r.stream) _mm_sfence();
}

// GCC 12's AVX-512 headers trip its own uninitialised-value warnings (the "undefined"
// pass-through operand of the unmasked intrinsics).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

// The 4 horizontal minima of b[0 .. 3] at once: the 128-bit quarters of all four gathered
// pairwise (quarter k of the result is b[k]'s), then each quarter's 8 lanes folded.
DEPTHSIM_TARGET_AVX512 inline void hmin4_avx512(const __m512i b[4], std::int16_t out[4]) {
    const __m512i m01 = _mm512_min_epu16(_mm512_shuffle_i64x2(b[0], b[1], 0x44),
                                         _mm512_shuffle_i64x2(b[0], b[1], 0xEE));
    const __m512i m23 = _mm512_min_epu16(_mm512_shuffle_i64x2(b[2], b[3], 0x44),
                                         _mm512_shuffle_i64x2(b[2], b[3], 0xEE));
    __m512i m = _mm512_min_epu16(_mm512_shuffle_i64x2(m01, m23, 0x88),
                                 _mm512_shuffle_i64x2(m01, m23, 0xDD));
    m = _mm512_min_epu16(m, _mm512_shuffle_epi32(m, _MM_PERM_BADC));
    m = _mm512_min_epu16(m, _mm512_shuffle_epi32(m, _MM_PERM_CDAB));
    m = _mm512_min_epu16(m, _mm512_srli_epi32(m, 16));  // the high word gets min(., 0): unused
    alignas(64) std::int16_t lanes[32];
    _mm512_store_si512(lanes, m);
    for (int k = 0; k < 4; ++k) out[k] = lanes[8 * k];
}

// The constants of the AVX-512 row loop: P1, the sentinel, and the lane indices of the
// neighbours d - 1 and d + 1 of the path along the row (permutex2var(a, index, b) picks lane
// index of a:b, a: 0 .. 31, b: 32 .. 63).
struct RowConstants {
    __m512i vp1, sentinel, lanes_down, lanes_up;
};

DEPTHSIM_TARGET_AVX512 inline RowConstants row_constants_avx512(std::int16_t p1) {
    alignas(64) std::int16_t down[32], up[32];
    for (int i = 0; i < 32; ++i) {
        down[i] = static_cast<std::int16_t>(31 + i);  // lane i - 1: a[31], then b[i - 1]
        up[i] = static_cast<std::int16_t>(i + 1);     // lane i + 1: a[i + 1], then b[0]
    }
    return {_mm512_set1_epi16(p1), _mm512_set1_epi16(kSgmPadCost), _mm512_load_si512(down),
            _mm512_load_si512(up)};
}

// Pixel number ix of row r (in sweep order): its kPaths path vectors, the sum, and the
// minima; `horiz_min` is the path along the row's minimum, of the previous pixel on entry.
template <int kPaths>
DEPTHSIM_TARGET_AVX512 __attribute__((always_inline)) inline void pixel_avx512(
    const PathRow& r, int ix, std::int16_t& horiz_min, const RowConstants& k0) {
    const PixelRefs p = pixel_refs<kPaths>(r, ix, horiz_min);
    __m512i pm[4], jump[4], best[4];
    for (int k = 0; k < kPaths; ++k) {
        pm[k] = _mm512_set1_epi16(p.prev_min[k]);
        jump[k] = _mm512_set1_epi16(p.jump[k]);
        best[k] = k0.sentinel;
    }
    // The path along the row reads the vector the previous pixel has just stored: whole,
    // aligned vectors (which the store forwards), the lane shifts in registers.
    const std::int16_t* hp = p.prev[0];
    __m512i before = k0.sentinel, mid = _mm512_load_si512(hp);
    for (int d = 0; d < r.lanes; d += 32) {
        const __m512i c = _mm512_load_si512(p.cost + d);
        __m512i total =
            p.sum_in != nullptr ? _mm512_load_si512(p.sum_in + d) : _mm512_setzero_si512();
        const __m512i after = d + 32 < r.lanes ? _mm512_load_si512(hp + d + 32) : k0.sentinel;
        for (int k = 0; k < kPaths; ++k) {
            const std::int16_t* q = p.prev[k] + d;
            __m512i lo, centre, hi;
            if (k == 0) {
                lo = _mm512_permutex2var_epi16(before, k0.lanes_down, mid);
                centre = mid;
                hi = _mm512_permutex2var_epi16(mid, k0.lanes_up, after);
            } else {
                lo = _mm512_loadu_si512(q - 1);
                centre = _mm512_load_si512(q);
                hi = _mm512_loadu_si512(q + 1);
            }
            const __m512i side = _mm512_add_epi16(_mm512_min_epi16(lo, hi), k0.vp1);
            const __m512i m = _mm512_min_epi16(_mm512_min_epi16(centre, side), jump[k]);
            const __m512i v = _mm512_sub_epi16(_mm512_add_epi16(c, m), pm[k]);
            _mm512_store_si512(p.out[k] + d, v);
            best[k] = _mm512_min_epi16(best[k], v);
            total = _mm512_add_epi16(total, v);
        }
        before = mid;
        mid = after;
        if (r.stream) {
            _mm512_stream_si512(reinterpret_cast<__m512i*>(p.sum_out + d), total);
        } else {
            _mm512_store_si512(p.sum_out + d, total);
        }
    }
    std::int16_t mins[4];
    if constexpr (kPaths == 4) {
        hmin4_avx512(best, mins);
    } else {
        mins[0] = static_cast<std::int16_t>(hmin_epu16_avx512(best[0]));
    }
    horiz_min = store_mins<kPaths>(r, p, mins);
}

template <int kPaths>
DEPTHSIM_TARGET_AVX512 void path_row_avx512(const PathRow& r) {
    const RowConstants k0 = row_constants_avx512(r.p1);
    std::int16_t horiz_min = 0;
    for (int ix = 0; ix < r.width; ++ix) pixel_avx512<kPaths>(r, ix, horiz_min, k0);
    if (r.stream) _mm_sfence();
}

// path_row_avx512<1> on two rows (not streamed), their pixel steps in turn.
DEPTHSIM_TARGET_AVX512 void along_two_avx512(const PathRow* rows) {
    const RowConstants k0 = row_constants_avx512(rows[0].p1);
    std::int16_t horiz_min[2] = {0, 0};
    for (int ix = 0; ix < rows[0].width; ++ix) {
        pixel_avx512<1>(rows[0], ix, horiz_min[0], k0);
        pixel_avx512<1>(rows[1], ix, horiz_min[1], k0);
    }
}
#pragma GCC diagnostic pop

template <sim::SimdLevel kLevel>
void along_rows(const PathRow* rows, int count) {
    const PathRowKernel one = kLevel == sim::SimdLevel::kScalar ? path_row_scalar<1>
                              : kLevel == sim::SimdLevel::kAvx2 ? path_row_avx2<1>
                                                                : path_row_avx512<1>;
    for (int i = 0; i < count; ++i) {
        DS_CHECK(!rows[i].stream && rows[i].step == -1 && rows[i].width == rows[0].width &&
                     rows[i].lanes == rows[0].lanes && rows[i].p1 == rows[0].p1,
                 "rows of one kind");
    }
    int i = 0;
    if constexpr (kLevel == sim::SimdLevel::kAvx512) {
        for (; i + 2 <= count; i += 2) along_two_avx512(rows + i);
    }
    for (; i < count; ++i) one(rows[i]);
}

}  // namespace

AlongRowsKernel along_rows_kernel(sim::SimdLevel level) {
    sim::require_simd_level(level);
    switch (level) {
        case sim::SimdLevel::kScalar:
            return along_rows<sim::SimdLevel::kScalar>;
        case sim::SimdLevel::kAvx2:
            return along_rows<sim::SimdLevel::kAvx2>;
        case sim::SimdLevel::kAvx512:
            return along_rows<sim::SimdLevel::kAvx512>;
    }
    return along_rows<sim::SimdLevel::kScalar>;
}

PathRowKernel path_row_kernel(sim::SimdLevel level, int paths) {
    sim::require_simd_level(level);
    DS_CHECK(paths == 1 || paths == 4, "paths {}", paths);
    const bool four = paths == 4;
    switch (level) {
        case sim::SimdLevel::kScalar:
            return four ? path_row_scalar<4> : path_row_scalar<1>;
        case sim::SimdLevel::kAvx2:
            return four ? path_row_avx2<4> : path_row_avx2<1>;
        case sim::SimdLevel::kAvx512:
            return four ? path_row_avx512<4> : path_row_avx512<1>;
    }
    return path_row_scalar<4>;
}

}  // namespace depthsim::estimators::stereo
