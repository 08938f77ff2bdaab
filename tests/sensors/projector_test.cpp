// The projector block and the projector as an emitter, against closed forms: the
// irradiance of a pinhole projector on a plane facing it, its total power with lens
// distortion, and the thin-lens defocus of an edge.

#include "sensors/structured_light/projector.h"
#include "sim/emitters.h"
#include "sim/error.h"
#include "sim/params.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace depthsim::sensors {
namespace {

using ::testing::HasSubstr;
using sim::Vec3d;
constexpr double kPi = 3.14159265358979323846;

Projector projector(const std::string& extra) {
    const std::string json = R"({"width": 64, "height": 48,
        "intrinsics": {"fx": 80, "fy": 60, "cx": 31.5, "cy": 23.5}, "power_w": 2)" + extra + "}";
    return read_projector(sim::Params::root(nlohmann::json::parse(json), "test.json"));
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
                const auto s = emitters->sample(0, x, -Vec3d::UnitZ(), (a + 0.5) / n,
                                                (b + 0.5) / n, 0.0);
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
    EXPECT_THAT(message(R"(, "baseline_m": 0.1, "camera_from_projector":
        [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]])"),
                HasSubstr("/camera_from_projector"));
    EXPECT_THAT(message(R"(, "camera_from_projector": [[2,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]])"),
                HasSubstr("/camera_from_projector: must be a rigid transform"));
}

}  // namespace
}  // namespace depthsim::sensors
