// The structured-light sensor against analytic answers: projector coordinates of a
// plane, shadows against a brute-force visibility check, the radiance of a white
// pattern, Gray-code bits on the right columns, interreflected pattern light,
// determinism and bad input.

#include "scenes/scene_file.h"
#include "sensors/emission.h"
#include "sensors/registry.h"
#include "sensors/structured_light/patterns.h"
#include "sim/error.h"
#include "sim/params.h"
#include "sim/scene.h"
#include "tests/support/error_message.h"
#include "tests/support/frame_bytes.h"
#include "tests/support/scene_loading.h"
#include "tests/support/test_support.h"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <cstring>

namespace depthsim::sensors {
namespace {

using sim::Vec3d;
using ::testing::HasSubstr;
constexpr double kPi = 3.14159265358979323846;

using testing::load_scene;
using testing::LoadedScene;

sim::Frame capture(const LoadedScene& l, std::uint64_t seed = 3) {
    FrameRequest request;
    request.seed = seed;
    return std::move(l.sensors.at(0)->capture(*l.scene, request).front().frame);
}

// A 48 x 32 camera at the origin looking along world +z (camera y = world -y), f = 40
// px, a noise-free linear pixel (1 DN per electron, QE 0.5 in red only) behind an
// f/16 pinhole without vignetting; the projector and `extra` keys are appended.
std::string sl_sensor(const std::string& projector, const std::string& extra, bool noise = false) {
    return fmt::format(R"({{"name": "sl", "type": "structured_light", "width": 48, "height": 32,
        "intrinsics": {{"fx": 40, "fy": 40, "cx": 23.5, "cy": 15.5}},
        "pose": {{"position_m": [0, 0, 0], "look_at_m": [0, 0, 1], "up": [0, 1, 0]}},
        "exposure_s": 0.01, "lens": {{"f_number": 16, "vignetting": false}},
        "pixel": {{"pitch_m": 5e-6, "quantum_efficiency": {{"R": 0.5, "G": 0, "B": 0, "NIR": 0}},
                  "full_well_e": 1e12, "adc_bits": 32, "gain_dn_per_e": 1, "noise": {}}},
        "projector": {}, {}}})",
                       noise ? "true" : "false", projector, extra);
}

// A 64 x 48 projector, 20 W of red light, baseline and rotation about y as given.
std::string projector_block(double baseline_m, double rotation_y_deg, double hfov_deg = 50.0) {
    return fmt::format(R"({{"width": 64, "height": 48, "intrinsics": {{"hfov_deg": {}}},
        "power_w": 20, "color": [1, 0, 0], "baseline_m": {}, "rotation_deg": [0, {}, 0]}})",
                       hfov_deg, baseline_m, rotation_y_deg);
}

std::string plane(double x, double z, double size, double rotation_y = 0.0, double albedo = 0.8) {
    return fmt::format(R"({{"shape": "plane", "size_m": [{}, {}],
        "transform": {{"translation_m": [{}, 0, {}], "rotation_deg": [0, {}, 0]}},
        "material": {{"model": "lambertian", "base_color": [{}, {}, {}]}}}})",
                       size, size, x, z, rotation_y, albedo, albedo, albedo);
}

std::string scene(const std::string& objects, const std::string& sensor,
                  const std::string& lights = "") {
    return R"({"seed": 3, "objects": [)" + objects + "], " +
           (lights.empty() ? "" : R"("lights": [)" + lights + "], ") + R"("sensors": [)" + sensor +
           "]}";
}

// The camera ray through pixel (i, j) hits the world plane z = z0 (camera frame z = z0).
Vec3d plane_point_cam(int i, int j, double z0) {
    return Vec3d((i - 23.5) / 40.0 * z0, (j - 15.5) / 40.0 * z0, z0);
}

struct ProjectorGeometry {
    sim::Affine3d camera_from_projector;
    double f = 0, cx = 31.5, cy = 23.5;
};

ProjectorGeometry geometry(const sim::Frame& frame) {
    const nlohmann::json& p = frame.metadata().at("projector");
    ProjectorGeometry g;
    for (int r = 0; r < 4; ++r) {
        for (int c = 0; c < 4; ++c) {
            g.camera_from_projector.matrix()(r, c) = p.at("camera_from_projector")[r][c];
        }
    }
    g.f = p.at("intrinsics").at("fx");
    return g;
}

