// Ray queries and their double-precision completion on hand-built scenes: Embree's
// float hits (RayTracer) refined by sim::Scene into exact distances, points, normals
// and attributes, checked against geometry computed here in double precision; and
// texture and material evaluation against hand-computed values.

#include "sim/ray_tracer.h"

#include "sim/rng.h"
#include "sim/scene.h"
#include "sim/scene_desc.h"
#include "sim/texture.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace depthsim::sim {
namespace {

using Triangle = std::array<std::uint32_t, 3>;

TriangleMesh make_mesh(std::vector<Vec3f> positions, std::vector<Triangle> triangles,
                       std::uint32_t material = 0) {
    TriangleMesh mesh;
    mesh.positions = std::move(positions);
    mesh.triangles = std::move(triangles);
    mesh.material = material;
    return mesh;
}

Sphere make_sphere(const Vec3d& center, double radius, std::uint32_t material = 0) {
    Sphere sphere;
    sphere.center = center;
    sphere.radius = radius;
    sphere.material = material;
    return sphere;
}

std::uint32_t add_prototype(SceneDesc& desc, std::vector<Geometry> geometries) {
    Prototype prototype;
    prototype.name = fmt::format("p{}", desc.prototypes.size());
    prototype.geometries = std::move(geometries);
    desc.prototypes.push_back(std::move(prototype));
    return static_cast<std::uint32_t>(desc.prototypes.size() - 1);
}

std::uint32_t add_instance(SceneDesc& desc, std::uint32_t prototype,
                           const Affine3d& world_from_object = Affine3d::Identity()) {
    desc.instances.push_back(
        Instance{fmt::format("i{}", desc.instances.size()), prototype, world_from_object});
    return static_cast<std::uint32_t>(desc.instances.size() - 1);
}

// One default material and one instance of one prototype holding `geometries`.
SceneDesc single(std::vector<Geometry> geometries,
                 const Affine3d& world_from_object = Affine3d::Identity()) {
    SceneDesc desc;
    desc.materials.push_back(Material{});
    add_instance(desc, add_prototype(desc, std::move(geometries)), world_from_object);
    return desc;
}

Affine3d translation(const Vec3d& t) {
    Affine3d a = Affine3d::Identity();
    a.translation() = t;
    return a;
}

// translate(t) * rotate(angle about axis) * scale(s): a general affine map whose linear
// part is not orthogonal, so normals need the inverse transpose.
Affine3d trs(const Vec3d& t, double angle_rad, const Vec3d& axis, const Vec3d& scale) {
    Affine3d a = Affine3d::Identity();
    a.translate(t);
    a.rotate(Eigen::AngleAxisd(angle_rad, axis.normalized()));
    a.scale(scale);
    return a;
}

// The world-space corners of triangle `primitive` of geometry `geometry` of `instance`,
// computed here in double from the float vertices.
std::array<Vec3d, 3> world_triangle(const SceneDesc& desc, std::uint32_t instance,
                                    std::uint32_t geometry, std::uint32_t primitive) {
    const Instance& inst = desc.instances[instance];
    const auto& mesh = std::get<TriangleMesh>(desc.prototypes[inst.prototype].geometries[geometry]);
    std::array<Vec3d, 3> w;
    for (int k = 0; k < 3; ++k) {
        w[k] = inst.world_from_object * mesh.positions[mesh.triangles[primitive][k]].cast<double>();
    }
    return w;
}

Vec3d point_at(const std::array<Vec3d, 3>& w, double b1, double b2) {
    return w[0] + b1 * (w[1] - w[0]) + b2 * (w[2] - w[0]);
}

// The ray from `origin` through `target`; the target is at t = 1.
Ray ray_through(const Vec3d& origin, const Vec3d& target) {
    return Ray{origin, target - origin, 0.0, kInf};
}

// A triangle in the plane z (exact in float) around the z axis.
TriangleMesh plane_z(float z, float half_size = 50.0f) {
    return make_mesh({{-half_size, -half_size, z}, {half_size, -half_size, z}, {0, half_size, z}},
                     {{0, 1, 2}});
}

TEST(RayTracer, ClosestTriangleAtKnownDistanceIsRefinedToDoublePrecision) {
    // Planes behind the origin (z = -1), at z = 2.5 and farther (z = 4): the closest in
    // front, geometry 1, is the answer.
    const Scene scene(single({plane_z(4.0f), plane_z(2.5f), plane_z(-1.0f)}));
    // Neither the origin nor the (non-unit) direction is representable in float, so
    // Embree's float distance is off by ~1e-8 relative; the exact answer is
    // t = (2.5 - 0.3) / 0.7.
    const Ray ray{Vec3d(0.1, -0.2, 0.3), Vec3d(0.03, -0.02, 0.7), 0.0, kInf};
    const double exact_t = (2.5 - 0.3) / 0.7;
    const RayHit hit = scene.tracer().intersect(ray);
    ASSERT_TRUE(hit.hit());
    EXPECT_EQ(hit.instance, 0u);
    EXPECT_EQ(hit.geometry, 1u);
    EXPECT_EQ(hit.primitive, 0u);
    // Float precision: 1e-6 relative (a few float ulps of t and of the float ray).
    EXPECT_NEAR(hit.t, exact_t, 1e-6 * exact_t);
    // The float answer alone is not good enough, so the next check tests refinement.
    EXPECT_GT(std::fabs(hit.t - exact_t), 1e-12 * exact_t);

    const SurfaceHit surface = scene.surface(ray, hit);
    // Double precision: Moller-Trumbore on exact float vertices, ~10 roundings of
    // 1.1e-16 each; 1e-12 relative leaves a margin of 1000.
    EXPECT_NEAR(surface.t, exact_t, 1e-12 * exact_t);
    EXPECT_EQ(surface.position, Vec3d(ray.origin + surface.t * ray.direction)) << "o + t d";
    EXPECT_NEAR(surface.position.z(), 2.5, 1e-12);  // metres, same rounding argument
    // The plane's normal is +-z; the ray comes from z < 2.5, so it faces -z.
    EXPECT_NEAR((surface.geometric_normal - Vec3d(0, 0, -1)).norm(), 0.0, 1e-15);
    EXPECT_EQ(surface.geometric_normal, surface.shading_normal) << "no vertex normals";
    EXPECT_EQ(surface.material, 0u);
}

// Both roots of |o + t d - c|^2 = r^2 in the sphere's object frame, smaller first.
std::pair<double, double> sphere_roots(const Vec3d& o, const Vec3d& d, const Vec3d& c, double r) {
    const double a = d.squaredNorm();
    const double b = 2.0 * d.dot(o - c);
    const double cc = (o - c).squaredNorm() - r * r;
    const double s = std::sqrt(b * b - 4.0 * a * cc);
    return {(-b - s) / (2.0 * a), (-b + s) / (2.0 * a)};
}

TEST(RayTracer, HitsFarFromTheWorldOriginAreRefinedToDoublePrecision) {
    // A wall and a ball 10 km from the world origin (a georeferenced scene), seen from
    // ~1.5 m. Float rounds the ray origin and the instance translations to ~5e-4 m there,
    // so Embree's t is off by up to ~1e-3 relative; the double-precision refinement must
    // not depend on how close that float answer happens to be.
    const Vec3d offset(10000.3, -2000.7, 5000.1);
    const Vec3d ball = offset + Vec3d(300.0, 0.0, 0.0);
    SceneDesc desc;
    desc.materials.push_back(Material{});
    add_instance(desc, add_prototype(desc, {plane_z(0.0f, 100.0f)}), translation(offset));
    add_instance(desc, add_prototype(desc, {make_sphere(Vec3d::Zero(), 1.0)}), translation(ball));
    const Scene scene(desc);
    RandomSequence rng(11, 0, 0, RngPurpose::kPixelSamples, 0, 0);
    for (int n = 0; n < 40; ++n) {
        const bool wall = n % 2 == 0;
        const Vec3d origin =
            (wall ? offset : ball) +
            Vec3d(rng.uniform() - 0.5, rng.uniform() - 0.5, -2.5 - 0.1 * rng.uniform());
        const Ray ray{origin, Vec3d(0.1 * rng.normal(), 0.1 * rng.normal(), 1.0), 0.0, kInf};
        // Wall: the plane z = offset.z (a translation keeps it exact). Ball: the near
        // root of |o + t d - ball| = 1.
        const double exact_t = wall ? (offset.z() - origin.z()) / ray.direction.z()
                                    : sphere_roots(origin, ray.direction, ball, 1.0).first;
        const std::optional<SurfaceHit> s = scene.intersect(ray);
        ASSERT_TRUE(s.has_value()) << n;
        ASSERT_EQ(s->instance, wall ? 0u : 1u) << n;
        // Double rounding of 1e4 m coordinates is ~1e-12 m, i.e. ~1e-12 of t ~ 1.5 m;
        // 1e-10 relative leaves a margin of 100, while float precision is ~1e-4.
        EXPECT_NEAR(s->t, exact_t, 1e-10 * exact_t) << (wall ? "wall" : "ball") << ", ray " << n;
    }
}

TEST(RayTracer, HitReportsBarycentricsOfTheHitPoint) {
    const TriangleMesh mesh =
        make_mesh({{0.1f, 0.2f, 1.0f}, {2.3f, 0.4f, 1.2f}, {0.7f, 1.9f, 0.8f}}, {{0, 1, 2}});
    const SceneDesc desc = single({mesh});
    const Scene scene(desc);
    const std::array<Vec3d, 3> w = world_triangle(desc, 0, 0, 0);
    for (const auto& [b1, b2] : {std::pair{0.2, 0.3}, std::pair{0.6, 0.1}, std::pair{0.05, 0.9}}) {
        const Ray ray = ray_through(Vec3d(0.4, -0.3, -2.0), point_at(w, b1, b2));
        const RayHit hit = scene.tracer().intersect(ray);
        ASSERT_TRUE(hit.hit());
        // Embree's float barycentrics: 1e-5 absolute (float rounding of a ~2 m ray).
        EXPECT_NEAR(hit.b1, b1, 1e-5);
        EXPECT_NEAR(hit.b2, b2, 1e-5);
        const SurfaceHit surface = scene.surface(ray, hit);
        // Refined in double: rounding only (1e-13 absolute, dimensionless).
        EXPECT_NEAR(surface.barycentric.x(), b1, 1e-13);
        EXPECT_NEAR(surface.barycentric.y(), b2, 1e-13);
        EXPECT_NEAR(surface.t, 1.0, 1e-13);  // the target is at t = 1 by construction
    }
}

// Two prototypes, three instances: prototype 0 (two meshes: 2 + 1 triangles, tilted so
// that no face normal is along an axis) placed once plainly and once with rotation and
// non-uniform scale; prototype 1 (a sphere, then a mesh of 3 triangles) placed once.
// Object-space pieces are >= 2 units apart and the scale is >= 0.5, so short rays
// along the face normal meet only the aimed-at face.
struct InstancedScene {
    SceneDesc desc;
    static constexpr std::uint32_t kStretched = 2;  // the non-uniformly scaled instance

