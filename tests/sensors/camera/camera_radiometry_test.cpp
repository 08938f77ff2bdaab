// The camera as a radiometer, against closed forms: the camera equation and the
// cos^4 falloff that emerges from the pixel's geometry, photon transfer (EMVA 1288)
// through the whole camera, fixed-pattern maps, saturation, thin-lens defocus, and
// the thin lens closed to a pinhole.

#include "sensors/camera/camera_sensor.h"
#include "sensors/camera/lens.h"
#include "sim/params.h"
#include "sim/scene.h"
#include "tests/support/sample_stats.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace depthsim::sensors {
namespace {

using sim::Vec3d;

constexpr double kPlanck = 6.62607015e-34;
constexpr double kLight = 299792458.0;

std::unique_ptr<Sensor> camera(const std::string& json) {
    return make_camera_sensor(sim::Params::root(nlohmann::json::parse(json), "test.json"));
}

sim::Frame capture(const Sensor& sensor, const sim::Scene& scene, std::int64_t frame = 0,
                   std::uint64_t seed = 1) {
    FrameRequest request;
    request.frame = frame;
    request.seed = seed;
    return std::move(sensor.capture(scene, request).front().frame);
}

// A copy of one float channel of a freshly captured frame (a span would dangle).
std::vector<float> captured(const Sensor& sensor, const sim::Scene& scene, const char* channel,
                            std::int64_t frame = 0) {
    const sim::Frame f = capture(sensor, scene, frame);
    const auto values = f.floats(channel);
    return std::vector<float>(values.begin(), values.end());
}

// Nothing but a uniform environment of radiance `l` in every band.
std::unique_ptr<sim::Scene> flat_field(double l) {
    sim::SceneDesc desc;
    desc.lights.emplace_back(sim::AmbientLight{sim::Spectrum::Constant(l)});
    return std::make_unique<sim::Scene>(std::move(desc));
}

// A camera looking along +z with a mono sensor whose QE is 0.5 in the red band only,
// so one band's photon energy converts power to electrons.
std::string radiometer(const std::string& extra) {
    return R"({"name": "c", "type": "camera", "width": 200, "height": 150,
        "intrinsics": {"fx": 100, "fy": 100, "cx": 99.5, "cy": 74.5},
        "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1]},
        "exposure_s": 0.002, "ground_truth": false,
        "pixel": {"pitch_m": 5e-6, "quantum_efficiency": {"R": 0.5, "G": 0, "B": 0, "NIR": 0},
                  "full_well_e": 1e12, "adc_bits": 32, "gain_dn_per_e": 1, "noise": false},
        )" +
           extra + "}";
}

// Electrons the camera equation predicts for radiance L through a small disc
// aperture of f-number N: E = L pi / (4 N^2) cos^4(theta) on the sensor, times
// pixel area, exposure and QE / photon energy (610 nm, the red band's centre).
double camera_equation_electrons(double l, double n, double cos_theta) {
    const double pitch = 5e-6;
    const double irradiance = l * sim::kPi / (4.0 * n * n) * std::pow(cos_theta, 4.0);
    return irradiance * pitch * pitch * 0.002 * 0.5 / (kPlanck * kLight / 610e-9);
}

