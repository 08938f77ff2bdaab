// The path tracer's BSDF (sim/bsdf.h): energy conservation (white furnace in one
// bounce), reciprocity, the glTF model's terms, agreement of
// sample() with eval() and pdf() (weights, densities, a chi-square goodness-of-fit
// test of sampled directions), the GGX terms' normalisation, and the light-leak rules
// for shading vs geometric normals. Monte Carlo checks use fixed seeds and
// statistical bounds (5 standard errors, or a chi-square p-value).

#include "sim/bsdf.h"

#include "sim/rng.h"
#include "sim/specular_albedo.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numeric>
#include <string>
#include <vector>

namespace depthsim::sim {
namespace {

constexpr std::uint64_t kSeed = 0xb5df;
const Vec3d kZ = Vec3d::UnitZ();

RandomSequence make_rng(std::uint32_t stream) {
    return RandomSequence(kSeed, 0, 0, RngPurpose::kPathTracing, stream, 0);
}

// Unit direction at polar angle theta from +z and azimuth phi (radians).
Vec3d direction(double theta, double phi = 0.0) {
    return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
}

BsdfParams gltf(double roughness, double metallic, Spectrum base = Spectrum::Ones()) {
    return BsdfParams{SurfaceModel::kGltf, base, metallic, roughness};
}

BsdfParams model(SurfaceModel m, Spectrum base = Spectrum::Ones()) {
    return BsdfParams{m, base, 0.0, 1.0};
}

// |a - b| <= tol * max(|a|, |b|) in every band (and exact equality for zeros).
bool relatively_equal(const Spectrum& a, const Spectrum& b, double tol) {
    return ((a - b).abs() <= tol * a.abs().max(b.abs())).all();
}

// Mean of per-sample values and its standard error.
struct Estimate {
    Spectrum mean = Spectrum::Zero();
    Spectrum std_error = Spectrum::Zero();
};

class Accumulator {
  public:
    void add(const Spectrum& v) {
        m_sum += v;
        m_sum2 += v * v;
        ++m_n;
    }
    void add_zero() { ++m_n; }
    Estimate estimate() const {
        const double n = static_cast<double>(m_n);
        const Spectrum mean = m_sum / n;
        return {mean, ((m_sum2 / n - mean * mean).max(0.0) / n).sqrt()};
    }