TEST(StructuredLightSensor, ProjectorCoordinatesAreTheAnalyticProjectionOfThePlane) {
    const LoadedScene l =
        load_scene(scene(plane(0, 1.5, 6), sl_sensor(projector_block(0.1, -4.0, 40.0),
                                                     R"("patterns": [{"type": "uniform"}])")));
    const sim::Frame frame = capture(l);
    const ProjectorGeometry g = geometry(frame);
    // The sidecar records the pose exactly as built: baseline along x, -4 deg about y.
    EXPECT_EQ(g.camera_from_projector.translation(), Vec3d(0.1, 0.0, 0.0));
    EXPECT_NEAR(g.camera_from_projector.linear()(0, 2), std::sin(-4.0 * kPi / 180.0), 1e-15);
    // hfov_deg spans the full image width: fx = (W / 2) / tan(hfov / 2).
    EXPECT_DOUBLE_EQ(g.f, 32.0 / std::tan(20.0 * kPi / 180.0));
    const auto u = frame.floats("proj.u");
    const auto v = frame.floats("proj.v");
    const auto shadow = frame.floats("mask.proj_shadow");
    int inside = 0, outside = 0;
    for (int j = 0; j < 32; ++j) {
        for (int i = 0; i < 48; ++i) {
            const std::size_t k = static_cast<std::size_t>(j) * 48 + i;
            const Vec3d p = g.camera_from_projector.inverse() * plane_point_cam(i, j, 1.5);
            const double eu = g.f * p.x() / p.z() + g.cx;
            const double ev = g.f * p.y() / p.z() + g.cy;
            if (eu < -0.5 || eu >= 63.5 || ev < -0.5 || ev >= 47.5) {
                EXPECT_TRUE(std::isnan(u[k]) && std::isnan(v[k])) << i << "," << j;
                EXPECT_EQ(shadow[k], 1.0f) << i << "," << j;
                ++outside;
                continue;
            }
            // Float32 channels: half an ulp of the value (6e-8 relative, < 4e-6 px below
            // 64 px) plus the double-precision ground-truth point's ~1e-12 m (1e-9 px).
            EXPECT_NEAR(u[k], eu, 6e-8 * std::fabs(eu) + 1e-9) << i << "," << j;
            EXPECT_NEAR(v[k], ev, 6e-8 * std::fabs(ev) + 1e-9) << i << "," << j;
            EXPECT_EQ(shadow[k], 0.0f) << i << "," << j;
            ++inside;
        }
    }
    // The 40-degree projector covers the middle of the 62-degree camera view.
    EXPECT_GT(inside, 500);
    EXPECT_GT(outside, 200);
}