TEST(CameraRadiometry, CameraEquationAndCosFourthFalloffEmergeFromTheGeometry) {
    const auto scene = flat_field(3.0);
    const auto sensor = camera(radiometer(R"("lens": {"f_number": 16},
        "render": {"samples_per_pixel": 256})"));
    const sim::Frame frame = capture(*sensor, *scene);
    const auto electrons = frame.floats("electrons_mean");
    const auto radiance = frame.floats("R");
    for (int j = 0; j < 150; j += 149) {
        for (int i : {0, 50, 99, 100, 160, 199}) {
            const std::size_t index = static_cast<std::size_t>(j) * 200 + i;
            const double x = (i - 99.5) / 100.0, y = (j - 74.5) / 100.0;
            const double cos_theta = 1.0 / std::sqrt(1.0 + x * x + y * y);
            const double expected = camera_equation_electrons(3.0, 16.0, cos_theta);
            // f/16: the small-aperture camera equation is exact to (D / 2s')^2 = 0.1%;
            // 256 samples over the pixel and aperture vary the geometry factor by < 1%,
            // averaging to well under 0.5%. 1% covers both.
            EXPECT_NEAR(electrons[index], expected, 0.01 * expected) << i << "," << j;
            // Radiance is not attenuated: every pixel sees the environment's 3 W/(m^2 sr).
            EXPECT_NEAR(radiance[index], 3.0, 1e-6) << i << "," << j;
        }
    }
    std::printf("measured: corner/centre electrons %.4f (cos^4 = 0.1524)\n",
                electrons[0] / electrons[74 * 200 + 99]);
    // The corner gets cos^4 = 0.152 of the centre: falloff that nobody painted on.
    EXPECT_NEAR(electrons[0] / electrons[74 * 200 + 99], 0.152, 0.005);
}

TEST(CameraRadiometry, VignettingOffGivesEveryPixelTheOnAxisEtendue) {
    const auto scene = flat_field(3.0);
    const auto sensor = camera(radiometer(R"("lens": {"f_number": 16, "vignetting": false},
        "render": {"samples_per_pixel": 4})"));
    const std::vector<float> electrons = captured(*sensor, *scene, "electrons_mean");
    const double expected = camera_equation_electrons(3.0, 16.0, 1.0);
    for (std::size_t i = 0; i < electrons.size(); i += 37) {
        // Without vignetting the geometry factor is constant: only the camera
        // equation's small-aperture approximation (0.1% at f/16) remains.
        ASSERT_NEAR(electrons[i], expected, 0.002 * expected) << i;
    }
}

TEST(CameraRadiometry, TransmissionFillFactorAndExposureScaleTheSignal) {
    const auto scene = flat_field(1.0);
    const auto base = camera(radiometer(R"("lens": {"f_number": 8, "vignetting": false},
        "render": {"samples_per_pixel": 1, "pixel_filter": "point"})"));
    const auto scaled = camera(R"({"name": "c", "type": "camera", "width": 200, "height": 150,
        "intrinsics": {"fx": 100, "fy": 100, "cx": 99.5, "cy": 74.5},
        "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1]},
        "exposure_s": 0.006, "ground_truth": false,
        "lens": {"f_number": 8, "vignetting": false, "transmission": 0.5},
        "render": {"samples_per_pixel": 1, "pixel_filter": "point"},
        "pixel": {"pitch_m": 5e-6, "fill_factor": 0.25,
                  "quantum_efficiency": {"R": 0.5, "G": 0, "B": 0, "NIR": 0},
                  "full_well_e": 1e12, "adc_bits": 32, "gain_dn_per_e": 1, "noise": false}})");
    const double a = captured(*base, *scene, "electrons_mean")[1234];
    const double b = captured(*scaled, *scene, "electrons_mean")[1234];
    // 3x exposure, half transmission, quarter fill factor: 3/8 of the signal.
    EXPECT_NEAR(b / a, 3.0 * 0.5 * 0.25, 1e-6);
}

std::string ptc_camera(double exposure_s) {
    return R"({"name": "c", "type": "camera", "width": 128, "height": 96,
        "intrinsics": {"fx": 100, "fy": 100, "cx": 63.5, "cy": 47.5},
        "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1]},
        "exposure_s": )" +
           std::to_string(exposure_s) + R"(, "ground_truth": false,
        "lens": {"f_number": 4, "vignetting": false},
        "render": {"samples_per_pixel": 1, "pixel_filter": "point"},
        "pixel": {"pitch_m": 4e-6, "quantum_efficiency": 0.6, "full_well_e": 15000,
                  "gain_dn_per_e": 0.2, "read_noise_e": 4, "dark_current_e_s": 50,
                  "dsnu_e": 3, "prnu": 0.01, "black_level_dn": 50, "adc_bits": 12,
                  "serial_number": 9}})";
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
    const std::size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return at == std::string::npos ? text : text.replace(at, from.size(), to);
}

std::vector<double> raw_of(const sim::Frame& frame) {
    const auto raw = frame.uints("raw");
    return std::vector<double>(raw.begin(), raw.end());
}

using testing::mean_of;
using testing::variance_of;

