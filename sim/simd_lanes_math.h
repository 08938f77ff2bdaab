// The lane math of the SIMD kernels (sim/simd_lanes.h): selects, conversions, square roots,
// e^x, ln x and sin/cos of a turn, written once over an `Isa`. A level part: no include
// guard, included in each level's namespace by sim/rng_lanes_kernels.h (sim/simd_lanes_levels.h).

#ifndef DEPTHSIM_LANES_LEVEL_PART
#error "sim/simd_lanes_math.h is a level part: include it through sim/simd_lanes_levels.h"
#endif

/// A vector with every lane `x`.
template <typename V, typename T>
inline V splat(T x) {
    return V{} + x;
}

/// Lane i of `a` where mask lane i is set (all ones), else of `b`.
template <typename M, typename V>
inline V select(M mask, V a, V b) {
    return mask ? a : b;
}

/// The low and high halves of float lanes widened to double (exact).
template <class Isa>
inline typename Isa::F64 low_f64(typename Isa::F32 x) {
    return __builtin_convertvector(Isa::low(x), typename Isa::F64);
}
template <class Isa>
inline typename Isa::F64 high_f64(typename Isa::F32 x) {
    return __builtin_convertvector(Isa::high(x), typename Isa::F64);
}

/// IEEE square root of every lane (the instruction: the files are built -fno-math-errno).
template <typename V>
inline V sqrt_lanes(V x) {
    V r;
    for (int i = 0; i < static_cast<int>(sizeof(V) / sizeof(x[0])); ++i)
        r[i] = __builtin_sqrt(x[i]);
    return r;
}
template <class Isa>
inline typename Isa::F32 sqrt_lanes_f(typename Isa::F32 x) {
    typename Isa::F32 r;
    for (int i = 0; i < Isa::kLanes; ++i) r[i] = __builtin_sqrtf(x[i]);
    return r;
}

/// floor(x) of lanes x >= 0 (NaN and negative lanes are not allowed): adding and
/// subtracting 2^52 rounds to an integer (round to nearest), then one down where that went
/// up; lanes at or above 2^52 are integers already.
template <class Isa>
inline typename Isa::F64 floor_nonnegative(typename Isa::F64 x) {
    using F64 = typename Isa::F64;
    const F64 big = splat<F64>(0x1p52);
    F64 r = (x + big) - big;
    r = select(r > x, r - 1.0, r);
    return select(x < big, r, x);
}

/// Integer-valued lanes in [0, 2^32) as uint32: the low word of x + 2^52's bits.
template <class Isa>
inline typename Isa::U32h to_u32_exact(typename Isa::F64 x) {
    const auto bits = reinterpret_cast<typename Isa::U64>(x + 0x1p52);
    return __builtin_convertvector(bits, typename Isa::U32h);
}

/// e^x for double lanes x in [-700, 0] (the sampler's range; others are not allowed):
/// x = n ln 2 + r with |r| <= ln 2 / 2 (Cody–Waite, fdlibm's split of ln 2, so n ln2_hi is
/// exact), e^r by its Taylor series to r^13 (error below 1e-17), and 2^n from the exponent
/// bits. About 1 ulp.
template <class Isa>
inline typename Isa::F64 exp_lanes(typename Isa::F64 x) {
    using F64 = typename Isa::F64;
    using U64 = typename Isa::U64;
    const F64 round = splat<F64>(0x1.8p52);  // adding it rounds to an integer in the low bits
    const F64 shifted = x * 1.44269504088896338700e+00 + round;
    const F64 n = shifted - round;
    const F64 r = (x - n * 6.93147180369123816490e-01) - n * 1.90821492927058770002e-10;
    F64 e = splat<F64>(1.0 / 6227020800.0);  // 1 / 13!
    constexpr double kInverseFactorial[] = {1.0 / 479001600.0,
                                            1.0 / 39916800.0,
                                            1.0 / 3628800.0,
                                            1.0 / 362880.0,
                                            1.0 / 40320.0,
                                            1.0 / 5040.0,
                                            1.0 / 720.0,
                                            1.0 / 120.0,
                                            1.0 / 24.0,
                                            1.0 / 6.0,
                                            0.5,
                                            1.0,
                                            1.0};  // 1/12! .. 1/0!
    for (const double c : kInverseFactorial) e = e * r + c;
    // n as an integer: the low bits of `shifted` less those of `round` (two's complement).
    const U64 n_bits = reinterpret_cast<U64>(shifted) - reinterpret_cast<U64>(round);
    const U64 scale_bits = (n_bits + 1023u) << 52;
    return e * reinterpret_cast<F64>(scale_bits);
}

