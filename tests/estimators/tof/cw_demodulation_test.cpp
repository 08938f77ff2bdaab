// N-tap demodulation against exact samples q_k = B + A cos(phi - theta_k): 2-tap (4
// samples in the 0, 180, 90, 270 order), 3- and 4-tap and uneven phase sets; the noise
// formula against its closed form and a Monte-Carlo estimate; the documented wiggling of
// a square-wave sensor.

#include "estimators/tof/cw_demodulation.h"

#include "sim/error.h"
#include "sim/math.h"
#include "sim/rng.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace depthsim::estimators::tof {
namespace {

using sim::kPi;

std::vector<double> degrees(std::initializer_list<double> deg) {
    std::vector<double> out;
    for (double d : deg) out.push_back(sim::radians(d));
    return out;
}

std::vector<double> samples(const std::vector<double>& theta, double b, double a, double phi) {
    std::vector<double> q;
    for (double t : theta) q.push_back(b + a * std::cos(phi - t));
    return q;
}

// Phase difference folded into (-pi, pi].
double phase_difference(double x, double y) {
    double d = std::fmod(x - y, 2.0 * kPi);
    if (d > kPi) d -= 2.0 * kPi;
    if (d <= -kPi) d += 2.0 * kPi;
    return d;
}

TEST(CwDemodulation, RecoversPhaseAmplitudeAndOffsetForEveryPhaseSet) {
    const std::vector<std::vector<double>> sets = {
        degrees({0, 180, 90, 270}),      // 2-tap pixel: complementary pairs
        degrees({0, 90, 180, 270}),      // 4 taps
        degrees({0, 120, 240}),          // 3 taps
        degrees({10, 95, 200, 330}),     // uneven
        degrees({0, 50, 170}),           // uneven, three
        degrees({0, 30, 60, 200, 201}),  // uneven, five
        degrees({45, 405, 165, 285}),    // a repeated phase (45 = 405)
    };
    for (const auto& theta : sets) {
        const CwDemodulator d(theta);
        for (double phi = 0.0; phi < 2.0 * kPi; phi += 0.137) {
            for (const auto& [b, a] : {std::pair{1000.0, 700.0}, std::pair{50.0, 3.0}}) {
                const Phasor p = d.demodulate(samples(theta, b, a, phi));
                // Rounding only: a 3x3 solve of values ~1e3.
                EXPECT_NEAR(phase_difference(p.phase_rad, phi), 0.0, 1e-12) << phi;
                EXPECT_NEAR(p.amplitude_e, a, 1e-9);
                EXPECT_NEAR(p.offset_e, b, 1e-9);
                EXPECT_GE(p.phase_rad, 0.0);
                EXPECT_LT(p.phase_rad, 2.0 * kPi);
            }
        }
    }
}

TEST(CwDemodulation, KnowsEvenlySpacedSetsAndCountsDistinctPhases) {
    EXPECT_TRUE(CwDemodulator(degrees({0, 180, 90, 270})).evenly_spaced());
    EXPECT_TRUE(CwDemodulator(degrees({30, 150, 270})).evenly_spaced());
    EXPECT_FALSE(CwDemodulator(degrees({10, 95, 200, 330})).evenly_spaced());
    EXPECT_EQ(distinct_phase_count(degrees({0, 360, 720})), 1u);
    EXPECT_EQ(distinct_phase_count(degrees({0, 0, 90, 180})), 3u);
    EXPECT_EQ(distinct_phase_count(degrees({-1e-10, 0, 90})), 2u);  // within 1e-9 rad
    EXPECT_THROW(CwDemodulator(degrees({0, 180, 360, 540})), sim::InternalError);
}

TEST(CwDemodulation, PhaseSigmaIsTheClosedFormForFourEvenTaps) {
    // sqrt(2 (B + s^2) / N) / A for N = 4 at every phase (cw_demodulation.cpp).
    const CwDemodulator d(degrees({0, 90, 180, 270}));
    for (double phi : {0.0, 0.4, 2.0, 5.9}) {
        const Phasor p = d.demodulate(samples(degrees({0, 90, 180, 270}), 500.0, 300.0, phi));
        const double expected = std::sqrt(2.0 * (500.0 + 25.0) / 4.0) / 300.0;
        EXPECT_NEAR(d.phase_sigma_rad(p, 25.0), expected, 1e-12 * expected) << phi;
    }
    EXPECT_EQ(d.phase_sigma_rad(Phasor{}, 1.0), sim::kInf);
}

TEST(CwDemodulation, PhaseSigmaMatchesMonteCarloForUnevenAndThreeTapSets) {
    // Gaussian noise of variance q_k + s^2 on each sample; 20000 trials give the std of the
    // std to 1/sqrt(2 * 20000) = 0.5%, so 3% is a 6-sigma bound (the first-order formula's
    // own error is (sigma_phi)^2 ~ 0.2% here).
    for (const auto& theta : {degrees({0, 120, 240}), degrees({10, 95, 200, 330})}) {
        const CwDemodulator d(theta);
        const double b = 400.0, a = 250.0, phi = 1.1, extra = 9.0;
        const std::vector<double> q = samples(theta, b, a, phi);
        const double predicted = d.phase_sigma_rad(d.demodulate(q), extra);
        const int trials = 20000;
        double sum = 0.0, sum2 = 0.0;
        for (int t = 0; t < trials; ++t) {
            sim::RandomSequence rng(7, 0, 0, sim::RngPurpose::kSensorNoise,
                                    static_cast<std::uint32_t>(t), 0);
            std::vector<double> noisy = q;
            for (double& x : noisy) x += std::sqrt(x + extra) * rng.normal();
            const double e = phase_difference(d.demodulate(noisy).phase_rad, phi);
            sum += e;
            sum2 += e * e;
        }
        const double mean = sum / trials;
        const double measured = std::sqrt(sum2 / trials - mean * mean);
        EXPECT_NEAR(measured / predicted, 1.0, 0.03) << theta.size() << " taps";
    }
}

TEST(CwDemodulation, SquareWaveWigglingIsTheDocumentedSixteenOver225) {
    // Triangle correlation, 4 even taps: the largest phase error is 0.07108 rad
    // (cw_demodulation.cpp), found here on a 1e-4 rad grid (error flat at its peak).
    const std::vector<double> theta = degrees({0, 90, 180, 270});
    const CwDemodulator d(theta);
    const auto triangle = [](double x) {
        const double w = std::fmod(std::fmod(x, 2.0 * kPi) + 2.0 * kPi, 2.0 * kPi);
        return 1.0 - 2.0 * std::min(w, 2.0 * kPi - w) / kPi;
    };
    double worst = 0.0;
    for (double phi = 0.0; phi < kPi / 2.0; phi += 1e-4) {
        std::vector<double> q;
        for (double t : theta) q.push_back(100.0 + 50.0 * triangle(phi - t));
        worst = std::max(worst, std::abs(phase_difference(d.demodulate(q).phase_rad, phi)));
    }
    EXPECT_NEAR(worst, 0.07108, 1e-4);  // rad; 1e-4 = grid and the quoted digits
}

}  // namespace
}  // namespace depthsim::estimators::tof
