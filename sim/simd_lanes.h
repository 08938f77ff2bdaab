#pragma once
#define DEPTHSIM_SIMD_LANES_H_INCLUDED 1
// Kernels written once for every SIMD level (sim/simd.h). A kernel is a function template
// over an instruction set, `Isa` = IsaSse2, IsaAvx2 or IsaAvx512 below, each of which names
// its lane count, its vector types (GCC vector extensions, which clang shares: +, *, <, ?:
// act lane by lane) and the few operations that need an intrinsic. Each type fills one
// register: 32-bit lanes (kLanes of them) for the random numbers, and doubles in two halves
// of kLanes / 2 (GCC splits wider vectors' comparisons into scalar code).
//
// A file's kernels are compiled once per level by sim/simd_lanes_levels.h: it includes the
// file's level part (a header without an include guard) once in each of the namespaces
// sse2, avx2 and avx512, inside a region compiled for that level (sim/simd.h), with
// `LevelIsa` naming the level's Isa. The lane math (sim/simd_lanes_math.h) and the random
// numbers (sim/rng_lanes_kernels.h) are such parts too, so that every function a kernel
// calls is compiled for its level: clang refuses a wide vector passed across functions
// compiled for different widths, and GCC inlines only into a function whose target has the
// callee's. The entry functions are `flatten` (DEPTHSIM_LANES_ENTRY): the whole kernel is
// inlined into them.
//
// Why every level gives the same bits: each lane computes the same sequence of IEEE
// operations (add, multiply, divide, square root, conversions, comparisons), each correctly
// rounded, in the same order; only how many lanes one instruction carries differs.
// Transcendentals are the polynomials of sim/simd_lanes_math.h, never libm's, whose vector
// and scalar forms may round differently. The files that instantiate kernels are built with
// -ffp-contract=off (no fused multiply-add on the levels that have one), -fno-math-errno (so
// that a square root over lanes stays the IEEE instruction) and -Wno-psabi (vectors wider
// than the baseline's registers pass only between functions of one level, whatever GCC's
// ABI note says).

#include "sim/simd.h"

