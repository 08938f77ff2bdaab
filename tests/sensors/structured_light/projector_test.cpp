// The projector block and the projector as an emitter, against closed forms: the
// irradiance of a pinhole projector on a plane facing it, its total power with lens
// distortion, the thin-lens defocus of an edge, and the Gaussian pixel blur (psf) of
// an edge, of one pixel's power and of a sinusoid's staircase.

#include "sensors/structured_light/projector.h"

#include "sim/emitters.h"
#include "sim/error.h"
#include "sim/params.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>

namespace depthsim::sensors {
namespace {

using sim::Vec3d;
using ::testing::HasSubstr;
constexpr double kPi = 3.14159265358979323846;

Projector projector(const std::string& extra) {
    const std::string json = R"({"width": 64, "height": 48,
        "intrinsics": {"fx": 80, "fy": 60, "cx": 31.5, "cy": 23.5}, "power_w": 2)" +
                             extra + "}";
    return read_projector(sim::Params::root(nlohmann::json::parse(json), "test.json"));
}

// A "psf" key with a Gaussian of `sigma_px`.
std::string fmt_psf(double sigma_px) {
    return R"(, "psf": {"type": "gaussian", "sigma_px": )" + std::to_string(sigma_px) + "}";
}

// The projector's emitters with `pattern` (all white when empty), camera at the origin.
struct Lit {
    sim::SceneDesc desc;
    std::unique_ptr<sim::Emitters> emitters;
    Lit(const Projector& p, std::vector<float> pattern) {
        if (pattern.empty()) pattern.assign(static_cast<std::size_t>(p.width) * p.height, 1.0f);
        desc.lights.emplace_back(p.light(sim::Affine3d::Identity(), std::move(pattern)));
        emitters = std::make_unique<sim::Emitters>(desc);
    }
    // Irradiance (red band, W/m^2) on the plane z = const facing the projector (normal
    // -z) at `x`, averaged over an n x n stratified grid of aperture samples.
    double irradiance(const Vec3d& x, int n = 1) const {
        double sum = 0.0;
        for (int a = 0; a < n; ++a) {
            for (int b = 0; b < n; ++b) {
                const auto s =
                    emitters->sample(0, x, -Vec3d::UnitZ(), (a + 0.5) / n, (b + 0.5) / n, 0.0);
                if (s) sum += s->radiance[0] * std::fabs(s->wi.z());
            }
        }
        return sum / (n * n);
    }
};

TEST(Projector, ReadsPoseBandAndDefocus) {
    const Projector p = projector(R"(, "baseline_m": 0.12, "rotation_deg": [0, -5, 0],
        "band": "nir", "wavelength_nm": 940,
        "defocus": {"f_number": 2, "focal_length_m": 0.01, "focus_distance_m": 1.5})");
    EXPECT_EQ(p.camera_from_projector.translation(), Vec3d(0.12, 0.0, 0.0));
    // A rotation of -5 degrees about y turns the projector's axis toward -x.
    const Vec3d axis = p.camera_from_projector.linear() * Vec3d::UnitZ();
    EXPECT_NEAR(axis.x(), std::sin(-5.0 * kPi / 180.0), 1e-15);  // rounding only
    EXPECT_EQ(p.power_spectrum()[3], 2.0);
    EXPECT_EQ(p.power_spectrum()[0], 0.0);
    EXPECT_DOUBLE_EQ(p.aperture_diameter_m, 0.005);
    EXPECT_EQ(p.focus_distance_m, 1.5);
    const nlohmann::json j = p.to_json(sim::Affine3d::Identity());
    EXPECT_EQ(j.at("camera_from_projector")[0][3], 0.12);
    EXPECT_EQ(j.at("defocus").at("focus_distance_m"), 1.5);
    EXPECT_EQ(j.at("wavelength_nm"), 940.0);
}

TEST(Projector, PinholeIrradianceOnAFacingPlaneIsPowerPerPixelTimesPixelDensity) {
    // Pixel (i, j) sends P / (W H) into its solid angle; on the plane z = z0 its
    // footprint is (z0 / fx) x (z0 / fy), so E = P fx fy / (W H z0^2) everywhere in the
    // image (the cos^3 of the pixel density cancels the cos / d^2 of the plane).
    const Projector p = projector(R"(, "baseline_m": 0)");
    const Lit lit(p, {});
    const double z0 = 1.7;
    const double expected = 2.0 * 80.0 * 60.0 / (64.0 * 48.0 * z0 * z0);
    for (const Vec3d& x : {Vec3d(0, 0, z0), Vec3d(0.6, -0.5, z0), Vec3d(-0.66, 0.49, z0)}) {
        EXPECT_NEAR(lit.irradiance(x), expected, 1e-12 * expected) << x.transpose();  // rounding
    }
    // The image ends at u = -0.5: x = (-0.5 - 31.5) / 80 z0.
    EXPECT_EQ(lit.irradiance(Vec3d(-32.01 / 80.0 * z0, 0.0, z0)), 0.0);
    EXPECT_GT(lit.irradiance(Vec3d(-31.99 / 80.0 * z0, 0.0, z0)), 0.0);
}

TEST(Projector, DistortedProjectorStillSendsItsWholePowerOntoAPlane) {
    // Barrel distortion reshapes where the pixels go, not how much power they send:
    // the irradiance integrated over a plane that catches the whole image is P.
    const Projector p = projector(R"(, "baseline_m": 0, "distortion": {"k1": -0.2, "k2": 0.05})");
    const Lit lit(p, {});
    const double z0 = 1.0;
    // A 1200 x 1200 midpoint grid over [-0.6, 0.6]^2 m (the image spans about
    // +-0.4 x +-0.4 m): only cells cut by the image border are misweighted, about
    // 4 x 700 of 1.44e6 cells, each by at most its own share: < 0.2% of P.
    constexpr int kN = 1200;
    const double side = 1.2, cell = side / kN;
    double power = 0.0;
    for (int a = 0; a < kN; ++a) {
        for (int b = 0; b < kN; ++b) {
            power += lit.irradiance(Vec3d(-0.6 + (a + 0.5) * cell, -0.6 + (b + 0.5) * cell, z0));
        }
    }
    std::printf("measured: power on the plane %.5f W of 2 W\n", power * cell * cell);
    EXPECT_NEAR(power * cell * cell, 2.0, 0.002 * 2.0);
}

// Share of a uniform disc of unit radius at x-coordinate > -t: the edge-spread
// function of a disc blur.
double disc_edge_spread(double t) {
    if (t <= -1.0) return 0.0;
    if (t >= 1.0) return 1.0;
    return 0.5 + (t * std::sqrt(1.0 - t * t) + std::asin(t)) / kPi;
}

TEST(Projector, DefocusBlursAnEdgeByTheThinLensCircleOfConfusion) {
    // Columns >= 32 white, the rest black: the edge is at u = 31.5. Through aperture
    // point a the pixel seen from x moves by fx a_x (1/s - 1/z), so the edge spreads
    // over a disc of radius R = fx (D / 2) |1/s - 1/z| px: the lit share at pinhole
    // coordinate u is the disc's edge-spread function at (u - 31.5) / R.
    const Projector p = projector(
        R"(, "baseline_m": 0, "defocus": {"aperture_diameter_m": 0.05, "focus_distance_m": 1.0})");
    std::vector<float> edge(64 * 48, 0.0f);
    for (int j = 0; j < 48; ++j) {
        for (int i = 32; i < 64; ++i) edge[j * 64 + i] = 1.0f;
    }
    const Lit lit(p, edge), white(p, {});
    double worst = 0.0;
    for (double z : {0.6, 1.6}) {
        const double radius_px = 80.0 * 0.025 * std::fabs(1.0 - 1.0 / z);
        for (double t : {-1.2, -0.7, -0.3, 0.0, 0.2, 0.6, 0.95, 1.3}) {
            const double u = 31.5 + t * radius_px;
            const Vec3d x((u - 31.5) / 80.0 * z, 0.1, z);
            // A 200 x 200 stratified grid on the area-preserving disc map: cells cut by
            // the blur's chord are at most ~2 x 200 of 4e4, a share error below 0.01.
            // The weights 1/|x - a|^2 vary by < 1e-3 over the aperture and mostly cancel
            // in the ratio to a white pattern.
            const double share = lit.irradiance(x, 200) / white.irradiance(x, 200);
            EXPECT_NEAR(share, disc_edge_spread(t), 0.01) << "z = " << z << ", t = " << t;
            worst = std::max(worst, std::fabs(share - disc_edge_spread(t)));
        }
    }
    std::printf("measured: largest edge-spread error %.2e (share of the white irradiance)\n",
                worst);
    // In focus the edge is sharp again.
    EXPECT_EQ(lit.irradiance(Vec3d(-0.001, 0.1, 1.0), 50), 0.0);
    EXPECT_GT(lit.irradiance(Vec3d(0.001, 0.1, 1.0), 50), 0.0);
}

// Share of a unit Gaussian at x-coordinate < t: its edge-spread function.
double normal_cdf(double t) { return 0.5 * std::erfc(-t / std::sqrt(2.0)); }

// Columns >= 32 white, the rest black: an edge at u = 31.5.
std::vector<float> edge_pattern() {
    std::vector<float> edge(64 * 48, 0.0f);
    for (int j = 0; j < 48; ++j) {
        for (int i = 32; i < 64; ++i) edge[j * 64 + i] = 1.0f;
    }
    return edge;
}

TEST(Projector, ReadsThePixelBlur) {
    const Projector p = projector(R"(, "psf": {"type": "gaussian", "sigma_px": 0.7})");
    EXPECT_EQ(p.psf_sigma_px, 0.7);
    EXPECT_EQ(p.light(sim::Affine3d::Identity(), {}).psf_sigma_px, 0.7);
    const nlohmann::json j = p.to_json(sim::Affine3d::Identity());
    EXPECT_EQ(j.at("psf").at("sigma_px"), 0.7);
    EXPECT_TRUE(projector("").to_json(sim::Affine3d::Identity()).at("psf").is_null());
}

TEST(Projector, GaussianPixelBlurSpreadsAnEdgeByTheNormalCdf) {
    // The box pixels convolved with a Gaussian of sigma px: the lit share at image point
    // u is the Gaussian's mass beyond the edge, Phi((u - 31.5) / sigma), wherever the
    // edge is relative to the pixel grid (no staircase). Tolerance 1e-4: the truncation
    // at 4 sigma moves the mass by at most (1 - erf(4 / sqrt 2)) / 2 = 3.2e-5; the rest
    // is rounding.
    for (double sigma : {0.3, 0.6, 1.5}) {
        const Projector p = projector(fmt_psf(sigma) + R"(, "baseline_m": 0)");
        const Lit lit(p, edge_pattern()), white(p, {});
        for (double t : {-4.5, -2.0, -1.0, -0.37, 0.0, 0.25, 0.8, 1.9, 3.0}) {
            const double u = 31.5 + t * sigma;
            const double z = 1.3;
            const Vec3d x((u - 31.5) / 80.0 * z, 0.05, z);
            EXPECT_NEAR(lit.irradiance(x) / white.irradiance(x), normal_cdf(t), 1e-4)
                << "sigma = " << sigma << ", t = " << t;
        }
    }
    // Without a blur the same edge is a step at the pixel border.
    const Lit sharp(projector(R"(, "baseline_m": 0)"), edge_pattern());
    EXPECT_EQ(sharp.irradiance(Vec3d(-0.001, 0.05, 1.0)), 0.0);
}

TEST(Projector, GaussianPixelBlurKeepsEachPixelsPowerAndCentre) {
    // One lit pixel, (0, 20) on the image's left border (its light spills beyond the
    // image) or (40, 30) inside. On the facing plane z0 the irradiance is P fx fy /
    // (W H z0^2) times the blurred pattern value (as the pinhole test) and an image-
    // plane cell du dv covers (z0 / fx)(z0 / fy) du dv, so the power is P / (W H) times
    // the integral of the value over the image plane, which the blur keeps at 1, and
    // the value's centroid is the pixel centre. Midpoint rule on a 0.02 px grid over
    // the blur's reach (the integrand is smooth but for its kinks at the 4-sigma
    // truncation, a 1e-6 error): tolerance 1e-4 relative on the power, 1e-4 px on the
    // centroid.
    const double sigma = 0.6, z0 = 1.0, h = 0.02;
    const Projector p = projector(fmt_psf(sigma) + R"(, "baseline_m": 0)");
    for (const auto& [pi, pj] : {std::pair{0, 20}, std::pair{40, 30}}) {
        std::vector<float> one(64 * 48, 0.0f);
        one[static_cast<std::size_t>(pj) * 64 + pi] = 1.0f;
        const Lit lit(p, one);
        const double reach = 0.5 + 4.0 * sigma + 0.1;
        double power = 0.0, first_u = 0.0, first_v = 0.0;
        const int n = static_cast<int>(std::ceil(2.0 * reach / h));
        for (int a = 0; a < n; ++a) {
            for (int b = 0; b < n; ++b) {
                const double u = pi - reach + (a + 0.5) * h;
                const double v = pj - reach + (b + 0.5) * h;
                const double e =
                    lit.irradiance(Vec3d((u - 31.5) / 80.0 * z0, (v - 23.5) / 60.0 * z0, z0));
                const double dp = e * (z0 / 80.0) * (z0 / 60.0) * h * h;
                power += dp;
                first_u += dp * u;
                first_v += dp * v;
            }
        }
        const double expected = 2.0 / (64.0 * 48.0);
        EXPECT_NEAR(power, expected, 1e-4 * expected) << pi << ", " << pj;
        EXPECT_NEAR(first_u / power, pi, 1e-4) << pi << ", " << pj;
        EXPECT_NEAR(first_v / power, pj, 1e-4) << pi << ", " << pj;
    }
}

TEST(Projector, GaussianPixelBlurRemovesTheStaircaseOfASinusoid) {
    // A 16 px cosine shown on box pixels is a staircase: its value at image point u is
    // the cosine at the nearest pixel centre. Blurred, the pattern is the cosine
    // convolved with box * Gaussian, c(u) = 0.5 + 0.5 g cos(2 pi u / 16) with
    // g = sinc(1/16) exp(-2 pi^2 sigma^2 / 16^2), plus the staircase's aliases at
    // 1 -+ 1/16 cycles/px, attenuated by sinc(15/16) exp(-2 pi^2 sigma^2 (15/16)^2) =
    // 0.066 x 1.9e-3 for sigma = 0.6: below 2e-4 of the amplitude each, so the value
    // is c(u) within 3e-4 (of a full scale of 1) everywhere. The box pixels miss it by
    // up to 0.5 sin(2 pi 0.5 / 16) = 0.098.
    const double sigma = 0.6, period = 16.0;
    std::vector<float> fringes(64 * 48);
    for (int j = 0; j < 48; ++j) {
        for (int i = 0; i < 64; ++i) {
            fringes[j * 64 + i] = static_cast<float>(0.5 + 0.5 * std::cos(2.0 * kPi * i / period));
        }
    }
    const auto sinc = [](double f) { return std::sin(kPi * f) / (kPi * f); };
    const double gain =
        sinc(1.0 / period) * std::exp(-2.0 * kPi * kPi * sigma * sigma / (period * period));
    const Projector blurred = projector(fmt_psf(sigma) + R"(, "baseline_m": 0)");
    const Projector boxes = projector(R"(, "baseline_m": 0)");
    const Lit lit(blurred, fringes), white(blurred, {});
    const Lit stairs(boxes, fringes), stairs_white(boxes, {});
    double worst = 0.0, worst_box = 0.0;
    for (int k = 0; k <= 320; ++k) {
        const double u = 16.0 + k * 0.1;  // well inside the image: no border light loss
        const double z = 1.0;
        const Vec3d x((u - 31.5) / 80.0 * z, 0.05, z);
        const double expected = 0.5 + 0.5 * gain * std::cos(2.0 * kPi * u / period);
        worst = std::max(worst, std::fabs(lit.irradiance(x) / white.irradiance(x) - expected));
        worst_box =
            std::max(worst_box, std::fabs(stairs.irradiance(x) / stairs_white.irradiance(x) -
                                          (0.5 + 0.5 * std::cos(2.0 * kPi * u / period))));
    }
    std::printf("measured: blurred fringes within %.2e of the analytic cosine (box pixels %.3f)\n",
                worst, worst_box);
    EXPECT_LT(worst, 3e-4);
    EXPECT_GT(worst_box, 0.09);  // the staircase this removes
}

TEST(Projector, RejectsBadKeysNamingTheirPath) {
    const auto message = [](const std::string& extra) {
        try {
            projector(extra);
        } catch (const sim::ConfigError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_THAT(message(R"(, "power_w": -1)"), HasSubstr("test.json: /power_w: must be > 0"));
    EXPECT_THAT(message(R"(, "colour": [1, 0, 0])"), HasSubstr("/colour"));
    EXPECT_THAT(message(R"(, "band": "nir", "color": [1, 0, 0])"), HasSubstr("/color"));
    EXPECT_THAT(message(R"(, "band": "uv")"), HasSubstr("/band"));
    EXPECT_THAT(message(R"(, "defocus": {"focus_distance_m": 1})"), HasSubstr("/defocus"));
    EXPECT_THAT(message(R"(, "defocus": {"aperture_diameter_m": 0.01, "focus_distance_m": 0})"),
                HasSubstr("/defocus/focus_distance_m: must be > 0"));
    EXPECT_THAT(message(R"(, "psf": {"sigma_px": 0.5})"), HasSubstr("test.json: /psf/type"));
    EXPECT_THAT(message(R"(, "psf": {"type": "disc", "sigma_px": 0.5})"), HasSubstr("/psf/type"));
    EXPECT_THAT(message(R"(, "psf": {"type": "gaussian"})"), HasSubstr("/psf/sigma_px"));
    EXPECT_THAT(message(R"(, "psf": {"type": "gaussian", "sigma_px": 0})"),
                HasSubstr("test.json: /psf/sigma_px: must be in (0, 4]"));
    EXPECT_THAT(message(R"(, "psf": {"type": "gaussian", "sigma_px": 4.5})"),
                HasSubstr("/psf/sigma_px: must be"));
    EXPECT_THAT(message(R"(, "psf": {"type": "gaussian", "sigma_px": 1, "radius_px": 2})"),
                HasSubstr("/psf/radius_px"));
    EXPECT_THAT(message(R"(, "baseline_m": 0.1, "camera_from_projector":
        [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]])"),
                HasSubstr("/camera_from_projector"));
    EXPECT_THAT(message(R"(, "camera_from_projector": [[2,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]])"),
                HasSubstr("/camera_from_projector: must be a rigid transform"));
}

}  // namespace
}  // namespace depthsim::sensors