TEST(StructuredLightSensor, ShadowMaskAgreesWithBruteForceVisibility) {
    // A box 0.6 m in front of a wall at 2 m, the projector 0.25 m to the right: the box
    // casts a shadow onto the wall to the left of it.
    const std::string box = R"({"shape": "box", "size_m": [0.3, 0.3, 0.3],
        "transform": {"translation_m": [0, 0, 1.4]},
        "material": {"model": "lambertian", "base_color": [0.5, 0.5, 0.5]}})";
    const LoadedScene l = load_scene(
        scene(plane(0, 2.0, 8) + "," + box,
              sl_sensor(projector_block(0.25, 0.0, 70.0), R"("patterns": [{"type": "uniform"}])")));
    const sim::Frame frame = capture(l);
    const ProjectorGeometry g = geometry(frame);
    const Vec3d centre = g.camera_from_projector.translation();  // world = camera axes
    const auto shadow = frame.floats("mask.proj_shadow");
    int agree = 0, shadowed = 0, lit = 0;
    for (int j = 0; j < 32; ++j) {
        for (int i = 0; i < 48; ++i) {
            const std::size_t k = static_cast<std::size_t>(j) * 48 + i;
            // Camera y is world -y; the pose is otherwise the identity.
            const Vec3d d_cam((i - 23.5) / 40.0, (j - 15.5) / 40.0, 1.0);
            const Vec3d d(d_cam.x(), -d_cam.y(), d_cam.z());
            const auto hit = l.scene->intersect(sim::Ray{Vec3d::Zero(), d.normalized()});
            ASSERT_TRUE(hit);
            // From the projector: the first surface toward the point must be the point.
            const Vec3d c(centre.x(), -centre.y(), centre.z());
            const Vec3d to = hit->position - c;
            const auto from_projector = l.scene->intersect(sim::Ray{c, to.normalized()});
            const Vec3d p_proj = g.camera_from_projector.inverse() *
                                 Vec3d(hit->position.x(), -hit->position.y(), hit->position.z());
            const double pu = g.f * p_proj.x() / p_proj.z() + g.cx;
            const double pv = g.f * p_proj.y() / p_proj.z() + g.cy;
            const bool in_image =
                p_proj.z() > 0.0 && pu >= -0.5 && pu < 63.5 && pv >= -0.5 && pv < 47.5;
            const bool visible = in_image && from_projector &&
                                 from_projector->t > to.norm() - 1e-6 &&
                                 hit->geometric_normal.dot(-to) > 0.0;
            const bool expected_shadow = !visible;
            agree += (shadow[k] == 1.0f) == expected_shadow;
            (expected_shadow ? shadowed : lit)++;
        }
    }
    // Every pixel agrees (the two checks trace opposite directions, so only a ray
    // grazing an edge to within ~1e-6 m could disagree; none does in this scene).
    EXPECT_EQ(agree, 48 * 32);
    EXPECT_GT(shadowed, 40);
    EXPECT_GT(lit, 600);
}

// Electrons the camera equation predicts for red radiance L (f/16, no vignetting,
// 5 um pixels, 10 ms, QE 0.5, 610 nm photons; tests/sensors/camera/camera_radiometry_test.cpp).
double camera_electrons(double l) {
    const double photon_j = 6.62607015e-34 * 299792458.0 / 610e-9;
    return l * kPi / (4.0 * 16.0 * 16.0) * 5e-6 * 5e-6 * 0.01 * 0.5 / photon_j;
}