/// ln x for positive normal float lanes (Cephes logf, S. L. Moshier: the exponent split
/// off and a degree-9 polynomial in m - 1 for the mantissa m in [sqrt(1/2), sqrt(2));
/// about 1 ulp).
template <class Isa>
inline typename Isa::F32 log_lanes(typename Isa::F32 x) {
    using F32 = typename Isa::F32;
    using I32 = typename Isa::I32;
    const I32 bits = reinterpret_cast<I32>(x);
    I32 e = ((bits >> 23) & 0xff) - 126;                              // x = m 2^e, m in [1/2, 1)
    F32 m = reinterpret_cast<F32>((bits & 0x807fffff) | 0x3f000000);  // m
    const auto small = m < 0.707106781186547524f;
    e = e + small;  // small is -1 where set
    m = select(small, m + m - 1.0f, m - 1.0f);
    const F32 ef = __builtin_convertvector(e, F32);
    const F32 z = m * m;
    F32 y = splat<F32>(7.0376836292e-2f);
    y = y * m - 1.1514610310e-1f;
    y = y * m + 1.1676998740e-1f;
    y = y * m - 1.2420140846e-1f;
    y = y * m + 1.4249322787e-1f;
    y = y * m - 1.6668057665e-1f;
    y = y * m + 2.0000714765e-1f;
    y = y * m - 2.4999993993e-1f;
    y = y * m + 3.3333331174e-1f;
    y = y * m * z;
    y = y + ef * -2.12194440e-4f;
    y = y - 0.5f * z;
    return (m + y) + ef * 0.693359375f;
}

/// sin and cos of 2 pi w / 2^32 for 32-bit words w (a uniform angle): the quadrant from
/// the top bits, the remainder in [-pi/4, pi/4) with 24 significant bits, and Cephes's
/// sinf / cosf polynomials on it (about 1 ulp).
template <class Isa>
inline void sincos_turn(typename Isa::U32 w, typename Isa::F32& s, typename Isa::F32& c) {
    using U32 = typename Isa::U32;
    using I32 = typename Isa::I32;
    using F32 = typename Isa::F32;
    const U32 q = (w + 0x20000000u) >> 30;                 // nearest quarter turn, 0..3 (wrapping)
    const I32 rem = reinterpret_cast<I32>(w - (q << 30));  // in [-2^29, 2^29)
    const F32 x = __builtin_convertvector(rem, F32) * 1.46291807926715968e-9f;  // 2 pi / 2^32
    const F32 z = x * x;
    F32 sr = splat<F32>(-1.9515295891e-4f);
    sr = sr * z + 8.3321608736e-3f;
    sr = sr * z - 1.6666654611e-1f;
    sr = sr * z * x + x;
    F32 cr = splat<F32>(2.443315711809948e-5f);
    cr = cr * z - 1.388731625493765e-3f;
    cr = cr * z + 4.166664568298827e-2f;
    cr = cr * z * z - 0.5f * z + 1.0f;
    // Rotate by q quarter turns: sin(x + q pi/2) is sin x, cos x, -sin x, -cos x for q = 0..3
    // and cos(x + q pi/2) is cos x, -sin x, -cos x, sin x.
    const auto odd = (q & 1u) != 0u;
    const auto sin_negative = (q & 2u) != 0u;         // q = 2, 3
    const auto cos_negative = ((q + 1u) & 2u) != 0u;  // q = 1, 2
    const F32 s0 = select(odd, cr, sr);
    const F32 c0 = select(odd, sr, cr);
    s = select(sin_negative, -s0, s0);
    c = select(cos_negative, -c0, c0);
}
