// The lane kernels of sim/rng_lanes.h (Philox4x32-10, Box–Muller normals, Poisson
// deviates), templates over an Isa (sim/simd_lanes.h) for the level parts that build on them
// (sim/rng_lanes_level.h, sensors/pixel/pixel_kernel_level.h). A level part itself: no
// include guard, included in each level's namespace by sim/simd_lanes_levels.h, after
// sim/rng_lanes.h; it brings the lane math (sim/simd_lanes_math.h) with it.

#ifndef DEPTHSIM_LANES_LEVEL_PART
#error "sim/rng_lanes_kernels.h is a level part: include it through sim/simd_lanes_levels.h"
#endif

#include "sim/simd_lanes_math.h"

/// Lanes 0, 1, 2, ... as 32-bit words.
template <class Isa>
inline typename Isa::U32 lane_index() {
    typename Isa::U32 v{};
    for (int i = 0; i < Isa::kLanes; ++i) v[i] = static_cast<std::uint32_t>(i);
    return v;
}

/// Philox4x32-10 (sim/rng.cpp) on 4 words of counter per lane, in place.
template <class Isa>
inline void philox4x32(typename Isa::U32 (&c)[4], const sim::RngKey& key) {
    using U32 = typename Isa::U32;
    std::uint32_t k0 = key.words[0], k1 = key.words[1];
    for (int round = 0; round < 10; ++round) {
        U32 hi0, lo0, hi1, lo1;
        Isa::mulhilo(c[0], 0xD2511F53u, hi0, lo0);
        Isa::mulhilo(c[2], 0xCD9E8D57u, hi1, lo1);
        const U32 next0 = hi1 ^ c[1] ^ k0;
        const U32 next2 = hi0 ^ c[3] ^ k1;
        c[0] = next0;
        c[1] = lo1;
        c[2] = next2;
        c[3] = lo0;
        k0 += 0x9E3779B9u;
        k1 += 0xBB67AE85u;
    }
}

/// Block 0 of pixels `pixel` (one a lane) of `stream`.
template <class Isa>
inline void first_block(const sim::LaneStream& stream, typename Isa::U32 pixel,
                        typename Isa::U32 (&w)[4]) {
    using U32 = typename Isa::U32;
    w[0] = pixel;
    w[1] = splat<U32>(stream.sample);
    w[2] = splat<U32>(stream.frame);
    w[3] = splat<U32>(0u);
    philox4x32<Isa>(w, stream.key);
}

/// A uniform number in (0, 1] from all 32 bits of w: (w + 1/2) 2^-32, exact where it
/// matters (below 2^-8: the tail of the normal), so -2 ln u <= 45.7 (|z| <= 6.76).
template <class Isa>
inline typename Isa::F32 open_unit(typename Isa::U32 w) {
    using F32 = typename Isa::F32;
    using I32 = typename Isa::I32;
    const F32 high = __builtin_convertvector(reinterpret_cast<I32>(w >> 8), F32);
    const F32 low =
        (__builtin_convertvector(reinterpret_cast<I32>(w & 0xffu), F32) + 0.5f) * 0x1p-8f;
    return (high + low) * 0x1p-24f;
}

/// Two independent standard normal deviates from two words (Box–Muller: radius from w0,
/// angle from w1).
template <class Isa>
inline void box_muller(typename Isa::U32 w0, typename Isa::U32 w1, typename Isa::F32& z0,
                       typename Isa::F32& z1) {
    using F32 = typename Isa::F32;
    const F32 radius = sqrt_lanes_f<Isa>(-2.0f * log_lanes<Isa>(open_unit<Isa>(w0)));
    F32 s, c;
    sincos_turn<Isa>(w1, s, c);
    z0 = radius * c;
    z1 = radius * s;
}

/// The corrected normal approximation of sim::kPoissonExactBelow's comment, for lanes whose
/// mean is at least the threshold.
template <class Isa>
inline typename Isa::F64 poisson_normal_approximation(typename Isa::F64 mean, typename Isa::F64 z) {
    using F64 = typename Isa::F64;
    const F64 spread = sqrt_lanes(mean - 5.0 / 36.0);
    const F64 x = mean + spread * z + (z * z - 1.0) / 6.0 + 0.5;
    return floor_nonnegative<Isa>(select(x > 0.0, x, splat<F64>(0.0)));
}