TEST(StructuredLightSensor, WhitePatternOnALambertianPlaneHasTheAnalyticRadiance) {
    // Projector and camera axes parallel, the plane fronto-parallel at z0 = 1.2 m: the
    // projector's irradiance is E = P fx fy / (W H z0^2) inside its image
    // (tests/sensors/structured_light/projector_test.cpp) and the plane's radiance rho E / pi.
    const LoadedScene l = load_scene(
        scene(plane(0, 1.2, 6), sl_sensor(projector_block(0.05, 0.0, 50.0),
                                          R"("patterns": [{"type": "uniform", "value": 1},
                                              {"type": "uniform", "value": 0.25}],
                                             "render": {"samples_per_pixel": 1,
                                                        "pixel_filter": "point"})")));
    const sim::Frame frame = capture(l);
    const double f = frame.metadata().at("projector").at("intrinsics").at("fx");
    const double irradiance = 20.0 * f * f / (64.0 * 48.0 * 1.2 * 1.2);
    const double expected = camera_electrons(0.8 * irradiance / kPi);
    const auto white = frame.floats("pattern.0");
    const auto quarter = frame.floats("pattern.1");
    const auto shadow = frame.floats("mask.proj_shadow");
    int lit = 0;
    for (std::size_t k = 0; k < white.size(); ++k) {
        if (shadow[k] != 0.0f) {
            EXPECT_EQ(white[k], 0.0f) << k;  // no other light in the scene
            continue;
        }
        ++lit;
        // The small-aperture camera equation is exact to (D / 2 s')^2 = 0.1% at f/16;
        // DN are rounded electrons (+-0.5 of ~4e4).
        EXPECT_NEAR(white[k], expected, 0.001 * expected + 0.5) << k;
        EXPECT_NEAR(quarter[k], 0.25 * expected, 0.001 * expected + 0.5) << k;
    }
    EXPECT_GT(lit, 700);
    std::printf("measured: white-pattern DN %.1f, analytic %.1f\n", white[16 * 48 + 24], expected);
}

TEST(StructuredLightSensor, GrayCodeBitsLightExactlyTheColumnsTheCodeSays) {
    const LoadedScene l = load_scene(
        scene(plane(0, 1.5, 6),
              sl_sensor(projector_block(0.1, -3.0, 45.0),
                        R"("patterns": [{"type": "gray_code", "axes": "columns", "inverted": false,
                         "white_black": false}],
           "render": {"samples_per_pixel": 1, "pixel_filter": "point", "max_bounces": 1})")));
    const sim::Frame frame = capture(l);
    const auto& names = frame.metadata().at("patterns").at("names");
    ASSERT_EQ(names.size(), 6u);  // ceil(log2(64)) bits
    const auto u = frame.floats("proj.u");
    const auto shadow = frame.floats("mask.proj_shadow");
    int checked = 0;
    for (std::size_t k = 0; k < u.size(); ++k) {
        if (shadow[k] != 0.0f) continue;
        const double col = std::floor(u[k] + 0.5);
        // Skip the (measure-zero) pixels within 1e-4 px of a column boundary, where the
        // float channel cannot tell the sides apart.
        if (std::fabs(u[k] - (col - 0.5)) < 1e-4 || std::fabs(u[k] - (col + 0.5)) < 1e-4) continue;
        const std::uint32_t gray = gray_encode(static_cast<std::uint32_t>(col));
        for (int b = 0; b < 6; ++b) {
            ASSERT_EQ(names[b], fmt::format("gray.col.{}", b));
            const bool bit = (gray >> (5 - b)) & 1u;
            const float dn = frame.floats(fmt::format("pattern.{}", b))[k];
            if (bit) {
                EXPECT_GT(dn, 100.0f) << "pixel " << k << " column " << col << " bit " << b;
            } else {
                EXPECT_EQ(dn, 0.0f) << "pixel " << k << " column " << col << " bit " << b;
            }
        }
        ++checked;
    }
    EXPECT_GT(checked, 700);
}

TEST(StructuredLightSensor, BouncesBringPatternLightWhereTheProjectorDoesNotReach) {
    // A narrow projector lights only the right-hand side wall; the camera also sees
    // the back wall on the left, outside the projector's image. That part receives
    // pattern light only by interreflection. (Point filter: a pixel's samples all see
    // the point its mask is computed for.)
    const std::string objects = plane(0, 2.0, 6) + "," + plane(0.6, 1.2, 4, -90.0);
    const auto render = [&](int bounces) {
        const LoadedScene l =
            load_scene(scene(objects, sl_sensor(projector_block(0.1, 30.0, 20.0),
                                                fmt::format(R"("patterns": [{{"type": "uniform"}}],
               "render": {{"samples_per_pixel": 16, "max_bounces": {},
                           "pixel_filter": "point"}})",
                                                            bounces))));
        return capture(l);
    };
    const sim::Frame direct = render(1);
    const sim::Frame bounced = render(3);
    const auto shadow = direct.floats("mask.proj_shadow");
    const auto z = direct.floats("Z");
    double direct_sum = 0.0, bounced_sum = 0.0;
    int pixels = 0;
    for (std::size_t k = 0; k < shadow.size(); ++k) {
        if (shadow[k] != 1.0f || !std::isfinite(z[k])) continue;
        ++pixels;
        direct_sum += direct.floats("pattern.0")[k];
        bounced_sum += bounced.floats("pattern.0")[k];
    }
    ASSERT_GT(pixels, 100);
    EXPECT_EQ(direct_sum, 0.0);  // direct light only: not lit, no other source
    EXPECT_GT(bounced_sum, 10.0 * pixels);
}

// The capture of `l` on one thread, expected to have the same bytes as on two.
sim::Frame capture_checking_threads(const LoadedScene& l) {
    sim::Frame one, two;
    tbb::task_arena(1).execute([&] { one = capture(l); });
    tbb::task_arena(2).execute([&] { two = capture(l); });
    testing::expect_same_bytes(one, two);
    return one;
}

