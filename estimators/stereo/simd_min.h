#pragma once
// The horizontal minimum of uint16 lanes (SSE4.1 phminposuw after folding the halves), for
// the SGM path kernel and the winner search. Internal to estimators/stereo.

#include "sim/simd.h"

#include <immintrin.h>

#include <cstdint>

namespace depthsim::estimators::stereo {

// GCC 12's AVX-512 headers trip its own uninitialised-value warnings (the "undefined"
// pass-through operand of the unmasked intrinsics).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
DEPTHSIM_TARGET_AVX2 inline std::uint16_t hmin_epu16_avx2(__m256i v) {
    const __m128i m = _mm_min_epu16(_mm256_castsi256_si128(v), _mm256_extracti128_si256(v, 1));
    return static_cast<std::uint16_t>(_mm_cvtsi128_si32(_mm_minpos_epu16(m)) & 0xFFFF);
}

DEPTHSIM_TARGET_AVX512 inline std::uint16_t hmin_epu16_avx512(__m512i v) {
    return hmin_epu16_avx2(
        _mm256_min_epu16(_mm512_castsi512_si256(v), _mm512_extracti64x4_epi64(v, 1)));
}
#pragma GCC diagnostic pop

}  // namespace depthsim::estimators::stereo
