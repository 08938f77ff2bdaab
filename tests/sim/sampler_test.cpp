// The samplers (sim/sampler.h): their points are uniform, a pure function of their
// key, stratified as promised, and their error on a smooth pixel integral falls at
// the rate each promises.

#include "sim/sampler.h"

#include "sim/math.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <set>
#include <vector>

namespace depthsim::sim {
namespace {

constexpr SamplerKind kAll[] = {SamplerKind::kIndependent, SamplerKind::kStratified,
                                SamplerKind::kSobol, SamplerKind::kZSobol};

// A smooth integrand over the unit square with a known integral: exp(u) cos(v) over
// [0, 1]^2 is (e - 1) sin(1).
double smooth(double u, double v) { return std::exp(u) * std::cos(v); }
const double kSmoothIntegral = (std::exp(1.0) - 1.0) * std::sin(1.0);

// The RMS error of the N-sample estimate of the integral over `pixels` pixels (each a
// fresh scramble), drawing the pair at `dimension` with get2d or get2d_symmetric.
double rms_error(SamplerKind kind, int n, std::uint32_t dimension, bool symmetric,
                 int pixels = 1024) {
    const Sampler sampler(kind, 3, 0, 0, 32, 32, n);
    double sum2 = 0.0;
    for (int p = 0; p < pixels; ++p) {
        double sum = 0.0;
        for (int s = 0; s < n; ++s) {
            SampleSequence seq = sampler.sequence(p % 32, p / 32, s);
            seq.skip_to(dimension);
            const auto u = symmetric ? seq.get2d_symmetric() : seq.get2d();
            sum += smooth(u[0], u[1]);
        }
        const double e = sum / n - kSmoothIntegral;
        sum2 += e * e;
    }
    return std::sqrt(sum2 / pixels);
}

// The least-squares slope of log(error) against log(N) over N = 4 ... 1024.
double convergence_slope(SamplerKind kind, std::uint32_t dimension, bool symmetric) {
    std::vector<double> x, y;
    for (int n = 4; n <= 1024; n *= 4) {
        const double e = rms_error(kind, n, dimension, symmetric, n >= 256 ? 256 : 1024);
        x.push_back(std::log(double(n)));
        y.push_back(std::log(e));
        std::printf("measured: %s%s dim %u, N = %4d: RMS error %.3g\n",
                    std::string(sampler_name(kind)).c_str(), symmetric ? " symmetric" : "",
                    dimension, n, e);
    }
    const double mx = std::accumulate(x.begin(), x.end(), 0.0) / x.size();
    const double my = std::accumulate(y.begin(), y.end(), 0.0) / y.size();
    double sxy = 0.0, sxx = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i) {
        sxy += (x[i] - mx) * (y[i] - my);
        sxx += (x[i] - mx) * (x[i] - mx);
    }
    return sxy / sxx;
}

TEST(Sampler, ErrorOnASmoothPixelIntegralFallsAsPromised) {
    // Independent points: N^-1/2. The RMS over 1024 (256) pixels is itself known to a
    // few percent, so the fitted slope lies within +-0.1 of -0.5.
    EXPECT_NEAR(convergence_slope(SamplerKind::kIndependent, 0, false), -0.5, 0.1);
    // Jittered strata on a smooth integrand: N^-1/2 - 1/d = N^-1 in 2-D.
    EXPECT_LT(convergence_slope(SamplerKind::kStratified, 0, false), -0.9);
    // Owen-scrambled (0,m,2)-nets: N^-3/2 (log N)^(1/2) on a smooth integrand; the
    // issue asks for N^-1 or better. -1.2 leaves room for the log factor at small N.
    for (SamplerKind kind : {SamplerKind::kSobol, SamplerKind::kZSobol}) {
        for (std::uint32_t dimension : {0u, 2u, 9u}) {
            EXPECT_LT(convergence_slope(kind, dimension, false), -1.2)
                << sampler_name(kind) << " " << dimension;
        }
    }
    // The symmetric pairs the camera draws for its pixel and aperture points.
    EXPECT_LT(convergence_slope(SamplerKind::kZSobol, 0, true), -1.2);
}

// Kolmogorov-Smirnov statistic of `values` against the uniform distribution on [0, 1).
double ks_statistic(std::vector<double> values) {
    std::sort(values.begin(), values.end());
    const double n = static_cast<double>(values.size());
    double d = 0.0;
    for (std::size_t i = 0; i < values.size(); ++i) {
        d = std::max({d, (i + 1) / n - values[i], values[i] - i / n});
    }
    return d;
}

TEST(Sampler, ScrambledPointsStayUniform) {
    // Every kind, 1-D values and 2-D pairs at several dimensions, over 64 x 64 pixels
    // and 4 samples each (16384 points). KS: sqrt(n) D > 1.95 has probability 0.001 for
    // independent uniform points; stratified points are closer still. Chi^2 over 16 x 16
    // cells (255 degrees of freedom): 330 has probability 0.001.
    for (SamplerKind kind : kAll) {
        const Sampler sampler(kind, 11, 2, 1, 64, 64, 4);
        for (std::uint32_t dimension : {0u, 2u, 5u, 17u, 40u}) {
            std::vector<double> values;
            std::vector<int> cells(256, 0);
            for (int p = 0; p < 64 * 64; ++p) {
                for (int s = 0; s < 4; ++s) {
                    SampleSequence a = sampler.sequence(p % 64, p / 64, s);
                    a.skip_to(dimension);
                    values.push_back(a.get1d());
                    SampleSequence b = sampler.sequence(p % 64, p / 64, s);
                    b.skip_to(dimension);
                    const auto u = b.get2d();
                    ASSERT_TRUE(u[0] >= 0.0 && u[0] < 1.0 && u[1] >= 0.0 && u[1] < 1.0);
                    ++cells[static_cast<std::size_t>(int(u[1] * 16) * 16 + int(u[0] * 16))];
                }
            }
            const double n = static_cast<double>(values.size());
            EXPECT_LT(std::sqrt(n) * ks_statistic(values), 1.95)
                << sampler_name(kind) << " dimension " << dimension;
            double chi2 = 0.0;
            const double expected = n / 256.0;
            for (int c : cells) chi2 += (c - expected) * (c - expected) / expected;
            EXPECT_LT(chi2, 330.0) << sampler_name(kind) << " dimension " << dimension;
        }
    }
}

TEST(Sampler, EachPixelsSobolPointsAreANet) {
    // 256 Owen-scrambled Sobol' points of one pixel form a (0,8,2)-net: every 16 x 16
    // cell, every 1/256 column and every 1/256 row holds exactly one point, at every
    // dimension pair, in every pixel; the 1-D values fill every 1/256 stratum once.
    for (SamplerKind kind : {SamplerKind::kSobol, SamplerKind::kZSobol}) {
        const Sampler sampler(kind, 5, 0, 0, 40, 30, 256);
        for (const auto& [x, y] : {std::pair{0, 0}, std::pair{17, 9}, std::pair{39, 29}}) {
            for (std::uint32_t dimension : {0u, 2u, 5u, 11u}) {
                std::set<int> squares, columns, rows, strata;
                for (int s = 0; s < 256; ++s) {
                    SampleSequence seq = sampler.sequence(x, y, s);
                    seq.skip_to(dimension);
                    const auto u = seq.get2d();
                    squares.insert(int(u[1] * 16) * 16 + int(u[0] * 16));
                    columns.insert(int(u[0] * 256));
                    rows.insert(int(u[1] * 256));
                    strata.insert(int(seq.get1d() * 256));
                }
                EXPECT_EQ(squares.size(), 256u) << sampler_name(kind) << " " << dimension;
                EXPECT_EQ(columns.size(), 256u) << sampler_name(kind) << " " << dimension;
                EXPECT_EQ(rows.size(), 256u) << sampler_name(kind) << " " << dimension;
                EXPECT_EQ(strata.size(), 256u) << sampler_name(kind) << " " << dimension;
            }
        }
    }
}

TEST(Sampler, StratifiedPointsFillEveryStratumOnce) {
    // 12 samples: 12 strata in 1-D, a 3 x 4 grid in 2-D.
    const Sampler sampler(SamplerKind::kStratified, 5, 0, 0, 8, 8, 12);
    std::set<int> strata, cells;
    for (int s = 0; s < 12; ++s) {
        SampleSequence seq = sampler.sequence(3, 4, s);
        strata.insert(int(seq.get1d() * 12));
        const auto u = seq.get2d();
        cells.insert(int(u[1] * 4) * 3 + int(u[0] * 3));
    }
    EXPECT_EQ(strata.size(), 12u);
    EXPECT_EQ(cells.size(), 12u);
}

TEST(Sampler, EveryValueIsAPureFunctionOfItsKey) {
    for (SamplerKind kind : kAll) {
        const Sampler a(kind, 9, 3, 2, 20, 10, 8);
        const Sampler b(kind, 9, 3, 2, 20, 10, 8);
        // Drawn in order, or jumped to: the same value.
        SampleSequence in_order = a.sequence(7, 4, 5);
        std::vector<double> drawn;
        for (int k = 0; k < 6; ++k) drawn.push_back(in_order.get1d());
        const auto pair = in_order.get2d();
        SampleSequence jumped = b.sequence(7, 4, 5);
        jumped.skip_to(3);
        EXPECT_EQ(jumped.get1d(), drawn[3]) << sampler_name(kind);
        jumped.skip_to(6);
        EXPECT_EQ(jumped.get2d(), pair) << sampler_name(kind);
        // Another seed, frame, sensor, pixel or sample: other values.
        const auto value = [](const Sampler& s, int x, int y, int sample) {
            SampleSequence q = s.sequence(x, y, sample);
            q.skip_to(3);
            return q.get1d();
        };
        const double v = value(a, 7, 4, 5);
        EXPECT_NE(value(Sampler(kind, 10, 3, 2, 20, 10, 8), 7, 4, 5), v) << sampler_name(kind);
        EXPECT_NE(value(Sampler(kind, 9, 4, 2, 20, 10, 8), 7, 4, 5), v) << sampler_name(kind);
        EXPECT_NE(value(Sampler(kind, 9, 3, 3, 20, 10, 8), 7, 4, 5), v) << sampler_name(kind);
        EXPECT_NE(value(a, 8, 4, 5), v) << sampler_name(kind);
        EXPECT_NE(value(a, 7, 4, 6), v) << sampler_name(kind);
    }
}

TEST(Sampler, SymmetricPairsMirrorTheFirstHalfThroughTheCentre) {
    for (SamplerKind kind : {SamplerKind::kStratified, SamplerKind::kSobol, SamplerKind::kZSobol}) {
        for (int spp : {2, 4, 7, 16}) {
            const Sampler sampler(kind, 1, 0, 0, 16, 16, spp);
            const int base = spp - spp / 2;
            double mean_x = 0.0, mean_y = 0.0;
            for (int s = 0; s < spp; ++s) {
                SampleSequence seq = sampler.sequence(5, 6, s);
                const auto u = seq.get2d_symmetric();
                ASSERT_TRUE(u[0] >= 0.0 && u[0] < 1.0 && u[1] >= 0.0 && u[1] < 1.0);
                if (s >= base) {
                    SampleSequence first = sampler.sequence(5, 6, s - base);
                    const auto m = first.get2d_symmetric();
                    EXPECT_DOUBLE_EQ(u[0], 1.0 - m[0]) << spp;
                    EXPECT_DOUBLE_EQ(u[1], 1.0 - m[1]) << spp;
                }
                mean_x += u[0];
                mean_y += u[1];
            }
            // An even count's mean is the centre exactly (to rounding).
            if (spp % 2 == 0) {
                EXPECT_NEAR(mean_x / spp, 0.5, 1e-12) << spp;
                EXPECT_NEAR(mean_y / spp, 0.5, 1e-12) << spp;
            }
        }
    }
}

TEST(Sampler, NamesRoundTrip) {
    for (SamplerKind kind : kAll) {
        SamplerKind parsed = SamplerKind::kIndependent;
        ASSERT_TRUE(parse_sampler(sampler_name(kind), parsed));
        EXPECT_EQ(parsed, kind);
    }
    SamplerKind unchanged = SamplerKind::kSobol;
    EXPECT_FALSE(parse_sampler("halton", unchanged));
    EXPECT_EQ(unchanged, SamplerKind::kSobol);
    EXPECT_EQ(kDefaultSampler, SamplerKind::kZSobol);
}

}  // namespace
}  // namespace depthsim::sim
