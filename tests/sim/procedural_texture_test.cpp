// Procedural textures: checker and stripe edges exactly where their formulas put
// them, and value noise that is deterministic, interpolates its lattice and has the
// statistics of uniform lattice values.

#include "sim/procedural_texture.h"

#include <gtest/gtest.h>

#include <cmath>

namespace depthsim::sim {
namespace {

ProceduralTexture checker(double period, TextureSpace space = TextureSpace::kUv) {
    ProceduralTexture t;
    t.kind = ProceduralTexture::Kind::kChecker;
    t.period = period;
    t.space = space;
    return t;
}

// Edges: 1e-9 either side of a cell boundary (exactly representable multiples are not
// needed: the floor of x / period changes there, far above rounding at 1e-16).
TEST(ProceduralTexture, CheckerEdgesAreAtMultiplesOfThePeriod) {
    const ProceduralTexture t = checker(0.25);
    for (int i = -8; i <= 8; ++i) {
        const double edge = 0.25 * i;
        for (double y : {0.1, 0.35, -0.6}) {
            const double before = procedural_value(t, Vec3d(edge - 1e-9, y, 0.0));
            const double after = procedural_value(t, Vec3d(edge + 1e-9, y, 0.0));
            EXPECT_NE(before, after) << "edge " << edge;
            const double parity =
                std::fmod(std::fabs(std::floor((edge + 1e-9) / 0.25) + std::floor(y / 0.25)), 2.0);
            EXPECT_EQ(after, parity);
        }
    }
    // Inside a cell the value is constant; diagonal neighbours share it.
    EXPECT_EQ(procedural_value(t, Vec3d(0.01, 0.01, 0)), procedural_value(t, Vec3d(0.24, 0.24, 0)));
    EXPECT_EQ(procedural_value(t, Vec3d(0.1, 0.1, 0)), procedural_value(t, Vec3d(0.35, 0.35, 0)));
    EXPECT_NE(procedural_value(t, Vec3d(0.1, 0.1, 0)), procedural_value(t, Vec3d(0.35, 0.1, 0)));
    // A solid (3-D) checker alternates along z too.
    EXPECT_NE(procedural_value(t, Vec3d(0.1, 0.1, 0.1)), procedural_value(t, Vec3d(0.1, 0.1, 0.3)));
    // No texture coordinates: t = 0.
    EXPECT_EQ(procedural_value(t, Vec3d(std::nan(""), 0.1, 0.0)), 0.0);
}

TEST(ProceduralTexture, StripesSwitchAtThePeriodAndTheDuty) {
    ProceduralTexture t;
    t.kind = ProceduralTexture::Kind::kStripes;
    t.period = 0.2;
    t.duty = 0.3;
    t.axis = 1;
    for (int i = -5; i <= 5; ++i) {
        const double start = 0.2 * i;
        const double end = start + 0.3 * 0.2;
        EXPECT_EQ(procedural_value(t, Vec3d(7.0, start + 1e-9, 0.0)), 1.0) << i;
        EXPECT_EQ(procedural_value(t, Vec3d(7.0, end - 1e-9, 0.0)), 1.0) << i;
        EXPECT_EQ(procedural_value(t, Vec3d(7.0, end + 1e-9, 0.0)), 0.0) << i;
        EXPECT_EQ(procedural_value(t, Vec3d(7.0, start - 1e-9, 0.0)), 0.0) << i;
    }
    // Along the other axes nothing changes.
    EXPECT_EQ(procedural_value(t, Vec3d(0.0, 0.01, 0.0)),
              procedural_value(t, Vec3d(5.3, 0.01, 9.0)));
}

TEST(ProceduralTexture, ValueNoiseIsDeterministicAndInterpolatesItsLattice) {
    for (std::int64_t i = -3; i <= 3; ++i) {
        for (std::int64_t j = -3; j <= 3; ++j) {
            const double v = lattice_value(5, 0, i, j, 0);
            EXPECT_EQ(v, lattice_value(5, 0, i, j, 0));
            EXPECT_NE(v, lattice_value(6, 0, i, j, 0));
            EXPECT_NE(v, lattice_value(5, 1, i, j, 0));
            // One octave of lattice spacing 0.5: equals the lattice value at lattice points.
            EXPECT_DOUBLE_EQ(value_noise(Vec3d(0.5 * i, 0.5 * j, 0.0), 0.5, 1, 0.5, 5), v);
        }
    }
    // Continuous: the quintic fade keeps steps tiny (gradient <= 15/8 per cell per unit
    // of value, so 1e-6 of a cell moves it by < 2e-6).
    for (double x = -1.0; x < 1.0; x += 0.0371) {
        const Vec3d p(x, 0.3 * x + 0.1, 0.2);
        const double a = value_noise(p, 0.2, 4, 0.5, 9);
        const double b = value_noise(p + Vec3d(2e-7, 0, 0), 0.2, 4, 0.5, 9);
        EXPECT_LT(std::fabs(a - b), 2e-5) << x;  // 4 octaves: the finest cell is 0.025
        EXPECT_GE(a, 0.0);
        EXPECT_LE(a, 1.0);
    }
}

// Lattice values are uniform on [0, 1): over N = 40000 of them the mean is within 5
// standard errors (sqrt(1/12 / N) = 1.4e-3) of 1/2 and the variance within 5 standard
// errors (sqrt((1/80 - 1/144) / N) = 3.7e-4) of 1/12; the 10 deciles hold N/10 each
// within a chi-square bound (9 dof, p = 1e-4: 33.7).
TEST(ProceduralTexture, LatticeValuesAreUniform) {
    constexpr int kSide = 200;
    constexpr double kN = kSide * kSide;
    double sum = 0.0, sum2 = 0.0;
    int bins[10] = {};
    for (int i = 0; i < kSide; ++i) {
        for (int j = 0; j < kSide; ++j) {
            const double v = lattice_value(11, 2, i - 100, j * 7 - 3, i % 3);
            sum += v;
            sum2 += v * v;
            ++bins[std::min(9, static_cast<int>(v * 10.0))];
        }
    }
    const double mean = sum / kN;
    const double var = sum2 / kN - mean * mean;
    EXPECT_NEAR(mean, 0.5, 5 * std::sqrt(1.0 / 12.0 / kN));
    EXPECT_NEAR(var, 1.0 / 12.0, 5 * std::sqrt((1.0 / 80.0 - 1.0 / 144.0) / kN));
    double chi2 = 0.0;
    for (int b : bins) chi2 += (b - kN / 10) * (b - kN / 10) / (kN / 10);
    EXPECT_LT(chi2, 33.7);
}

// Between lattice points the one-octave noise averages its corners: over many random
// cells its mean is 1/2, and its variance is below the lattice's 1/12 (interpolation
// smooths): with the quintic fade, E[w^2 + (1-w)^2] = 1 - 2 E[w(1-w)] = 0.5909 per
// axis at uniform s, so 3-D variance = (1/12) 0.5909^3 = 0.01719 (+-5%: N = 40000
// correlated samples).
TEST(ProceduralTexture, ValueNoiseBetweenLatticePointsHasTheInterpolatedVariance) {
    double sum = 0.0, sum2 = 0.0;
    constexpr int kN = 40000;
    for (int k = 0; k < kN; ++k) {
        // Points spread over many cells with well-mixed fractional parts.
        const Vec3d p(k * 0.7548776662, k * 0.5698402910 + 0.13, k * 0.3141592654 + 0.71);
        const double v = value_noise(p, 1.0, 1, 0.5, 21);
        sum += v;
        sum2 += v * v;
    }
    const double mean = sum / kN, var = sum2 / kN - mean * mean;
    EXPECT_NEAR(mean, 0.5, 0.01);
    double e_w_1mw = 0.0;  // E[w(1-w)] for s uniform: numerical, 1e5 midpoints
    for (int i = 0; i < 100000; ++i) {
        const double s = (i + 0.5) / 100000.0;
        const double w = s * s * s * (s * (6 * s - 15) + 10);
        e_w_1mw += w * (1 - w) / 100000.0;
    }
    const double expected = (1.0 / 12.0) * std::pow(1.0 - 2.0 * e_w_1mw, 3);
    EXPECT_NEAR(var, expected, 0.05 * expected);
}

}  // namespace
}  // namespace depthsim::sim
