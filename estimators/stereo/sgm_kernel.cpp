// The 4-path SGM pixel step in scalar, AVX2 and AVX-512BW code (see sgm_kernel.h).
//
// Per lane d and path k (no term overflows int16, see sgm_kernel.h):
//   m = min(prev[d], min(prev[d - 1], prev[d + 1]) + P1, prev_min + P2)
//   L = cost[d] + m - prev_min
// Path costs are >= 0 (m >= prev_min), so the unsigned horizontal minimum (SSE4.1
// phminposuw) is the signed one.

#include "estimators/stereo/sgm_kernel.h"

#include "sim/error.h"

#include <immintrin.h>

#include <algorithm>

namespace depthsim::estimators::stereo {

namespace {

void path_pixel_scalar(PathPixel& px, const std::uint16_t* cost, std::uint16_t* sum, int lanes,
                       std::int16_t p1, bool accumulate) {
    std::int16_t best[4] = {kSgmPadCost, kSgmPadCost, kSgmPadCost, kSgmPadCost};
    for (int d = 0; d < lanes; ++d) {
        unsigned total = accumulate ? sum[d] : 0u;
        for (int k = 0; k < 4; ++k) {
            const std::int16_t* p = px.prev[k] + d;
            const int side = std::min(p[-1], p[1]) + p1;
            const int m = std::min({static_cast<int>(p[0]), side, px.prev_min[k] + px.p2[k]});
            const auto v = static_cast<std::int16_t>(static_cast<std::int16_t>(cost[d]) + m -
                                                     px.prev_min[k]);
            px.out[k][d] = v;
            best[k] = std::min(best[k], v);
            total += static_cast<std::uint16_t>(v);
        }
        sum[d] = static_cast<std::uint16_t>(total);
    }
    for (int k = 0; k < 4; ++k) px.out_min[k] = best[k];
}

__attribute__((target("avx2"))) inline std::int16_t hmin_avx2(__m256i v) {
    const __m128i m = _mm_min_epu16(_mm256_castsi256_si128(v), _mm256_extracti128_si256(v, 1));
    return static_cast<std::int16_t>(_mm_cvtsi128_si32(_mm_minpos_epu16(m)) & 0xFFFF);
}

__attribute__((target("avx2"))) void path_pixel_avx2(PathPixel& px, const std::uint16_t* cost,
                                                     std::uint16_t* sum, int lanes,
                                                     std::int16_t p1, bool accumulate) {
    const __m256i vp1 = _mm256_set1_epi16(p1);
    __m256i pm[4], jump[4], best[4];
    for (int k = 0; k < 4; ++k) {
        pm[k] = _mm256_set1_epi16(px.prev_min[k]);
        jump[k] = _mm256_set1_epi16(static_cast<std::int16_t>(px.prev_min[k] + px.p2[k]));
        best[k] = _mm256_set1_epi16(kSgmPadCost);
    }
    for (int d = 0; d < lanes; d += 16) {
        const __m256i c = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(cost + d));
        __m256i total = accumulate ? _mm256_loadu_si256(reinterpret_cast<const __m256i*>(sum + d))
                                   : _mm256_setzero_si256();
        for (int k = 0; k < 4; ++k) {
            const std::int16_t* p = px.prev[k] + d;
            const __m256i lo = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p - 1));
            const __m256i mid = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p));
            const __m256i hi = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p + 1));
            const __m256i side = _mm256_add_epi16(_mm256_min_epi16(lo, hi), vp1);
            const __m256i m = _mm256_min_epi16(_mm256_min_epi16(mid, side), jump[k]);
            const __m256i v = _mm256_sub_epi16(_mm256_add_epi16(c, m), pm[k]);
            _mm256_storeu_si256(reinterpret_cast<__m256i*>(px.out[k] + d), v);
            best[k] = _mm256_min_epi16(best[k], v);
            total = _mm256_add_epi16(total, v);
        }
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(sum + d), total);
    }
    for (int k = 0; k < 4; ++k) px.out_min[k] = hmin_avx2(best[k]);
}