TEST(StructuredLightSensor, BlurredDefocusedProjectorGivesTheSameBytesOnOneAndTwoThreads) {
    // The pixel blur's footprints and the aperture samples are pure functions of the
    // sample keys: phase-shift fringes from a blurred, defocused projector.
    const std::string projector =
        R"({"width": 64, "height": 48, "intrinsics": {"hfov_deg": 50}, "power_w": 20,
            "color": [1, 0, 0], "baseline_m": 0.1, "psf": {"type": "gaussian", "sigma_px": 0.8},
            "defocus": {"aperture_diameter_m": 0.003, "focus_distance_m": 1.0}})";
    const LoadedScene l = load_scene(
        scene(plane(0, 1.5, 6),
              sl_sensor(projector,
                        R"("patterns": [{"type": "phase_shift", "steps": 3, "periods_px": [8]}],
                                   "render": {"samples_per_pixel": 2})",
                        true),
              R"({"type": "ambient", "radiance_w_m2_sr": 0.02})"));
    const sim::Frame one = capture_checking_threads(l);
    double sum = 0.0;
    for (float v : one.floats("pattern.0")) sum += v;
    EXPECT_GT(sum, 0.0);  // the fringes are lit
}

TEST(StructuredLightSensor, SameBytesForOneAndTwoThreadsAndIndependentNoisePerPattern) {
    const LoadedScene l =
        load_scene(scene(plane(0, 1.5, 6) + "," + plane(0.6, 1.2, 4, -90.0),
                         sl_sensor(projector_block(0.1, 0.0),
                                   R"("patterns": [{"type": "uniform"}, {"type": "uniform"}],
                                             "render": {"samples_per_pixel": 2})",
                                   true),
                         R"({"type": "ambient", "radiance_w_m2_sr": 0.02})"));
    const sim::Frame one = capture_checking_threads(l);
    // Two identical patterns are two exposures: the same expected signal, different
    // shot noise (a shared noise key would make them equal everywhere).
    const auto p0 = one.floats("pattern.0");
    const auto p1 = one.floats("pattern.1");
    int differ = 0;
    for (std::size_t k = 0; k < p0.size(); ++k) differ += p0[k] != p1[k];
    EXPECT_GT(differ, static_cast<int>(p0.size()) / 2);
}

std::string error_of(const std::string& json) {
    return testing::message_of<sim::ConfigError>([&] { load_scene(json); });
}

TEST(StructuredLightSensor, RejectsBadKeysWithOneLineNamingThePath) {
    const std::string ok_projector = projector_block(0.1, 0.0);
    const std::string planes = plane(0, 1.5, 6);
    const auto with = [&](const std::string& projector, const std::string& extra) {
        return error_of(scene(planes, sl_sensor(projector, extra)));
    };
    EXPECT_THAT(error_of(scene(planes, R"({"name": "sl", "type": "structured_light",
        "width": 8, "height": 8, "intrinsics": {"hfov_deg": 60},
        "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1]}})")),
                HasSubstr("/sensors/0/projector"));
    EXPECT_THAT(with(ok_projector, R"("patterns": [{"type": "gray_code"}], "colour": 1)"),
                HasSubstr("/sensors/0/colour"));
    EXPECT_THAT(with(R"({"width": 0, "height": 48, "intrinsics": {"hfov_deg": 50}})", R"("a": 1)"),
                HasSubstr("/sensors/0/projector/width"));
    EXPECT_THAT(with(R"({"width": 64, "height": 48, "intrinsics": {"hfov_deg": 50},
                         "power_w": 0})",
                     R"("patterns": [])"),
                HasSubstr("/sensors/0/projector/power_w: must be > 0"));
    EXPECT_THAT(with(ok_projector, R"("patterns": [{"type": "stripes"}])"),
                HasSubstr("/sensors/0/patterns/0/type"));
    EXPECT_THAT(with(ok_projector, R"("patterns": [{"type": "gray_code"}], "ground_truth": 2)"),
                HasSubstr("/sensors/0/ground_truth"));
    EXPECT_THAT(with(ok_projector, R"("pattern_period_s": 0.005)"),
                HasSubstr("/sensors/0/pattern_period_s: must be >= 0.01, got 0.005"));
    EXPECT_THAT(with(ok_projector, R"("motion": {"velocity_m_s": [0, 0]})"),
                HasSubstr("/sensors/0/motion/velocity_m_s"));
    EXPECT_THAT(with(R"({"width": 64, "height": 48, "intrinsics": {"hfov_deg": 50},
                         "seen_by_other_sensors": "no"})",
                     R"("a": 1)"),
                HasSubstr("/sensors/0/projector/seen_by_other_sensors"));
    const std::string message = with(ok_projector, R"("patterns": [{"type": "stripes"}])");
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    EXPECT_THAT(message, HasSubstr("scene.json: "));
}