  private:
    Spectrum m_sum = Spectrum::Zero();
    Spectrum m_sum2 = Spectrum::Zero();
    long m_n = 0;
};

// Directional albedo  a(wo) = integral of f cos over the hemisphere, estimated with
// the BSDF's own importance sampling (a failed sample contributes 0).
Estimate albedo(const Bsdf& bsdf, const Vec3d& wo, int n, std::uint32_t stream) {
    RandomSequence rng = make_rng(stream);
    Accumulator acc;
    for (int i = 0; i < n; ++i) {
        const double u0 = rng.uniform(), u1 = rng.uniform(), u2 = rng.uniform();
        if (const auto s = bsdf.sample(wo, u0, u1, u2)) {
            acc.add(s->weight);
        } else {
            acc.add_zero();
        }
    }
    return acc.estimate();
}

// Regularised upper incomplete gamma function Q(a, x) (Numerical Recipes, 3rd ed.,
// section 6.2: the series for x < a + 1, Lentz's continued fraction otherwise).
double gamma_q(double a, double x) {
    if (x <= 0.0) return 1.0;
    const double log_prefactor = -x + a * std::log(x) - std::lgamma(a);
    if (x < a + 1.0) {
        double ap = a, term = 1.0 / a, sum = term;
        for (int n = 0; n < 10000 && std::abs(term) > std::abs(sum) * 1e-15; ++n) {
            ap += 1.0;
            term *= x / ap;
            sum += term;
        }
        return 1.0 - sum * std::exp(log_prefactor);
    }
    constexpr double kTiny = 1e-300;
    double b = x + 1.0 - a, c = 1.0 / kTiny, d = 1.0 / b, h = d;
    for (int i = 1; i < 10000; ++i) {
        const double an = -i * (i - a);
        b += 2.0;
        d = an * d + b;
        if (std::abs(d) < kTiny) d = kTiny;
        c = b + an / c;
        if (std::abs(c) < kTiny) c = kTiny;
        d = 1.0 / d;
        const double delta = d * c;
        h *= delta;
        if (std::abs(delta - 1.0) < 1e-15) break;
    }
    return std::exp(log_prefactor) * h;
}

// P(X >= chi2) for X ~ chi-square with `dof` degrees of freedom.
double chi2_p_value(double chi2, int dof) { return gamma_q(0.5 * dof, 0.5 * chi2); }

struct Chi2Result {
    double chi2 = 0.0;
    int dof = 0;
    double p_value = 0.0;
    bool samples_where_pdf_is_zero = false;
};

// Pearson's test of observed against expected cell counts, as pbrt-v4's Chi2Test:
// cells with expected count < 5 are pooled (in increasing order of expectation) until
// the pool reaches 5, so the chi-square approximation holds.
Chi2Result chi2_test(const std::vector<double>& observed, const std::vector<double>& expected) {
    constexpr double kMinExpected = 5.0;
    std::vector<std::size_t> order(observed.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return expected[a] < expected[b]; });
    Chi2Result r;
    double pooled_observed = 0.0, pooled_expected = 0.0;
    for (std::size_t i : order) {
        if (expected[i] == 0.0) {
            r.samples_where_pdf_is_zero |= observed[i] > 0.0;
        } else if (expected[i] < kMinExpected ||
                   (pooled_expected > 0.0 && pooled_expected < kMinExpected)) {
            pooled_observed += observed[i];
            pooled_expected += expected[i];
        } else {
            const double diff = observed[i] - expected[i];
            r.chi2 += diff * diff / expected[i];
            ++r.dof;
        }
    }
    if (pooled_expected > 0.0) {
        const double diff = pooled_observed - pooled_expected;
        r.chi2 += diff * diff / pooled_expected;
        ++r.dof;
    }
    r.dof -= 1;
    r.p_value = chi2_p_value(r.chi2, r.dof);
    return r;
}

// Adaptive Simpson quadrature of f over [a, b] to absolute error ~eps, with at least
// 2^min_depth panels (so a narrow peak between the first nodes is not missed).
template <class F>
double simpson(const F& f, double a, double b, double fa, double fm, double fb, double whole,
               double eps, int min_depth, int max_depth) {
    const double m = 0.5 * (a + b), lm = 0.5 * (a + m), rm = 0.5 * (m + b);
    const double flm = f(lm), frm = f(rm);
    const double left = (m - a) / 6.0 * (fa + 4.0 * flm + fm);
    const double right = (b - m) / 6.0 * (fm + 4.0 * frm + fb);
    const double delta = left + right - whole;
    if (max_depth <= 0 || (min_depth <= 0 && std::abs(delta) <= 15.0 * eps)) {
        return left + right + delta / 15.0;
    }
    return simpson(f, a, m, fa, flm, fm, left, 0.5 * eps, min_depth - 1, max_depth - 1) +
           simpson(f, m, b, fm, frm, fb, right, 0.5 * eps, min_depth - 1, max_depth - 1);
}

template <class F>
double integrate(const F& f, double a, double b, double eps, int min_depth = 4) {
    const double fa = f(a), fm = f(0.5 * (a + b)), fb = f(b);
    return simpson(f, a, b, fa, fm, fb, (b - a) / 6.0 * (fa + 4.0 * fm + fb), eps, min_depth, 24);
}

// Composite Simpson rule with n (even) panels, for smooth integrands.
template <class F>
double simpson_rule(const F& f, double a, double b, int n) {
    const double h = (b - a) / n;
    double sum = f(a) + f(b);
    for (int i = 1; i < n; ++i) sum += (i % 2 ? 4.0 : 2.0) * f(a + i * h);
    return sum * h / 3.0;
}

// A microfacet normal (local frame) with density D(h) (n.h): Walter et al. 2007,
// eqs. 35-36. Independent of the visible-normal sampler under test.
Vec3d sample_ggx_normal(double alpha, double u1, double u2) {
    const double tan2 = alpha * alpha * u1 / (1.0 - u1);
    const double cos_theta = 1.0 / std::sqrt(1.0 + tan2);
    const double sin_theta = std::sqrt(std::max(0.0, 1.0 - cos_theta * cos_theta));
    const double phi = 2.0 * kPi * u2;
    return {sin_theta * std::cos(phi), sin_theta * std::sin(phi), cos_theta};
}

TEST(Bsdf, LambertianAlbedoOneConservesEnergy) {
    const Bsdf bsdf(model(SurfaceModel::kLambertian), kZ, kZ);
    constexpr int kN = 100000;
    std::uint32_t view = 0;
    for (double theta_deg : {0.0, 45.0, 80.0, 89.9}) {
        SCOPED_TRACE("theta_o = " + std::to_string(theta_deg) + " deg");
        ++view;
        const Vec3d wo = direction(radians(theta_deg), 0.7);
        // Importance sampling: every weight is f cos / pdf = 1 exactly, so the
        // estimate's standard error is 0; 1e-12 allows for summation rounding.
        const Estimate is = albedo(bsdf, wo, kN, view);
        EXPECT_TRUE(((is.mean - 1.0).abs() <= 5.0 * is.std_error + 1e-12).all())
            << is.mean.transpose();
        // Independently of sample(): uniform hemisphere sampling of eval() cos, density
        // 1 / (2 pi); the estimator's variance is 1/3, a standard error of 1.8e-3.
        RandomSequence rng = make_rng(10 + view);
        Accumulator acc;
        for (int i = 0; i < kN; ++i) {
            Vec3d wi = sample_uniform_sphere(rng.uniform(), rng.uniform());
            wi.z() = std::abs(wi.z());
            acc.add(bsdf.eval(wo, wi) * wi.z() * (2.0 * kPi));
        }
        const Estimate uniform = acc.estimate();
        EXPECT_TRUE(((uniform.mean - 1.0).abs() <= 5.0 * uniform.std_error).all())
            << uniform.mean.transpose() << " +- " << uniform.std_error.transpose();
    }
}

// Monte Carlo integral over the sphere of `integrand(wi)` for a view wo in the frame of
// the shading normal +z, with a proposal independent of the sampler under test: half
// cosine-weighted, half the reflection of normals drawn from D(h) (n.h), whose density
// is D(h) (n.h) / (4 wo.h) (Walter et al. 2007, eq. 14). `integrand` must return a
// Spectrum, not an Eigen expression (which would refer to its dead temporaries).
template <class F>
Estimate reference_integral(const Vec3d& wo, double alpha, int n, std::uint32_t stream,
                            const F& integrand) {
    RandomSequence rng = make_rng(stream);
    Accumulator acc;
    for (int i = 0; i < n; ++i) {
        const double u0 = rng.uniform(), u1 = rng.uniform(), u2 = rng.uniform();
        Vec3d wi;
        if (u0 < 0.5) {
            wi = sample_cosine_hemisphere(u1, u2);
        } else {
            const Vec3d m = sample_ggx_normal(alpha, u1, u2);
            if (m.dot(wo) <= 0.0) {
                acc.add_zero();
                continue;
            }
            wi = 2.0 * wo.dot(m) * m - wo;
        }
        const Vec3d h = (wo + wi).normalized();
        const double q = 0.5 * cosine_hemisphere_pdf(wi.z()) +
                         0.5 * ggx_distribution(alpha, h.z()) * h.z() / (4.0 * wo.dot(h));
        if (q > 0.0) {
            acc.add(integrand(wi) / q);
        } else {
            acc.add_zero();
        }
    }
    return acc.estimate();
}

// The views of the albedo tables (degrees from the normal).
constexpr std::array<double, 5> kAlbedoViewsDeg = {0.0, 30.0, 60.0, 80.0, 89.0};

// The glTF albedo for base colour 1 at `metallic` over roughness x view: checks that
// the importance-sampled estimate agrees with the reference estimate (so a sampler
// that loses energy cannot pass the bound), and that it is at most 1 for views up to
// `max_bounded_view_deg`. Prints the table; returns the estimates, row-major.
std::vector<Estimate> check_gltf_albedo(double metallic, double max_bounded_view_deg,
                                        std::uint32_t stream) {
    constexpr int kN = 100000;
    std::vector<Estimate> table;
    std::printf("glTF albedo, base colour 1, metallic %.0f (rows: roughness; columns: theta_o)\n",
                metallic);
    std::printf("  r   ");
    for (double v : kAlbedoViewsDeg) std::printf("  %4.0f deg       ", v);
    std::printf("\n");
    for (double roughness : {0.05, 0.3, 0.7, 1.0}) {
        const Bsdf bsdf(gltf(roughness, metallic), kZ, kZ);
        std::printf("  %.2f", roughness);
        for (double theta_deg : kAlbedoViewsDeg) {
            const Vec3d wo = direction(radians(theta_deg));
            const Estimate a = albedo(bsdf, wo, kN, stream++);
            const Estimate ref = reference_integral(
                wo, ggx_alpha(roughness), kN, stream++, [&](const Vec3d& wi) -> Spectrum {
                    return bsdf.eval(wo, wi) * std::max(wi.z(), 0.0);
                });
            std::printf("  %.4f(+-%.0e)", a.mean[0], a.std_error[0]);
            table.push_back(a);
            const std::string where =
                "roughness " + std::to_string(roughness) + " theta_o " + std::to_string(theta_deg);
            // z-test of two independent estimates at 5 combined standard errors.
            const Spectrum bound = 5.0 * (a.std_error.square() + ref.std_error.square()).sqrt();
            EXPECT_TRUE(((a.mean - ref.mean).abs() <= bound).all())
                << where << ": " << a.mean[0] << " vs reference " << ref.mean[0];
            // At most 1 within 5 standard errors (one-sided; false alarm 3e-7).
            if (theta_deg <= max_bounded_view_deg) {
                EXPECT_TRUE((a.mean <= 1.0 + 5.0 * a.std_error).all())
                    << where << ": " << a.mean.transpose();
            }
            EXPECT_GT(a.mean.minCoeff(), 0.0) << where;
        }
        std::printf("\n");
    }
    return table;
}

TEST(Bsdf, GltfMetalAlbedoIsAtMostOne) {
    // A pure GGX lobe with single scattering loses, never gains, energy at every view.
    check_gltf_albedo(1.0, 90.0, 1000);
}

TEST(Bsdf, GltfWhiteDielectricReflectsExactlyOneAtEveryAngle) {
    // The diffuse lobe takes what the dielectric specular lobe leaves (Kulla & Conty
    // coupling, sim/bsdf.cpp), so a white dielectric conserves energy at every view,
    // grazing included (the glTF spec's per-direction fresnel_mix reached 1.8 here).
    const std::vector<Estimate> table = check_gltf_albedo(0.0, 90.0, 2000);
    for (const Estimate& a : table) {
        // 1e5 samples: standard error <= 8e-3 at grazing; the tabulated specular
        // albedo is accurate to ~1e-3. 5 standard errors plus 3e-3.
        EXPECT_TRUE(((a.mean - 1.0).abs() <= 5.0 * a.std_error + 3e-3).all()) << a.mean.transpose();
    }
}

TEST(SpecularAlbedo, TableMatchesDirectIntegration) {
    // E(mu, alpha) against a fine midpoint quadrature of f_spec cos over the hemisphere
    // (a white metal-free specular lobe: a dielectric BSDF with base colour 0 reflects
    // only its specular lobe).
    // Lobes wide enough for a 400 x 400 grid in (cos theta, phi) to resolve; narrow
    // lobes are checked by the white-furnace test above (albedo 1 needs E right).
    for (double roughness : {0.3, 0.6, 0.9}) {
        const double alpha = ggx_alpha(roughness);
        for (double mu : {0.2, 0.5, 0.95}) {
            const Vec3d wo = direction(std::acos(mu));
            BsdfParams p = gltf(roughness, 0.0);
            p.base_color = Spectrum::Zero();
            const Bsdf black(p, kZ, kZ);
            double sum = 0.0;
            constexpr int kT = 400, kP = 400;
            for (int t = 0; t < kT; ++t) {
                const double ct = (t + 0.5) / kT;  // cos(theta_i), uniform: dOmega = dct dphi
                for (int f = 0; f < kP; ++f) {
                    const double phi = 2.0 * kPi * (f + 0.5) / kP;
                    const double st = std::sqrt(1.0 - ct * ct);
                    const Vec3d wi(st * std::cos(phi), st * std::sin(phi), ct);
                    sum += black.eval(wo, wi)[0] * ct;
                }
            }
            const double direct = sum * (2.0 * kPi) / (kT * kP);
            // Midpoint quadrature error ~1e-3 for these lobes; the table's bilinear
            // interpolation ~1e-3: 5e-3 absolute covers both.
            EXPECT_NEAR(dielectric_specular_albedo(mu, alpha), direct, 5e-3)
                << "roughness " << roughness << " mu " << mu;
        }
    }
}

TEST(Bsdf, MirrorReflectsExactlyAboutTheShadingNormal) {
    const Spectrum base = make_spectrum(0.2, 0.5, 0.7, 0.9);
    RandomSequence rng = make_rng(20);
    int reflected = 0;
    for (int i = 0; i < 1000; ++i) {
        const Vec3d ns = sample_uniform_sphere(rng.uniform(), rng.uniform());
        // A geometric normal up to ~25 degrees away, so that reflecting about the wrong
        // normal shows.
        const Vec3d ng =
            (ns + 0.4 * sample_uniform_sphere(rng.uniform(), rng.uniform())).normalized();
        Vec3d wo = sample_uniform_sphere(rng.uniform(), rng.uniform());
        if (wo.dot(ng) < 0.0) wo = -wo;
        const Bsdf bsdf(model(SurfaceModel::kMirror, base), ns, ng);
        ASSERT_TRUE(bsdf.is_delta());
        const Vec3d mirror = 2.0 * ns.dot(wo) * ns - wo;
        const auto s = bsdf.sample(wo, rng.uniform(), rng.uniform(), rng.uniform());
        ASSERT_EQ(s.has_value(), mirror.dot(ng) > 0.0);  // the geometric rule
        if (!s) continue;
        ++reflected;
        EXPECT_TRUE(s->delta);
        EXPECT_EQ(s->pdf, 0.0);
        EXPECT_TRUE((s->weight == base).all());  // the reflectance, copied
        // Rounding of unit vectors, 1e-15: wi is the mirror direction, unit, at the
        // angle of wo from n_s and in the plane of (n_s, wo).
        EXPECT_LT((s->wi - mirror).norm(), 1e-15);
        EXPECT_NEAR(s->wi.norm(), 1.0, 1e-15);
        EXPECT_NEAR(s->wi.dot(ns), wo.dot(ns), 1e-15);
        EXPECT_NEAR(s->wi.cross(ns).dot(wo.cross(ns)), -wo.cross(ns).squaredNorm(), 1e-15);
        EXPECT_TRUE((bsdf.eval(wo, s->wi) == 0.0).all());
        EXPECT_EQ(bsdf.pdf(wo, s->wi), 0.0);
    }
    EXPECT_GT(reflected, 500);
}

TEST(Bsdf, IsReciprocal) {
    RandomSequence rng = make_rng(21);
    int nonzero = 0;
    for (int i = 0; i < 20000; ++i) {
        const Vec3d ns = sample_uniform_sphere(rng.uniform(), rng.uniform());
        // A geometric normal up to ~25 degrees from the shading normal.
        const Vec3d ng =
            (ns + 0.4 * sample_uniform_sphere(rng.uniform(), rng.uniform())).normalized();
        const Vec3d wo = sample_uniform_sphere(rng.uniform(), rng.uniform());
        const Vec3d wi = sample_uniform_sphere(rng.uniform(), rng.uniform());
        const Spectrum base =
            make_spectrum(rng.uniform(), rng.uniform(), rng.uniform(), rng.uniform());
        const double roughness = i % 5 == 0 ? 0.0 : rng.uniform();
        const BsdfParams params = i % 3 == 0
                                      ? model(SurfaceModel::kLambertian, base)
                                      : gltf(roughness, i % 4 == 0 ? 1.0 : rng.uniform(), base);
        const Bsdf bsdf(params, ns, ng);
        const Spectrum f = bsdf.eval(wo, wi);
        const Spectrum f_swapped = bsdf.eval(wi, wo);
        nonzero += (f > 0.0).any();
        // Exact in real arithmetic: only v.h = l.h and the order of products differ;
        // 1e-12 relative is far above their rounding (~1e-15).
        EXPECT_TRUE(relatively_equal(f, f_swapped, 1e-12))
            << f.transpose() << " vs " << f_swapped.transpose();
    }
    EXPECT_GT(nonzero, 3000);  // the pairs are not all in the zero region
}

TEST(Bsdf, EvalWithAndWithoutTheDensityGivesTheSameBits) {
    // Light sampling skips the density for delta lights (eval without pdf), and the BSDF
    // computes its sampling terms only when asked: every order of calls on one BSDF must
    // give the values a fresh one gives.
    RandomSequence rng = make_rng(23);
    const auto same = [](const Spectrum& a, const Spectrum& b) {
        return std::memcmp(a.data(), b.data(), sizeof(double) * 4) == 0;
    };
    int nonzero = 0;
    for (int i = 0; i < 5000; ++i) {
        const Vec3d ns = sample_uniform_sphere(rng.uniform(), rng.uniform());
        const Vec3d wo = (ns + sample_uniform_sphere(rng.uniform(), rng.uniform())).normalized();
        const Vec3d wi = (ns + sample_uniform_sphere(rng.uniform(), rng.uniform())).normalized();
        const BsdfParams params =
            i % 4 == 0 ? model(SurfaceModel::kLambertian)
                       : gltf(i % 5 == 0 ? 0.0 : rng.uniform(), i % 3 == 0 ? 1.0 : rng.uniform());
        const double u[3] = {rng.uniform(), rng.uniform(), rng.uniform()};
        double pdf_fresh = 0.0;
        const Spectrum f_fresh = Bsdf(params, ns, ns).eval(wo, wi, pdf_fresh);
        const auto sample_fresh = Bsdf(params, ns, ns).sample(wo, u[0], u[1], u[2]);
        const Bsdf bsdf(params, ns, ns);
        const Spectrum f = bsdf.eval(wo, wi);  // albedo only
        double pdf = 0.0;
        const Spectrum f_with = bsdf.eval(wo, wi, pdf);  // then the sampling terms
        const auto sample = bsdf.sample(wo, u[0], u[1], u[2]);
        ASSERT_TRUE(same(f, f_fresh) && same(f_with, f_fresh)) << i;
        ASSERT_EQ(std::memcmp(&pdf, &pdf_fresh, sizeof pdf), 0) << i;
        ASSERT_EQ(bsdf.pdf(wo, wi), pdf_fresh) << i;
        ASSERT_EQ(sample.has_value(), sample_fresh.has_value()) << i;
        if (sample) ASSERT_TRUE(sample->wi == sample_fresh->wi) << i;
        nonzero += (f > 0.0).any();
    }
    EXPECT_GT(nonzero, 1000);  // most pairs are above both hemispheres
}

TEST(Bsdf, GltfSpecularLobeIsTheSpecsTerm) {
    // With base colour 0 only the specular lobe remains: F D V of the glTF spec
    // (Appendix B), F0 = 0.04, height-correlated Smith.
    const double roughness = 0.45;
    BsdfParams p = gltf(roughness, 0.0);
    p.base_color = Spectrum::Zero();
    const Bsdf bsdf(p, kZ, kZ);
    const Vec3d wo = direction(radians(35.0));
    const Vec3d wi = Vec3d(-0.3, 0.2, 0.9).normalized();
    const Vec3d h = (wo + wi).normalized();
    const double a = roughness * roughness, a2 = a * a;
    const double d = a2 / (kPi * std::pow(h.z() * h.z() * (a2 - 1.0) + 1.0, 2.0));
    const double v = 0.5 / (wi.z() * std::sqrt(wo.z() * wo.z() * (1 - a2) + a2) +
                            wo.z() * std::sqrt(wi.z() * wi.z() * (1 - a2) + a2));
    const double f = 0.04 + 0.96 * std::pow(1.0 - wo.dot(h), 5.0);
    EXPECT_NEAR(bsdf.eval(wo, wi)[0], f * d * v, 1e-12 * f * d * v);
    // And the diffuse lobe of a white base is the coupling term on top of it.
    const Bsdf white(gltf(roughness, 0.0), kZ, kZ);
    const double coupling = (1.0 - dielectric_specular_albedo(wo.z(), a)) *
                            (1.0 - dielectric_specular_albedo(wi.z(), a)) /
                            (kPi * (1.0 - dielectric_specular_albedo_average(a)));
    EXPECT_NEAR(white.eval(wo, wi)[0], f * d * v + coupling, 1e-12);
}

// The (material, geometric normal, view) combinations the sampling tests run over:
// smooth to rough, dielectric and metal, a coloured half-metal, a black base (the
// specular lobe alone), Lambertian, and geometric normals tilted away from the
// shading normal (which cut off part of the lobes).
struct SamplingCase {
    BsdfParams params;
    Vec3d ng;
    double theta_o_deg;
};

std::vector<SamplingCase> sampling_cases() {
    const Vec3d tilted = Vec3d(0.3, 0.1, 1.0).normalized();
    BsdfParams lambert;
    lambert.model = SurfaceModel::kLambertian;
    lambert.base_color = make_spectrum(0.9, 0.5, 0.2, 0.7);
    return {
        {gltf(0.05, 0.0), kZ, 30.0},
        {gltf(0.3, 0.0), kZ, 60.0},
        {gltf(0.7, 0.0), kZ, 10.0},
        {gltf(1.0, 0.0), kZ, 75.0},
        {gltf(0.3, 1.0), kZ, 45.0},
        {gltf(0.7, 1.0), kZ, 80.0},
        {gltf(0.5, 0.5, make_spectrum(0.8, 0.4, 0.2, 0.5)), kZ, 20.0},
        {gltf(0.4, 0.0, Spectrum::Zero()), kZ, 50.0},
        {gltf(0.5, 0.0), tilted, 40.0},
        {lambert, tilted, 30.0},
    };
}

TEST(Bsdf, SampleWeightIsEvalCosOverPdf) {
    std::uint32_t stream = 100;
    for (const SamplingCase& c : sampling_cases()) {
        const Bsdf bsdf(c.params, kZ, c.ng);
        const Vec3d wo = direction(radians(c.theta_o_deg), 0.3);
        RandomSequence rng = make_rng(stream++);
        int accepted = 0;
        for (int i = 0; i < 20000; ++i) {
            const auto s = bsdf.sample(wo, rng.uniform(), rng.uniform(), rng.uniform());
            if (!s) continue;
            ++accepted;
            ASSERT_FALSE(s->delta);
            EXPECT_NEAR(s->wi.norm(), 1.0, 1e-14);  // rounding of normalize()
            EXPECT_GT(s->wi.dot(kZ), 0.0);
            EXPECT_GT(s->wi.dot(c.ng), 0.0);
            EXPECT_GT(s->pdf, 0.0);
            // Rounding only (1e-12 relative): the same functions, recomputed.
            EXPECT_NEAR(bsdf.pdf(wo, s->wi), s->pdf, 1e-12 * s->pdf);
            const Spectrum expected = bsdf.eval(wo, s->wi) * s->wi.dot(kZ) / s->pdf;
            EXPECT_TRUE(relatively_equal(s->weight, expected, 1e-12))
                << s->weight.transpose() << " vs " << expected.transpose();
        }
        EXPECT_GT(accepted, 10000);
    }
}

TEST(Bsdf, PdfIntegratesToTheAcceptedFraction) {
    constexpr int kN = 200000;
    std::uint32_t stream = 200;
    for (const SamplingCase& c : sampling_cases()) {
        const Bsdf bsdf(c.params, kZ, c.ng);
        const Vec3d wo = direction(radians(c.theta_o_deg), 0.3);
        const double alpha = ggx_alpha(c.params.roughness);
        const Estimate integral = reference_integral(
            wo, alpha, kN, stream++,
            [&](const Vec3d& wi) -> Spectrum { return Spectrum::Constant(bsdf.pdf(wo, wi)); });
        RandomSequence rng = make_rng(stream++);
        int accepted = 0;
        for (int i = 0; i < kN; ++i) {
            accepted += bsdf.sample(wo, rng.uniform(), rng.uniform(), rng.uniform()).has_value();
        }
        const double p = static_cast<double>(accepted) / kN;
        // z-test of the difference: both estimates' standard errors (binomial for p).
        const double bound =
            5.0 * std::sqrt(integral.std_error[0] * integral.std_error[0] + p * (1.0 - p) / kN);
        EXPECT_NEAR(integral.mean[0], p, bound)
            << "roughness " << c.params.roughness << " metallic " << c.params.metallic
            << " theta_o " << c.theta_o_deg;
    }
}

// Chi-square test of sample() against pdf() on a grid of cells in (cos theta, phi) of
// the shading frame: equal solid angle per cell; expected counts are N times the
// integral of pdf() over the cell (adaptive Simpson, to ~1e-8 in probability).
Chi2Result chi2_of_sampler(const Bsdf& bsdf, const Vec3d& wo, int n, std::uint32_t stream) {
    constexpr int kCosBins = 10;
    constexpr int kPhiBins = 20;
    std::vector<double> observed(kCosBins * kPhiBins, 0.0);
    RandomSequence rng = make_rng(stream);
    for (int i = 0; i < n; ++i) {
        const auto s = bsdf.sample(wo, rng.uniform(), rng.uniform(), rng.uniform());
        if (!s) continue;
        double phi = std::atan2(s->wi.y(), s->wi.x());
        if (phi < 0.0) phi += 2.0 * kPi;
        const int cos_bin = std::clamp(static_cast<int>(s->wi.z() * kCosBins), 0, kCosBins - 1);
        const int phi_bin =
            std::clamp(static_cast<int>(phi / (2.0 * kPi) * kPhiBins), 0, kPhiBins - 1);
        observed[cos_bin * kPhiBins + phi_bin] += 1.0;
    }
    std::vector<double> expected(observed.size(), 0.0);
    for (int cos_bin = 0; cos_bin < kCosBins; ++cos_bin) {
        for (int phi_bin = 0; phi_bin < kPhiBins; ++phi_bin) {
            const double phi0 = 2.0 * kPi * phi_bin / kPhiBins;
            const double phi1 = 2.0 * kPi * (phi_bin + 1) / kPhiBins;
            const auto over_phi = [&](double cos_theta) {
                const double sin_theta = std::sqrt(std::max(0.0, 1.0 - cos_theta * cos_theta));
                const auto pdf_at = [&](double phi) {
                    const Vec3d wi(sin_theta * std::cos(phi), sin_theta * std::sin(phi), cos_theta);
                    return bsdf.pdf(wo, wi);
                };
                return integrate(pdf_at, phi0, phi1, 1e-9);
            };
            expected[cos_bin * kPhiBins + phi_bin] =
                n * integrate(over_phi, static_cast<double>(cos_bin) / kCosBins,
                              static_cast<double>(cos_bin + 1) / kCosBins, 1e-8);
        }
    }
    return chi2_test(observed, expected);
}

TEST(Bsdf, SampledDirectionsFitPdfChiSquare) {
    // The p-value helper against published chi-square quantiles (to their 4 digits).
    ASSERT_NEAR(chi2_p_value(3.841, 1), 0.05, 1e-4);
    ASSERT_NEAR(chi2_p_value(23.209, 10), 0.01, 1e-4);
    ASSERT_NEAR(chi2_p_value(124.342, 100), 0.05, 1e-4);

    constexpr int kN = 200000;
    const auto cases = sampling_cases();
    // Significance 0.01 for the whole family of tests (Sidak correction).
    const double alpha = 1.0 - std::pow(1.0 - 0.01, 1.0 / static_cast<double>(cases.size()));
    std::uint32_t stream = 300;
    for (const SamplingCase& c : cases) {
        const Bsdf bsdf(c.params, kZ, c.ng);
        const Vec3d wo = direction(radians(c.theta_o_deg), 0.3);
        const Chi2Result r = chi2_of_sampler(bsdf, wo, kN, stream++);
        EXPECT_FALSE(r.samples_where_pdf_is_zero);
        EXPECT_GT(r.dof, 10);
        EXPECT_GT(r.p_value, alpha)
            << "model " << static_cast<int>(c.params.model) << " roughness " << c.params.roughness
            << " metallic " << c.params.metallic << " theta_o " << c.theta_o_deg << ": chi2 "
            << r.chi2 << " dof " << r.dof;
    }
}

TEST(Bsdf, GgxDistributionIsNormalised) {
    // Integral of D(h) (n.h) over the hemisphere. With s = sin^2(theta_h) it is
    // pi * integral_0^1 D(s) ds, and with s = e^y the peak of width ~alpha^2 at s = 0
    // is smooth in y. The part s < 1e-20 adds at most pi 1e-20 D(0) = 1e-20 / alpha^2.
    for (double roughness : {0.0, 0.05, 0.3, 0.7, 1.0}) {
        const double alpha = ggx_alpha(roughness);
        const auto integrand = [alpha](double y) {
            const double s = std::exp(y);
            return kPi * ggx_distribution(alpha, std::sqrt(1.0 - s)) * s;
        };
        // Simpson's error with 4000 panels on a bump of unit width in y: < 1e-9.
        EXPECT_NEAR(simpson_rule(integrand, std::log(1e-20), 0.0, 4000), 1.0, 1e-9)
            << "roughness " << roughness;
    }
}

// Integral over phi_h in [0, 2 pi) of max(0, a cos(phi) + b).
double clamped_cosine_over_phi(double a, double b) {
    if (b >= std::abs(a)) return 2.0 * kPi * b;
    if (b <= -std::abs(a)) return 0.0;
    const double phi0 = std::acos(-b / std::abs(a));  // where a cos(phi) + b = 0
    return 2.0 * (std::abs(a) * std::sin(phi0) + b * phi0);
}

TEST(Bsdf, GgxVisibleNormalsAreNormalised) {
    // Heitz 2014, eq. 2: the visible normals' distribution G1(wo) max(0, wo.h) D(h) /
    // (n.wo) integrates to 1, which holds only with the right G1. The azimuth integral
    // is analytic. Over theta_h the integrand has a kink where max(0, .) starts to clip
    // (theta_h = 90 deg - theta_o), so the range is split there and at 45 degrees:
    // below 45 degrees the variable is y = log(sin^2 theta_h) (the peak of width
    // ~alpha^2 in sin^2 is smooth in y), above it cos(theta_h).
    for (double roughness : {0.0, 0.1, 0.3, 0.7, 1.0}) {
        for (double theta_o_deg : {0.0, 30.0, 60.0, 85.0}) {
            const double alpha = ggx_alpha(roughness);
            const double cos_o = std::cos(radians(theta_o_deg));
            const double sin_o = std::sin(radians(theta_o_deg));
            const auto in_cos = [&](double c) {
                const double s = std::sqrt(std::max(0.0, 1.0 - c * c));
                return ggx_distribution(alpha, c) * clamped_cosine_over_phi(sin_o * s, cos_o * c);
            };
            const auto in_log_sin2 = [&](double y) {
                const double s2 = std::exp(y);
                const double c = std::sqrt(1.0 - s2);
                return in_cos(c) * s2 / (2.0 * c);  // dc = -d(sin^2) / (2 c)
            };
            const double c_split = std::sqrt(0.5);
            const double c_kink = sin_o;  // cos(90 deg - theta_o)
            double integral = 0.0;
            if (c_kink > 0.0 && c_kink < c_split) {
                integral += simpson_rule(in_cos, 0.0, c_kink, 4000) +
                            simpson_rule(in_cos, c_kink, c_split, 4000);
            } else {
                integral += simpson_rule(in_cos, 0.0, c_split, 4000);
            }
            const double y_lo = std::log(1e-20), y_split = std::log(0.5);
            const double y_kink = std::log(cos_o * cos_o);  // sin^2 at the kink
            if (y_kink > y_lo && y_kink < y_split) {
                integral += simpson_rule(in_log_sin2, y_lo, y_kink, 4000) +
                            simpson_rule(in_log_sin2, y_kink, y_split, 4000);
            } else {
                integral += simpson_rule(in_log_sin2, y_lo, y_split, 4000);
            }
            // Quadrature error of Simpson's rule on smooth pieces, 4000 panels each:
            // < 1e-10 (measured 5e-11); the part sin^2 < 1e-20 adds < 1e-20 / alpha^2.
            EXPECT_NEAR(integral * ggx_smith_g1(alpha, cos_o) / cos_o, 1.0, 1e-9)
                << "roughness " << roughness << " theta_o " << theta_o_deg;
        }
    }
}

TEST(Bsdf, GeometricNormalBlocksLightLeaks) {
    // Shading normal tilted 20 degrees towards +x from the geometric normal +z.
    const Vec3d ns = direction(radians(20.0));
    const Vec3d above_both = direction(radians(30.0), kPi);
    const Vec3d below_geometry_only = direction(radians(95.0));  // n_s . w = sin 15 deg
    ASSERT_GT(ns.dot(below_geometry_only), 0.0);
    for (SurfaceModel m : {SurfaceModel::kGltf, SurfaceModel::kLambertian}) {
        const Bsdf bsdf(BsdfParams{m, Spectrum::Ones(), 0.0, 0.5}, ns, kZ);
        SCOPED_TRACE("model " + std::to_string(static_cast<int>(m)));
        EXPECT_TRUE((bsdf.eval(above_both, above_both) > 0.0).all());  // the control
        EXPECT_GT(bsdf.pdf(above_both, above_both), 0.0);
        EXPECT_TRUE((bsdf.eval(above_both, below_geometry_only) == 0.0).all());
        EXPECT_TRUE((bsdf.eval(below_geometry_only, above_both) == 0.0).all());
        EXPECT_EQ(bsdf.pdf(above_both, below_geometry_only), 0.0);
        EXPECT_EQ(bsdf.pdf(below_geometry_only, above_both), 0.0);
        RandomSequence rng = make_rng(23);
        int rejected = 0;
        for (int i = 0; i < 10000; ++i) {
            const double u0 = rng.uniform(), u1 = rng.uniform(), u2 = rng.uniform();
            EXPECT_FALSE(bsdf.sample(below_geometry_only, u0, u1, u2).has_value());
            const auto s = bsdf.sample(above_both, u0, u1, u2);
            if (!s) {
                ++rejected;
                continue;
            }
            EXPECT_GT(s->wi.dot(kZ), 0.0);
            EXPECT_GT(s->wi.dot(ns), 0.0);
        }
        // Directions above n_s but below n_g carry some cosine-weighted mass: the
        // rule removed samples.
        EXPECT_GT(rejected, 10);
    }
    // A mirror whose reflection would leave below the geometric surface.
    const Bsdf mirror(model(SurfaceModel::kMirror), ns, kZ);
    const Vec3d grazing = direction(radians(80.0), kPi);  // reflects to 120 deg from n_g
    EXPECT_FALSE(mirror.sample(grazing, 0.5, 0.5, 0.5).has_value());
    EXPECT_TRUE(mirror.sample(above_both, 0.5, 0.5, 0.5).has_value());  // the control
    EXPECT_FALSE(mirror.sample(below_geometry_only, 0.5, 0.5, 0.5).has_value());
}

TEST(Bsdf, ShadingNormalLimitsNonDeltaLobes) {
    const Vec3d ns = direction(radians(20.0));
    const Vec3d above_both = direction(radians(30.0));
    const Vec3d below_shading_only = direction(radians(85.0), kPi);  // n_s . w = -sin 15 deg
    ASSERT_GT(kZ.dot(below_shading_only), 0.0);
    ASSERT_LT(ns.dot(below_shading_only), 0.0);
    for (SurfaceModel m : {SurfaceModel::kGltf, SurfaceModel::kLambertian}) {
        const Bsdf bsdf(BsdfParams{m, Spectrum::Ones(), 0.0, 0.5}, ns, kZ);
        SCOPED_TRACE("model " + std::to_string(static_cast<int>(m)));
        EXPECT_TRUE((bsdf.eval(above_both, above_both) > 0.0).all());  // the control
        EXPECT_TRUE((bsdf.eval(above_both, below_shading_only) == 0.0).all());
        EXPECT_TRUE((bsdf.eval(below_shading_only, above_both) == 0.0).all());
        EXPECT_EQ(bsdf.pdf(above_both, below_shading_only), 0.0);
        EXPECT_EQ(bsdf.pdf(below_shading_only, above_both), 0.0);
        EXPECT_FALSE(bsdf.sample(below_shading_only, 0.3, 0.4, 0.5).has_value());
        EXPECT_FALSE(bsdf.sample(below_shading_only, 0.9, 0.4, 0.5).has_value());
    }
}

TEST(Bsdf, AbsorberReflectsNothing) {
    const Bsdf absorber(model(SurfaceModel::kAbsorber), kZ, kZ);
    EXPECT_TRUE(absorber.is_black());
    EXPECT_FALSE(absorber.is_delta());
    RandomSequence rng = make_rng(24);
    for (int i = 0; i < 1000; ++i) {
        const Vec3d wo = direction(std::acos(rng.uniform()), 2.0 * kPi * rng.uniform());
        const Vec3d wi = direction(std::acos(rng.uniform()), 2.0 * kPi * rng.uniform());
        EXPECT_TRUE((absorber.eval(wo, wi) == 0.0).all());
        EXPECT_EQ(absorber.pdf(wo, wi), 0.0);
        EXPECT_FALSE(absorber.sample(wo, rng.uniform(), rng.uniform(), rng.uniform()));
    }
    for (SurfaceModel m : {SurfaceModel::kGltf, SurfaceModel::kLambertian, SurfaceModel::kMirror}) {
        EXPECT_FALSE(Bsdf(model(m), kZ, kZ).is_black()) << static_cast<int>(m);
        EXPECT_EQ(Bsdf(model(m), kZ, kZ).is_delta(), m == SurfaceModel::kMirror);
    }
}

}  // namespace
}  // namespace depthsim::sim