// GCC 12's AVX-512 headers trip its own uninitialised-value warnings (the "undefined"
// pass-through operand of the unmasked intrinsics).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
__attribute__((target("avx512bw"))) inline std::int16_t hmin_avx512(__m512i v) {
    const __m256i h = _mm256_min_epu16(_mm512_castsi512_si256(v), _mm512_extracti64x4_epi64(v, 1));
    const __m128i m = _mm_min_epu16(_mm256_castsi256_si128(h), _mm256_extracti128_si256(h, 1));
    return static_cast<std::int16_t>(_mm_cvtsi128_si32(_mm_minpos_epu16(m)) & 0xFFFF);
}

__attribute__((target("avx512bw"))) void path_pixel_avx512(PathPixel& px,
                                                           const std::uint16_t* cost,
                                                           std::uint16_t* sum, int lanes,
                                                           std::int16_t p1, bool accumulate) {
    const __m512i vp1 = _mm512_set1_epi16(p1);
    __m512i pm[4], jump[4], best[4];
    for (int k = 0; k < 4; ++k) {
        pm[k] = _mm512_set1_epi16(px.prev_min[k]);
        jump[k] = _mm512_set1_epi16(static_cast<std::int16_t>(px.prev_min[k] + px.p2[k]));
        best[k] = _mm512_set1_epi16(kSgmPadCost);
    }
    for (int d = 0; d < lanes; d += 32) {
        const __m512i c = _mm512_loadu_si512(cost + d);
        __m512i total = accumulate ? _mm512_loadu_si512(sum + d) : _mm512_setzero_si512();
        for (int k = 0; k < 4; ++k) {
            const std::int16_t* p = px.prev[k] + d;
            const __m512i lo = _mm512_loadu_si512(p - 1);
            const __m512i mid = _mm512_loadu_si512(p);
            const __m512i hi = _mm512_loadu_si512(p + 1);
            const __m512i side = _mm512_add_epi16(_mm512_min_epi16(lo, hi), vp1);
            const __m512i m = _mm512_min_epi16(_mm512_min_epi16(mid, side), jump[k]);
            const __m512i v = _mm512_sub_epi16(_mm512_add_epi16(c, m), pm[k]);
            _mm512_storeu_si512(px.out[k] + d, v);
            best[k] = _mm512_min_epi16(best[k], v);
            total = _mm512_add_epi16(total, v);
        }
        _mm512_storeu_si512(sum + d, total);
    }
    for (int k = 0; k < 4; ++k) px.out_min[k] = hmin_avx512(best[k]);
}
#pragma GCC diagnostic pop

}  // namespace

SimdLevel best_simd_level() {
    if (__builtin_cpu_supports("avx512bw")) return SimdLevel::kAvx512;
    if (__builtin_cpu_supports("avx2")) return SimdLevel::kAvx2;
    return SimdLevel::kScalar;
}

std::vector<SimdLevel> supported_simd_levels() {
    std::vector<SimdLevel> out{SimdLevel::kScalar};
    const SimdLevel best = best_simd_level();
    if (best != SimdLevel::kScalar) out.push_back(SimdLevel::kAvx2);
    if (best == SimdLevel::kAvx512) out.push_back(SimdLevel::kAvx512);
    return out;
}

PathKernel path_kernel(SimdLevel level) {
    DS_CHECK(static_cast<int>(level) <= static_cast<int>(best_simd_level()),
             "SIMD level {} not supported by this CPU", static_cast<int>(level));
    switch (level) {
        case SimdLevel::kScalar: return path_pixel_scalar;
        case SimdLevel::kAvx2: return path_pixel_avx2;
        case SimdLevel::kAvx512: return path_pixel_avx512;
    }
    return path_pixel_scalar;
}

}  // namespace depthsim::estimators::stereo
