#include "tests/bench/bench_scene.h"

#include "scenes/gltf_import.h"
#include "scenes/shapes.h"
#include "sim/error.h"
#include "sim/pose.h"
#include "tests/support/opencv_left_camera.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

namespace depthsim::bench {

using sim::Vec2d;
using sim::Vec3d;
using sim::Vec3f;

namespace {

// Rolling hills (up to 0.49 m) of 5-8 m wavelength plus small bumps (4 cm, 2 m),
// so that neighbouring rays diverge in the BVH as on real terrain, not on a flat plane.
double terrain_height(double x, double z) {
    return 0.30 * std::sin(0.9 * x + 0.3) * std::cos(0.76 * z) + 0.15 * std::sin(1.2 * (x + z)) +
           0.04 * std::sin(3.1 * x) * std::sin(2.7 * z);
}

// The upward unit normal of terrain_height, from its analytic gradient.
Vec3d terrain_normal(double x, double z) {
    const double dx = 0.27 * std::cos(0.9 * x + 0.3) * std::cos(0.76 * z) +
                      0.18 * std::cos(1.2 * (x + z)) +
                      0.124 * std::cos(3.1 * x) * std::sin(2.7 * z);
    const double dz = -0.228 * std::sin(0.9 * x + 0.3) * std::sin(0.76 * z) +
                      0.18 * std::cos(1.2 * (x + z)) +
                      0.108 * std::sin(3.1 * x) * std::cos(2.7 * z);
    return Vec3d(-dx, 1.0, -dz).normalized();
}

// Where the camera ray through pixel coordinates `uv` (which may lie a little outside
// the image) meets the plane y = 0.
Vec3d ground_point(const sim::CameraModel& model, const sim::Affine3d& world_from_camera,
                   const Vec2d& uv) {
    const std::optional<Vec3d> d_cam = model.ray(uv);
    DS_CHECK(d_cam.has_value(), "no ray through ({}, {})", uv.x(), uv.y());
    const Vec3d o = world_from_camera.translation();
    const Vec3d d = world_from_camera.linear() * *d_cam;
    // At least ~3 degrees below the horizon, or the ray would run off to the far distance.
    DS_CHECK(d.y() < -0.05, "benchmark ray through ({}, {}) does not look down", uv.x(), uv.y());
    return o + (-o.y() / d.y()) * d;
}

// True if any vertex of `tri` projects into the image.
bool in_view(const sim::CameraModel& model, const sim::Affine3d& camera_from_world,
             const sim::TriangleMesh& mesh, const std::array<std::uint32_t, 3>& tri) {
    for (std::uint32_t v : tri) {
        const auto uv = model.project(camera_from_world * mesh.positions[v].cast<double>());
        if (uv && uv->x() >= -0.5 && uv->y() >= -0.5 && uv->x() <= model.width() - 0.5 &&
            uv->y() <= model.height() - 0.5) {
            return true;
        }
    }
    return false;
}

// A regular grid in pixel coordinates, kMarginPx beyond the image on each side, whose
// vertices are the ground points of their pixel rays, lifted onto the hills: about
// 3 px per triangle over the whole image, as a mesh scanned from this viewpoint.
sim::TriangleMesh make_terrain(const sim::CameraModel& model,
                               const sim::Affine3d& world_from_camera, std::size_t triangles,
                               std::uint32_t material) {
    // The hills move a vertex by up to 0.5 m vertically, i.e. by up to ~10 px across the
    // image at its bottom edge (rays 70 degrees down, ~10 m long), so the margin covers
    // nearly all of it; a pixel it misses sees the ground plane instead.
    constexpr double kMarginPx = 8.0;
    const double w = model.width() - 1 + 2 * kMarginPx;
    const double h = model.height() - 1 + 2 * kMarginPx;
    const int nv = std::max(1, static_cast<int>(std::lround(std::sqrt(triangles / 2.0 * h / w))));
    const int nu = std::max(1, static_cast<int>(std::lround(triangles / 2.0 / nv)));
    sim::TriangleMesh mesh;
    mesh.material = material;
    for (int b = 0; b <= nv; ++b) {
        for (int a = 0; a <= nu; ++a) {
            const Vec2d uv(-kMarginPx + w * a / nu, -kMarginPx + h * b / nv);
            const Vec3d g = ground_point(model, world_from_camera, uv);
            mesh.positions.push_back(
                Vec3d(g.x(), terrain_height(g.x(), g.z()), g.z()).cast<float>());
            mesh.normals.push_back(terrain_normal(g.x(), g.z()).cast<float>());
            mesh.texcoords[0].push_back(sim::Vec2f(g.x() / 4.0, g.z() / 4.0));  // 4 m texture tile
        }
    }
    const auto vertex = [&](int a, int b) { return static_cast<std::uint32_t>(b * (nu + 1) + a); };
    for (int b = 0; b < nv; ++b) {
        for (int a = 0; a < nu; ++a) {
            mesh.triangles.push_back({vertex(a, b), vertex(a + 1, b), vertex(a + 1, b + 1)});
            mesh.triangles.push_back({vertex(a, b), vertex(a + 1, b + 1), vertex(a, b + 1)});
        }
    }
    return mesh;
}

std::size_t prototype_triangles(const sim::Prototype& prototype) {
    std::size_t n = 0;
    for (const sim::Geometry& g : prototype.geometries) {
        if (const auto* mesh = std::get_if<sim::TriangleMesh>(&g)) n += mesh->triangles.size();
    }
    return n;
}

// Maps the asset's bounding box to `height_m` tall, its bottom centre to the origin.
sim::Affine3d normalize_asset(const sim::SceneDesc& desc, const std::vector<std::uint32_t>& ids,
                              double height_m) {
    Eigen::AlignedBox3d bounds;
    for (std::uint32_t id : ids) {
        const sim::Instance& instance = desc.instances[id];
        for (const sim::Geometry& g : desc.prototypes[instance.prototype].geometries) {
            const auto* mesh = std::get_if<sim::TriangleMesh>(&g);
            if (mesh == nullptr) continue;
            for (const Vec3f& p : mesh->positions) {
                bounds.extend(instance.world_from_object * p.cast<double>());
            }
        }
    }
    DS_CHECK(!bounds.isEmpty(), "asset without triangles");
    const Vec3d bottom(bounds.center().x(), bounds.min().y(), bounds.center().z());
    return Eigen::Scaling(height_m / bounds.sizes().y()) * Eigen::Translation3d(-bottom);
}

struct Placement {
    Vec2d image_fraction;  // where in the image the model's foot is, (0, 0) top left
    double yaw_rad;
};

// Imports one glTF asset and stands it, `height_m` tall, at each placement on the
// terrain: the first placement reuses the imported instances, the others add
// instances of the same prototypes (Embree instancing, no copies).
void place_asset(const std::filesystem::path& path, double height_m,
                 const std::vector<Placement>& placements, const sim::CameraModel& model,
                 const sim::Affine3d& world_from_camera, sim::SceneDesc& desc) {
    const scenes::GltfImport imported =
        scenes::import_gltf(path, sim::Affine3d::Identity(), path.stem().string(), desc);
    const sim::Affine3d normalized = normalize_asset(desc, imported.instances, height_m);
    std::vector<sim::Instance> originals;
    for (std::uint32_t id : imported.instances) originals.push_back(desc.instances[id]);
    for (std::size_t p = 0; p < placements.size(); ++p) {
        const Vec2d image_size(model.width() - 1, model.height() - 1);
        const Vec3d g = ground_point(model, world_from_camera,
                                     placements[p].image_fraction.cwiseProduct(image_size));
        // Sunk 5 cm so that no model floats above a hill's slope.
        const Vec3d foot(g.x(), terrain_height(g.x(), g.z()) - 0.05, g.z());
        const sim::Affine3d world_from_asset =
            Eigen::Translation3d(foot) * Eigen::AngleAxisd(placements[p].yaw_rad, Vec3d::UnitY()) *
            normalized;
        for (std::size_t k = 0; k < originals.size(); ++k) {
            sim::Instance instance = originals[k];
            instance.name += fmt::format("#{}", p);
            instance.world_from_object = world_from_asset * originals[k].world_from_object;
            if (p == 0) {
                desc.instances[imported.instances[k]] = instance;
            } else {
                desc.instances.push_back(instance);
            }
        }
    }
}

void add_single_instance(sim::SceneDesc& desc, std::string name, sim::Geometry geometry,
                         const sim::Affine3d& world_from_object) {
    sim::Prototype prototype;
    prototype.name = name;
    prototype.geometries.push_back(std::move(geometry));
    desc.prototypes.push_back(std::move(prototype));
    desc.instances.push_back(sim::Instance{std::move(name),
                                           static_cast<std::uint32_t>(desc.prototypes.size() - 1),
                                           world_from_object});
}

}  // namespace

sim::CameraModel make_left_camera() { return testing::left_camera(); }

sim::CameraModel scaled_left_camera(double scale) {
    const sim::CameraModel full = make_left_camera();
    sim::Intrinsics k = full.intrinsics();
    k.fx *= scale;
    k.fy *= scale;
    k.cx = (k.cx + 0.5) * scale - 0.5;
    k.cy = (k.cy + 0.5) * scale - 0.5;
    return sim::CameraModel(static_cast<int>(full.width() * scale),
                            static_cast<int>(full.height() * scale), k, full.distortion());
}

sim::Affine3d benchmark_pose() {
    return *sim::look_at(Vec3d(0.0, 9.0, 9.0), Vec3d::Zero(), Vec3d::UnitY());
}

sim::SceneDesc make_benchmark_scene(const sim::CameraModel& model,
                                    const sim::Affine3d& world_from_camera,
                                    std::size_t terrain_triangles,
                                    const std::filesystem::path& gltf_dir, SceneStats& stats) {
    sim::SceneDesc desc;
    sim::Material terrain_material;
    terrain_material.name = "terrain";
    terrain_material.base_color = {0.35, 0.45, 0.25, 1.0};
    desc.materials.push_back(terrain_material);
    add_single_instance(desc, "terrain",
                        make_terrain(model, world_from_camera, terrain_triangles, 0),
                        sim::Affine3d::Identity());
    // A 1 km ground plane 2 m below the lowest hill catches any ray past the terrain's
    // edge, so every pixel has a surface (make_plane's normal +z turned to +y).
    sim::Affine3d ground = sim::Affine3d::Identity();
    ground.translate(Vec3d(0.0, -2.5, 0.0))
        .rotate(Eigen::AngleAxisd(-sim::kPi / 2, Vec3d::UnitX()));
    add_single_instance(desc, "ground", scenes::make_plane(Vec2d(1000.0, 1000.0), 0), ground);

    place_asset(gltf_dir / "Fox/glTF/Fox.gltf", 1.0,
                {{{0.2, 0.35}, 0.3}, {{0.6, 0.55}, 2.0}, {{0.45, 0.85}, -1.0}}, model,
                world_from_camera, desc);
    place_asset(gltf_dir / "Avocado/glTF/Avocado.gltf", 1.2,
                {{{0.5, 0.3}, 0.0}, {{0.85, 0.7}, 1.0}, {{0.15, 0.8}, 2.5}}, model,
                world_from_camera, desc);
    place_asset(gltf_dir / "Box/glTF/Box.gltf", 0.8,
                {{{0.8, 0.4}, 0.4}, {{0.3, 0.6}, 0.8}, {{0.7, 0.8}, 1.2}}, model, world_from_camera,
                desc);

    stats = SceneStats{};
    stats.terrain_triangles = prototype_triangles(desc.prototypes[0]);
    const sim::Affine3d camera_from_world = world_from_camera.inverse();
    const auto& terrain = std::get<sim::TriangleMesh>(desc.prototypes[0].geometries[0]);
    for (const auto& tri : terrain.triangles) {
        if (in_view(model, camera_from_world, terrain, tri)) ++stats.terrain_triangles_in_view;
    }
    for (std::size_t i = kFirstModelInstance; i < desc.instances.size(); ++i) {
        stats.model_triangles += prototype_triangles(desc.prototypes[desc.instances[i].prototype]);
        ++stats.model_instances;
    }
    for (const sim::Prototype& p : desc.prototypes) {
        stats.unique_triangles += prototype_triangles(p);
    }
    return desc;
}

}  // namespace depthsim::bench
