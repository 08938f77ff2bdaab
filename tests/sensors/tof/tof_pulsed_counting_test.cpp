// The SPAD counting model (sensors/tof/spad_counting.h) against closed forms: the
// first-photon distribution, geometric ambient-only histograms, the dead-time
// recursion against a cycle-by-cycle simulation, the binomial sampler's moments; and
// the pulse shapes' overlaps against numerical integration.

#include "sensors/tof/pulse_shape.h"
#include "sensors/tof/spad_counting.h"
#include "sensors/tof/spad_histogram_sink.h"
#include "sim/rng.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <vector>

namespace depthsim::sensors {
namespace {

TEST(SpadCounting, FirstPhotonDistributionIsTheClosedForm) {
    const std::vector<double> lambda = {0.2, 0.05, 1.5, 0.7, 0.01, 0.3};
    std::vector<double> d(lambda.size());
    expected_detections(lambda, static_cast<int>(lambda.size()), d);
    double survive = 1.0;
    for (std::size_t b = 0; b < lambda.size(); ++b) {
        // p_b = (1 - e^-lambda_b) prod_{j<b} e^-lambda_j
        EXPECT_NEAR(d[b], (1.0 - std::exp(-lambda[b])) * survive, 1e-15) << b;
        survive *= std::exp(-lambda[b]);
    }
    // At most one detection per cycle: the total is 1 - e^{-sum lambda}.
    const double total = std::accumulate(d.begin(), d.end(), 0.0);
    EXPECT_NEAR(total, 1.0 - std::exp(-std::accumulate(lambda.begin(), lambda.end(), 0.0)), 1e-15);
}

TEST(SpadCounting, AmbientOnlyHistogramIsGeometricUnderPileUp) {
    const std::vector<double> lambda(200, 0.03);
    std::vector<double> d(lambda.size());
    expected_detections(lambda, 200, d);
    const double q = 1.0 - std::exp(-0.03);
    for (std::size_t b = 0; b < d.size(); ++b) {
        EXPECT_NEAR(d[b], q * std::pow(1.0 - q, static_cast<double>(b)), 1e-15) << b;
    }
}

TEST(SpadCounting, NoDeadTimeCountsEveryBinIndependently) {
    const std::vector<double> lambda = {0.2, 3.0, 0.7};
    std::vector<double> d(lambda.size());
    expected_detections(lambda, 0, d);
    for (std::size_t b = 0; b < d.size(); ++b) EXPECT_NEAR(d[b], 1.0 - std::exp(-lambda[b]), 1e-15);
}

TEST(SpadCounting, DeadTimeRecursionMatchesACycleByCycleSimulation) {
    // Flat 0.15 photons per bin, 3 dead bins, 40 bins: simulate 200000 cycles photon by
    // photon (a Poisson count per bin, the detector armed unless it fired in the last 3
    // bins) and compare each bin's mean with the recursion: a z-test per bin at 5 sigma.
    const std::vector<double> lambda(40, 0.15);
    std::vector<double> d(lambda.size());
    expected_detections(lambda, 3, d);
    const int cycles = 200000;
    std::vector<double> sum(lambda.size(), 0.0);
    for (int c = 0; c < cycles; ++c) {
        sim::RandomSequence rng(9, 0, 0, sim::RngPurpose::kSensorNoise,
                                static_cast<std::uint32_t>(c), 0);
        int dead_until = -1;
        for (int b = 0; b < 40; ++b) {
            const bool photon = rng.poisson(lambda[b]) > 0;
            if (photon && b > dead_until) {
                sum[b] += 1.0;
                dead_until = b + 3;
            }
        }
    }
    for (std::size_t b = 0; b < d.size(); ++b) {
        const double mean = sum[b] / cycles;
        const double sigma = std::sqrt(d[b] * (1.0 - d[b]) / cycles);
        EXPECT_LT(std::fabs(mean - d[b]), 5.0 * sigma) << b;
    }
}

TEST(SpadCounting, SampledCountsHaveTheExpectedMeanAndTotalVariance) {
    // First-photon mode: the total over the histogram is Binomial(N, 1 - e^{-sum
    // lambda}) exactly; its mean and variance over 4000 draws within 5 standard errors.
    const std::vector<double> lambda = {0.01, 0.02, 0.6, 1.2, 0.4, 0.02, 0.01, 0.01};
    const std::uint64_t cycles = 500;
    const double p = 1.0 - std::exp(-std::accumulate(lambda.begin(), lambda.end(), 0.0));
    std::vector<double> expected(lambda.size()), counts(lambda.size());
    expected_detections(lambda, 8, expected);
    const int draws = 4000;
    double s = 0.0, s2 = 0.0;
    std::vector<double> bin_sum(lambda.size(), 0.0);
    for (int k = 0; k < draws; ++k) {
        sim::RandomSequence rng(3, 0, 0, sim::RngPurpose::kSensorNoise,
                                static_cast<std::uint32_t>(k), 0);
        sample_counts(lambda, 8, cycles, rng, counts);
        const double t = std::accumulate(counts.begin(), counts.end(), 0.0);
        s += t, s2 += t * t;
        for (std::size_t b = 0; b < counts.size(); ++b) bin_sum[b] += counts[b];
    }
    const double mean = s / draws, var = s2 / draws - mean * mean;
    const double n = static_cast<double>(cycles);
    EXPECT_NEAR(mean, n * p, 5.0 * std::sqrt(n * p * (1 - p) / draws));
    // The sample variance of 4000 draws has a relative standard error ~ sqrt(2 / 4000).
    EXPECT_NEAR(var / (n * p * (1 - p)), 1.0, 5.0 * std::sqrt(2.0 / draws));
    for (std::size_t b = 0; b < lambda.size(); ++b) {
        const double m = n * expected[b];
        EXPECT_NEAR(bin_sum[b] / draws, m, 5.0 * std::sqrt(m / draws) + 1e-9) << b;
    }
}

TEST(SpadCounting, BinomialSamplerHasBinomialMoments) {
    struct Case {
        std::uint64_t n;
        double p;
    };
    // Inversion (n p < 10), BTRS (n p >= 10), and p > 1/2 through the flip.
    for (const Case c : {Case{40, 0.05}, Case{1000, 0.3}, Case{100000, 0.002}, Case{300, 0.9}}) {
        const int draws = 20000;
        double s = 0.0, s2 = 0.0;
        for (int k = 0; k < draws; ++k) {
            sim::RandomSequence rng(1, 0, 0, sim::RngPurpose::kSensorNoise,
                                    static_cast<std::uint32_t>(k), 7);
            const double x = static_cast<double>(binomial(rng, c.n, c.p));
            ASSERT_LE(x, static_cast<double>(c.n));
            s += x, s2 += x * x;
        }
        const double mean = s / draws, var = s2 / draws - mean * mean;
        const double m = static_cast<double>(c.n) * c.p, v = m * (1.0 - c.p);
        EXPECT_NEAR(mean, m, 5.0 * std::sqrt(v / draws)) << c.n << " " << c.p;
        EXPECT_NEAR(var / v, 1.0, 5.0 * std::sqrt(2.0 / draws)) << c.n << " " << c.p;
    }
}

double numeric_overlap(const PulseShape& s, double delay, double a, double b) {
    const int n = 200000;
    double sum = 0.0;
    for (int i = 0; i < n; ++i) sum += s(a + (i + 0.5) * (b - a) / n - delay);
    return sum * (b - a) / n;
}

TEST(PulseShape, OverlapsMatchNumericalIntegration) {
    for (const PulseShape& s : {PulseShape::rectangular(10e-9), PulseShape::gaussian(10e-9),
                                PulseShape::trapezoid(10e-9, 4e-9)}) {
        EXPECT_NEAR(s.cumulative(1.0), s.energy_s(), 1e-22) << s.name();
        EXPECT_NEAR(s(s.centre_s()), 1.0, 1e-12) << s.name();
        EXPECT_NEAR(s(0.0), s.kind() == PulseShape::Kind::kRectangular ? 1.0 : 0.5, 1e-12)
            << s.name();
        for (double delay : {-3e-9, 2e-9, 7.5e-9}) {
            // Midpoint rule with 2e5 steps of 60 fs: a discontinuity (rectangle) costs up to
            // one step at each edge, smooth shapes far less; 1.5e-13 s (1.5e-5 of the energy).
            EXPECT_NEAR(s.overlap(delay, 0.0, 12e-9), numeric_overlap(s, delay, 0.0, 12e-9),
                        1.5e-13)
                << s.name() << " " << delay;
        }
    }
    EXPECT_NEAR(PulseShape::gaussian(10e-9).energy_s(),
                10e-9 * std::sqrt(3.14159265358979323846 / (4.0 * std::log(2.0))), 1e-20);
}

TEST(ArrivalProfile, JitterBlursButKeepsTheEnergyAndTheCentre) {
    // Rectangular 1 ns pulse with 100 ps jitter (tabulated) against the closed form
    // F_j(x) = E[clamp(x - u, 0, w)]: int Phi = x Phi(x/s) + s phi(x/s).
    const double w = 1e-9, sj = 100e-12;
    const ArrivalProfile profile(PulseShape::rectangular(w), sj);
    const auto ramp = [&](double x) {
        const double z = x / sj;
        return x * 0.5 * std::erfc(-z / std::sqrt(2.0)) +
               sj * std::exp(-0.5 * z * z) / std::sqrt(2.0 * 3.14159265358979323846);
    };
    for (double x = -0.5e-9; x <= 1.5e-9; x += 0.0371e-9) {
        // Table step h = 0.54 ps: linear interpolation errs by h^2 max|F''| / 8 =
        // 1.5e-16 s (F'' <= 1 / (sigma sqrt(2 pi))); Simpson's rule over the kinks of the
        // rectangle's F (1024 steps of 1.2 ps) adds ~h^2 / sigma ~ 1e-15 s. 1e-14 s is
        // 1e-5 of the pulse energy, a timing error of 10 fs.
        EXPECT_NEAR(profile.cumulative(x), ramp(x) - ramp(x - w), 1e-14) << x;
    }
    // A Gaussian pulse with Gaussian jitter stays Gaussian (analytic), centre fixed.
    const PulseShape g = PulseShape::gaussian(400e-12);
    const ArrivalProfile gj(g, 40e-12);
    EXPECT_NEAR(gj.cumulative(g.centre_s()), 0.5 * g.energy_s(), 1e-22);
    EXPECT_NEAR(gj.cumulative(1e-6), g.energy_s(), 1e-22);
}

}  // namespace
}  // namespace depthsim::sensors
