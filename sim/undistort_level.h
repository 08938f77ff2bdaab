// The lane kernel of sim/undistort_lanes.h for one SIMD level: a level part
// (sim/simd_lanes_levels.h), no include guard. Every expression below is undistort()'s and
// distort()'s (sim/distortion.cpp), in the same order: products and sums left to right as
// written there, and Eigen's 2x2 determinant, inverse and product spelled out as Eigen
// computes them (LU/InverseImpl.h: det = a d - c b, inverse = (d, -b; -c, a) / det).

#ifndef DEPTHSIM_LANES_LEVEL_PART
#error "sim/undistort_level.h is a level part: include it through sim/simd_lanes_levels.h"
#endif

#include "sim/simd_lanes_math.h"

// The lane masks of comparisons of doubles, and "x is finite" as one of them (x - x is 0
// for finite x, NaN for an infinity or NaN).
template <class Isa>
using DoubleMask = decltype(typename Isa::F64{} < typename Isa::F64{});

template <class Isa>
inline DoubleMask<Isa> finite(typename Isa::F64 x) {
    return (x - x) == 0.0;
}

// distort() of lanes (x, y): the distorted point and its Jacobian, as sim/distortion.cpp.
template <class Isa>
struct Distorted {
    typename Isa::F64 x, y, j00, j01, j10, j11;
};

template <class Isa>
inline Distorted<Isa> distort_lanes(const sim::Distortion& d, bool rational, typename Isa::F64 x,
                                    typename Isa::F64 y) {
    using F64 = typename Isa::F64;
    const F64 r2 = x * x + y * y;
    const F64 r4 = r2 * r2;
    const F64 r6 = r4 * r2;
    const F64 num = 1.0 + d.k1 * r2 + d.k2 * r4 + d.k3 * r6;
    const F64 dnum = d.k1 + 2.0 * d.k2 * r2 + 3.0 * d.k3 * r4;
    F64 radial = num, dradial = dnum;
    if (rational) {
        const F64 den = 1.0 + d.k4 * r2 + d.k5 * r4 + d.k6 * r6;
        const F64 dden = d.k4 + 2.0 * d.k5 * r2 + 3.0 * d.k6 * r4;
        radial = num / den;
        dradial = (dnum * den - num * dden) / (den * den);
    }
    const F64 a1 = 2.0 * x * y;
    const F64 a2 = r2 + 2.0 * x * x;
    const F64 a3 = r2 + 2.0 * y * y;
    Distorted<Isa> out;
    out.x = x * radial + d.p1 * a1 + d.p2 * a2 + d.s1 * r2 + d.s2 * r4;
    out.y = y * radial + d.p1 * a3 + d.p2 * a1 + d.s3 * r2 + d.s4 * r4;
    const F64 prism_x = d.s1 + 2.0 * d.s2 * r2;
    const F64 prism_y = d.s3 + 2.0 * d.s4 * r2;
    out.j00 = radial + 2.0 * x * x * dradial + 2.0 * d.p1 * y + 6.0 * d.p2 * x + 2.0 * x * prism_x;
    out.j01 = 2.0 * x * y * dradial + 2.0 * d.p1 * x + 2.0 * d.p2 * y + 2.0 * y * prism_x;
    out.j10 = 2.0 * x * y * dradial + 2.0 * d.p1 * x + 2.0 * d.p2 * y + 2.0 * x * prism_y;
    out.j11 = radial + 2.0 * y * y * dradial + 6.0 * d.p1 * y + 2.0 * d.p2 * x + 2.0 * y * prism_y;
    return out;
}

