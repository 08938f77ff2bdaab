#include "sim/distortion.h"

#include <cmath>

namespace depthsim::sim {

bool Distortion::is_zero() const {
    return k1 == 0.0 && k2 == 0.0 && p1 == 0.0 && p2 == 0.0 && k3 == 0.0 && k4 == 0.0 &&
           k5 == 0.0 && k6 == 0.0 && s1 == 0.0 && s2 == 0.0 && s3 == 0.0 && s4 == 0.0;
}

Vec2d distort(const Distortion& d, const Vec2d& xy) {
    Eigen::Matrix2d unused;
    return distort(d, xy, unused);
}

Vec2d distort(const Distortion& d, const Vec2d& xy, Eigen::Matrix2d& jacobian) {
    const double x = xy.x();
    const double y = xy.y();
    const double r2 = x * x + y * y;
    const double r4 = r2 * r2;
    const double r6 = r4 * r2;
    const double num = 1.0 + d.k1 * r2 + d.k2 * r4 + d.k3 * r6;
    const double dnum = d.k1 + 2.0 * d.k2 * r2 + 3.0 * d.k3 * r4;  // d num / d r2
    double radial = num, dradial = dnum;
    // Without the rational terms den = 1: the same values without the two divisions (this
    // runs a few times per camera sample, in undistort()).
    if (d.k4 != 0.0 || d.k5 != 0.0 || d.k6 != 0.0) {
        const double den = 1.0 + d.k4 * r2 + d.k5 * r4 + d.k6 * r6;
        const double dden = d.k4 + 2.0 * d.k5 * r2 + 3.0 * d.k6 * r4;  // d den / d r2
        radial = num / den;
        dradial = (dnum * den - num * dden) / (den * den);
    }
    const double a1 = 2.0 * x * y;
    const double a2 = r2 + 2.0 * x * x;
    const double a3 = r2 + 2.0 * y * y;

    const Vec2d out(x * radial + d.p1 * a1 + d.p2 * a2 + d.s1 * r2 + d.s2 * r4,
                    y * radial + d.p1 * a3 + d.p2 * a1 + d.s3 * r2 + d.s4 * r4);

    const double prism_x = d.s1 + 2.0 * d.s2 * r2;  // d (s1 r2 + s2 r4) / d r2
    const double prism_y = d.s3 + 2.0 * d.s4 * r2;
    jacobian(0, 0) =
        radial + 2.0 * x * x * dradial + 2.0 * d.p1 * y + 6.0 * d.p2 * x + 2.0 * x * prism_x;
    jacobian(0, 1) = 2.0 * x * y * dradial + 2.0 * d.p1 * x + 2.0 * d.p2 * y + 2.0 * y * prism_x;
    jacobian(1, 0) = 2.0 * x * y * dradial + 2.0 * d.p1 * x + 2.0 * d.p2 * y + 2.0 * x * prism_y;
    jacobian(1, 1) =
        radial + 2.0 * y * y * dradial + 6.0 * d.p1 * y + 2.0 * d.p2 * x + 2.0 * y * prism_y;
    return out;
}

std::optional<Vec2d> undistort(const Distortion& d, const Vec2d& target, double tolerance,
                               double max_radius) {
    return undistort(d, target, tolerance, max_radius, target);
}

std::optional<Vec2d> undistort(const Distortion& d, const Vec2d& target, double tolerance,
                               double max_radius, const Vec2d& guess) {
    if (d.is_zero()) return target;
    // Residual sizes are compared squared (no square roots in the loop: it runs for every
    // camera sample of a box filter).
    const double tolerance2 = tolerance * tolerance;
    Vec2d x = guess;
    Eigen::Matrix2d jacobian;
    Vec2d residual = distort(d, x, jacobian) - target;
    double residual2 = residual.squaredNorm();  // not finite where the residual is not
    constexpr int kMaxIterations = 100;
    for (int iteration = 0; iteration < kMaxIterations; ++iteration) {
        if (std::isfinite(residual2) && residual2 <= tolerance2) break;
        const double det = jacobian.determinant();
        if (!std::isfinite(det) || det == 0.0) return std::nullopt;
        const Vec2d step = jacobian.inverse() * residual;
        // Backtracking: halve the Newton step until the residual decreases.
        double scale = 1.0;
        bool improved = false;
        for (int halving = 0; halving < 30; ++halving) {
            const Vec2d candidate = x - scale * step;
            Eigen::Matrix2d candidate_jacobian;
            const Vec2d candidate_residual = distort(d, candidate, candidate_jacobian) - target;
            const double candidate2 = candidate_residual.squaredNorm();
            if (std::isfinite(candidate2) && candidate2 < residual2) {
                x = candidate;
                residual = candidate_residual;
                residual2 = candidate2;
                jacobian = candidate_jacobian;
                improved = true;
                break;
            }
            scale *= 0.5;
        }
        if (!improved) break;
    }
    if (!std::isfinite(residual2) || residual2 > tolerance2) return std::nullopt;
    if (x.squaredNorm() > max_radius * max_radius || jacobian.determinant() <= 0.0) {
        return std::nullopt;
    }
    return x;
}

double fold_radius(const Distortion& d, double search_limit) {
    // d/dr [ r * radial(r^2) ] along the radial direction, ignoring the small
    // tangential and prism terms; sampled finely enough (1e-4) for any polynomial
    // of the degrees OpenCV uses within the search range.
    const auto slope = [&](double r) {
        const double r2 = r * r;
        const double num = 1.0 + d.k1 * r2 + d.k2 * r2 * r2 + d.k3 * r2 * r2 * r2;
        const double den = 1.0 + d.k4 * r2 + d.k5 * r2 * r2 + d.k6 * r2 * r2 * r2;
        const double dnum = d.k1 + 2.0 * d.k2 * r2 + 3.0 * d.k3 * r2 * r2;
        const double dden = d.k4 + 2.0 * d.k5 * r2 + 3.0 * d.k6 * r2 * r2;
        if (den <= 0.0) return -1.0;
        return num / den + 2.0 * r2 * (dnum * den - num * dden) / (den * den);
    };
    constexpr double kStep = 1e-4;
    const int steps = static_cast<int>(search_limit / kStep);
    for (int i = 1; i <= steps; ++i) {
        if (slope(i * kStep) <= 0.0) return (i - 1) * kStep;
    }
    return kInf;
}

}  // namespace depthsim::sim