TEST(CameraRadiometry, PhotonTransferThroughTheWholeCameraGivesTheSystemGain) {
    // EMVA 1288: a flat field at 10 exposure times, two frames each; mean and half the
    // variance of the difference, dark-corrected; slope of variance over mean = K.
    const auto light = flat_field(0.02);
    const auto dark = flat_field(0.0);
    std::vector<double> means, variances;
    for (int level = 0; level <= 10; ++level) {
        const double exposure = 0.001 + 0.0035 * level;
        const auto sensor = camera(ptc_camera(exposure));
        const auto& scene = level == 0 ? *dark : *light;
        const std::vector<double> a = raw_of(capture(*sensor, scene, 2 * level));
        const std::vector<double> b = raw_of(capture(*sensor, scene, 2 * level + 1));
        std::vector<double> diff(a.size());
        for (std::size_t i = 0; i < a.size(); ++i) diff[i] = a[i] - b[i];
        means.push_back(0.5 * (mean_of(a) + mean_of(b)));
        variances.push_back(0.5 * variance_of(diff));
    }
    // Dark frames change with exposure only by dark current, so subtracting the
    // shortest dark frame leaves the photon signal to within 50 e-/s * 35 ms * K = 0.35 DN.
    double sxy = 0.0, sxx = 0.0;
    for (std::size_t k = 1; k < means.size(); ++k) {
        const double x = means[k] - means[0];
        const double y = variances[k] - variances[0];
        sxy += x * y;
        sxx += x * x;
    }
    const double k = sxy / sxx;
    std::printf("measured: photon-transfer slope K = %.5f DN/e- (set 0.2)\n", k);
    // 12288 pixels: each variance has a relative standard error of 1.3%; the fit over
    // 10 levels is well inside the issue's 2%.
    EXPECT_NEAR(k / 0.2, 1.0, 0.02) << "K = " << k;
    // The top level stays below saturation (15000 e- = 3000 DN + 50).
    EXPECT_LT(means.back(), 0.9 * (0.2 * 15000 + 50));
    EXPECT_GT(means.back() - means[0], 500.0) << "the levels span a useful range";
}

TEST(CameraRadiometry, FixedPatternMapsAreTheDeviceNotTheFrame) {
    const auto scene = flat_field(0.01);
    const std::string with_maps = std::string(ptc_camera(0.01)).insert(1, R"("fpn_maps": true, )");
    const auto sensor = camera(with_maps);
    const sim::Frame f0 = capture(*sensor, *scene, 0);
    const sim::Frame f1 = capture(*sensor, *scene, 1);
    const auto d0 = f0.floats("dsnu");
    const auto d1 = f1.floats("dsnu");
    EXPECT_TRUE(std::equal(d0.begin(), d0.end(), d1.begin()));
    EXPECT_TRUE(
        std::equal(f0.floats("prnu").begin(), f0.floats("prnu").end(), f1.floats("prnu").begin()));
    EXPECT_NE(raw_of(f0), raw_of(f1)) << "temporal noise differs between frames";
    const std::string other = replaced(with_maps, "\"serial_number\": 9", "\"serial_number\": 10");
    const std::vector<float> d2 = captured(*camera(other), *scene, "dsnu");
    EXPECT_FALSE(std::equal(d0.begin(), d0.end(), d2.begin()));
    // The map's spread is the DSNU parameter: 12288 pixels, relative standard error
    // of a standard deviation 0.6%; 5% is the issue's bound.
    const std::vector<double> dsnu(d0.begin(), d0.end());
    EXPECT_NEAR(std::sqrt(variance_of(dsnu)) / 3.0, 1.0, 0.05);
}

TEST(CameraRadiometry, SaturationClipsAtFullWell) {
    const auto scene = flat_field(50.0);
    std::string json =
        replaced(ptc_camera(0.05), "\"dsnu_e\": 3, \"prnu\": 0.01", "\"dsnu_e\": 0, \"prnu\": 0");
    json = replaced(json, "\"read_noise_e\": 4", "\"read_noise_e\": 0");
    const sim::Frame frame = capture(*camera(json), *scene);
    const auto raw = frame.uints("raw");
    const auto electrons = frame.floats("electrons_mean");
    for (std::size_t i = 0; i < raw.size(); i += 101) {
        ASSERT_EQ(raw[i], static_cast<std::uint32_t>(std::floor(0.2 * 15000 + 50 + 0.5)));
        ASSERT_FLOAT_EQ(electrons[i], 15000.0f);
    }
}

