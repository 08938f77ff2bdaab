// The tile pipeline of render_ground_truth (structure-of-arrays rays, 16-ray packets, the
// SIMD completion kernel of sim/ground_truth_kernel.h) against Scene::intersect traced
// ray by ray, on a scene with every kind of surface the kernel treats apart: a mesh with
// vertex normals and texture coordinates under a non-uniform scale, one with neither, one
// whose vertex normals are zero (the face-normal fallback), and a sphere (completed one
// ray at a time); an image whose size is no multiple of the 16-pixel tile. And the bytes:
// the same for every SIMD level and thread count.

#include "sensors/camera/ground_truth_render.h"
#include "sim/camera_model.h"
#include "sim/frame.h"
#include "sim/pose.h"
#include "sim/scene.h"
#include "sim/simd.h"

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>
#include <variant>
#include <vector>

namespace depthsim::sensors {
namespace {

using sim::Vec3d;

// No multiple of the 16-pixel tile, so the last column and row of tiles are partial.
constexpr int kWidth = 75;
constexpr int kHeight = 53;

enum class Attributes { kNormalsAndUv, kNone, kZeroNormals };

// A 4x4 grid of quads (32 triangles) spanning [-1, 1]^2 at z = 0, with vertex normals
// tilted away from +z by position (or all zero), and uv = (x, y) / 2 + 1/2.
sim::TriangleMesh grid(Attributes attributes, std::uint32_t material) {
    sim::TriangleMesh mesh;
    constexpr int kN = 4;
    for (int j = 0; j <= kN; ++j) {
        for (int i = 0; i <= kN; ++i) {
            const float x = -1.0f + 2.0f * i / kN, y = -1.0f + 2.0f * j / kN;
            mesh.positions.emplace_back(x, y, 0.0f);
            if (attributes == Attributes::kNormalsAndUv) {
                mesh.normals.push_back(sim::Vec3f(0.3f * x, -0.2f * y, -1.0f).normalized());
                mesh.texcoords[0].emplace_back(0.5f * x + 0.5f, 0.5f * y + 0.5f);
            } else if (attributes == Attributes::kZeroNormals) {
                mesh.normals.emplace_back(0.0f, 0.0f, 0.0f);
            }
        }
    }
    for (std::uint32_t j = 0; j < kN; ++j) {
        for (std::uint32_t i = 0; i < kN; ++i) {
            const std::uint32_t v = j * (kN + 1) + i;
            mesh.triangles.push_back({v, v + 1, v + kN + 2});
            mesh.triangles.push_back({v, v + kN + 2, v + kN + 1});
        }
    }
    mesh.material = material;
    return mesh;
}

void add(sim::SceneDesc& desc, sim::Geometry geometry, const sim::Affine3d& world_from_object) {
    sim::Prototype prototype;
    prototype.geometries.push_back(std::move(geometry));
    desc.prototypes.push_back(std::move(prototype));
    desc.instances.push_back(sim::Instance{
        "i", static_cast<std::uint32_t>(desc.prototypes.size() - 1), world_from_object});
}

sim::Scene make_scene() {
    sim::SceneDesc desc;
    for (int m = 0; m < 4; ++m) desc.materials.push_back(sim::Material{});
    sim::Affine3d a = sim::Affine3d::Identity();  // rotated, scaled unevenly
    a.translate(Vec3d(-0.3, 0.1, 3.0));
    a.rotate(Eigen::AngleAxisd(0.5, Vec3d(1, 2, 0.5).normalized()));
    a.scale(Vec3d(1.5, 0.8, 1.2));
    add(desc, grid(Attributes::kNormalsAndUv, 0), a);
    sim::Affine3d b = sim::Affine3d::Identity();  // the background
    b.translate(Vec3d(0.0, 0.0, 5.0));
    b.scale(6.0);
    add(desc, grid(Attributes::kNone, 1), b);
    sim::Affine3d c = sim::Affine3d::Identity();
    c.translate(Vec3d(1.2, -0.6, 2.5));
    c.rotate(Eigen::AngleAxisd(-0.7, Vec3d::UnitY()));
    c.scale(0.5);
    add(desc, grid(Attributes::kZeroNormals, 2), c);
    sim::Sphere sphere;
    sphere.center = Vec3d(0.9, 0.7, 2.2);
    sphere.radius = 0.35;
    sphere.material = 3;
    add(desc, sphere, sim::Affine3d::Identity());
    return sim::Scene(std::move(desc));
}

sim::CameraModel camera() {
    sim::Distortion d;
    d.k1 = -0.2;
    d.k2 = 0.03;
    d.p1 = 1e-3;
    return sim::CameraModel(kWidth, kHeight, sim::Intrinsics{55.0, 57.0, 37.2, 25.9, 0.0}, d);
}

const sim::Affine3d kPose =
    *sim::look_at(Vec3d(0.2, -0.1, -0.5), Vec3d(0.3, 0.0, 3.0), Vec3d(0.05, 1.0, 0.0));

struct Render {
    sim::Frame frame{kWidth, kHeight};
    std::vector<Vec3d> points;
};

Render render(const sim::Scene& scene, const sim::CameraModel& model, sim::SimdLevel level) {
    Render r;
    GroundTruthOptions options;
    options.points_cam = &r.points;
    options.simd = level;
    render_ground_truth(scene, model, kPose, options, r.frame);
    return r;
}

TEST(GroundTruthKernel, AgreesWithSceneIntersectRayByRay) {
    const sim::Scene scene = make_scene();
    const sim::CameraModel model = camera();
    const Render r = render(scene, model, sim::detected_simd_level());
    const sim::Mat3d camera_from_world = kPose.linear().transpose();
    const char* normal_names[3] = {"N.X", "N.Y", "N.Z"};
    int hits[4] = {0, 0, 0, 0};
    int zero_normal_pixels = 0;
    for (std::size_t p = 0; p < r.frame.pixel_count(); ++p) {
        const Vec3d& d_cam = model.pixel_rays()[p];
        ASSERT_TRUE(d_cam.allFinite());
        const auto hit = scene.intersect(sim::Ray{kPose.translation(), kPose.linear() * d_cam});
        const std::uint32_t instance = r.frame.uints("instance")[p];
        if (!hit) {
            EXPECT_EQ(instance, 0u) << "pixel " << p;
            EXPECT_TRUE(std::isinf(r.frame.floats("Z")[p])) << "pixel " << p;
            continue;
        }
        ASSERT_EQ(instance, hit->instance + 1) << "pixel " << p;
        ASSERT_EQ(r.frame.uints("material")[p], hit->material + 1) << "pixel " << p;
        ++hits[hit->instance];
        // Both refine t in double from the same triangle or sphere, the same way up to
        // the order of a few sums: 1e-12 relative is rounding of doubles.
        const Vec3d expected_point = hit->t * d_cam;
        ASSERT_NEAR((r.points[p] - expected_point).norm(), 0.0, 1e-12 * hit->t) << "pixel " << p;
        ASSERT_NEAR(r.frame.floats("range")[p], hit->t, 1e-6 * hit->t) << "pixel " << p;
        // Channels are float: 1e-6 is float rounding (6e-8) with a margin. Where the
        // vertex normals are zero, ground truth falls back to the face normal (facing
        // the camera), which Scene::surface gives as the geometric normal.
        const Vec3d world_normal = hit->instance == 2 ? hit->geometric_normal : hit->shading_normal;
        const Vec3d normal = camera_from_world * world_normal;
        for (int c = 0; c < 3; ++c) {
            ASSERT_NEAR(r.frame.floats(normal_names[c])[p], normal[c], 1e-6) << "pixel " << p;
        }
        const sim::Vec2d uv = hit->texcoords[0];
        if (std::isnan(uv.x())) {
            EXPECT_TRUE(std::isnan(r.frame.floats("u")[p])) << "pixel " << p;
        } else {
            ASSERT_NEAR(r.frame.floats("u")[p], uv.x(), 1e-6) << "pixel " << p;
            ASSERT_NEAR(r.frame.floats("v")[p], uv.y(), 1e-6) << "pixel " << p;
        }
        if (hit->instance == 2) ++zero_normal_pixels;
    }
    for (int i = 0; i < 4; ++i) EXPECT_GT(hits[i], 40) << "instance " << i << " in view";
    EXPECT_GT(zero_normal_pixels, 0);
}

// Past the fold of a strong barrel distortion no ray maps onto a pixel: those pixels are
// misses in every channel (the tiles still trace their other lanes), whatever lies
// straight ahead of the camera.
TEST(GroundTruthKernel, PixelsNoRayMapsOntoAreMisses) {
    const sim::Scene scene = make_scene();
    sim::Distortion d;
    d.k1 = -0.5;  // the distorted radius peaks at 0.54 (normalised): the corners have no ray
    const sim::CameraModel model(kWidth, kHeight, sim::Intrinsics{30.0, 30.0, 37.0, 26.0, 0.0}, d);
    const Render r = render(scene, model, sim::detected_simd_level());
    int without_ray = 0, hits = 0;
    for (std::size_t p = 0; p < r.frame.pixel_count(); ++p) {
        if (model.pixel_rays()[p].allFinite()) {
            hits += r.frame.uints("instance")[p] != 0 ? 1 : 0;
            continue;
        }
        ++without_ray;
        EXPECT_TRUE(std::isinf(r.frame.floats("Z")[p])) << "pixel " << p;
        EXPECT_TRUE(std::isinf(r.frame.floats("range")[p])) << "pixel " << p;
        EXPECT_TRUE(std::isnan(r.frame.floats("N.X")[p])) << "pixel " << p;
        EXPECT_EQ(r.frame.uints("instance")[p], 0u) << "pixel " << p;
        EXPECT_EQ(r.frame.uints("material")[p], 0u) << "pixel " << p;
        EXPECT_TRUE(std::isinf(r.points[p].x())) << "pixel " << p;
    }
    EXPECT_GT(without_ray, 100);
    EXPECT_GT(hits, 500);
}

// A channel's bytes (NaN planes compare equal to themselves).
std::vector<unsigned char> channel_bytes(const sim::Channel& c) {
    return std::visit(
        [](const auto& data) {
            const auto* b = reinterpret_cast<const unsigned char*>(data.data());
            return std::vector<unsigned char>(b, b + data.size() * sizeof(data[0]));
        },
        c.data);
}

// A frame's channels and points as bytes.
std::vector<unsigned char> bytes(const Render& r) {
    std::vector<unsigned char> out;
    for (const sim::Channel& c : r.frame.channels()) {
        const std::vector<unsigned char> b = channel_bytes(c);
        out.insert(out.end(), b.begin(), b.end());
    }
    const auto* b = reinterpret_cast<const unsigned char*>(r.points.data());
    out.insert(out.end(), b, b + r.points.size() * sizeof(Vec3d));
    return out;
}

TEST(GroundTruthKernel, EverySimdLevelAndThreadCountGivesTheSameBytes) {
    const sim::Scene scene = make_scene();
    const sim::CameraModel model = camera();
    const std::vector<unsigned char> reference =
        bytes(render(scene, model, sim::SimdLevel::kScalar));
    for (const sim::SimdLevel level : sim::supported_simd_levels()) {
        for (const int threads : {1, 2}) {
            tbb::task_arena arena(threads);
            std::vector<unsigned char> got;
            arena.execute([&] { got = bytes(render(scene, model, level)); });
            EXPECT_TRUE(got == reference) << sim::to_string(level) << ", " << threads << " threads";
        }
    }
}

// A subset of the channels: exactly those planes, with the bytes of the full render's
// (the work skipped for the others does not change them), and the same points.
TEST(GroundTruthKernel, ChannelSubsetsGiveTheFullRendersBytes) {
    const sim::Scene scene = make_scene();
    const sim::CameraModel model = camera();
    const Render full = render(scene, model, sim::detected_simd_level());
    const std::vector<std::vector<std::string_view>> subsets = {
        {"Z"}, {"range", "instance"}, {"N"}, {"uv", "material"}, {"P", "N", "uv"}};
    for (const auto& names : subsets) {
        GroundTruthOptions options;
        options.which = GroundTruthChannels::none();
        for (std::string_view name : names) options.which.add(*ground_truth_channel(name));
        Render part;
        options.points_cam = &part.points;
        render_ground_truth(scene, model, kPose, options, part.frame);
        std::string label;
        for (std::string_view name : names) label += std::string(name) + " ";
        EXPECT_TRUE(part.points == full.points) << label;
        for (const sim::Channel& c : full.frame.channels()) {
            const sim::Channel* got = part.frame.find(c.name);
            const bool asked = [&] {
                for (std::string_view name : names) {
                    const std::string n(name);
                    if (c.name == n || c.name.rfind(n + ".", 0) == 0 ||
                        (n == "uv" && (c.name == "u" || c.name == "v"))) {
                        return true;
                    }
                }
                return false;
            }();
            ASSERT_EQ(got != nullptr, asked) << label << c.name;
            if (got != nullptr) {
                EXPECT_TRUE(channel_bytes(*got) == channel_bytes(c)) << label << c.name;
            }
        }
    }
    EXPECT_FALSE(ground_truth_channel("depth").has_value());
}

}  // namespace
}  // namespace depthsim::sensors