// One vector of points (n <= its lanes valid; the others compute on copies of lane 0).
template <class Isa>
inline void undistort_vector(const sim::Distortion& d, bool rational, const sim::UndistortPoints& p,
                             std::size_t first, int n, double tolerance2, double max_radius,
                             double* x_out, double* y_out, std::uint8_t* ok_out) {
    using F64 = typename Isa::F64;
    using Mask = DoubleMask<Isa>;
    constexpr int kLanes = static_cast<int>(sizeof(F64) / sizeof(double));
    F64 tx, ty, x, y;
    for (int k = 0; k < kLanes; ++k) {
        const std::size_t i = first + static_cast<std::size_t>(k < n ? k : 0);
        tx[k] = p.x_distorted[i];
        ty[k] = p.y_distorted[i];
        x[k] = p.x_guess[i];
        y[k] = p.y_guess[i];
    }
    Distorted<Isa> at = distort_lanes<Isa>(d, rational, x, y);
    F64 rx = at.x - tx, ry = at.y - ty;
    F64 residual2 = rx * rx + ry * ry;
    const Mask none{};  // no lane set
    Mask failed = none;
    Mask active = ~none;
    constexpr int kMaxIterations = 100;
    for (int iteration = 0; iteration < kMaxIterations; ++iteration) {
        active = active & ~(finite<Isa>(residual2) & (residual2 <= tolerance2));
        if (!Isa::any(active)) break;
        const F64 det = at.j00 * at.j11 - at.j10 * at.j01;
        const Mask singular = active & (~finite<Isa>(det) | (det == 0.0));
        failed = failed | singular;
        active = active & ~singular;
        if (!Isa::any(active)) break;
        const F64 invdet = 1.0 / det;
        const F64 i00 = at.j11 * invdet;
        const F64 i10 = -at.j10 * invdet;
        const F64 i01 = -at.j01 * invdet;
        const F64 i11 = at.j00 * invdet;
        const F64 sx = i00 * rx + i01 * ry;
        const F64 sy = i10 * rx + i11 * ry;
        // Backtracking: halve the Newton step until the residual decreases.
        double scale = 1.0;
        Mask searching = active;
        for (int halving = 0; halving < 30 && Isa::any(searching); ++halving) {
            const F64 cx = x - scale * sx;
            const F64 cy = y - scale * sy;
            const Distorted<Isa> c = distort_lanes<Isa>(d, rational, cx, cy);
            const F64 crx = c.x - tx, cry = c.y - ty;
            const F64 candidate2 = crx * crx + cry * cry;
            const Mask accept = searching & finite<Isa>(candidate2) & (candidate2 < residual2);
            x = select(accept, cx, x);
            y = select(accept, cy, y);
            rx = select(accept, crx, rx);
            ry = select(accept, cry, ry);
            residual2 = select(accept, candidate2, residual2);
            at.j00 = select(accept, c.j00, at.j00);
            at.j01 = select(accept, c.j01, at.j01);
            at.j10 = select(accept, c.j10, at.j10);
            at.j11 = select(accept, c.j11, at.j11);
            searching = searching & ~accept;
            scale *= 0.5;
        }
        active = active & ~searching;  // no improvement: the lane stops where it is
    }
    const F64 det = at.j00 * at.j11 - at.j10 * at.j01;
    const Mask ok = ~failed & finite<Isa>(residual2) & (residual2 <= tolerance2) &
                    ~(x * x + y * y > max_radius * max_radius) & ~(det <= 0.0);
    for (int k = 0; k < n; ++k) {
        x_out[first + k] = x[k];
        y_out[first + k] = y[k];
        ok_out[first + k] = ok[k] != 0 ? 1 : 0;
    }
}

DEPTHSIM_LANES_ENTRY void undistort_all(const sim::Distortion& d, const sim::UndistortPoints& p,
                                        double tolerance, double max_radius, double* x, double* y,
                                        std::uint8_t* ok) {
    using F64 = typename LevelIsa::F64;
    constexpr std::size_t kLanes = sizeof(F64) / sizeof(double);
    const bool rational = d.k4 != 0.0 || d.k5 != 0.0 || d.k6 != 0.0;
    const double tolerance2 = tolerance * tolerance;
    const std::size_t n = p.x_distorted.size();
    for (std::size_t first = 0; first < n; first += kLanes) {
        const int count = static_cast<int>(n - first < kLanes ? n - first : kLanes);
        undistort_vector<LevelIsa>(d, rational, p, first, count, tolerance2, max_radius, x, y, ok);
    }
}
