#include "sim/rng.h"

#include "sim/log_gamma.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <vector>

namespace depthsim::sim {
namespace {

TEST(Philox, MatchesRandom123KnownAnswers) {
    // Known-answer vectors from Random123's kat_vectors for philox4x32_10.
    EXPECT_EQ(philox4x32({0, 0, 0, 0}, {0, 0}),
              (std::array<std::uint32_t, 4>{0x6627e8d5u, 0xe169c58du, 0xbc57ac4cu, 0x9b00dbd8u}));
    EXPECT_EQ(philox4x32({0xffffffffu, 0xffffffffu, 0xffffffffu, 0xffffffffu},
                         {0xffffffffu, 0xffffffffu}),
              (std::array<std::uint32_t, 4>{0x408f276du, 0x41c83b0eu, 0xa20bc7c6u, 0x6d5451fdu}));
    EXPECT_EQ(philox4x32({0x243f6a88u, 0x85a308d3u, 0x13198a2eu, 0x03707344u},
                         {0xa4093822u, 0x299f31d0u}),
              (std::array<std::uint32_t, 4>{0xd16cfe09u, 0x94fdccebu, 0x5001e420u, 0x24126ea1u}));
}

TEST(LogGamma, IsStdLgammaToTheBit) {
    // The samplers switched from std::lgamma to log_gamma (no global sign): the same bits
    // keep every rendered frame the same.
    for (double x : {0.5, 1.0, 1.5, 2.0, 3.0, 10.0, 17.25, 101.0, 1e4, 2.5e6, 1e12}) {
        EXPECT_EQ(log_gamma(x), std::lgamma(x)) << "x = " << x;
    }
}

TEST(RandomSequence, IsAPureFunctionOfItsKey) {
    RandomSequence a(7, 3, 1, RngPurpose::kSensorNoise, 12345, 2);
    RandomSequence b(7, 3, 1, RngPurpose::kSensorNoise, 12345, 2);
    for (int i = 0; i < 100; ++i) EXPECT_EQ(a.uniform(), b.uniform());
}

TEST(RandomSequence, DifferentKeysGiveDifferentNumbers) {
    std::set<double> first;
    for (std::uint64_t seed : {0ull, 1ull}) {
        for (std::uint32_t frame : {0u, 1u}) {
            for (std::uint32_t sensor : {0u, 1u}) {
                for (RngPurpose purpose : {RngPurpose::kSensorNoise, RngPurpose::kFixedPattern}) {
                    for (std::uint32_t pixel : {0u, 1u}) {
                        RandomSequence r(seed, frame, sensor, purpose, pixel, 0);
                        first.insert(r.uniform());
                    }
                }
            }
        }
    }
    EXPECT_EQ(first.size(), 32u);
}

TEST(RandomSequence, SkipToReachesTheSameDraw) {
    RandomSequence a(1, 0, 0, RngPurpose::kPathTracing, 5, 0);
    std::vector<std::uint32_t> words;
    for (int i = 0; i < 10; ++i)
        words.push_back(static_cast<std::uint32_t>(a.uniform32() * 0x1p32));
    RandomSequence b(1, 0, 0, RngPurpose::kPathTracing, 5, 0);
    b.skip_to(7);
    EXPECT_EQ(static_cast<std::uint32_t>(b.uniform32() * 0x1p32), words[7]);
}

TEST(RandomSequence, UniformMomentsMatch) {
    RandomSequence r(42, 0, 0, RngPurpose::kPathTracing, 0, 0);
    constexpr int kN = 200000;
    double sum = 0.0, sum2 = 0.0;
    for (int i = 0; i < kN; ++i) {
        const double u = r.uniform();
        ASSERT_GE(u, 0.0);
        ASSERT_LT(u, 1.0);
        sum += u;
        sum2 += u * u;
    }
    // Mean 1/2 with standard error sqrt(1/12 / N) = 6.5e-4: 5 sigma is 3.2e-3.
    EXPECT_NEAR(sum / kN, 0.5, 3.2e-3);
    // E[u^2] = 1/3, standard error sqrt(4/45 / N) = 6.7e-4.
    EXPECT_NEAR(sum2 / kN, 1.0 / 3.0, 3.4e-3);
}

TEST(RandomSequence, NormalAndPoissonMoments) {
    RandomSequence r(9, 0, 0, RngPurpose::kSensorNoise, 0, 0);
    constexpr int kN = 100000;
    double sum = 0.0, sum2 = 0.0;
    for (int i = 0; i < kN; ++i) {
        const double x = r.normal();
        sum += x;
        sum2 += x * x;
    }
    // Standard errors: mean 1/sqrt(N) = 3.2e-3, variance sqrt(2/N) = 4.5e-3; 5 sigma.
    EXPECT_NEAR(sum / kN, 0.0, 1.6e-2);
    EXPECT_NEAR(sum2 / kN, 1.0, 2.3e-2);
    for (double mean : {0.5, 3.0, 25.0, 1e4}) {
        double s = 0.0, s2 = 0.0;
        for (int i = 0; i < kN; ++i) {
            const double k = static_cast<double>(r.poisson(mean));
            s += k;
            s2 += k * k;
        }
        const double m = s / kN;
        const double var = s2 / kN - m * m;
        // Mean: standard error sqrt(mean / N); variance ~ mean * sqrt(2 / N) (plus a
        // kurtosis term 1/mean that is small here); 5 sigma each.
        EXPECT_NEAR(m, mean, 5.0 * std::sqrt(mean / kN)) << "mean " << mean;
        EXPECT_NEAR(var, mean, 5.0 * mean * std::sqrt((2.0 + 1.0 / mean) / kN)) << "mean " << mean;
    }
}

}  // namespace
}  // namespace depthsim::sim