// An emissive disc facing the camera at depth z in the dark; a thin lens focused at
// 1 m. Returns the red radiance image.
std::vector<double> disc_image(const std::string& lens_json, double z, double radius_m, int spp) {
    sim::SceneDesc desc;
    sim::Material emitter;
    emitter.model = sim::SurfaceModel::kAbsorber;
    emitter.emissive = Vec3d::Constant(1.0);
    desc.materials = {emitter};
    sim::TriangleMesh disc;
    disc.material = 0;
    disc.positions.emplace_back(0.0f, 0.0f, static_cast<float>(z));
    constexpr int kSegments = 256;
    for (int i = 0; i < kSegments; ++i) {
        const double a = 2.0 * sim::kPi * i / kSegments;
        disc.positions.emplace_back(static_cast<float>(radius_m * std::cos(a)),
                                    static_cast<float>(radius_m * std::sin(a)),
                                    static_cast<float>(z));
        disc.triangles.push_back({0u, 1u + i, 1u + (i + 1) % kSegments});
    }
    sim::Prototype p;
    p.geometries.push_back(disc);
    desc.prototypes.push_back(p);
    desc.instances.push_back({"disc", 0, sim::Affine3d::Identity()});
    const sim::Scene scene(std::move(desc));
    const auto sensor = camera(R"({"name": "c", "type": "camera", "width": 128, "height": 128,
        "intrinsics": {"fx": 4000, "fy": 4000, "cx": 63.5, "cy": 63.5},
        "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1], "up": [0, 1, 0]},
        "ground_truth": false, "pixel": {"pitch_m": 5e-6, "noise": false},
        "render": {"samples_per_pixel": )" +
                               std::to_string(spp) + R"(, "max_bounces": 0},
        "lens": )" + lens_json +
                               "}");
    const std::vector<float> r = captured(*sensor, scene, "R");
    return std::vector<double>(r.begin(), r.end());
}

// Radial second moment E[r^2] (px^2) of an image about its centroid.
double second_moment(const std::vector<double>& image, int width) {
    double sum = 0.0, sx = 0.0, sy = 0.0;
    for (std::size_t i = 0; i < image.size(); ++i) {
        sum += image[i];
        sx += image[i] * static_cast<double>(i % width);
        sy += image[i] * static_cast<double>(i / width);
    }
    const double cx = sx / sum, cy = sy / sum;
    double m = 0.0;
    for (std::size_t i = 0; i < image.size(); ++i) {
        const double dx = static_cast<double>(i % width) - cx;
        const double dy = static_cast<double>(i / width) - cy;
        m += image[i] * (dx * dx + dy * dy);
    }
    return m / sum;
}

TEST(ThinLens, DefocusBlurHasTheThinLensDiameter) {
    // f/2, focused at 1 m, the disc at 0.5 m. s' = fx pitch = 20 mm, f = s' s / (s + s')
    // = 19.6 mm, D = f / 2; c = D fx |1/z - 1/s| = 39.2 px.
    constexpr double kZ = 0.5, kRadius = 0.0005;
    const std::string lens = R"({"model": "thin_lens", "f_number": 2, "focus_distance_m": 1})";
    const std::vector<double> image = disc_image(lens, kZ, kRadius, 256);
    const double f = 0.02 * 1.0 / 1.02;
    const double expected_c = f / 2.0 * 4000.0 * std::fabs(1.0 / kZ - 1.0);
    // The image is the disc's pinhole image (radius fx r / z = 4 px, E[r^2] = 4^2 / 2)
    // convolved with the uniform blur disc (E[r^2] = c^2 / 8) and the pixel box
    // (1/12 px^2 per axis); second moments add.
    const double image_radius = 4000.0 * kRadius / kZ;
    const double blur = second_moment(image, 128) - image_radius * image_radius / 2.0 - 1.0 / 6.0;
    const double measured_c = std::sqrt(8.0 * blur);
    std::printf("measured: blur diameter %.3f px, thin-lens formula %.3f px\n", measured_c,
                expected_c);
    EXPECT_NEAR(measured_c, expected_c, 0.05 * expected_c);  // the issue's 5%
    // And in focus (the disc at 1 m) it stays the disc's own size.
    const std::vector<double> sharp = disc_image(lens, 1.0, 0.001, 16);
    EXPECT_NEAR(second_moment(sharp, 128), 4.0 * 4.0 / 2.0 + 1.0 / 6.0, 0.5);
}