#include <immintrin.h>

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace depthsim::sim::lanes {

/// The x86-64 baseline: 4 lanes of SSE2 (2 of doubles).
struct IsaSse2 {
    static constexpr int kLanes = 4;
    using U32 = std::uint32_t __attribute__((vector_size(16)));
    using I32 = std::int32_t __attribute__((vector_size(16)));
    using F32 = float __attribute__((vector_size(16)));
    using F32h = float __attribute__((vector_size(8)));
    using U32h = std::uint32_t __attribute__((vector_size(8)));
    using I32h = std::int32_t __attribute__((vector_size(8)));
    using F64 = double __attribute__((vector_size(16)));
    using U64 = std::uint64_t __attribute__((vector_size(16)));
    static F32h low(F32 x) { return __builtin_shufflevector(x, x, 0, 1); }
    static F32h high(F32 x) { return __builtin_shufflevector(x, x, 2, 3); }
    static U32h low(U32 x) { return __builtin_shufflevector(x, x, 0, 1); }
    static U32h high(U32 x) { return __builtin_shufflevector(x, x, 2, 3); }
    /// Whether any / every lane of a comparison mask of doubles is set.
    template <typename M>
    static bool any(M mask) {
        return _mm_movemask_pd(reinterpret_cast<__m128d>(mask)) != 0;
    }
    template <typename M>
    static bool all(M mask) {
        return _mm_movemask_pd(reinterpret_cast<__m128d>(mask)) == 0x3;
    }

    /// The high and low 32 bits of a[i] * m (SSE2 has no 32-bit multiply-high: the even
    /// and odd lanes' 64-bit products, recombined).
    static inline void mulhilo(U32 a, std::uint32_t m, U32& hi, U32& lo) {
        const __m128i va = reinterpret_cast<__m128i>(a);
        const __m128i vm = _mm_set1_epi32(static_cast<int>(m));
        const __m128i even = _mm_mul_epu32(va, vm);
        const __m128i odd = _mm_mul_epu32(_mm_srli_epi64(va, 32), vm);
        const __m128i low_half = _mm_set_epi32(0, -1, 0, -1);
        hi = reinterpret_cast<U32>(
            _mm_or_si128(_mm_srli_epi64(even, 32), _mm_andnot_si128(low_half, odd)));
        lo = reinterpret_cast<U32>(
            _mm_or_si128(_mm_and_si128(low_half, even), _mm_slli_epi64(odd, 32)));
    }
};

/// SimdLevel::kAvx2: 8 lanes (4 of doubles).
struct IsaAvx2 {
    static constexpr int kLanes = 8;
    using U32 = std::uint32_t __attribute__((vector_size(32)));
    using I32 = std::int32_t __attribute__((vector_size(32)));
    using F32 = float __attribute__((vector_size(32)));
    using F32h = float __attribute__((vector_size(16)));
    using U32h = std::uint32_t __attribute__((vector_size(16)));
    using I32h = std::int32_t __attribute__((vector_size(16)));
    using F64 = double __attribute__((vector_size(32)));
    using U64 = std::uint64_t __attribute__((vector_size(32)));
    DEPTHSIM_TARGET_AVX2 static F32h low(F32 x) {
        return __builtin_shufflevector(x, x, 0, 1, 2, 3);
    }
    DEPTHSIM_TARGET_AVX2 static F32h high(F32 x) {
        return __builtin_shufflevector(x, x, 4, 5, 6, 7);
    }
    DEPTHSIM_TARGET_AVX2 static U32h low(U32 x) {
        return __builtin_shufflevector(x, x, 0, 1, 2, 3);
    }
    DEPTHSIM_TARGET_AVX2 static U32h high(U32 x) {
        return __builtin_shufflevector(x, x, 4, 5, 6, 7);
    }
    template <typename M>
    DEPTHSIM_TARGET_AVX2 static bool any(M mask) {
        return _mm256_movemask_pd(reinterpret_cast<__m256d>(mask)) != 0;
    }
    template <typename M>
    DEPTHSIM_TARGET_AVX2 static bool all(M mask) {
        return _mm256_movemask_pd(reinterpret_cast<__m256d>(mask)) == 0xf;
    }

    DEPTHSIM_TARGET_AVX2 static inline void mulhilo(U32 a, std::uint32_t m, U32& hi, U32& lo) {
        const __m256i va = reinterpret_cast<__m256i>(a);
        const __m256i vm = _mm256_set1_epi32(static_cast<int>(m));
        const __m256i even = _mm256_mul_epu32(va, vm);
        const __m256i odd = _mm256_mul_epu32(_mm256_srli_epi64(va, 32), vm);
        hi = reinterpret_cast<U32>(_mm256_blend_epi32(_mm256_srli_epi64(even, 32), odd, 0xAA));
        lo = reinterpret_cast<U32>(_mm256_blend_epi32(even, _mm256_slli_epi64(odd, 32), 0xAA));
    }
};

// GCC 12's AVX-512 headers trip its own uninitialised-value warnings (the "undefined"
// pass-through operand of the unmasked intrinsics).
#if !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
/// SimdLevel::kAvx512: 16 lanes (8 of doubles).
struct IsaAvx512 {
    static constexpr int kLanes = 16;
    using U32 = std::uint32_t __attribute__((vector_size(64)));
    using I32 = std::int32_t __attribute__((vector_size(64)));
    using F32 = float __attribute__((vector_size(64)));
    using F32h = float __attribute__((vector_size(32)));
    using U32h = std::uint32_t __attribute__((vector_size(32)));
    using I32h = std::int32_t __attribute__((vector_size(32)));
    using F64 = double __attribute__((vector_size(64)));
    using U64 = std::uint64_t __attribute__((vector_size(64)));
    DEPTHSIM_TARGET_AVX512 static F32h low(F32 x) {
        return __builtin_shufflevector(x, x, 0, 1, 2, 3, 4, 5, 6, 7);
    }
    DEPTHSIM_TARGET_AVX512 static F32h high(F32 x) {
        return __builtin_shufflevector(x, x, 8, 9, 10, 11, 12, 13, 14, 15);
    }
    DEPTHSIM_TARGET_AVX512 static U32h low(U32 x) {
        return __builtin_shufflevector(x, x, 0, 1, 2, 3, 4, 5, 6, 7);
    }
    DEPTHSIM_TARGET_AVX512 static U32h high(U32 x) {
        return __builtin_shufflevector(x, x, 8, 9, 10, 11, 12, 13, 14, 15);
    }
    template <typename M>
    DEPTHSIM_TARGET_AVX512 static bool any(M mask) {
        const __m512i m = reinterpret_cast<__m512i>(mask);
        return _mm512_test_epi64_mask(m, m) != 0;
    }
    template <typename M>
    DEPTHSIM_TARGET_AVX512 static bool all(M mask) {
        const __m512i m = reinterpret_cast<__m512i>(mask);
        return _mm512_test_epi64_mask(m, m) == 0xff;
    }

    DEPTHSIM_TARGET_AVX512 static inline void mulhilo(U32 a, std::uint32_t m, U32& hi, U32& lo) {
        const __m512i va = reinterpret_cast<__m512i>(a);
        const __m512i vm = _mm512_set1_epi32(static_cast<int>(m));
        const __m512i even = _mm512_mul_epu32(va, vm);
        const __m512i odd = _mm512_mul_epu32(_mm512_srli_epi64(va, 32), vm);
        hi = reinterpret_cast<U32>(
            _mm512_mask_blend_epi32(0xAAAA, _mm512_srli_epi64(even, 32), odd));
        lo = reinterpret_cast<U32>(
            _mm512_mask_blend_epi32(0xAAAA, even, _mm512_slli_epi64(odd, 32)));
    }
};
#if !defined(__clang__)
#pragma GCC diagnostic pop
#endif

}  // namespace depthsim::sim::lanes

/// A level's entry function: `flatten` (sim/simd_lanes_levels.h compiles it for its level).
#define DEPTHSIM_LANES_ENTRY __attribute__((flatten))
