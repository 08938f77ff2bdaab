// Direct light in packets (sim/direct_light.h) against trace_path, ray by ray: the same
// contributions (value, optical length, bounces, source, projector pixel) in the same
// order, on a scene with every kind of surface and delta light, and when it applies.

#include "sim/direct_light.h"

#include "sim/camera_model.h"
#include "sim/emitters.h"
#include "sim/path_tracer.h"
#include "sim/pose.h"
#include "sim/rng.h"
#include "sim/sampler.h"
#include "sim/scene.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

namespace depthsim::sim {
namespace {

struct Record {
    Spectrum radiance;
    double length_m;
    int bounces;
    int source;
    std::int64_t pattern_pixel;
};

class Recorder final : public PathRecorder {
  public:
    void record(const Spectrum& radiance, double length_m, int bounces, int source) override {
        records.push_back({radiance, length_m, bounces, source, -1});
    }
    void record_projected(const Spectrum& radiance, double length_m, int bounces, int source,
                          std::int64_t pattern_pixel, const Vec2d&) override {
        records.push_back({radiance, length_m, bounces, source, pattern_pixel});
    }
    std::vector<Record> records;
};

Material material(SurfaceModel model, double albedo, double metallic, double roughness) {
    Material m;
    m.model = model;
    m.base_color = Vec4d(albedo, 0.8 * albedo, 0.6 * albedo, 1.0);
    m.nir_reflectance = albedo;
    m.metallic = metallic;
    m.roughness = roughness;
    return m;
}

void add(SceneDesc& desc, Geometry geometry, const Affine3d& xf) {
    Prototype p;
    p.geometries.push_back(std::move(geometry));
    desc.prototypes.push_back(std::move(p));
    desc.instances.push_back(
        Instance{"i", static_cast<std::uint32_t>(desc.prototypes.size() - 1), xf});
}

// A ground plane (glTF, rough) under spheres of every surface model: glossy metal,
// Lambertian, a mirror (delta: no light gathered) and an absorber (black).
SceneDesc surfaces() {
    SceneDesc desc;
    desc.materials = {material(SurfaceModel::kGltf, 0.7, 0.0, 0.9),
                      material(SurfaceModel::kGltf, 0.9, 0.8, 0.3),
                      material(SurfaceModel::kLambertian, 0.5, 0.0, 1.0),
                      material(SurfaceModel::kMirror, 0.9, 0.0, 0.0),
                      material(SurfaceModel::kAbsorber, 0.0, 0.0, 1.0)};
    TriangleMesh ground;
    ground.positions = {Vec3f(-5, 0, -5), Vec3f(5, 0, -5), Vec3f(5, 0, 5), Vec3f(-5, 0, 5)};
    ground.triangles = {{0, 2, 1}, {0, 3, 2}};
    add(desc, ground, Affine3d::Identity());
    for (std::uint32_t m = 1; m < 5; ++m) {
        Sphere s;
        s.radius = 0.4;
        s.material = m;
        add(desc, s, Affine3d(Eigen::Translation3d(-1.5 + m * 0.7, 0.4, 0.3 * m)));
    }
    return desc;
}

// The scene's lights: a point light, the sun, and a defocused projector (whose light
// samples take two numbers each, so the packet's numbers must come in trace_path's order).
void add_lights(SceneDesc& desc) {
    PointLight point;
    point.position_m = Vec3d(1.0, 3.0, -1.0);
    point.power_w = make_spectrum(10.0, 10.0, 10.0, 20.0);
    desc.lights.push_back(point);
    DirectionalLight sun;
    sun.direction = Vec3d(0.3, -1.0, 0.4).normalized();
    sun.irradiance_w_m2 = make_spectrum(1.0, 1.0, 1.0, 5.0);
    desc.lights.push_back(sun);
    ProjectorLight projector;
    Intrinsics k;
    k.fx = k.fy = 8.0;
    k.cx = k.cy = 3.5;
    projector.lens = std::make_shared<CameraModel>(8, 8, k, Distortion{});
    projector.world_from_projector =
        *look_at(Vec3d(-1.0, 3.0, -2.0), Vec3d(0.0, 0.0, 0.5), Vec3d::UnitY());
    for (int i = 0; i < 64; ++i)
        projector.pattern.push_back(static_cast<float>((i * 37) % 64) / 63.0f);
    projector.power_w = make_spectrum(1.0, 1.0, 1.0, 3.0);
    projector.aperture_diameter_m = 0.02;
    projector.focus_distance_m = 3.0;
    desc.lights.push_back(projector);
}

TEST(DirectLightPacket, GivesTrace_pathsContributionsRayByRay) {
    SceneDesc desc = surfaces();
    add_lights(desc);
    const Scene scene(std::move(desc));
    // The sensor's own emitter: a point light beside the camera.
    SceneDesc own_desc;
    PointLight own;
    own.position_m = Vec3d(0.05, 2.0, -4.0);
    own.power_w = make_spectrum(0.0, 0.0, 0.0, 2.0);
    own_desc.lights.push_back(own);
    const Emitters own_emitters(own_desc);
    PathTracerSettings settings;
    settings.max_bounces = 1;
    ASSERT_TRUE(direct_light_only(scene, settings));
    ASSERT_TRUE(light_sampling_draws(scene.emitters(), &own_emitters));  // the projector

    const Vec3d camera(0.0, 2.0, -4.0);
    const std::size_t numbers = light_number_count(scene.emitters(), &own_emitters);
    std::size_t compared = 0, contributions = 0;
    // The default sampler's sequences, one pixel of a wide row per ray.
    const Sampler sampler(kDefaultSampler, 5, 0, 0, 64 * 13, 1, 1);
    for (std::uint32_t packet = 0; packet < 64; ++packet) {
        // 13 rays in this packet (a partial one): a fan over the spheres and the ground.
        constexpr std::size_t kRays = 13;
        std::vector<DirectLightRay> rays(kRays);
        std::vector<Recorder> fast(kRays);
        std::vector<std::vector<double>> u(kRays, std::vector<double>(numbers));
        for (std::size_t k = 0; k < kRays; ++k) {
            const std::uint32_t id = packet * kRays + static_cast<std::uint32_t>(k);
            RandomSequence dir(5, 0, 0, RngPurpose::kPixelSamples, id, 0);
            const Vec3d target(-2.0 + 4.0 * dir.uniform(), 0.8 * dir.uniform(),
                               -1.0 + 3.0 * dir.uniform());
            rays[k].ray = Ray{camera, (target - camera).normalized(), 0.0, kInf};
            rays[k].recorder = &fast[k];
            SampleSequence sequence = sampler.sequence(static_cast<int>(id), 0, 0);
            draw_light_numbers(scene.emitters(), &own_emitters, sequence, u[k]);
            rays[k].light_numbers = u[k];
        }
        PathStats stats;
        trace_direct_packet(scene, rays, &own_emitters, stats);
        for (std::size_t k = 0; k < kRays; ++k) {
            const std::uint32_t id = packet * kRays + static_cast<std::uint32_t>(k);
            Recorder slow;
            SampleSequence sequence = sampler.sequence(static_cast<int>(id), 0, 0);
            sequence.skip_to(sample_dim::kPath);
            trace_path(scene, rays[k].ray, sequence, settings,
                       {.recorder = &slow, .sensor_emitters = &own_emitters});
            ASSERT_EQ(fast[k].records.size(), slow.records.size()) << "ray " << id;
            for (std::size_t r = 0; r < slow.records.size(); ++r) {
                const Record& a = fast[k].records[r];
                const Record& b = slow.records[r];
                EXPECT_EQ(a.source, b.source);
                EXPECT_EQ(a.bounces, b.bounces);
                EXPECT_EQ(a.pattern_pixel, b.pattern_pixel);
                // The same code on the same hit: equal but for a hit Embree's packet and
                // single-ray traversals might assign to a neighbouring primitive (the
                // double-precision surface then differs in the last bits).
                if (std::isinf(b.length_m)) {
                    EXPECT_EQ(a.length_m, b.length_m);  // the sun: no delay
                } else {
                    EXPECT_NEAR(a.length_m, b.length_m, 1e-12 * b.length_m);
                }
                EXPECT_LE((a.radiance - b.radiance).abs().maxCoeff(),
                          1e-12 * b.radiance.abs().maxCoeff());
            }
            ++compared;
            contributions += slow.records.size();
        }
    }
    EXPECT_EQ(compared, 64u * 13u);
    // Most rays see several lights: the comparison is not vacuous.
    EXPECT_GT(contributions, 2 * compared);
}

TEST(DirectLightPacket, AppliesOnlyWhereTrace_pathGathersDirectLightAlone) {
    PathTracerSettings one;
    one.max_bounces = 1;
    PathTracerSettings two;
    two.max_bounces = 2;
    SceneDesc plain = surfaces();
    add_lights(plain);
    const Scene lit(std::move(plain));
    EXPECT_TRUE(direct_light_only(lit, one));
    EXPECT_FALSE(direct_light_only(lit, two));
    // An environment or an emissive surface: the last continuation ray can hit emission.
    SceneDesc with_sky = surfaces();
    AmbientLight sky;
    sky.radiance_w_m2_sr = make_spectrum(0.1, 0.1, 0.1, 0.1);
    with_sky.lights.push_back(sky);
    EXPECT_FALSE(direct_light_only(Scene(std::move(with_sky)), one));
    SceneDesc glowing = surfaces();
    glowing.materials[2].emission_nir_w_m2_sr = 1.0;
    EXPECT_FALSE(direct_light_only(Scene(std::move(glowing)), one));
    // No light draws numbers without the projector.
    SceneDesc delta = surfaces();
    delta.lights.push_back(PointLight{});
    const Scene point_only(std::move(delta));
    EXPECT_FALSE(light_sampling_draws(point_only.emitters(), nullptr));
}

}  // namespace
}  // namespace depthsim::sim