    InstancedScene() {
        desc.materials = {Material{}, Material{}, Material{}};
        const TriangleMesh quad = make_mesh({{0, 0, 0}, {1, 0, 0.5f}, {1, 1, 0.2f}, {0, 1, -0.4f}},
                                            {{0, 1, 2}, {0, 2, 3}}, 1);
        const TriangleMesh single_triangle =
            make_mesh({{0, 3, 0}, {1.5f, 3.2f, 0.9f}, {0.2f, 4.4f, -0.6f}}, {{0, 1, 2}}, 2);
        const TriangleMesh strip = make_mesh({{3, 0, 0},
                                              {4, 0, 0.3f},
                                              {3, 1, -0.2f},
                                              {6, 0, 0},
                                              {7, 0, -0.5f},
                                              {6, 1, 0.4f},
                                              {9, 0, 0},
                                              {10, 0.2f, 0.1f},
                                              {9, 1, 0.8f}},
                                             {{0, 1, 2}, {3, 4, 5}, {6, 7, 8}});
        const std::uint32_t p0 = add_prototype(desc, {quad, single_triangle});
        const std::uint32_t p1 = add_prototype(desc, {make_sphere(Vec3d(0, 0, 0), 1.0), strip});
        add_instance(desc, p0, translation(Vec3d(-10, 0, 0)));
        add_instance(desc, p1, translation(Vec3d(0, -3, 1)));
        add_instance(desc, p0, trs(Vec3d(20, 1, -2), 0.9, Vec3d(1, 2, 3), Vec3d(3.0, 0.5, 1.5)));
    }
};

struct Target {
    std::uint32_t instance, geometry, primitive;
};

const Target kTriangleTargets[] = {{0, 0, 0}, {0, 0, 1}, {0, 1, 0}, {1, 1, 0}, {1, 1, 1},
                                   {1, 1, 2}, {2, 0, 0}, {2, 0, 1}, {2, 1, 0}};

TEST(RayTracer, InstancedMeshHitsReportInstanceGeometryAndPrimitive) {
    const InstancedScene s;
    const Scene scene(s.desc);
    for (const Target& target : kTriangleTargets) {
        const std::array<Vec3d, 3> w =
            world_triangle(s.desc, target.instance, target.geometry, target.primitive);
        const Vec3d unit_normal = (w[1] - w[0]).cross(w[2] - w[0]).normalized();
        const Vec3d aim = point_at(w, 0.25, 0.35);
        for (double side : {1.0, -1.0}) {
            // A short, slightly oblique ray from either side of the face.
            const Vec3d origin = aim + side * 0.4 * unit_normal + 0.05 * (w[1] - w[0]).normalized();
            const Ray ray = ray_through(origin, aim);
            const RayHit hit = scene.tracer().intersect(ray);
            ASSERT_TRUE(hit.hit());
            EXPECT_EQ(hit.instance, target.instance);
            EXPECT_EQ(hit.geometry, target.geometry);
            EXPECT_EQ(hit.primitive, target.primitive);
            const SurfaceHit surface = scene.surface(ray, hit);
            EXPECT_EQ(surface.instance, target.instance);
            EXPECT_EQ(surface.geometry, target.geometry);
            EXPECT_EQ(surface.primitive, target.primitive);
            const auto& mesh = std::get<TriangleMesh>(
                s.desc.prototypes[s.desc.instances[target.instance].prototype]
                    .geometries[target.geometry]);
            EXPECT_EQ(surface.material, mesh.material);
            // Double precision: coordinates ~15 m, a dozen roundings of 1.1e-16 amplified
            // by the scale ratio 6 -> ~1e-13 m; float would be ~1e-6 m. Bound: 1e-11 m.
            EXPECT_LT(std::fabs(unit_normal.dot(surface.position - w[0])), 1e-11)
                << "on the world triangle's plane";
            EXPECT_NEAR(surface.t, 1.0, 1e-11);  // aim is at t = 1 (ray length ~0.4 m)
            EXPECT_NEAR(surface.barycentric.x(), 0.25, 1e-11);  // affine maps keep them
            EXPECT_NEAR(surface.barycentric.y(), 0.35, 1e-11);
            // The normal is perpendicular to the world-space edges (what the inverse
            // transpose guarantees) and faces the ray origin. 1e-12: rounding only.
            const Vec3d& n = surface.geometric_normal;
            EXPECT_NEAR(n.norm(), 1.0, 1e-12);
            EXPECT_NEAR(n.dot((w[1] - w[0]).normalized()), 0.0, 1e-12);
            EXPECT_NEAR(n.dot((w[2] - w[0]).normalized()), 0.0, 1e-12);
            EXPECT_LT(n.dot(ray.direction), 0.0) << "faces the origin, side " << side;
            EXPECT_EQ(surface.shading_normal, n) << "no vertex normals";
        }
    }
    // The sphere of prototype 1 (geometry 0 of instance 1; spheres are primitive 0).
    const Vec3d ball = s.desc.instances[1].world_from_object * Vec3d::Zero();
    const RayHit hit = scene.tracer().intersect(ray_through(ball + Vec3d(0.2, 0.1, -3.0), ball));
    ASSERT_TRUE(hit.hit());
    EXPECT_EQ(hit.instance, 1u);
    EXPECT_EQ(hit.geometry, 0u);
    EXPECT_EQ(hit.primitive, 0u);
}

TEST(RayTracer, NonUniformScaleTransformsNormalsByTheInverseTranspose) {
    // Precondition for the test above to discriminate: on the stretched instance, the
    // linear part applied to the object normal is far from the true world normal.
    const InstancedScene s;
    const Affine3d& xf = s.desc.instances[InstancedScene::kStretched].world_from_object;
    const auto& quad = std::get<TriangleMesh>(s.desc.prototypes[0].geometries[0]);
    const Vec3d e1 = (quad.positions[1] - quad.positions[0]).cast<double>();
    const Vec3d e2 = (quad.positions[2] - quad.positions[0]).cast<double>();
    const Vec3d n_obj = e1.cross(e2);
    const Vec3d naive = (xf.linear() * n_obj).normalized();
    const Vec3d correct = (xf.linear() * e1).cross(xf.linear() * e2).normalized();
    EXPECT_GT((naive - correct).norm(), 0.2) << "the scale must make the difference visible";
    EXPECT_NEAR((transform_normal(xf, n_obj).normalized() - correct).norm(), 0.0, 1e-12);

    const Scene scene(s.desc);
    const std::array<Vec3d, 3> w = world_triangle(s.desc, InstancedScene::kStretched, 0, 0);
    const Vec3d aim = point_at(w, 0.3, 0.3);
    const Ray ray = ray_through(aim + 0.5 * correct, aim);
    const std::optional<SurfaceHit> surface = scene.intersect(ray);
    ASSERT_TRUE(surface.has_value());
    // Facing the origin, so equal to +correct; 1e-12 is rounding only.
    EXPECT_NEAR((surface->geometric_normal - correct).norm(), 0.0, 1e-12);
}

TEST(RayTracer, SphereFromOutsideHitsTheNearSide) {
    const Vec3d centre(0.3, -0.2, 4.0);
    constexpr double kRadius = 1.25;
    const Scene scene(single({make_sphere(centre, kRadius)}));
    const Vec3d origin(-0.1, 0.15, 0.05);
    RandomSequence rng(7, 0, 0, RngPurpose::kPixelSamples, 0, 0);
    for (int n = 0; n < 100; ++n) {
        // Aim at a point inside the sphere, so that every ray hits.
        const Vec3d aim =
            centre +
            0.9 * kRadius * Vec3d(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5);
        const Ray ray{origin, 0.7 * (aim - origin), 0.0, kInf};
        const auto [t_near, t_far] = sphere_roots(ray.origin, ray.direction, centre, kRadius);
        const std::optional<SurfaceHit> s = scene.intersect(ray);
        ASSERT_TRUE(s.has_value()) << n;
        EXPECT_EQ(s->primitive, 0u);
        EXPECT_EQ(s->geometry, 0u);
        // Double precision, distances ~4 m: 1e-12 relative is rounding with margin.
        EXPECT_NEAR(s->t, t_near, 1e-12 * t_near) << n;
        // On the sphere: rounding of ~4 m coordinates, 1e-12 relative (metres).
        EXPECT_NEAR((s->position - centre).norm(), kRadius, 1e-12 * 4.0) << n;
        // Outward normal, which faces the outside origin.
        EXPECT_NEAR((s->geometric_normal - (s->position - centre) / kRadius).norm(), 0.0, 1e-12);
        EXPECT_LT(s->geometric_normal.dot(ray.direction), 0.0);
        EXPECT_GT(t_far - t_near, 0.1) << "not grazing";
    }
}

TEST(RayTracer, SphereFromInsideHitsTheFarSideFacingInward) {
    const Vec3d centre(0.3, -0.2, 4.0);
    constexpr double kRadius = 1.25;
    const Scene scene(single({make_sphere(centre, kRadius)}));
    const Vec3d origin = centre + Vec3d(0.2, -0.4, 0.3);  // inside
    RandomSequence rng(8, 0, 0, RngPurpose::kPixelSamples, 0, 0);
    for (int n = 0; n < 100; ++n) {
        const Vec3d d(rng.normal(), rng.normal(), rng.normal());
        const Ray ray{origin, d, 0.0, kInf};
        const auto [t_near, t_far] = sphere_roots(ray.origin, ray.direction, centre, kRadius);
        ASSERT_LT(t_near, 0.0);
        const std::optional<SurfaceHit> s = scene.intersect(ray);
        ASSERT_TRUE(s.has_value()) << n;
        EXPECT_NEAR(s->t, t_far, 1e-12 * t_far) << n;  // rounding only, as above
        // On the sphere: rounding of ~4 m coordinates, 1e-12 relative (metres).
        EXPECT_NEAR((s->position - centre).norm(), kRadius, 1e-12 * 4.0) << n;
        // Two-sided: the reported side faces the origin, i.e. inward.
        EXPECT_NEAR((s->geometric_normal + (s->position - centre) / kRadius).norm(), 0.0, 1e-12);
        EXPECT_LT(s->geometric_normal.dot(ray.direction), 0.0);
    }
}

TEST(RayTracer, SphereWithTMinPastTheNearSideHitsTheFarSide) {
    const Vec3d centre(0.0, 0.0, 5.0);
    const Scene scene(single({make_sphere(centre, 1.0)}));
    const Ray from_outside{Vec3d(0.1, 0.2, 0.0), Vec3d(0, 0, 1), 0.0, kInf};
    const auto [t_near, t_far] =
        sphere_roots(from_outside.origin, from_outside.direction, centre, 1.0);
    Ray late = from_outside;
    late.t_min = 0.5 * (t_near + t_far);
    const std::optional<SurfaceHit> s = scene.intersect(late);
    ASSERT_TRUE(s.has_value());
    EXPECT_NEAR(s->t, t_far, 1e-12 * t_far);  // rounding only
    EXPECT_LT(s->geometric_normal.dot(late.direction), 0.0) << "inner side faces the origin";
    late.t_min = t_far + 1e-3;  // past both roots: nothing left
    EXPECT_FALSE(scene.intersect(late).has_value());
}

TEST(RayTracer, EllipsoidInstanceHitLiesOnTheEllipsoid) {
    const Vec3d centre(0.1, 0.2, -0.3);
    constexpr double kRadius = 0.7;
    const Affine3d xf = trs(Vec3d(1, -2, 6), 0.6, Vec3d(-1, 2, 0.5), Vec3d(2.0, 0.5, 1.2));
    const Scene scene(single({make_sphere(centre, kRadius)}, xf));
    const Affine3d object_from_world = xf.inverse();
    const Vec3d world_centre = xf * centre;
    RandomSequence rng(9, 0, 0, RngPurpose::kPixelSamples, 0, 0);
    int checked = 0;
    for (int n = 0; n < 200; ++n) {
        // Rays from outside (origin near the world origin) and from inside (at the centre).
        const bool inside = n % 2 == 1;
        const Vec3d origin = inside ? world_centre : Vec3d(0.2, 0.1, -0.1);
        const Vec3d dir =
            inside ? Vec3d(rng.normal(), rng.normal(), rng.normal())
                   : Vec3d(world_centre +
                           Vec3d(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5) -
                           origin);
        const Ray ray{origin, dir, 0.0, kInf};
        // The exact roots, from the ray mapped into the object frame (t is unchanged).
        const Vec3d o_obj = object_from_world * origin;
        const Vec3d d_obj = object_from_world.linear() * dir;
        const auto [t_near, t_far] = sphere_roots(o_obj, d_obj, centre, kRadius);
        if (!(t_far > 0.0)) {
            ASSERT_FALSE(scene.intersect(ray).has_value()) << n;
            continue;
        }
        if (!inside && t_far - t_near < 1e-3) continue;  // grazing: float may miss
        const std::optional<SurfaceHit> s = scene.intersect(ray);
        ASSERT_TRUE(s.has_value()) << n;
        ++checked;
        const double expected_t = t_near > 0.0 ? t_near : t_far;
        EXPECT_NEAR(s->t, expected_t, 1e-11 * expected_t) << n;  // rounding, scale ratio 4
        const Vec3d q = object_from_world * s->position;
        // Rounding of coordinates up to ~10 (object units), 1e-12 relative.
        EXPECT_NEAR((q - centre).norm(), kRadius, 1e-12 * 10.0) << "on the ellipsoid, " << n;
        // Perpendicular to two world-space tangents of the ellipsoid at the point (the
        // images of object-space tangents), and facing the origin. Rounding only.
        const Vec3d radial = (q - centre).normalized();
        const Vec3d t1 = radial.cross(Vec3d(0.3, 0.9, -0.2)).normalized();
        const Vec3d t2 = radial.cross(t1);
        const Vec3d& normal = s->geometric_normal;
        EXPECT_NEAR(normal.norm(), 1.0, 1e-12);
        EXPECT_NEAR(normal.dot((xf.linear() * t1).normalized()), 0.0, 1e-12) << n;
        EXPECT_NEAR(normal.dot((xf.linear() * t2).normalized()), 0.0, 1e-12) << n;
        EXPECT_LT(normal.dot(dir), 0.0) << n;
        // The image of the radial direction points out of the ellipsoid (its dot product
        // with the outward normal A^-T r is |r|^2 > 0): outward from outside, inward
        // from inside.
        const double outwardness = normal.dot(xf.linear() * radial);
        EXPECT_EQ(outwardness > 0.0, !inside) << n;
    }
    EXPECT_GT(checked, 150);
}

TEST(RayTracer, ShadingNormalInterpolatesVertexNormalsGeometricNormalIsTheFace) {
    // A triangle in z = 1 whose vertex normals lean in different directions; through a
    // non-uniform scale, so the interpolated normal also needs the inverse transpose.
    TriangleMesh mesh = make_mesh({{0, 0, 1}, {2, 0, 1}, {0, 2, 1}}, {{0, 1, 2}});
    const std::array<Vec3d, 3> vertex_normals = {Vec3d(0.6, 0.1, 1.0).normalized(),
                                                 Vec3d(0.2, 0.7, 1.0).normalized(),
                                                 Vec3d(0.5, -0.2, 1.0).normalized()};
    for (const Vec3d& n : vertex_normals) mesh.normals.push_back(n.cast<float>());
    const Affine3d xf = trs(Vec3d(0.5, 0.2, 3.0), 0.3, Vec3d(1, 0, 1), Vec3d(1.0, 2.5, 0.6));
    const SceneDesc desc = single({mesh}, xf);
    const Scene scene(desc);
    const std::array<Vec3d, 3> w = world_triangle(desc, 0, 0, 0);
    const Vec3d face = (w[1] - w[0]).cross(w[2] - w[0]).normalized();
    const Mat3d normal_from_object = xf.linear().inverse().transpose();
    constexpr double b1 = 0.3, b2 = 0.45;
    const Vec3d n_obj = (1.0 - b1 - b2) * mesh.normals[0].cast<double>() +
                        b1 * mesh.normals[1].cast<double>() + b2 * mesh.normals[2].cast<double>();
    const Vec3d interpolated = (normal_from_object * n_obj).normalized();
    ASSERT_GT((interpolated - face).norm(), 0.1) << "the vertex normals must differ from the face";
    const Vec3d aim = point_at(w, b1, b2);
    for (double side : {1.0, -1.0}) {
        const Ray ray = ray_through(aim + side * 0.7 * face + 0.1 * (w[2] - w[0]), aim);
        const std::optional<SurfaceHit> s = scene.intersect(ray);
        ASSERT_TRUE(s.has_value());
        const Vec3d facing = face.dot(ray.direction) < 0.0 ? face : Vec3d(-face);
        // 1e-12: rounding only (dimensionless).
        EXPECT_NEAR((s->geometric_normal - facing).norm(), 0.0, 1e-12) << side;
        const Vec3d expected = interpolated.dot(facing) > 0.0 ? interpolated : Vec3d(-interpolated);
        EXPECT_NEAR((s->shading_normal - expected).norm(), 0.0, 1e-12) << side;
    }
}

TEST(RayTracer, TexcoordsAndVertexColoursAreInterpolatedBarycentrically) {
    TriangleMesh mesh = make_mesh({{0, 0, 2}, {1, 0, 2}, {0, 1, 2}}, {{0, 1, 2}});
    mesh.texcoords[0] = {{0.0f, 0.0f}, {1.0f, 0.0f}, {0.0f, 1.0f}};
    mesh.texcoords[1] = {{0.5f, 0.25f}, {-1.0f, 2.0f}, {3.0f, 0.5f}};
    mesh.colors = {{1.0f, 0.0f, 0.0f, 1.0f}, {0.0f, 1.0f, 0.0f, 0.5f}, {0.0f, 0.0f, 1.0f, 0.0f}};
    TriangleMesh bare = make_mesh({{5, 0, 2}, {6, 0, 2}, {5, 1, 2}}, {{0, 1, 2}});
    const Scene scene(single({mesh, bare}));
    constexpr double b1 = 0.2, b2 = 0.5, b0 = 1.0 - b1 - b2;
    const std::optional<SurfaceHit> s =
        scene.intersect(ray_through(Vec3d(0.1, 0.3, 0.0), Vec3d(b1, b2, 2.0)));
    ASSERT_TRUE(s.has_value());
    // Hand-computed b0 * a0 + b1 * a1 + b2 * a2; 1e-12 is rounding of the refined
    // barycentrics (dimensionless).
    EXPECT_NEAR(s->texcoords[0].x(), 0.2, 1e-12);
    EXPECT_NEAR(s->texcoords[0].y(), 0.5, 1e-12);
    EXPECT_NEAR(s->texcoords[1].x(), b0 * 0.5 - b1 + 3.0 * b2, 1e-12);         // 1.45
    EXPECT_NEAR(s->texcoords[1].y(), b0 * 0.25 + 2.0 * b1 + 0.5 * b2, 1e-12);  // 0.725
    EXPECT_NEAR(s->vertex_color[0], 0.3, 1e-12);
    EXPECT_NEAR(s->vertex_color[1], 0.2, 1e-12);
    EXPECT_NEAR(s->vertex_color[2], 0.5, 1e-12);
    EXPECT_NEAR(s->vertex_color[3], 0.3 + 0.5 * 0.2, 1e-12);

    const std::optional<SurfaceHit> plain =
        scene.intersect(ray_through(Vec3d(5.2, 0.3, 0.0), Vec3d(5.25, 0.25, 2.0)));
    ASSERT_TRUE(plain.has_value());
    EXPECT_EQ(plain->geometry, 1u);
    for (const Vec2d& uv : plain->texcoords) EXPECT_TRUE(std::isnan(uv.x()) && std::isnan(uv.y()));
    EXPECT_EQ(plain->vertex_color, Vec4d(1, 1, 1, 1)) << "no COLOR_0 means white";
}

TEST(RayTracer, SphereTexcoordsAreSpherical) {
    const Vec3d centre(0.0, 0.0, 10.0);
    const Scene scene(single({make_sphere(centre, 2.0)}));
    struct Case {
        Vec3d direction_to_point;  // from the centre, object frame
        double u, v;
    };
    // u = 0.5 - atan2(z, x) / (2 pi), v = acos(y) / pi of the unit object-frame normal:
    // +x on the equator is (0.5, 0.5), +z (0.25, 0.5), -z (0.75, 0.5); the +y pole v = 0.
    const Case cases[] = {
        {Vec3d(1, 0, 0), 0.5, 0.5},           {Vec3d(0, 0, 1), 0.25, 0.5},
        {Vec3d(0, 0, -1), 0.75, 0.5},         {Vec3d(0, 1, 0), std::nan(""), 0.0},
        {Vec3d(0, -1, 0), std::nan(""), 1.0}, {Vec3d(1, 1, 0).normalized(), 0.5, 0.25}};
    for (const Case& c : cases) {
        const Vec3d point = centre + 2.0 * c.direction_to_point;
        const std::optional<SurfaceHit> s =
            scene.intersect(ray_through(point + 3.0 * c.direction_to_point, point));
        ASSERT_TRUE(s.has_value());
        // u: rounding only (1e-9, generous); v: acos near the poles turns the 1e-16
        // rounding of y into ~1e-8, so 1e-7 (dimensionless).
        if (!std::isnan(c.u)) {
            EXPECT_NEAR(s->texcoords[0].x(), c.u, 1e-9) << c.direction_to_point.transpose();
        }
        EXPECT_NEAR(s->texcoords[0].y(), c.v, 1e-7) << c.direction_to_point.transpose();
        EXPECT_EQ(s->texcoords[0], s->texcoords[1]);
    }
}

TEST(RayTracer, RaysThatMissReportNoHit) {
    // A 2 m triangle in z = 2 around the z axis, and a unit sphere at x = 5.
    const Scene scene(single({plane_z(2.0f, 1.0f), make_sphere(Vec3d(5, 0, 0), 1.0)}));
    const Ray misses[] = {
        {Vec3d(0, 0, 0), Vec3d(0, 0, -1), 0.0, kInf},    // away from both
        {Vec3d(3, 0, 0), Vec3d(0, 0, 1), 0.0, kInf},     // between them
        {Vec3d(-3, 0, 2.5), Vec3d(1, 0, 0), 0.0, kInf},  // parallel to the plane, over the sphere
        {Vec3d(5, 0, 3), Vec3d(0, 1, -0.1), 0.0, kInf},  // passes over the sphere
    };
    for (const Ray& ray : misses) {
        const RayHit hit = scene.tracer().intersect(ray);
        EXPECT_FALSE(hit.hit()) << ray.origin.transpose();
        EXPECT_EQ(hit.instance, kNoId);
        EXPECT_EQ(hit.geometry, kNoId);
        EXPECT_EQ(hit.primitive, kNoId);
        EXPECT_EQ(hit.t, kInfF);
        EXPECT_FALSE(scene.intersect(ray).has_value());
        EXPECT_FALSE(scene.occluded(ray));
    }
    // The same origins aimed at the shapes do hit, so the misses above are not vacuous.
    EXPECT_TRUE(scene.intersect(Ray{Vec3d(0, 0, 0), Vec3d(0, 0, 1), 0.0, kInf}).has_value());
    EXPECT_TRUE(scene.intersect(Ray{Vec3d(3, 0, 0), Vec3d(1, 0, 0), 0.0, kInf}).has_value());
    EXPECT_TRUE(scene.intersect(Ray{Vec3d(5, 0, 3), Vec3d(0, 0, -1), 0.0, kInf}).has_value());
}

TEST(RayTracer, TMinAndTMaxBoundTheHit) {
    const Scene scene(single({plane_z(2.0f), plane_z(5.0f)}));
    const auto t_of = [&](double t_min, double t_max) {
        const RayHit hit =
            scene.tracer().intersect(Ray{Vec3d(0, 0, 0), Vec3d(0, 0, 1), t_min, t_max});
        return hit.hit() ? static_cast<double>(hit.t) : kInf;
    };
    EXPECT_EQ(t_of(0.0, kInf), 2.0);
    EXPECT_EQ(t_of(0.0, 1.9), kInf) << "t_max before the first plane";
    EXPECT_EQ(t_of(0.0, 3.0), 2.0);
    EXPECT_EQ(t_of(2.1, kInf), 5.0) << "t_min past the first plane";
    EXPECT_EQ(t_of(2.1, 4.9), kInf) << "between the planes";
    EXPECT_EQ(t_of(5.1, kInf), kInf) << "past both";
    // Scene::intersect and the geometry ids follow.
    const std::optional<SurfaceHit> far =
        scene.intersect(Ray{Vec3d(0, 0, 0), Vec3d(0, 0, 1), 3.0, kInf});
    ASSERT_TRUE(far.has_value());
    EXPECT_EQ(far->geometry, 1u);
    EXPECT_NEAR(far->t, 5.0, 1e-12 * 5.0);  // double rounding only
}

TEST(RayTracer, OccludedIsTrueOnlyForABlockerWithinTheSegment) {
    const Scene scene(single({plane_z(2.0f)}));
    const Vec3d o(0.1, 0.2, 0.0);
    EXPECT_TRUE(scene.occluded(Ray{o, Vec3d(0, 0, 1), 0.0, kInf}));
    EXPECT_TRUE(scene.occluded(Ray{o, Vec3d(0.1, 0, 1), 0.0, 3.0}));
    EXPECT_TRUE(scene.tracer().occluded(Ray{o, Vec3d(0, 0, 0.5), 0.0, 4.5})) << "t in units of |d|";
    EXPECT_FALSE(scene.occluded(Ray{o, Vec3d(0, 0, 1), 0.0, 1.5})) << "t_max short of the blocker";
    EXPECT_FALSE(scene.occluded(Ray{o, Vec3d(0, 0, 0.5), 0.0, 3.5})) << "t_max short, |d| = 0.5";
    EXPECT_FALSE(scene.occluded(Ray{o, Vec3d(0, 0, 1), 2.5, kInf})) << "t_min past the blocker";
    EXPECT_FALSE(scene.occluded(Ray{o, Vec3d(0, 0, -1), 0.0, kInf})) << "pointing away";
}

// Rays from random origins in a box around InstancedScene: three in four aimed at a
// random point of a random geometry of instance n mod 3 (mostly hits, on every instance
// and geometry type), the rest in random directions (mostly misses).
std::vector<Ray> random_rays(const SceneDesc& desc, std::size_t count) {
    std::vector<Ray> rays;
    for (std::uint32_t n = 0; n < count; ++n) {
        RandomSequence rng(42, 0, 0, RngPurpose::kPixelSamples, n, 0);
        const Vec3d origin(-14.0 + 40.0 * rng.uniform(), -6.0 + 12.0 * rng.uniform(),
                           -6.0 + 12.0 * rng.uniform());
        Vec3d direction(rng.normal(), rng.normal(), rng.normal());
        if (n % 4 != 3 && !desc.instances.empty()) {
            const std::uint32_t k = n % desc.instances.size();
            const Prototype& prototype = desc.prototypes[desc.instances[k].prototype];
            const auto g = static_cast<std::uint32_t>(rng.uniform() * prototype.geometries.size());
            Vec3d aim;
            if (const auto* mesh = std::get_if<TriangleMesh>(&prototype.geometries[g])) {
                const auto p = static_cast<std::uint32_t>(rng.uniform() * mesh->triangles.size());
                const double b1 = rng.uniform(), b2 = rng.uniform() * (1.0 - b1);
                aim = point_at(world_triangle(desc, k, g, p), b1, b2);
            } else {
                const Sphere& sphere = std::get<Sphere>(prototype.geometries[g]);
                aim = desc.instances[k].world_from_object *
                      (sphere.center +
                       0.5 * sphere.radius * Vec3d(rng.normal(), rng.normal(), rng.normal()));
            }
            direction = aim - origin;
        }
        rays.push_back(Ray{origin, direction, 0.0, kInf});
    }
    return rays;
}

TEST(RayTracer, BatchIntersectEqualsOneByOne) {
    const InstancedScene s;
    const Scene scene(s.desc);
    // 1000 = 15 full batches of 64 and a partial one.
    const std::vector<Ray> rays = random_rays(s.desc, 1000);
    std::vector<RayHit> single_hits;
    for (const Ray& ray : rays) single_hits.push_back(scene.tracer().intersect(ray));
    std::array<int, 3> hits_per_instance{};
    int sphere_hits = 0;
    for (const RayHit& h : single_hits) {
        if (!h.hit()) continue;
        ++hits_per_instance[h.instance];
        if (h.instance == 1 && h.geometry == 0) ++sphere_hits;
    }
    const int hit_count = hits_per_instance[0] + hits_per_instance[1] + hits_per_instance[2];
    // A meaningful mix: every instance and the sphere hit many times, and many misses.
    for (int count : hits_per_instance) EXPECT_GT(count, 150);
    EXPECT_GT(sphere_hits, 20);
    EXPECT_GT(1000 - hit_count, 200);
    for (bool coherent : {true, false}) {
        SCOPED_TRACE(coherent ? "coherent" : "incoherent");
        std::vector<RayHit> batch(rays.size());
        scene.tracer().intersect(rays, batch, coherent);
        for (std::size_t i = 0; i < rays.size(); ++i) {
            const RayHit& a = batch[i];
            const RayHit& b = single_hits[i];
            // The same primitive, bit for bit.
            ASSERT_EQ(a.instance, b.instance) << "ray " << i;
            ASSERT_EQ(a.geometry, b.geometry) << "ray " << i;
            ASSERT_EQ(a.primitive, b.primitive) << "ray " << i;
            if (!a.hit()) continue;
            // Embree's packet and single-ray kernels may round differently (FMA, order
            // of the instance transform), so the float values agree to a few float ulps:
            // 1e-6 relative for t, 1e-5 absolute for the barycentrics of a ~1-10 m ray.
            EXPECT_NEAR(a.t, b.t, 1e-6 * b.t) << "ray " << i;
            EXPECT_NEAR(a.b1, b.b1, 1e-5) << "ray " << i;
            EXPECT_NEAR(a.b2, b.b2, 1e-5) << "ray " << i;
            // The double-precision completion does not depend on those float
            // differences: it is recomputed from the exact primitive, bit for bit.
            const SurfaceHit sa = scene.surface(rays[i], a);
            const SurfaceHit sb = scene.surface(rays[i], b);
            EXPECT_EQ(sa.t, sb.t) << "ray " << i;
            EXPECT_EQ(sa.position, sb.position) << "ray " << i;
            EXPECT_EQ(sa.geometric_normal, sb.geometric_normal) << "ray " << i;
            EXPECT_EQ(sa.barycentric, sb.barycentric) << "ray " << i;
        }
    }
}

TEST(RayTracer, EmptySceneMissesEverything) {
    const Scene scene{SceneDesc{}};
    const std::vector<Ray> rays = random_rays(InstancedScene().desc, 100);
    for (const Ray& ray : rays) {
        EXPECT_FALSE(scene.tracer().intersect(ray).hit());
        EXPECT_FALSE(scene.intersect(ray).has_value());
        EXPECT_FALSE(scene.occluded(ray));
    }
    std::vector<RayHit> hits(rays.size());
    scene.tracer().intersect(rays, hits, true);
    for (const RayHit& hit : hits) EXPECT_FALSE(hit.hit());
    // A standalone tracer of an empty description, too.
    const RayTracer tracer{SceneDesc{}};
    EXPECT_FALSE(tracer.intersect(rays[0]).hit());
}

TEST(RayTracer, PrototypeWithZeroTrianglesIsSkippedAndKeepsGeometryIds) {
    SceneDesc desc;
    desc.materials.push_back(Material{});
    TriangleMesh empty;
    TriangleMesh vertices_only;  // positions but no triangles
    vertices_only.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    const std::uint32_t hollow = add_prototype(desc, {empty});
    const std::uint32_t mixed = add_prototype(desc, {empty, vertices_only, plane_z(3.0f)});
    add_instance(desc, hollow);
    add_instance(desc, mixed);
    const Scene scene(desc);
    const Ray ray{Vec3d(0.2, 0.1, 0.0), Vec3d(0, 0, 1), 0.0, kInf};
    const RayHit hit = scene.tracer().intersect(ray);
    ASSERT_TRUE(hit.hit());
    EXPECT_EQ(hit.instance, 1u);
    ASSERT_EQ(hit.geometry, 2u) << "the index into the prototype's geometries, empty ones count";
    EXPECT_NEAR(scene.surface(ray, hit).t, 3.0, 1e-12 * 3.0);  // double rounding only
    EXPECT_FALSE(
        scene.tracer().intersect(Ray{Vec3d(0.2, 0.1, 4.0), Vec3d(0, 0, 1), 0.0, kInf}).hit());
}

// A 4x2 texture whose red channel is i + 10 j at texel (i, j) (column i, row j from the
// top), green 100 + that, blue constant and alpha the row.
Texture ramp_texture() {
    Texture t;
    t.name = "ramp";
    t.width = 4;
    t.height = 2;
    for (int j = 0; j < t.height; ++j) {
        for (int i = 0; i < t.width; ++i) {
            const float r = static_cast<float>(i + 10 * j);
            t.texels.push_back(Vec4f(r, 100.0f + r, 7.0f, static_cast<float>(j)));
        }
    }
    return t;
}

TextureRef wrap(Wrap s, Wrap t) {
    TextureRef ref;
    ref.texture = 0;
    ref.wrap_s = s;
    ref.wrap_t = t;
    return ref;
}

// Red channel of the ramp at uv; all values below are exact in binary to ~1e-15.
double red(const TextureRef& ref, double u, double v) {
    return sample_texture(ramp_texture(), ref, Vec2d(u, v)).x();
}

// Tolerance for bilinear weights computed in double from uv: 1e-12 (dimensionless).
constexpr double kTexelTol = 1e-12;

TEST(SampleTexture, TexelCentresReturnTheTexels) {
    const TextureRef ref = wrap(Wrap::kRepeat, Wrap::kRepeat);
    const Texture texture = ramp_texture();
    for (int j = 0; j < 2; ++j) {
        for (int i = 0; i < 4; ++i) {
            const Vec4d s = sample_texture(texture, ref, Vec2d((i + 0.5) / 4.0, (j + 0.5) / 2.0));
            EXPECT_NEAR((s - texture.texels[j * 4 + i].cast<double>()).norm(), 0.0, kTexelTol)
                << i << "," << j;
        }
    }
}

TEST(SampleTexture, BetweenTexelCentresIsBilinear) {
    const TextureRef ref = wrap(Wrap::kClampToEdge, Wrap::kClampToEdge);
    // u = 0.25 is the edge between columns 0 and 1 (x = 0.5): halfway, red 0.5.
    EXPECT_NEAR(red(ref, 0.25, 0.25), 0.5, kTexelTol);
    // v = 0.5 is the edge between the rows: halfway between 0 and 10.
    EXPECT_NEAR(red(ref, 0.125, 0.5), 5.0, kTexelTol);
    // x = 4 * 0.3 - 0.5 = 0.7, y = 2 * 0.6 - 0.5 = 0.7: 0.7 + 10 * 0.7.
    EXPECT_NEAR(red(ref, 0.3, 0.6), 7.7, kTexelTol);
    const Vec4d s = sample_texture(ramp_texture(), ref, Vec2d(0.3, 0.6));
    EXPECT_NEAR(s.y(), 107.7, kTexelTol);
    EXPECT_NEAR(s.z(), 7.0, kTexelTol);
    EXPECT_NEAR(s.w(), 0.7, kTexelTol);
}

TEST(SampleTexture, RepeatWrapsAround) {
    const TextureRef ref = wrap(Wrap::kRepeat, Wrap::kRepeat);
    // The corner (0, 0) is halfway between texels 0 and 3 across and rows 0 and 1
    // down: (0 + 3 + 10 + 13) / 4.
    EXPECT_NEAR(red(ref, 0.0, 0.0), 6.5, kTexelTol);
    // u = 1.3: x = 4.7 -> columns 4 = 0 and 5 = 1, weights 0.3 / 0.7; row 0.
    EXPECT_NEAR(red(ref, 1.3, 0.25), 0.7, kTexelTol);
    // u = -0.3: x = -1.7 -> columns -2 = 2 and -1 = 3, weights 0.7 / 0.3.
    EXPECT_NEAR(red(ref, -0.3, 0.25), 2.3, kTexelTol);
    // v = 2.25 is the same as v = 0.25 (row 0); v = -0.75 likewise.
    EXPECT_NEAR(red(ref, 0.375, 2.25), 1.0, kTexelTol);
    EXPECT_NEAR(red(ref, 0.375, -0.75), 1.0, kTexelTol);
}

TEST(SampleTexture, ClampToEdgeHoldsTheEdgeTexels) {
    const TextureRef ref = wrap(Wrap::kClampToEdge, Wrap::kClampToEdge);
    EXPECT_NEAR(red(ref, 0.0, 0.0), 0.0, kTexelTol);
    EXPECT_NEAR(red(ref, 1.3, 0.25), 3.0, kTexelTol);
    EXPECT_NEAR(red(ref, -0.3, 0.25), 0.0, kTexelTol);
    EXPECT_NEAR(red(ref, 1.0, 1.0), 13.0, kTexelTol);
    EXPECT_NEAR(red(ref, 0.375, 5.0), 11.0, kTexelTol);  // x = 1: column 1, bottom row
}

TEST(SampleTexture, MirroredRepeatReflectsEveryOtherPeriod) {
    const TextureRef ref = wrap(Wrap::kMirroredRepeat, Wrap::kMirroredRepeat);
    // Column -1 mirrors to 0, row -1 to 0: the corner is texel (0, 0).
    EXPECT_NEAR(red(ref, 0.0, 0.0), 0.0, kTexelTol);
    // u = 1.3: columns 4 -> 3 and 5 -> 2, weights 0.3 / 0.7: 0.9 + 1.4.
    EXPECT_NEAR(red(ref, 1.3, 0.25), 2.3, kTexelTol);
    // u = -0.3: columns -2 -> 1 and -1 -> 0, weights 0.7 / 0.3.
    EXPECT_NEAR(red(ref, -0.3, 0.25), 0.7, kTexelTol);
    // u = 2.3 is a whole mirrored period (2 widths) on: same as 0.3 (x = 0.7).
    EXPECT_NEAR(red(ref, 2.3, 0.25), 0.7, kTexelTol);
    // v = 1.25: y = 2 -> row 2 mirrors to 1; v = 1.75: row 3 -> 0.
    EXPECT_NEAR(red(ref, 0.125, 1.25), 10.0, kTexelTol);
    EXPECT_NEAR(red(ref, 0.125, 1.75), 0.0, kTexelTol);
}

TEST(SampleTexture, WrapModesApplyPerAxis) {
    // Repeat across, clamp down: u = 1.3 repeats, v = 3 clamps to the bottom row.
    EXPECT_NEAR(red(wrap(Wrap::kRepeat, Wrap::kClampToEdge), 1.3, 3.0), 10.7, kTexelTol);
    // Clamp across, mirror down: v = 1.25 mirrors to row 1, u = -1 clamps to column 0.
    EXPECT_NEAR(red(wrap(Wrap::kClampToEdge, Wrap::kMirroredRepeat), -1.0, 1.25), 10.0, kTexelTol);
}

TEST(SampleTexture, MissingTexcoordsGiveWhite) {
    const Vec4d s = sample_texture(ramp_texture(), wrap(Wrap::kRepeat, Wrap::kRepeat),
                                   Vec2d(std::nan(""), std::nan("")));
    EXPECT_EQ(s, Vec4d::Ones());
}

// A unit square at z = 1 (two triangles) with TEXCOORD_0 = (x, y), TEXCOORD_1 = (1 - x, y)
// and one vertex colour everywhere.
TriangleMesh textured_square(const Vec4f& color, std::uint32_t material) {
    TriangleMesh mesh =
        make_mesh({{0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}}, {{0, 1, 2}, {0, 2, 3}}, material);
    mesh.texcoords[0] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    mesh.texcoords[1] = {{1, 0}, {0, 0}, {0, 1}, {1, 1}};
    mesh.colors.assign(4, color);
    return mesh;
}

TEST(Scene, MaterialAtCombinesFactorTextureAndVertexColour) {
    SceneDesc desc;
    Texture base;  // 2x2, texel (0, 0) top-left
    base.width = base.height = 2;
    base.texels = {{0.5f, 0.25f, 1.0f, 0.5f},
                   {1.0f, 1.0f, 1.0f, 1.0f},
                   {0.0f, 0.0f, 0.0f, 0.0f},
                   {0.75f, 0.75f, 0.75f, 0.75f}};
    Texture mr;  // metallic-roughness: R unused (occlusion), G roughness, B metallic
    mr.width = mr.height = 2;
    mr.texels = {{0.9f, 0.6f, 0.25f, 1.0f},
                 {0.1f, 0.2f, 0.8f, 1.0f},
                 {0.3f, 0.4f, 0.5f, 1.0f},
                 {0.7f, 0.9f, 1.0f, 1.0f}};
    desc.textures = {base, mr};
    Material m;
    m.base_color = {0.8, 0.5, 0.25, 0.9};
    m.base_color_texture.texture = 0;  // TEXCOORD_0
    m.metallic = 0.8;
    m.roughness = 0.5;
    m.metallic_roughness_texture.texture = 1;
    m.metallic_roughness_texture.texcoord = 1;
    Material untextured = m;
    untextured.base_color_texture = TextureRef{};
    untextured.metallic_roughness_texture = TextureRef{};
    desc.materials = {untextured, m};
    const Vec4f vertex_color(0.5f, 1.0f, 0.25f, 1.0f);
    add_instance(desc, add_prototype(desc, {textured_square(vertex_color, 1)}));
    add_instance(desc, add_prototype(desc, {textured_square(vertex_color, 0)}),
                 translation(Vec3d(5, 0, 0)));
    const Scene scene(desc);

    // uv0 = (0.25, 0.25) is the centre of base texel (0, 0); uv1 = (0.75, 0.25) the
    // centre of metallic-roughness texel (1, 0).
    const std::optional<SurfaceHit> s =
        scene.intersect(ray_through(Vec3d(0.3, 0.2, 0.0), Vec3d(0.25, 0.25, 1.0)));
    ASSERT_TRUE(s.has_value());
    const SurfaceMaterial sm = scene.material_at(*s);
    // factor x texel (0, 0) x vertex colour, per channel; 1e-9 absorbs float texels
    // (exact here) and the 1e-16 rounding of the bilinear weights at the texel centre.
    EXPECT_NEAR(sm.bsdf.base_color[0], 0.8 * 0.5 * 0.5, 1e-9);
    EXPECT_NEAR(sm.bsdf.base_color[1], 0.5 * 0.25 * 1.0, 1e-9);
    EXPECT_NEAR(sm.bsdf.base_color[2], 0.25 * 1.0 * 0.25, 1e-9);
    EXPECT_NEAR(sm.alpha, 0.9 * 0.5 * 1.0, 1e-9);
    // NIR reflectance defaults to the luminance of the visible base colour.
    EXPECT_NEAR(sm.bsdf.base_color[3], luminance(sm.bsdf.base_color), 1e-12);
    // Roughness factor x G, metallic factor x B of texel (1, 0) through TEXCOORD_1.
    EXPECT_NEAR(sm.bsdf.roughness, 0.5 * 0.2, 1e-7);  // float texel 0.2: 1e-8 off, so 1e-7
    EXPECT_NEAR(sm.bsdf.metallic, 0.8 * 0.8, 1e-7);

    const std::optional<SurfaceHit> plain =
        scene.intersect(ray_through(Vec3d(5.3, 0.2, 0.0), Vec3d(5.25, 0.25, 1.0)));
    ASSERT_TRUE(plain.has_value());
    const SurfaceMaterial pm = scene.material_at(*plain);
    EXPECT_NEAR((pm.bsdf.base_color.head<3>() - Eigen::Array3d(0.8 * 0.5, 0.5, 0.25 * 0.25))
                    .matrix()
                    .norm(),
                0.0, 1e-9);
    EXPECT_NEAR(pm.alpha, 0.9, 1e-9);
    EXPECT_EQ(pm.bsdf.roughness, 0.5);
    EXPECT_EQ(pm.bsdf.metallic, 0.8);
}

}  // namespace
}  // namespace depthsim::sim
