#include "sensors/tof/spad_counting.h"

#include "sim/error.h"
#include "sim/log_gamma.h"

#include <algorithm>
#include <cmath>

namespace depthsim::sensors {

namespace {

// Binomial(n, p) for p <= 1/2 and n p < 10: the CDF searched from 0.
std::uint64_t binomial_inversion(sim::RandomSequence& rng, std::uint64_t n, double p) {
    const double q = 1.0 - p;
    const double ratio = p / q;
    double pk = std::pow(q, static_cast<double>(n));
    double cdf = pk;
    const double u = rng.uniform();
    std::uint64_t k = 0;
    while (u > cdf && k < n) {
        pk *= ratio * static_cast<double>(n - k) / static_cast<double>(k + 1);
        ++k;
        cdf += pk;
        if (pk < 1e-300 && cdf < u) break;  // rounding left u above the total
    }
    return k;
}

// BTRS for p <= 1/2 and n p >= 10: transformed rejection with a squeeze; the
// acceptance test compares with log(f(k) / f(m)) at the mode m, here from log_gamma.
std::uint64_t binomial_btrs(sim::RandomSequence& rng, std::uint64_t n_int, double p) {
    const double n = static_cast<double>(n_int);
    const double q = 1.0 - p;
    const double spq = std::sqrt(n * p * q);
    const double b = 1.15 + 2.53 * spq;
    const double a = -0.0873 + 0.0248 * b + 0.01 * p;
    const double c = n * p + 0.5;
    const double vr = 0.92 - 4.2 / b;
    const double alpha = (2.83 + 5.1 / b) * spq;
    const double lpq = std::log(p / q);
    const double m = std::floor((n + 1.0) * p);
    const double log_fm = -sim::log_gamma(m + 1.0) - sim::log_gamma(n - m + 1.0);
    for (;;) {
        const double u = rng.uniform() - 0.5;
        double v = rng.uniform();
        const double us = 0.5 - std::fabs(u);
        const double k = std::floor((2.0 * a / us + b) * u + c);
        if (k < 0.0 || k > n) continue;
        if (us >= 0.07 && v <= vr) return static_cast<std::uint64_t>(k);
        v = std::log(v * alpha / (a / (us * us) + b));
        const double bound =
            -sim::log_gamma(k + 1.0) - sim::log_gamma(n - k + 1.0) - log_fm + (k - m) * lpq;
        if (v <= bound) return static_cast<std::uint64_t>(k);
    }
}

}  // namespace

std::uint64_t binomial(sim::RandomSequence& rng, std::uint64_t n, double p) {
    if (n == 0 || !(p > 0.0)) return 0;
    if (p >= 1.0) return n;
    const bool flip = p > 0.5;
    const double pp = flip ? 1.0 - p : p;
    const std::uint64_t k = static_cast<double>(n) * pp < 10.0 ? binomial_inversion(rng, n, pp)
                                                               : binomial_btrs(rng, n, pp);
    return flip ? n - k : k;
}

void expected_detections(std::span<const double> lambda, int dead_bins, std::span<double> out) {
    DS_CHECK(out.size() == lambda.size() && dead_bins >= 0, "{} {} {}", out.size(), lambda.size(),
             dead_bins);
    const std::size_t d = static_cast<std::size_t>(dead_bins);
    double dead = 0.0;  // sum of d_j over the D bins before b
    for (std::size_t b = 0; b < lambda.size(); ++b) {
        if (d > 0 && b > d) dead -= out[b - d - 1];
        // -expm1: q_b without cancellation for small lambda.
        const double q = -std::expm1(-std::max(lambda[b], 0.0));
        out[b] = std::max(0.0, 1.0 - dead) * q;
        if (d > 0) dead += out[b];
    }
}

void sample_counts(std::span<const double> lambda, int dead_bins, std::uint64_t cycles,
                   sim::RandomSequence& rng, std::span<double> out) {
    DS_CHECK(out.size() == lambda.size() && dead_bins >= 0, "{} {} {}", out.size(), lambda.size(),
             dead_bins);
    const std::size_t d = static_cast<std::size_t>(dead_bins);
    std::uint64_t dead = 0;  // cycles that detected in the D bins before b
    for (std::size_t b = 0; b < lambda.size(); ++b) {
        if (d > 0 && b > d) dead -= static_cast<std::uint64_t>(out[b - d - 1]);
        const double q = -std::expm1(-std::max(lambda[b], 0.0));
        const std::uint64_t k = binomial(rng, cycles - dead, q);
        out[b] = static_cast<double>(k);
        if (d > 0) dead += k;
    }
}

}  // namespace depthsim::sensors
