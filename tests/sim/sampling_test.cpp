// The warps of sim/sampling.h: every sample lies in its domain, and its density is
// the documented one, checked by moments whose exact values follow from that density
// (a z-test at 5 standard errors each, with a fixed seed); and Frame3 is an
// orthonormal, right-handed basis wherever its normal points.

#include "sim/sampling.h"

#include "sim/rng.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace depthsim::sim {
namespace {

constexpr std::uint64_t kSeed = 0x5a3d1e;
constexpr int kSamples = 200000;

// A moment E[g(X)] with its exact value under the claimed density.
struct Moment {
    std::string name;
    std::function<double(const Vec3d&)> g;
    double expected;
};

// z-test of each moment's sample mean against its exact value. The bound is 5
// standard errors of the mean, estimated from the samples (false-alarm probability
// 6e-7 per moment), plus 1e-12 for moments with zero variance.
void expect_moments(const std::vector<Vec3d>& samples, const std::vector<Moment>& moments) {
    const double n = static_cast<double>(samples.size());
    for (const Moment& m : moments) {
        double sum = 0.0, sum2 = 0.0;
        for (const Vec3d& x : samples) {
            const double v = m.g(x);
            sum += v;
            sum2 += v * v;
        }
        const double mean = sum / n;
        const double std_error = std::sqrt(std::max(0.0, sum2 / n - mean * mean) / n);
        EXPECT_NEAR(mean, m.expected, 5.0 * std_error + 1e-12) << m.name;
    }
}

template <class Warp>
std::vector<Vec3d> draw(std::uint32_t stream, const Warp& warp) {
    RandomSequence rng(kSeed, 0, 0, RngPurpose::kPathTracing, stream, 0);
    std::vector<Vec3d> out;
    out.reserve(kSamples);
    for (int i = 0; i < kSamples; ++i) {
        const double u1 = rng.uniform();
        const double u2 = rng.uniform();
        out.push_back(warp(u1, u2));
    }
    return out;
}

double azimuth(const Vec3d& v) { return std::atan2(v.y(), v.x()); }

// E[cos(k phi)] = E[sin(k phi)] = 0 for k = 1..4: an azimuth uniform in [0, 2 pi).
std::vector<Moment> uniform_azimuth_moments() {
    std::vector<Moment> m;
    for (int k = 1; k <= 4; ++k) {
        m.push_back({"cos(" + std::to_string(k) + " phi)",
                     [k](const Vec3d& v) { return std::cos(k * azimuth(v)); }, 0.0});
        m.push_back({"sin(" + std::to_string(k) + " phi)",
                     [k](const Vec3d& v) { return std::sin(k * azimuth(v)); }, 0.0});
    }
    return m;
}

std::vector<Moment> concat(std::vector<Moment> a, const std::vector<Moment>& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
}

TEST(Frame3, IsOrthonormalAndRightHanded) {
    const double e = 1e-9;
    std::vector<Vec3d> normals = {{0, 0, 1},   {0, 0, -1}, {1, 0, 0},  {-1, 0, 0},
                                  {0, 1, 0},   {0, -1, 0}, {e, e, 1},  {e, -e, -1},
                                  {-e, 0, -1}, {1, e, e},  {1, 0, -e}, {0, 1, -0.0}};
    RandomSequence rng(kSeed, 0, 0, RngPurpose::kPathTracing, 1, 0);
    for (int i = 0; i < 1000; ++i)
        normals.push_back(sample_uniform_sphere(rng.uniform(), rng.uniform()));
    for (Vec3d n : normals) {
        n.normalize();
        const Frame3 f(n);
        // Duff et al. 2017 report errors of a few ulps; 1e-14 is ~50 ulps of 1.
        EXPECT_NEAR(f.s.norm(), 1.0, 1e-14) << n.transpose();
        EXPECT_NEAR(f.t.norm(), 1.0, 1e-14) << n.transpose();
        EXPECT_NEAR(f.s.dot(f.t), 0.0, 1e-14) << n.transpose();
        EXPECT_NEAR(f.s.dot(f.n), 0.0, 1e-14) << n.transpose();
        EXPECT_NEAR(f.t.dot(f.n), 0.0, 1e-14) << n.transpose();
        EXPECT_LT((f.s.cross(f.t) - n).norm(), 1e-14) << n.transpose();  // right-handed
        EXPECT_EQ(f.n, n);
    }
}

TEST(Frame3, ToWorldInvertsToLocal) {
    RandomSequence rng(kSeed, 0, 0, RngPurpose::kPathTracing, 2, 0);
    for (int i = 0; i < 1000; ++i) {
        const Vec3d n = sample_uniform_sphere(rng.uniform(), rng.uniform());
        const Vec3d v = 3.0 * sample_uniform_sphere(rng.uniform(), rng.uniform());
        const Frame3 f(n);
        // Rounding of two 3x3 products on vectors of length 3: 1e-14 absolute.
        EXPECT_LT((f.to_world(f.to_local(v)) - v).norm(), 1e-14);
        EXPECT_LT((f.to_local(n) - Vec3d::UnitZ()).norm(), 1e-14);
        EXPECT_LT((f.to_world(Vec3d::UnitZ()) - n).norm(), 1e-14);
    }
}

TEST(Sampling, ConcentricDiscIsUniformOnTheDisc) {
    EXPECT_EQ(sample_concentric_disc(0.5, 0.5), Vec2d::Zero());
    const auto samples = draw(3, [](double u1, double u2) {
        const Vec2d p = sample_concentric_disc(u1, u2);
        return Vec3d(p.x(), p.y(), 0.0);
    });
    for (const Vec3d& p : samples) ASSERT_LE(p.norm(), 1.0 + 1e-15);  // rounding of r (cos, sin)
    // Uniform on the unit disc: r^2 is uniform in [0,1], so E[r^k] = 2 / (k + 2), and
    // the azimuth is uniform.
    std::vector<Moment> m;
    for (int k = 1; k <= 4; ++k) {
        m.push_back({"r^" + std::to_string(k),
                     [k](const Vec3d& v) { return std::pow(v.norm(), k); }, 2.0 / (k + 2)});
    }
    expect_moments(samples, concat(m, uniform_azimuth_moments()));
}

TEST(Sampling, CosineHemisphereHasCosineDensity) {
    const auto samples = draw(4, sample_cosine_hemisphere);
    for (const Vec3d& w : samples) {
        ASSERT_GE(w.z(), 0.0);
        ASSERT_NEAR(w.norm(), 1.0, 1e-15);  // rounding of the lift z = sqrt(1 - r^2)
    }
    // Density cos / pi: cos(theta) = sqrt(1 - r^2) with r^2 uniform, so E[cos^k] = 2 / (k + 2).
    std::vector<Moment> m;
    for (int k = 1; k <= 4; ++k) {
        m.push_back({"cos^" + std::to_string(k), [k](const Vec3d& v) { return std::pow(v.z(), k); },
                     2.0 / (k + 2)});
    }
    expect_moments(samples, concat(m, uniform_azimuth_moments()));
    EXPECT_DOUBLE_EQ(cosine_hemisphere_pdf(0.5), 0.5 / kPi);
    EXPECT_EQ(cosine_hemisphere_pdf(-0.5), 0.0);
}

TEST(Sampling, UniformSphereHasUniformDensity) {
    const auto samples = draw(5, sample_uniform_sphere);
    for (const Vec3d& w : samples) ASSERT_NEAR(w.norm(), 1.0, 1e-15);  // rounding
    // z uniform in [-1, 1]: E[z] = 0, E[z^2] = 1/3, E[|z|] = 1/2, E[z^4] = 1/5.
    const std::vector<Moment> m = {
        {"z", [](const Vec3d& v) { return v.z(); }, 0.0},
        {"z^2", [](const Vec3d& v) { return v.z() * v.z(); }, 1.0 / 3.0},
        {"|z|", [](const Vec3d& v) { return std::abs(v.z()); }, 0.5},
        {"z^4", [](const Vec3d& v) { return std::pow(v.z(), 4); }, 0.2},
        {"x^2", [](const Vec3d& v) { return v.x() * v.x(); }, 1.0 / 3.0},
        {"xz", [](const Vec3d& v) { return v.x() * v.z(); }, 0.0},
    };
    expect_moments(samples, concat(m, uniform_azimuth_moments()));
}

TEST(Sampling, UniformConeHasUniformDensity) {
    for (double c : {-0.5, 0.0, 0.5, 0.99}) {
        SCOPED_TRACE("cos_max = " + std::to_string(c));
        const auto samples =
            draw(6, [c](double u1, double u2) { return sample_uniform_cone(u1, u2, c); });
        for (const Vec3d& w : samples) {
            ASSERT_NEAR(w.norm(), 1.0, 1e-15);  // rounding
            ASSERT_GE(w.z(), c - 1e-15);        // rounding of (1 - u) + u c
        }
        // z uniform in [c, 1]: E[z] = (1 + c) / 2, E[z^2] = (1 + c + c^2) / 3.
        const double ez2 = (1.0 + c + c * c) / 3.0;
        const std::vector<Moment> m = {
            {"z", [](const Vec3d& v) { return v.z(); }, 0.5 * (1.0 + c)},
            {"z^2", [](const Vec3d& v) { return v.z() * v.z(); }, ez2},
            {"x^2", [](const Vec3d& v) { return v.x() * v.x(); }, 0.5 * (1.0 - ez2)},
        };
        expect_moments(samples, concat(m, uniform_azimuth_moments()));
    }
}

TEST(Sampling, UniformTriangleHasUniformDensity) {
    const auto samples = draw(7, [](double u1, double u2) {
        const Vec2d b = sample_uniform_triangle(u1, u2);
        return Vec3d(b.x(), b.y(), 0.0);
    });
    for (const Vec3d& b : samples) {
        ASSERT_GE(b.x(), 0.0);
        ASSERT_GE(b.y(), 0.0);
        ASSERT_LE(b.x() + b.y(), 1.0 + 1e-15);  // rounding of 1 - sqrt(u1) + u2 sqrt(u1)
    }
    // Uniform barycentrics are Dirichlet(1, 1, 1): E[b_i] = 1/3, E[b_i^2] = 1/6,
    // E[b_i b_j] = 1/12, E[b_i^3] = 1/10.
    const std::vector<Moment> m = {
        {"b1", [](const Vec3d& v) { return v.x(); }, 1.0 / 3.0},
        {"b2", [](const Vec3d& v) { return v.y(); }, 1.0 / 3.0},
        {"b1^2", [](const Vec3d& v) { return v.x() * v.x(); }, 1.0 / 6.0},
        {"b2^2", [](const Vec3d& v) { return v.y() * v.y(); }, 1.0 / 6.0},
        {"b1 b2", [](const Vec3d& v) { return v.x() * v.y(); }, 1.0 / 12.0},
        {"b1^3", [](const Vec3d& v) { return std::pow(v.x(), 3); }, 0.1},
        {"b2^3", [](const Vec3d& v) { return std::pow(v.y(), 3); }, 0.1},
        {"b0^3", [](const Vec3d& v) { return std::pow(1.0 - v.x() - v.y(), 3); }, 0.1},
    };
    expect_moments(samples, m);
}

TEST(Sampling, PowerHeuristicWeightsSumToOne) {
    const std::pair<double, double> pairs[] = {{1.0, 1.0}, {2.0, 0.5}, {3.0, 0.0}, {1e-3, 7.0}};
    for (const auto& [a, b] : pairs) {
        EXPECT_NEAR(power_heuristic(a, b) + power_heuristic(b, a), 1.0, 1e-15);  // rounding
    }
    EXPECT_DOUBLE_EQ(power_heuristic(2.0, 1.0), 0.8);
    EXPECT_EQ(power_heuristic(0.0, 0.0), 0.0);
}

}  // namespace
}  // namespace depthsim::sim