TEST(StructuredLightSensor, EachPatternIsTakenAtItsOwnTime) {
    // Gray-code patterns 10 ms apart (white, black and 6 bits for 64 columns), 10 us
    // exposures, a plane receding at 10 m/s from 1 m: pattern k sees the plane at
    // 1 + 0.1 k m (it moves 0.1 mm during an exposure), as a still scene with the plane there
    // does, to a DN (the transforms differ in the last bits).
    const std::string patterns =
        R"("patterns": [{"type": "gray_code", "axes": "columns", "inverted": false,
                         "white_black": true}], "pattern_period_s": 0.01)";
    std::string sensor = sl_sensor(projector_block(0.1, 0.0), patterns);
    const std::string exposure = R"("exposure_s": 0.01)";
    sensor.replace(sensor.find(exposure), exposure.size(), R"("exposure_s": 1e-5)");
    const std::string receding = R"({"shape": "plane", "size_m": [20, 20],
        "transform": {"translation_m": [0, 0, 1]}, "motion": {"velocity_m_s": [0, 0, 10]},
        "material": {"model": "lambertian", "base_color": [0.8, 0.8, 0.8]}})";
    const sim::Frame moving = capture(load_scene(scene(receding, sensor)));
    for (int k = 0; k < 8; ++k) {
        const double z = 1.0 + 10.0 * (0.01 * k + 5e-6);
        const sim::Frame still = capture(load_scene(scene(plane(0, z, 20), sensor)));
        const auto a = moving.floats(fmt::format("pattern.{}", k));
        const auto b = still.floats(fmt::format("pattern.{}", k));
        for (std::size_t i = 0; i < a.size(); ++i) {
            ASSERT_NEAR(a[i], b[i], 1.0 + 1e-4 * b[i]) << "pattern " << k << " pixel " << i;
        }
    }
    // The 8 patterns span [0, 7 x 10 ms + 10 us]; ground truth is of its middle.
    const nlohmann::json& time = moving.metadata().at("time");
    const double end = 0.07 + 1e-5;
    EXPECT_DOUBLE_EQ(time.at("exposure_end_s").get<double>(), end);
    EXPECT_DOUBLE_EQ(time.at("exposure_mid_s").get<double>(), 0.5 * end);
    // Z in float: 1.35 m to 1.2e-7.
    EXPECT_NEAR(moving.floats("Z")[16 * 48 + 24], 1.0 + 10.0 * 0.5 * end, 2e-7);
    EXPECT_DOUBLE_EQ(moving.metadata().at("pattern_period_s").get<double>(), 0.01);
}

TEST(StructuredLightSensor, OtherCamerasSeeTheProjectorWhileItShowsAPattern) {
    // The projector shows one uniform pattern for the sensor's 10 ms exposure; a camera
    // beside it integrates 20 ms from the same trigger, so sees it half the time. A pinhole
    // projector's pixel covers (z / fx)(z / fy) of a fronto-parallel plane at depth z, so the
    // plane's irradiance is uniform, E = P fx fy / (W H z^2), and a Lambertian plane's
    // radiance L = rho E / pi.
    const std::string sl =
        sl_sensor(projector_block(0.1, 0.0), R"("patterns": [{"type": "uniform", "value": 1}])");
    const std::string camera = R"({"name": "cam", "type": "camera", "width": 9, "height": 5,
        "intrinsics": {"fx": 40, "fy": 40, "cx": 4, "cy": 2},
        "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1], "up": [0, 1, 0]},
        "exposure_s": 0.02, "ground_truth": false,
        "render": {"samples_per_pixel": 4, "max_bounces": 1, "pixel_filter": "point"}})";
    const LoadedScene l = load_scene(scene(plane(0, 2.0, 20), sl + "," + camera));
    const EmissionSet set = gather_emissions(l.sensors, 30.0, 3);
    ASSERT_EQ(set.size(), 1u);
    FrameRequest request;
    request.seed = 3;
    request.sensor_index = 1;
    request.emissions = &set;
    const sim::Frame frame = l.sensors.at(1)->capture(*l.scene, request).front().frame;
    const double f = 0.5 * 64 / std::tan(0.5 * 50.0 * kPi / 180.0);
    const double irradiance = 20.0 * f * f / (64.0 * 48.0 * 2.0 * 2.0);
    const double expected = 0.8 / kPi * irradiance * 0.5;
    // Direct light of a delta projector through the pixel centre: double rounding and the
    // float channel (6e-8).
    EXPECT_NEAR(frame.floats("R")[2 * 9 + 4] / expected, 1.0, 1e-6);
    EXPECT_EQ(frame.floats("G")[2 * 9 + 4], 0.0f);
}

