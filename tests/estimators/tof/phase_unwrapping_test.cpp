// Multi-frequency unwrapping against exact wrapped half paths: the ranges and limits it
// derives, exact recovery over the whole unambiguous range, tolerance to noise below the
// documented bound, the documented gross-error failure mode, the residual and range
// limits, and every rejected option.

#include "estimators/tof/phase_unwrapping.h"

#include "sim/error.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace depthsim::estimators::tof {
namespace {

using ::testing::HasSubstr;

constexpr double kC = 299792458.0;

std::vector<double> wrapped(const PhaseUnwrapper& u, double h,
                            const std::vector<double>& noise = {}) {
    std::vector<double> r;
    for (std::size_t i = 0; i < u.frequency_count(); ++i) {
        const double R = u.wrap_interval_m(i);
        double x = std::fmod(h + (noise.empty() ? 0.0 : noise[i]), R);
        if (x < 0.0) x += R;
        r.push_back(x);
    }
    return r;
}

std::vector<double> sig(std::initializer_list<double> sigma_m) { return sigma_m; }

UnwrapOptions max_range(double m) {
    UnwrapOptions o;
    o.max_range_m = m;
    return o;
}

UnwrapOptions max_residual(double m) {
    UnwrapOptions o;
    o.max_residual_m = m;
    return o;
}

// Distance of x and y on a circle of circumference `period`.
double circular(double x, double y, double period) {
    const double d = std::fmod(std::abs(x - y), period);
    return std::min(d, period - d);
}

TEST(PhaseUnwrapping, DerivesTheUnambiguousRangeAndTheResidualLimit) {
    const PhaseUnwrapper u({80e6, 16e6, 120e6}, kC, {});
    EXPECT_DOUBLE_EQ(u.unambiguous_range_m(), kC / (2.0 * 8e6));  // gcd 8 MHz: 18.737 m
    EXPECT_DOUBLE_EQ(u.max_range_m(), u.unambiguous_range_m());
    EXPECT_DOUBLE_EQ(u.wrap_interval_m(1), kC / 32e6);
    // Pairs: (80, 16) -> c 16e6 / (2 80e6 16e6), (80, 120) and (16, 120) -> c / 480e6.
    EXPECT_DOUBLE_EQ(min_wrong_separation_m(std::vector<double>{80e6, 16e6, 120e6}, kC),
                     kC / 480e6);
    EXPECT_NEAR(u.max_residual_m(), kC / 480e6 / 4.0, 1e-15);
    EXPECT_EQ(u.candidate_count(), 11u * 3u * 16u);  // n_i = 0..f_i / gcd
    EXPECT_EQ(frequency_gcd_hz(std::vector<double>{80e6, 100e6}), 20'000'000u);
}

TEST(PhaseUnwrapping, RecoversEveryHalfPathOverTheUnambiguousRange) {
    const PhaseUnwrapper u({80e6, 16e6, 120e6}, kC, {});
    const std::vector<double> sigma = {1e-3, 5e-3, 0.7e-3};
    for (double h = 0.001; h < u.unambiguous_range_m(); h += 0.0173) {
        const Unwrapped out = u.unwrap(wrapped(u, h), sigma);
        ASSERT_NEAR(out.range_m, h, 1e-9) << h;  // m, rounding of fmod and the mean
        EXPECT_LT(out.residual_m, 1e-9);
        EXPECT_TRUE(out.in_range);
    }
}

TEST(PhaseUnwrapping, IsRightWhenEveryErrorIsBelowAQuarterOfTheSeparation) {
    // Two frequencies: the right wraps win whenever |d0 - d1| < D / 2 (the wrong ones then
    // differ by more than D / 2), so errors up to 0.24 D of opposite signs are still right.
    const PhaseUnwrapper u({80e6, 100e6}, kC, {});
    const double d = min_wrong_separation_m(std::vector<double>{80e6, 100e6}, kC);
    EXPECT_NEAR(d, kC / 800e6, 1e-12);  // 0.375 m
    for (double h = 0.2; h < 7.2; h += 0.0931) {
        for (double s : {-0.24, 0.24}) {
            const Unwrapped out = u.unwrap(wrapped(u, h, {s * d, -s * d}), sig({0.01, 0.01}));
            ASSERT_NEAR(out.range_m, h, 1e-9) << h;  // the two errors cancel in the mean
            EXPECT_NEAR(out.residual_m, 0.24 * d, 1e-9);
            EXPECT_LT(out.residual_m, u.max_residual_m());
        }
    }
    // Three frequencies with errors of 0.2 D in every sign pattern.
    const PhaseUnwrapper three({80e6, 16e6, 120e6}, kC, {});
    const double d3 = kC / 480e6;
    for (double h = 0.3; h < 18.0; h += 0.377) {
        for (int signs = 0; signs < 8; ++signs) {
            std::vector<double> noise;
            for (int i = 0; i < 3; ++i) noise.push_back(((signs >> i) & 1 ? 0.2 : -0.2) * d3 / 2.0);
            const Unwrapped out = three.unwrap(wrapped(three, h, noise), sig({0.01, 0.01, 0.01}));
            EXPECT_LE(circular(out.range_m, h, three.unambiguous_range_m()), 0.1 * d3 + 1e-9) << h;
        }
    }
}

TEST(PhaseUnwrapping, FailureModeJumpsByWholeWrapsWithALowResidual) {
    // The documented failure: errors of D / 4 + 1 mm, opposite signs, at 80 and 100 MHz make
    // the wraps (n0 - 1, n1 - 1) fit better; the result jumps by (R0 + R1) / 2 = 1.686 m, and
    // its residual D / 4 - 1 mm is below the limit D / 4, so the pixel is not flagged.
    const PhaseUnwrapper u({80e6, 100e6}, kC, {});
    const double d = kC / 800e6;
    const double h = 3.0;
    const double e = d / 4.0 + 0.001;
    const Unwrapped out = u.unwrap(wrapped(u, h, {e, -e}), sig({0.01, 0.01}));
    const double jump = (u.wrap_interval_m(0) + u.wrap_interval_m(1)) / 2.0;
    EXPECT_NEAR(out.range_m, h - jump, 1e-9);
    EXPECT_NEAR(out.residual_m, d / 4.0 - 0.001, 1e-9);
    EXPECT_LT(out.residual_m, u.max_residual_m());
}

TEST(PhaseUnwrapping, ResidualIsTheWeightedSpreadSoANoisyFrequencyHardlyCounts) {
    // A precise frequency (1 mm) and a poor one (10 mm) 0.45 D apart: the mean sits near the
    // precise one and the residual is 0.45 D sqrt(w0 w1) / (w0 + w1) = 0.45 D 10 / 101,
    // below D / 4; with equal weights it is 0.45 D / 2 (two equal-weight frequencies never
    // exceed D / 4: the better choice always disagrees by at most D / 2).
    const PhaseUnwrapper u({80e6, 100e6}, kC, {});
    const double d = kC / 800e6;
    const Unwrapped out = u.unwrap(wrapped(u, 2.0, {0.0, 0.45 * d}), sig({0.001, 0.01}));
    EXPECT_NEAR(out.range_m, 2.0 + 0.45 * d / 101.0, 1e-9);
    EXPECT_NEAR(out.residual_m, 0.45 * d * 10.0 / 101.0, 1e-9);
    EXPECT_LT(out.residual_m, u.max_residual_m());
    EXPECT_NEAR(out.sigma_m, 1.0 / std::sqrt(1e6 + 1e4), 1e-12);
    const Unwrapped equal = u.unwrap(wrapped(u, 2.0, {0.0, 0.45 * d}), sig({0.01, 0.01}));
    EXPECT_NEAR(equal.residual_m, 0.45 * d / 2.0, 1e-9);
    // Three frequencies whose phases fit no half path: flagged, and the residual is the
    // weighted RMS of the chosen wraps.
    const PhaseUnwrapper three({80e6, 16e6, 120e6}, kC, {});
    const std::vector<double> r = {0.9, 0.0, 0.3};  // residual 0.287 m (computed)
    const std::vector<double> s = {0.01, 0.02, 0.01};
    const Unwrapped bad = three.unwrap(r, s);
    EXPECT_GT(bad.residual_m, three.max_residual_m());
    double spread = 0.0, weight = 0.0;
    for (std::size_t i = 0; i < 3; ++i) {
        double y = r[i] + bad.wraps[i] * three.wrap_interval_m(i);
        const double m = bad.range_m;
        // The result may have been taken modulo R_u with the wraps shifted alike.
        spread += (y - m) * (y - m) / (s[i] * s[i]);
        weight += 1.0 / (s[i] * s[i]);
    }
    EXPECT_NEAR(bad.residual_m, std::sqrt(spread / weight), 1e-9);
}

TEST(PhaseUnwrapping, TargetsBeyondAShorterMaxRangeAreFlagged) {
    const PhaseUnwrapper u({80e6, 100e6}, kC, max_range(5.0));
    EXPECT_FALSE(u.unwrap(wrapped(u, 6.0), sig({0.01, 0.01})).in_range);
    const Unwrapped near = u.unwrap(wrapped(u, 4.0), sig({0.01, 0.01}));
    EXPECT_TRUE(near.in_range);
    EXPECT_NEAR(near.range_m, 4.0, 1e-9);
    // Without the limit, 9 m aliases to 9 - R_u = 1.505 m.
    const PhaseUnwrapper periodic({80e6, 100e6}, kC, {});
    EXPECT_NEAR(periodic.unwrap(wrapped(periodic, 9.0), sig({0.01, 0.01})).range_m,
                9.0 - periodic.unambiguous_range_m(), 1e-9);
}

TEST(PhaseUnwrapping, OneFrequencyIsItsWrappedValue) {
    const PhaseUnwrapper u({80e6}, kC, {});
    EXPECT_DOUBLE_EQ(u.unambiguous_range_m(), kC / 160e6);
    const Unwrapped out = u.unwrap(std::vector<double>{1.25}, std::vector<double>{0.002});
    EXPECT_EQ(out.range_m, 1.25);
    EXPECT_EQ(out.sigma_m, 0.002);
    EXPECT_EQ(out.residual_m, 0.0);
}

TEST(PhaseUnwrapping, RejectsBadOptionsNamingTheFlag) {
    const auto message = [](const std::vector<double>& f, const UnwrapOptions& o) {
        try {
            PhaseUnwrapper u(f, kC, o);
        } catch (const sim::UsageError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_THAT(message({80e6, 100e6}, max_range(0.0)),
                HasSubstr("--max-range 0: must be in (0, 7.494811] m"));
    EXPECT_THAT(message({80e6, 100e6}, max_range(8.0)), HasSubstr("--max-range 8:"));
    EXPECT_THAT(message({80e6, 100e6}, max_residual(-1.0)),
                HasSubstr("--max-residual -1: must be > 0"));
    // Frequencies with a 1 Hz common divisor repeat only every 150,000 km.
    EXPECT_THAT(message({80e6 + 1.0, 100e6}, {}), HasSubstr("give a smaller --max-range"));
    EXPECT_EQ(message({80e6 + 1.0, 100e6}, max_range(20.0)), "no error");
}

}  // namespace
}  // namespace depthsim::estimators::tof