TEST(ThinLens, ClosedToAPinholeItRendersThePinholeImage) {
    sim::SceneDesc desc;
    sim::Material m;
    m.model = sim::SurfaceModel::kLambertian;
    m.base_color = sim::Vec4d(0.6, 0.5, 0.4, 1.0);
    desc.materials = {m};
    sim::Sphere ball;
    ball.center = Vec3d(0.1, 0.05, 2.0);
    ball.radius = 0.6;
    sim::Prototype p;
    p.geometries.push_back(ball);
    desc.prototypes.push_back(p);
    desc.instances.push_back({"ball", 0, sim::Affine3d::Identity()});
    sim::PointLight light;
    light.position_m = Vec3d(1.0, 1.0, 0.0);
    light.power_w = sim::Spectrum::Constant(30.0);
    desc.lights.emplace_back(light);
    const sim::Scene scene(std::move(desc));
    const auto make = [&](const std::string& lens) {
        return camera(R"({"name": "c", "type": "camera", "width": 80, "height": 60,
            "intrinsics": {"hfov_deg": 50}, "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1]},
            "ground_truth": false, "render": {"samples_per_pixel": 2, "max_bounces": 1},
            "lens": )" +
                      lens + "}");
    };
    const std::vector<float> pinhole = captured(*make(R"({"model": "pinhole"})"), scene, "R");
    const std::vector<float> closed = captured(*make(R"({"model": "thin_lens",
        "focus_distance_m": 3, "aperture_diameter_m": 1e-9})"),
                                               scene, "R");
    int lit = 0;
    for (std::size_t i = 0; i < pinhole.size(); ++i) {
        // Direct light from a point light is deterministic; a 1 nm aperture moves the
        // rays by 1e-9 m, so only rounding separates the two (1e-6 relative).
        ASSERT_NEAR(closed[i], pinhole[i], 1e-6 * std::max(1e-3f, pinhole[i])) << i;
        lit += pinhole[i] > 0.0f ? 1 : 0;
    }
    EXPECT_GT(lit, 500);
}

TEST(ThinLens, CircleOfConfusionGroundTruthFollowsTheFormula) {
    const sim::Params block = sim::Params::root(
        nlohmann::json::parse(R"({"model": "thin_lens", "f_number": 2, "focus_distance_m": 1})"),
        "test.json");
    const Lens lens = read_lens(block, 0.02);
    const double f = 0.02 / 1.02;
    EXPECT_NEAR(lens.focal_length_m, f, 1e-15);
    EXPECT_NEAR(circle_of_confusion_px(lens, 5e-6, 0.5), f / 2 * 4000 * 1.0, 1e-9);
    EXPECT_NEAR(circle_of_confusion_px(lens, 5e-6, 1.0), 0.0, 1e-12);
    EXPECT_NEAR(circle_of_confusion_px(lens, 5e-6, sim::kInf), f / 2 * 4000, 1e-9);
}

// A Lambertian plane of albedo 0.7 at z = 2 facing the camera, lit by `light`.
std::unique_ptr<sim::Scene> lit_plane(sim::Light light) {
    sim::SceneDesc desc;
    sim::Material m;
    m.model = sim::SurfaceModel::kLambertian;
    m.base_color = sim::Vec4d(0.7, 0.7, 0.7, 1.0);
    m.nir_reflectance = 0.7;
    desc.materials = {m};
    sim::TriangleMesh plane;
    plane.positions = {{-20, -20, 2}, {20, -20, 2}, {20, 20, 2}, {-20, 20, 2}};
    plane.triangles = {{0, 1, 2}, {0, 2, 3}};
    sim::Prototype p;
    p.geometries.push_back(plane);
    desc.prototypes.push_back(p);
    desc.instances.push_back({"plane", 0, sim::Affine3d::Identity()});
    desc.lights.push_back(std::move(light));
    return std::make_unique<sim::Scene>(std::move(desc));
}