TEST(StructuredLightSensor, ItsCameraSeesAnotherSensorsProjectorWhileItIsOn) {
    // Sensor A shows one white pattern for 10 ms from t = 0; sensor B, at the same pose with
    // its own projector dark, exposes two patterns 10 ms apart: its first sees A's light for
    // its whole exposure (the analytic radiance rho E / pi of a white pattern), its second not
    // at all.
    std::string a = sl_sensor(projector_block(0.05, 0.0, 50.0),
                              R"("patterns": [{"type": "uniform", "value": 1}],
                                 "render": {"samples_per_pixel": 1, "pixel_filter": "point"})");
    a.replace(a.find(R"("name": "sl")"), 12, R"("name": "a")");
    const std::string b = sl_sensor(projector_block(0.05, 0.0, 50.0),
                                    R"("patterns": [{"type": "uniform", "value": 0},
                                                    {"type": "uniform", "value": 0}],
                                       "pattern_period_s": 0.01,
                                       "render": {"samples_per_pixel": 1, "pixel_filter": "point"})");
    const LoadedScene l = load_scene(scene(plane(0, 1.2, 6), b + "," + a));
    const EmissionSet set = gather_emissions(l.sensors, 30.0, 3);
    FrameRequest request;
    request.seed = 3;
    request.emissions = &set;
    const sim::Frame frame = l.sensors.at(0)->capture(*l.scene, request).front().frame;
    request.sensor_index = 1;
    const sim::Frame of_a = l.sensors.at(1)->capture(*l.scene, request).front().frame;
    const double f = of_a.metadata().at("projector").at("intrinsics").at("fx");
    const double expected = camera_electrons(0.8 * 20.0 * f * f / (64.0 * 48.0 * 1.2 * 1.2) / kPi);
    const auto first = frame.floats("pattern.0"), second = frame.floats("pattern.1");
    const auto shadow = of_a.floats("mask.proj_shadow");  // the same pose: A's lit pixels
    int lit = 0;
    for (std::size_t k = 0; k < first.size(); ++k) {
        EXPECT_EQ(second[k], 0.0f) << k;
        if (shadow[k] != 0.0f) continue;
        ++lit;
        // As the white-pattern test: the camera equation to 0.1%, DN rounding.
        EXPECT_NEAR(first[k], expected, 0.001 * expected + 0.5) << k;
    }
    EXPECT_GT(lit, 700);
}

TEST(StructuredLightSensor, AProjectorOnAlternateFramesIsDarkOnTheOthers) {
    std::string projector = projector_block(0.05, 0.0, 50.0);
    projector.replace(projector.rfind('}'), 1, R"(, "on_frames": {"every": 2, "first": 1}})");
    const LoadedScene l = load_scene(scene(
        plane(0, 1.2, 6), sl_sensor(projector, R"("patterns": [{"type": "uniform", "value": 1}],
            "render": {"samples_per_pixel": 1, "pixel_filter": "point"})")));
    FrameRequest request;
    request.seed = 3;
    for (std::int64_t frame : {0, 1}) {
        request.frame = frame;
        const sim::Frame f = l.sensors.at(0)->capture(*l.scene, request).front().frame;
        double sum = 0.0;
        for (float v : f.floats("pattern.0")) sum += v;
        // No other light in the scene: frame 0 is dark, frame 1 lit.
        if (frame == 0) {
            EXPECT_EQ(sum, 0.0);
        } else {
            EXPECT_GT(sum, 1e6);
        }
        EXPECT_EQ(f.metadata().at("projector").at("on_frames").at("every"), 2);
    }
}

}  // namespace
}  // namespace depthsim::sensors