/// Uniform numbers in [0, 1) with 53 bits from words `hi` and `lo` of the lanes of one half
/// (as RandomSequence::uniform: 27 bits of hi over 26 of lo).
template <class Isa>
inline typename Isa::F64 uniform53(typename Isa::U32h hi, typename Isa::U32h lo) {
    using F64 = typename Isa::F64;
    using I32h = typename Isa::I32h;
    // Both parts below 2^31 convert exactly as signed integers; the sum is below 2^53.
    const F64 high = __builtin_convertvector(reinterpret_cast<I32h>(hi >> 5), F64);
    const F64 low = __builtin_convertvector(reinterpret_cast<I32h>(lo >> 6), F64);
    return (high * 0x1p26 + low) * 0x1.0p-53;
}

/// Poisson deviates of the two halves of a vector's lanes (kLanes doubles, `mean[h]` with
/// the lanes' normal `z[h]` and uniform `u[h]`): exact below the threshold, by inversion
/// (k = the least k with u <= P(X <= k), the CDF summed term by term, p_k = p_{k-1} (mean
/// (1 / k)) from p_0 = e^-mean), and the corrected normal approximation at and above it.
/// Lanes whose mean is not positive give 0. The lanes still searching at step k all stand at
/// k, so the step's reciprocal is one number for the vector; the two halves search in one
/// loop (two independent chains of multiplications).
template <class Isa>
inline void poisson(const typename Isa::F64 (&mean)[2], const typename Isa::F64 (&z)[2],
                    const typename Isa::F64 (&u)[2], typename Isa::F64 (&k)[2]) {
    using F64 = typename Isa::F64;
    using Mask = decltype(mean[0] < mean[0]);
    const F64 zero = splat<F64>(0.0);
    const F64 threshold = splat<F64>(sim::kPoissonExactBelow);
    bool all_approximate = true;
    F64 m[2], p[2], cdf[2];
    Mask searching[2];
    for (int h = 0; h < 2; ++h) {
        const Mask approximate = mean[h] >= sim::kPoissonExactBelow;
        k[h] = poisson_normal_approximation<Isa>(select(approximate, mean[h], threshold), z[h]);
        all_approximate = all_approximate && Isa::all(approximate);
    }
    if (all_approximate) return;
    for (int h = 0; h < 2; ++h) {
        const Mask exact = (mean[h] > 0.0) & (mean[h] < sim::kPoissonExactBelow);
        m[h] = select(exact, mean[h], zero);
        p[h] = exp_lanes<Isa>(-m[h]);
        cdf[h] = p[h];
        k[h] = select(mean[h] >= sim::kPoissonExactBelow, k[h], zero);
        searching[h] = exact & (u[h] > cdf[h]);
    }
    // A cap far beyond any draw below the threshold (P(X > 200) < 1e-70 for a mean of 32).
    for (int step = 1; step <= 200 && (Isa::any(searching[0]) || Isa::any(searching[1])); ++step) {
        const double s = step, inverse = 1.0 / s;
        for (int h = 0; h < 2; ++h) {
            k[h] = select(searching[h], splat<F64>(s), k[h]);
            p[h] = p[h] * (m[h] * inverse);
            cdf[h] = select(searching[h], cdf[h] + p[h], cdf[h]);
            searching[h] = searching[h] & (u[h] > cdf[h]);
        }
    }
}

/// Loads `n` values (at most a vector's) from `p` into a vector whose other lanes are 0.
template <typename V, typename T>
inline V load_partial(const T* p, int n) {
    V v{};
    if (n == static_cast<int>(sizeof(V) / sizeof(T))) {
        std::memcpy(&v, p, sizeof(V));  // one load
    } else {
        std::memcpy(&v, p, sizeof(T) * static_cast<std::size_t>(n));
    }
    return v;
}

/// Stores the first `n` lanes of `v` (at most all) to `p`.
template <typename V, typename T>
inline void store_partial(T* p, const V& v, int n) {
    if (n == static_cast<int>(sizeof(V) / sizeof(T))) {
        std::memcpy(p, &v, sizeof(V));
    } else {
        std::memcpy(p, &v, sizeof(T) * static_cast<std::size_t>(n));
    }
}