TEST(CameraRadiometry, EveryPixelFollowsTheInverseSquareAndCosineLaws) {
    // A point light off to the side; direct light only, each sample through the
    // pixel centre, so the radiance of every pixel has a closed form at its
    // ground-truth point: L = rho / pi * P / (4 pi) * cos(theta) / d^2.
    sim::PointLight light;
    light.position_m = Vec3d(0.7, -0.4, 0.5);
    light.power_w = sim::make_spectrum(8.0, 4.0, 2.0, 1.0);
    const auto scene = lit_plane(light);
    const auto sensor = camera(R"({"name": "c", "type": "camera", "width": 96, "height": 72,
        "intrinsics": {"hfov_deg": 90}, "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1]},
        "distortion": {"k1": -0.2, "k2": 0.05},
        "render": {"samples_per_pixel": 1, "max_bounces": 1, "pixel_filter": "point"}})");
    const sim::Frame frame = capture(*sensor, *scene);
    const auto px = frame.floats("P.X"), py = frame.floats("P.Y"), pz = frame.floats("P.Z");
    const char* bands[4] = {"R", "G", "B", "NIR"};
    for (int b = 0; b < 4; ++b) {
        const auto radiance = frame.floats(bands[b]);
        for (std::size_t i = 0; i < radiance.size(); ++i) {
            // Looking along +z with +y up: x_cam = -x_world, y_cam = -y_world.
            const Vec3d p(-px[i], -py[i], pz[i]);
            const Vec3d to_light = light.position_m - p;
            const double d2 = to_light.squaredNorm();
            const double cos_theta = std::fabs(to_light.z()) / std::sqrt(d2);  // normal is z
            const double expected =
                0.7 / sim::kPi * light.power_w[b] / (4.0 * sim::kPi) * cos_theta / d2;
            // The issue's 0.5%; the delta light's estimate is exact but for float
            // channels (P and the radiance, 1e-7 relative each).
            ASSERT_NEAR(radiance[i], expected, 0.005 * expected) << bands[b] << " pixel " << i;
        }
    }
}

TEST(CameraRadiometry, BayerPixelsSeeTheirFilterColour) {
    // Red light only: under RGGB the red sites (even row, even column) collect the most,
    // green sites the filters' red leakage, blue sites least.
    const sim::Light light =
        sim::DirectionalLight{Vec3d(0, 0, 1), sim::make_spectrum(5.0, 0, 0, 0)};
    const auto scene = lit_plane(light);
    const auto sensor = camera(R"({"name": "c", "type": "camera", "width": 8, "height": 8,
        "intrinsics": {"hfov_deg": 20}, "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1]},
        "render": {"samples_per_pixel": 1, "max_bounces": 1, "pixel_filter": "point"},
        "lens": {"vignetting": false},
        "pixel": {"color_filter": "RGGB", "noise": false, "full_well_e": 1e9, "adc_bits": 32,
                  "quantum_efficiency": {"R": [0.5, 0.05, 0.02, 0], "G": [0.1, 0.6, 0.1, 0],
                                         "B": [0.02, 0.1, 0.5, 0]}}})");
    const std::vector<float> e = captured(*sensor, *scene, "electrons_mean");
    const double red = e[0], green_a = e[1], green_b = e[8], blue = e[9];
    // QE ratios in the red band: the same light reaches every pixel (no vignetting, a
    // uniformly lit plane facing the camera); 1e-3 is float rounding and the plane's
    // 1/cos radiance-angle terms over 20 degrees cancelling exactly.
    EXPECT_NEAR(green_a / red, 0.1 / 0.5, 1e-3);
    EXPECT_NEAR(green_b / red, 0.1 / 0.5, 1e-3);
    EXPECT_NEAR(blue / red, 0.02 / 0.5, 1e-3);
    EXPECT_NEAR(e[2] / red, 1.0, 1e-3) << "the pattern repeats every 2 pixels";
}

TEST(CameraRadiometry, NirCameraSeesOnlyNirLightAndNirReflectance) {
    sim::PointLight ir;
    ir.position_m = Vec3d(0.0, 0.0, 0.0);
    ir.power_w = sim::make_spectrum(0.0, 0.0, 0.0, 2.0);
    const auto scene = lit_plane(ir);
    const auto make = [](const std::string& qe) {
        return camera(R"({"name": "c", "type": "camera", "width": 4, "height": 4,
            "intrinsics": {"hfov_deg": 10}, "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1]},
            "render": {"samples_per_pixel": 1, "max_bounces": 1, "pixel_filter": "point"},
            "pixel": {"noise": false, "quantum_efficiency": )" +
                      qe + "}}");
    };
    const auto visible = capture(*make(R"({"R": 0.5, "G": 0.5, "B": 0.5, "NIR": 0})"), *scene);
    const auto infrared = capture(*make(R"({"R": 0, "G": 0, "B": 0, "NIR": 0.4})"), *scene);
    EXPECT_EQ(visible.floats("electrons_mean")[5], 0.0f);
    EXPECT_GT(infrared.floats("electrons_mean")[5], 0.0f);
    EXPECT_GT(infrared.floats("NIR")[5], 0.0f);
    EXPECT_EQ(infrared.floats("R")[5], 0.0f);
}

}  // namespace
}  // namespace depthsim::sensors
