// Light transport against analytic answers: white furnaces, a closed emitting
// enclosure (Le / (1 - rho)), the inverse-square and cosine laws for every kind of
// delta emitter, and emission profiles that keep their total power.

#include "sim/path_tracer.h"

#include "sim/emitters.h"
#include "sim/rng.h"
#include "sim/scene.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <utility>
#include <vector>

namespace depthsim::sim {
namespace {

// The sample sequence of path k: pixel k of a one-sample row of the default sampler,
// from the first path dimension on.
SampleSequence path_sequence(const Sampler& sampler, std::uint32_t k) {
    SampleSequence sequence = sampler.sequence(static_cast<int>(k), 0, 0);
    sequence.skip_to(sample_dim::kPath);
    return sequence;
}

Material lambertian(double albedo, double emission = 0.0) {
    Material m;
    m.model = SurfaceModel::kLambertian;
    m.base_color = Vec4d(albedo, albedo, albedo, 1.0);
    m.nir_reflectance = albedo;
    m.emissive = Vec3d::Constant(emission);
    m.emission_nir_w_m2_sr = emission;
    return m;
}

void add(SceneDesc& desc, Geometry geometry, const Affine3d& xf = Affine3d::Identity()) {
    Prototype p;
    p.geometries.push_back(std::move(geometry));
    desc.prototypes.push_back(std::move(p));
    desc.instances.push_back(
        Instance{"i", static_cast<std::uint32_t>(desc.prototypes.size() - 1), xf});
}

Sphere sphere(double radius, std::uint32_t material) {
    Sphere s;
    s.radius = radius;
    s.material = material;
    return s;
}

// A closed axis-aligned cube of side 2 centred on the origin, 12 triangles.
TriangleMesh cube(std::uint32_t material) {
    TriangleMesh mesh;
    mesh.material = material;
    for (int i = 0; i < 8; ++i) {
        mesh.positions.emplace_back(i & 1 ? 1.0f : -1.0f, i & 2 ? 1.0f : -1.0f,
                                    i & 4 ? 1.0f : -1.0f);
    }
    const std::uint32_t faces[6][4] = {{0, 1, 3, 2}, {4, 6, 7, 5}, {0, 4, 5, 1},
                                       {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 5, 7, 3}};
    for (const auto& f : faces) {
        mesh.triangles.push_back({f[0], f[1], f[2]});
        mesh.triangles.push_back({f[0], f[2], f[3]});
    }
    return mesh;
}

struct Estimate {
    Spectrum mean = Spectrum::Zero();
    Spectrum standard_error = Spectrum::Zero();
};

// Averages `n` one-sample estimates along rays from `origin` to uniformly random
// directions (or toward `target` jittered over a small square, if given).
Estimate average(const Scene& scene, const Vec3d& origin, int n, const PathTracerSettings& s,
                 std::uint64_t seed) {
    Spectrum sum = Spectrum::Zero(), sum2 = Spectrum::Zero();
    for (int k = 0; k < n; ++k) {
        RandomSequence dir_rng(seed, 0, 0, RngPurpose::kPixelSamples, static_cast<std::uint32_t>(k),
                               0);
        const double z = 1.0 - 2.0 * dir_rng.uniform();
        const double phi = 2.0 * kPi * dir_rng.uniform();
        const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
        const Vec3d dir(r * std::cos(phi), r * std::sin(phi), z);
        const Sampler sampler(kDefaultSampler, seed, 0, 0, 65536, 1, 1);
        SampleSequence rng = path_sequence(sampler, static_cast<std::uint32_t>(k));
        const Spectrum l = trace_path(scene, Ray{origin, dir, 0.0, kInf}, rng, s);
        sum += l;
        sum2 += l * l;
    }
    Estimate e;
    e.mean = sum / n;
    e.standard_error = ((sum2 / n - e.mean * e.mean).max(0.0) / n).sqrt();
    return e;
}

TEST(PathTracer, WhiteFurnaceConvexAlbedoOneObjectRendersTheEnvironment) {
    SceneDesc desc;
    desc.materials = {lambertian(1.0)};
    add(desc, sphere(1.0, 0));
    const Spectrum environment = make_spectrum(2.0, 1.5, 0.5, 3.0);
    desc.lights.emplace_back(AmbientLight{environment});
    const Scene scene(std::move(desc));
    PathTracerSettings settings;
    settings.max_bounces = 4;  // a convex object sees no more of itself after one bounce
    // Rays from outside toward the sphere: every one hits it (seen from 5 m its edge is
    // asin(1/5) = 11.5 degrees off the centre; aim inside 10 degrees).
    Spectrum sum = Spectrum::Zero();
    constexpr int kRays = 4000;
    for (int k = 0; k < kRays; ++k) {
        RandomSequence aim(3, 0, 0, RngPurpose::kPixelSamples, static_cast<std::uint32_t>(k), 0);
        const double a = radians(10.0) * std::sqrt(aim.uniform());
        const double phi = 2.0 * kPi * aim.uniform();
        const Vec3d dir(std::sin(a) * std::cos(phi), std::sin(a) * std::sin(phi), std::cos(a));
        ASSERT_TRUE(scene.intersect(Ray{Vec3d(0, 0, -5), dir}).has_value());
        const Sampler sampler(kDefaultSampler, 3, 0, 0, 65536, 1, 1);
        SampleSequence rng = path_sequence(sampler, static_cast<std::uint32_t>(k));
        sum += trace_path(scene, Ray{Vec3d(0, 0, -5), dir}, rng, settings);
    }
    const Spectrum mean = sum / kRays;
    // 4000 paths, up to 4 bounces. Light and BSDF sampling are both cosine-weighted here,
    // so each path's estimate is exactly rho * L (MIS halves of L each): the 1% of the
    // issue is met by a wide margin; 1e-9 relative allows only rounding.
    for (int b = 0; b < kBandCount; ++b) {
        EXPECT_NEAR(mean[b], environment[b], 1e-9 * environment[b]) << kBandNames[b];
    }
}

TEST(PathTracer, ClosedSphereConvergesToEmissionOverOneMinusAlbedo) {
    constexpr double kAlbedo = 0.6;
    constexpr double kEmission = 1.0;
    SceneDesc desc;
    desc.materials = {lambertian(kAlbedo, kEmission)};
    add(desc, sphere(1.0, 0));
    const Scene scene(std::move(desc));
    PathTracerSettings settings;
    settings.max_bounces = 64;  // truncation: albedo^65 = 4e-15 of the answer
    const Estimate e = average(scene, Vec3d(0.2, -0.1, 0.3), 100000, settings, 11);
    const double expected = kEmission / (1.0 - kAlbedo);
    std::printf("measured: closed sphere %.5f +- %.5f, Le / (1 - rho) = %.5f\n", e.mean[0],
                e.standard_error[0], expected);
    for (int b = 0; b < kBandCount; ++b) {
        // 1e5 paths, up to 64 bounces with Russian roulette after 3; 1% is the issue's
        // bound and must also hold at 5 standard errors of this estimate.
        EXPECT_NEAR(e.mean[b], expected, 0.01 * expected) << kBandNames[b];
        EXPECT_LT(5.0 * e.standard_error[b], 0.01 * expected);
    }
}

TEST(PathTracer, ClosedTriangleBoxWithAreaLightSamplingConverges) {
    // The same enclosure made of emissive triangles: next-event estimation samples
    // them as area lights and MIS weighs that against BSDF sampling.
    constexpr double kAlbedo = 0.5;
    constexpr double kEmission = 0.8;
    SceneDesc desc;
    desc.materials = {lambertian(kAlbedo, kEmission)};
    add(desc, cube(0));
    const Scene scene(std::move(desc));
    ASSERT_EQ(scene.emitters().emissive_triangles().size(), 12u);
    PathTracerSettings settings;
    settings.max_bounces = 64;
    // 1e5 paths, up to 64 bounces, Russian roulette after 3.
    const Estimate e = average(scene, Vec3d(0.3, 0.5, -0.2), 100000, settings, 12);
    const double expected = kEmission / (1.0 - kAlbedo);
    std::printf("measured: closed box %.5f +- %.5f, Le / (1 - rho) = %.5f\n", e.mean[0],
                e.standard_error[0], expected);
    for (int b = 0; b < kBandCount; ++b) {
        EXPECT_NEAR(e.mean[b], expected, 0.01 * expected) << kBandNames[b];
        EXPECT_LT(5.0 * e.standard_error[b], 0.01 * expected);
    }
}

// A Lambertian plane z = 0 of albedo 0.7 and the radiance its points reflect toward
// a viewpoint, one deterministic direct-light path per point.
struct LitPlane {
    std::unique_ptr<Scene> scene;
    static constexpr double kAlbedo = 0.7;
    explicit LitPlane(Light light) {
        SceneDesc desc;
        desc.materials = {lambertian(kAlbedo)};
        TriangleMesh plane;
        plane.positions = {{-50, -50, 0}, {50, -50, 0}, {50, 50, 0}, {-50, 50, 0}};
        plane.triangles = {{0, 1, 2}, {0, 2, 3}};
        add(desc, plane);
        desc.lights.push_back(std::move(light));
        scene = std::make_unique<Scene>(std::move(desc));
    }
    // Radiance at plane point (x, y) seen from `eye`, and the point.
    Spectrum radiance(double x, double y, const Vec3d& eye) const {
        const Vec3d target(x, y, 0.0);
        PathTracerSettings settings;
        settings.max_bounces = 1;
        const Sampler sampler(kDefaultSampler, 1, 0, 0, 65536, 1, 1);
        SampleSequence rng = path_sequence(sampler, 0);
        return trace_path(*scene, Ray{eye, (target - eye).normalized()}, rng, settings);
    }
};

TEST(PathTracer, PointLightFollowsInverseSquareAndCosineLaws) {
    const Vec3d light_position(0.3, -0.4, 1.5);
    const Spectrum power = make_spectrum(10.0, 20.0, 5.0, 0.0);
    PointLight light;
    light.position_m = light_position;
    light.power_w = power;
    const LitPlane plane(light);
    const Vec3d eye(0.0, 0.0, 3.0);
    for (double x = -3.0; x <= 3.0; x += 0.25) {
        for (double y = -3.0; y <= 3.0; y += 0.5) {
            const Vec3d p(x, y, 0.0);
            const Vec3d to_light = light_position - p;
            const double d2 = to_light.squaredNorm();
            const double cos_theta = to_light.z() / std::sqrt(d2);
            // L = rho / pi * I cos(theta) / d^2 with I = P / (4 pi).
            const Spectrum expected =
                LitPlane::kAlbedo / kPi * power / (4.0 * kPi) * cos_theta / d2;
            const Spectrum got = plane.radiance(x, y, eye);
            for (int b = 0; b < kBandCount; ++b) {
                // The issue allows 0.5%; a delta light's estimate is exact up to rounding
                // and the float offset of the shadow ray (1e-5 m), so 1e-6 relative.
                ASSERT_NEAR(got[b], expected[b], 1e-6 * expected.maxCoeff() + 1e-15)
                    << "x " << x << " y " << y << " band " << kBandNames[b];
            }
        }
    }
}

// Collects what a path reports.
struct Recorded : PathRecorder {
    struct Entry {
        Spectrum radiance;
        double length_m;
        int bounces;
        int source;
    };
    std::vector<Entry> entries;
    void record(const Spectrum& radiance, double length_m, int bounces, int source) override {
        entries.push_back({radiance, length_m, bounces, source});
    }
};

TEST(PathTracer, RecordsEachContributionWithItsOpticalPathLength) {
    PointLight light;
    light.position_m = Vec3d(0.3, -0.4, 1.5);
    light.power_w = Spectrum::Constant(10.0);
    const LitPlane plane(light);
    const Vec3d eye(0.0, 0.0, 3.0);
    const Vec3d target(1.0, 0.5, 0.0);
    PathTracerSettings settings;
    settings.max_bounces = 1;
    const Sampler sampler(kDefaultSampler, 1, 0, 0, 65536, 1, 1);
    SampleSequence rng = path_sequence(sampler, 0);
    Recorded recorded;
    const Spectrum total = trace_path(*plane.scene, Ray{eye, (target - eye).normalized()}, rng,
                                      settings, {.recorder = &recorded});
    ASSERT_EQ(recorded.entries.size(), 1u) << "one direct path";
    const auto& e = recorded.entries[0];
    // Camera to surface plus surface to emitter, in double precision: 1e-9 m.
    EXPECT_NEAR(e.length_m, (target - eye).norm() + (light.position_m - target).norm(), 1e-9);
    EXPECT_EQ(e.bounces, 1);
    EXPECT_EQ(e.source, 0) << "the scene's first (only) light";
    EXPECT_TRUE((e.radiance == total).all()) << "the recorded parts add up to the estimate";
}

TEST(PathTracer, TwoBouncePathsReportTheirLongerLength) {
    // A white floor and wall and a point light: light that reaches the floor by way of
    // the wall must have come a longer way than the direct path.
    SceneDesc desc;
    desc.materials = {lambertian(0.9)};
    TriangleMesh floor;
    floor.positions = {{-5, -5, 0}, {5, -5, 0}, {5, 5, 0}, {-5, 5, 0}};
    floor.triangles = {{0, 1, 2}, {0, 2, 3}};
    TriangleMesh wall;
    wall.positions = {{-5, 2, 0}, {5, 2, 0}, {5, 2, 5}, {-5, 2, 5}};
    wall.triangles = {{0, 1, 2}, {0, 2, 3}};
    add(desc, floor);
    add(desc, wall);
    PointLight light;
    light.position_m = Vec3d(0.0, 0.0, 2.0);
    light.power_w = Spectrum::Constant(50.0);
    desc.lights.emplace_back(light);
    const Scene scene(std::move(desc));
    const Vec3d eye(0.0, -3.0, 1.0);
    const Vec3d target(0.0, 0.0, 0.0);
    const double direct = (target - eye).norm() + (light.position_m - target).norm();
    PathTracerSettings settings;
    settings.max_bounces = 2;
    settings.russian_roulette = false;
    int indirect = 0;
    for (std::uint32_t k = 0; k < 200; ++k) {
        const Sampler sampler(kDefaultSampler, 2, 0, 0, 65536, 1, 1);
        SampleSequence rng = path_sequence(sampler, k);
        Recorded recorded;
        trace_path(scene, Ray{eye, (target - eye).normalized()}, rng, settings,
                   {.recorder = &recorded});
        for (const auto& e : recorded.entries) {
            if (e.bounces == 1) {
                EXPECT_NEAR(e.length_m, direct, 1e-9);
            }
            if (e.bounces == 2) {
                // Triangle inequality: any detour through a second surface is longer.
                EXPECT_GT(e.length_m, direct);
                ++indirect;
            }
        }
    }
    EXPECT_GT(indirect, 50) << "the wall reflects light onto the floor";
}

TEST(PathTracer, DirectionalLightFollowsTheCosineLaw) {
    const Vec3d direction = Vec3d(0.4, 0.2, -1.0).normalized();
    const LitPlane plane(DirectionalLight{direction, make_spectrum(0.0, 0.0, 0.0, 900.0)});
    const Spectrum got = plane.radiance(0.5, -0.3, Vec3d(0, 1, 2));
    const double expected = LitPlane::kAlbedo / kPi * 900.0 * -direction.z();
    EXPECT_NEAR(got[kNir], expected, 1e-9 * expected);
    EXPECT_EQ(got[kRed], 0.0) << "an NIR light lights the NIR band only";
}

TEST(PathTracer, LedProfileSpreadsItsPowerAsCosinePower) {
    // A LED facing down (-z), cos^n profile: I(alpha) = P (n + 1) / (2 pi) cos^n(alpha).
    constexpr double kExponent = 4.0;
    PointLight led;
    led.position_m = Vec3d(0.0, 0.0, 2.0);
    led.power_w = Spectrum::Constant(3.0);
    led.profile.kind = EmissionProfile::Kind::kCosinePower;
    led.profile.axis = -Vec3d::UnitZ();
    led.profile.exponent = kExponent;
    const LitPlane plane(led);
    for (double x : {0.0, 0.5, 1.0, 2.0, 4.0}) {
        const Vec3d to_point = Vec3d(x, 0.0, 0.0) - led.position_m;
        const double d2 = to_point.squaredNorm();
        const double cos_alpha = -to_point.z() / std::sqrt(d2);  // from the axis, = cos(theta)
        const double intensity =
            3.0 * (kExponent + 1.0) / (2.0 * kPi) * std::pow(cos_alpha, kExponent);
        const double expected = LitPlane::kAlbedo / kPi * intensity * cos_alpha / d2;
        // The profile's normalisation is a quadrature (sim/emitters.cpp): 1e-6 relative.
        EXPECT_NEAR(plane.radiance(x, 0.0, Vec3d(0, 0, 3))[kRed], expected, 1e-6 * expected) << x;
    }
}

TEST(PathTracer, SpotLightIsFullInsideItsConeAndDarkOutside) {
    PointLight spot;
    spot.position_m = Vec3d(0.0, 0.0, 2.0);
    spot.power_w = Spectrum::Constant(1.0);
    spot.profile.kind = EmissionProfile::Kind::kSpot;
    spot.profile.axis = -Vec3d::UnitZ();
    spot.profile.inner_rad = radians(20.0);
    spot.profile.outer_rad = radians(30.0);
    const LitPlane plane(spot);
    const double r_inner = 2.0 * std::tan(radians(19.0));
    const double r_outer = 2.0 * std::tan(radians(31.0));
    EXPECT_GT(plane.radiance(r_inner, 0.0, Vec3d(0, 0, 3))[kRed], 0.0);
    EXPECT_EQ(plane.radiance(r_outer, 0.0, Vec3d(0, 0, 3))[kRed], 0.0);
    // Inside the inner cone the intensity is P / integral of the profile.
    const double integral = profile_integral(spot.profile);
    const Vec3d p(0.3, 0.2, 0.0);
    const Vec3d to_light = spot.position_m - p;
    const double d2 = to_light.squaredNorm();
    const double cos_theta = to_light.z() / std::sqrt(d2);
    const double expected = LitPlane::kAlbedo / kPi * (1.0 / integral) * cos_theta / d2;
    EXPECT_NEAR(plane.radiance(p.x(), p.y(), Vec3d(0, 0, 3))[kRed], expected, 1e-9 * expected);
}

TEST(Emitters, ProfilesIntegrateToTheirAnalyticSolidAngles) {
    EmissionProfile p;
    // Midpoint quadrature with 2e5 steps: 1e-8 relative for these smooth profiles.
    EXPECT_NEAR(profile_integral(p), 4.0 * kPi, 1e-8 * 4.0 * kPi);
    p.kind = EmissionProfile::Kind::kCosinePower;
    for (double n : {0.0, 1.0, 2.5, 20.0}) {
        p.exponent = n;
        EXPECT_NEAR(profile_integral(p), 2.0 * kPi / (n + 1.0), 1e-6 * 2.0 * kPi / (n + 1.0)) << n;
    }
    // A hard-edged cone: 2 pi (1 - cos(half angle)), the table stepping from 1 to 0.
    p.kind = EmissionProfile::Kind::kTable;
    p.table_angle_rad = {0.0, radians(30.0), radians(30.0) + 1e-9};
    p.table_value = {1.0, 1.0, 0.0};
    // The midpoint rule misplaces a discontinuity by up to one step (1e-5 in cos theta):
    // 2 pi 1e-5 sr.
    EXPECT_NEAR(profile_integral(p), 2.0 * kPi * (1.0 - std::cos(radians(30.0))), 2.0 * kPi * 1e-5);
}

TEST(Emitters, SpotShortcutGivesTheProfileValueToTheBit) {
    // The shortcut settles 1 inside the inner cone and 0 outside the outer one without the
    // arc cosine; every cosine, and most of all those next to its bounds and to the cones'
    // edges, must give what profile_value gives.
    int settled = 0, compared = 0;
    for (const auto& [inner, outer] :
         std::vector<std::pair<double, double>>{{radians(18.0), radians(20.0)},
                                                {0.0, radians(5.0)},
                                                {radians(60.0), radians(179.9999)},
                                                {radians(30.0), radians(30.0)}}) {
        EmissionProfile p;
        p.kind = EmissionProfile::Kind::kSpot;
        p.inner_rad = inner;
        p.outer_rad = outer;
        const ProfileShortcut shortcut = profile_shortcut(p);
        std::vector<double> cosines;
        for (int i = 0; i <= 20000; ++i) cosines.push_back(-1.0 + i * 1e-4);
        for (double edge : {shortcut.one_at_or_above, shortcut.zero_at_or_below, std::cos(inner),
                            std::cos(outer)}) {
            double c = edge;
            for (int k = 0; k < 50; ++k) c = std::nextafter(c, -3.0);
            for (int k = 0; k < 100; ++k, c = std::nextafter(c, 3.0)) cosines.push_back(c);
        }
        for (double c : cosines) {
            const double expected = profile_value(p, c);
            const double got = profile_value(p, shortcut, c);
            ASSERT_EQ(std::memcmp(&got, &expected, sizeof got), 0)
                << inner << " " << outer << " cos " << c;
            ++compared;
            settled += c >= shortcut.one_at_or_above || c <= shortcut.zero_at_or_below;
        }
    }
    EXPECT_GT(settled, compared / 2);  // the shortcut is taken for most directions
}

TEST(PathTracer, ProjectorPixelsSpreadTheirPowerOverTheirFootprint) {
    // A 64x48 projector 2 m above the plane looking straight down, uniform white: each
    // pixel sends P / N onto its footprint (z / fx) x (z / fy), so the irradiance is
    // E = P fx fy / (N z^2) everywhere inside the projected image and 0 outside.
    constexpr int kW = 64, kH = 48;
    const Intrinsics k{80.0, 60.0, 31.5, 23.5, 0.0};
    ProjectorLight projector;
    projector.lens = std::make_shared<CameraModel>(kW, kH, k, Distortion{});
    projector.pattern.assign(kW * kH, 1.0f);
    projector.power_w = Spectrum::Constant(2.0);
    // Camera frame z forward = world -z; y down = world -y; x = world x.
    projector.world_from_projector.linear() = Vec3d(1.0, -1.0, -1.0).asDiagonal();
    projector.world_from_projector.translation() = Vec3d(0.0, 0.0, 2.0);
    const LitPlane plane(projector);
    const double irradiance = 2.0 * k.fx * k.fy / (kW * kH * 4.0);
    const double expected = LitPlane::kAlbedo / kPi * irradiance;
    for (double x : {0.0, 0.3, -0.7}) {
        for (double y : {0.0, 0.4, -0.5}) {
            EXPECT_NEAR(plane.radiance(x, y, Vec3d(0, 0, 3))[kRed], expected, 1e-9 * expected)
                << x << "," << y;
        }
    }
    // Outside: the image spans x in +-0.80 m (32 px * 2 m / 80 px) at the plane.
    EXPECT_EQ(plane.radiance(0.9, 0.0, Vec3d(0, 0, 3))[kRed], 0.0);
    // A pattern pixel at 0 is dark: the centre of pixel (i, j) = (47, 23) lands at
    // x = (47 - 31.5) / 80 * 2 and y = -(23 - 23.5) / 60 * 2 (image y is world -y).
    ProjectorLight masked = projector;
    masked.pattern[23 * kW + 47] = 0.0f;
    const LitPlane dark(masked);
    const double x = (47 - 31.5) / 80.0 * 2.0, y = 0.5 / 60.0 * 2.0;
    EXPECT_EQ(dark.radiance(x, y, Vec3d(0, 0, 3))[kRed], 0.0);
    EXPECT_NEAR(plane.radiance(x, y, Vec3d(0, 0, 3))[kRed], expected, 1e-9 * expected);
}

}  // namespace
}  // namespace depthsim::sim
