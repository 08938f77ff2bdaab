// The random numbers in SIMD lanes (sim/rng_lanes.h): Philox to the bit of the scalar
// generator, the same bits on every SIMD level this CPU runs, the normal pairs and Poisson
// deviates against their distributions, and the switch from exact Poisson draws to the
// corrected normal approximation at kPoissonExactBelow.

#include "sim/rng_lanes.h"

#include "sim/rng.h"
#include "sim/simd.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

namespace depthsim::sim {
namespace {

const LaneStream kStream{rng_key(11, 2, RngPurpose::kSensorNoise), 7, 3};

// Kolmogorov–Smirnov critical value at significance 1e-3 for n samples (sqrt(-ln(a/2) / 2) /
// sqrt(n) = 1.95 / sqrt(n)): a correct generator fails one run in a thousand at most, and the
// seeds are fixed, so a pass is a pass for good.
double ks_bound(std::size_t n) { return 1.95 / std::sqrt(static_cast<double>(n)); }

double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

// The largest distance between the empirical CDF of `x` and `cdf`.
template <typename F>
double ks_distance(std::vector<double> x, const F& cdf) {
    std::sort(x.begin(), x.end());
    const double n = static_cast<double>(x.size());
    double d = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i) {
        const double f = cdf(x[i]);
        d = std::max({d, std::fabs((i + 1) / n - f), std::fabs(f - i / n)});
    }
    return d;
}

// The Poisson CDF at 0..k_max (log-space terms, summed in order).
std::vector<double> poisson_cdf(double mean, int k_max) {
    std::vector<double> cdf;
    double c = 0.0;
    for (int k = 0; k <= k_max; ++k) {
        c += std::exp(-mean + k * std::log(mean) - std::lgamma(k + 1.0));
        cdf.push_back(std::min(c, 1.0));
    }
    return cdf;
}

// The largest distance between the empirical CDF of integer draws and the Poisson CDF,
// over every integer (a discrete KS distance; the continuous bound is conservative for it).
double poisson_ks_distance(const std::vector<double>& draws, double mean) {
    const int k_max = static_cast<int>(mean + 20.0 * std::sqrt(mean) + 40.0);
    const std::vector<double> cdf = poisson_cdf(mean, k_max);
    std::vector<double> count(static_cast<std::size_t>(k_max) + 1, 0.0);
    for (double k : draws) count[static_cast<std::size_t>(std::min<double>(k, k_max))] += 1.0;
    double seen = 0.0, d = 0.0;
    for (int k = 0; k <= k_max; ++k) {
        seen += count[static_cast<std::size_t>(k)];
        d = std::max(d, std::fabs(seen / static_cast<double>(draws.size()) - cdf[k]));
    }
    return d;
}

std::vector<double> poisson_draws(SimdLevel level, double mean, std::size_t n,
                                  std::uint32_t first_pixel = 0) {
    const std::vector<double> means(n, mean);
    std::vector<double> out(n);
    poisson_lanes(level, kStream, first_pixel, means, out);
    return out;
}

TEST(PhiloxLanes, AreTheScalarGeneratorToTheBitOnEveryLevel) {
    // The Random123 known answers first, then counters laid out as the pixel model's (pixel
    // counting up in word 0), 37 of them so that every level has a partial last vector.
    std::vector<std::array<std::uint32_t, 4>> counters = {
        {0, 0, 0, 0},
        {0xffffffffu, 0xffffffffu, 0xffffffffu, 0xffffffffu},
        {0x243f6a88u, 0x85a308d3u, 0x13198a2eu, 0x03707344u}};
    for (std::uint32_t p = 0; p < 34; ++p) counters.push_back({p * 977u, 5u, 3u + p % 2, p % 3});
    for (const RngKey key : {RngKey{{0, 0}}, RngKey{{0xa4093822u, 0x299f31d0u}},
                             rng_key(42, 1, RngPurpose::kSensorNoise)}) {
        for (SimdLevel level : supported_simd_levels()) {
            std::vector<std::array<std::uint32_t, 4>> out(counters.size());
            philox4x32_lanes(level, counters, key, out);
            for (std::size_t i = 0; i < counters.size(); ++i) {
                ASSERT_EQ(out[i], philox4x32(counters[i], key.words))
                    << to_string(level) << " counter " << i;
            }
        }
    }
    std::vector<std::array<std::uint32_t, 4>> kat(1);
    philox4x32_lanes(SimdLevel::kScalar, std::vector<std::array<std::uint32_t, 4>>{{0, 0, 0, 0}},
                     RngKey{{0, 0}}, kat);
    EXPECT_EQ(kat[0],
              (std::array<std::uint32_t, 4>{0x6627e8d5u, 0xe169c58du, 0xbc57ac4cu, 0x9b00dbd8u}));
}

TEST(RandomSequence, FromAKeyIsTheSequenceOfItsSeed) {
    RandomSequence a(9, 4, 2, RngPurpose::kSensorNoise, 1234, 5);
    RandomSequence b(rng_key(9, 2, RngPurpose::kSensorNoise), 4, 1234, 5);
    for (int i = 0; i < 20; ++i) EXPECT_EQ(a.uniform(), b.uniform());
}

TEST(NormalLanes, AreTheSameBitsOnEveryLevel) {
    constexpr std::size_t kN = 1003;  // not a multiple of any lane count
    std::vector<float> z0(kN), z1(kN), r0(kN), r1(kN);
    normal_pairs_lanes(SimdLevel::kScalar, kStream, 17, r0, r1);
    for (SimdLevel level : supported_simd_levels()) {
        normal_pairs_lanes(level, kStream, 17, z0, z1);
        EXPECT_EQ(std::memcmp(z0.data(), r0.data(), kN * sizeof(float)), 0) << to_string(level);
        EXPECT_EQ(std::memcmp(z1.data(), r1.data(), kN * sizeof(float)), 0) << to_string(level);
    }
    // A pixel's pair does not depend on where its vector starts.
    std::vector<float> shifted0(kN - 5), shifted1(kN - 5);
    normal_pairs_lanes(detected_simd_level(), kStream, 22, shifted0, shifted1);
    EXPECT_EQ(shifted0[0], r0[5]);
    EXPECT_EQ(shifted1[100], r1[105]);
}

TEST(NormalLanes, AreIndependentStandardNormals) {
    constexpr std::size_t kN = 1 << 20;
    std::vector<float> z0(kN), z1(kN);
    normal_pairs_lanes(detected_simd_level(), kStream, 0, z0, z1);
    for (const std::vector<float>* z : {&z0, &z1}) {
        const std::vector<double> x(z->begin(), z->end());
        double sum = 0.0, sum2 = 0.0, tail = 0.0;
        for (double v : x) {
            sum += v;
            sum2 += v * v;
            tail += std::fabs(v) > 3.0;
        }
        // Standard errors over 2^20 draws: mean 1/sqrt(N) = 9.8e-4, variance sqrt(2/N) =
        // 1.4e-3, P(|z| > 3) = 2.70e-3 with sqrt(p/N) = 5.1e-5; 5 sigma each.
        EXPECT_NEAR(sum / kN, 0.0, 4.9e-3);
        EXPECT_NEAR(sum2 / kN, 1.0, 6.9e-3);
        EXPECT_NEAR(tail / kN, 2.6998e-3, 2.6e-4);
        EXPECT_LT(ks_distance(x, normal_cdf), ks_bound(kN));
    }
    // Uncorrelated: the sample correlation has standard error 1/sqrt(N); 5 sigma.
    double cross = 0.0;
    for (std::size_t i = 0; i < kN; ++i) cross += double(z0[i]) * z1[i];
    EXPECT_NEAR(cross / kN, 0.0, 4.9e-3);
    // The radius is capped at sqrt(-2 ln 2^-33) = 6.76 (open_unit's smallest value); 2^20
    // draws reach past 4.5 sigma about 7 times.
    const auto [lo, hi] = std::minmax_element(z0.begin(), z0.end());
    EXPECT_LE(std::max(-*lo, *hi), 6.77f);
    EXPECT_GT(std::max(-*lo, *hi), 4.0f);
}

TEST(PoissonLanes, AreTheSameBitsOnEveryLevel) {
    // Every regime in one vector: nothing, exact (inversion, PTRS), the threshold, the
    // approximation, large means, and what must give 0.
    const std::vector<double> means = {
        0.0,   0.3,    4.0,  9.99,  10.0,
        25.0,  31.999, 32.0, 32.01, 100.0,
        2.5e4, 1e9,    1e17, -3.0,  std::numeric_limits<double>::quiet_NaN(),
        60.0,  3.0};
    std::vector<double> reference(means.size());
    poisson_lanes(SimdLevel::kScalar, kStream, 40, means, reference);
    for (SimdLevel level : supported_simd_levels()) {
        std::vector<double> out(means.size());
        poisson_lanes(level, kStream, 40, means, out);
        EXPECT_EQ(std::memcmp(out.data(), reference.data(), out.size() * sizeof(double)), 0)
            << to_string(level);
    }
    EXPECT_EQ(reference[0], 0.0);
    EXPECT_EQ(reference[13], 0.0);  // a negative mean
    EXPECT_EQ(reference[14], 0.0);  // NaN
    for (double k : reference) EXPECT_EQ(k, std::floor(k));
}

// Inversion of `u` by sequential search, as the exact sampler searches (in scalar code).
double inversion(double mean, double u) {
    double p = std::exp(-mean), cdf = p, k = 0.0;
    while (u > cdf && k < 200.0) {
        k += 1.0;
        p = p * mean * (1.0 / k);
        cdf += p;
    }
    return k;
}

// Below the threshold every draw is the inversion of the pixel's uniform number; at it and
// above, the corrected normal approximation of the pixel's own z0.
TEST(PoissonLanes, SwitchFromExactToTheApproximationAtTheThreshold) {
    constexpr std::size_t kN = 2000;
    std::vector<float> z0(kN), z1(kN);
    normal_pairs_lanes(detected_simd_level(), kStream, 100, z0, z1);
    const double below = std::nextafter(kPoissonExactBelow, 0.0);
    for (SimdLevel level : supported_simd_levels()) {
        const std::vector<double> exact = poisson_draws(level, below, kN, 100);
        const std::vector<double> approx = poisson_draws(level, kPoissonExactBelow, kN, 100);
        std::size_t differ = 0;
        for (std::size_t i = 0; i < kN; ++i) {
            const double u = poisson_uniform(kStream, static_cast<std::uint32_t>(100 + i));
            // The lanes' e^-mean is their own polynomial, libm's here: a draw could differ
            // only where u falls within rounding (1e-15) of a CDF step, never in 2000 draws.
            ASSERT_EQ(exact[i], inversion(below, u)) << to_string(level) << " " << i;
            const double z = z0[i], m = kPoissonExactBelow;
            const double x = m + std::sqrt(m - 5.0 / 36.0) * z + (z * z - 1.0) / 6.0 + 0.5;
            ASSERT_EQ(approx[i], std::floor(std::max(x, 0.0))) << to_string(level) << " " << i;
            differ += approx[i] != inversion(kPoissonExactBelow, u);
        }
        // The two samplers use different numbers, so they disagree on most pixels: this test
        // tells the paths apart.
        EXPECT_GT(differ, kN * 8 / 10) << to_string(level);
    }
}

TEST(PoissonLanes, HaveThePoissonMeanVarianceAndDistribution) {
    constexpr std::size_t kN = 1 << 18;
    for (double mean : {0.05, 0.7, 2.5, 6.0, 20.0, 31.9, 32.0, 45.0, 400.0, 1e4}) {
        const std::vector<double> k = poisson_draws(detected_simd_level(), mean, kN);
        double s = 0.0, s2 = 0.0;
        for (double v : k) {
            s += v;
            s2 += v * v;
        }
        const double m = s / kN;
        const double var = s2 / kN - m * m;
        // Mean: standard error sqrt(mean / N); variance: mean sqrt((2 + 1/mean) / N) (the
        // Poisson kurtosis term); 5 sigma each. The approximation keeps both moments (its
        // bias is below 1e-4 relative, far inside these bounds).
        EXPECT_NEAR(m, mean, 5.0 * std::sqrt(mean / kN)) << "mean " << mean;
        EXPECT_NEAR(var, mean, 5.0 * mean * std::sqrt((2.0 + 1.0 / mean) / kN)) << "mean " << mean;
        // The distribution: the KS bound plus, for the approximation, its own Kolmogorov
        // distance (2.8e-4 at the threshold, as 1/mean above it; kPoissonExactBelow). The plain
        // normal approximation (1.2e-2 at 32, 1.0e-2 at 45) would fail this at 2^18 draws.
        const double model = mean >= kPoissonExactBelow ? 2.8e-4 * kPoissonExactBelow / mean : 0.0;
        EXPECT_LT(poisson_ks_distance(k, mean), ks_bound(kN) + model) << "mean " << mean;
    }
}

}  // namespace
}  // namespace depthsim::sim
