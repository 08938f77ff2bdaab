#include "sim/scene.h"

#include "sim/error.h"
#include "sim/texture.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace depthsim::sim {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Every instance's transform at scene time `time_s`.
std::vector<Affine3d> placements_at(const SceneDesc& desc, double time_s) {
    std::vector<Affine3d> out;
    out.reserve(desc.instances.size());
    for (const Instance& instance : desc.instances) {
        out.push_back(instance.world_from_object_at(time_s));
    }
    return out;
}

void validate(const SceneDesc& desc) {
    for (std::size_t i = 0; i < desc.instances.size(); ++i) {
        DS_CHECK(desc.instances[i].prototype < desc.prototypes.size(), "instance {}", i);
    }
    const auto check_texture = [&](const TextureRef& ref) {
        DS_CHECK(ref.texture < static_cast<int>(desc.textures.size()), "texture {}", ref.texture);
        DS_CHECK(ref.texcoord == 0 || ref.texcoord == 1, "texcoord {}", ref.texcoord);
    };
    for (const Material& m : desc.materials) {
        check_texture(m.base_color_texture);
        check_texture(m.metallic_roughness_texture);
        check_texture(m.normal_texture);
        check_texture(m.emissive_texture);
    }
    for (const Texture& t : desc.textures) {
        DS_CHECK(t.texels.size() == static_cast<std::size_t>(t.width) * t.height, "texture '{}'",
                 t.name);
    }
    for (const Prototype& p : desc.prototypes) {
        for (const Geometry& g : p.geometries) {
            if (const auto* mesh = std::get_if<TriangleMesh>(&g)) {
                DS_CHECK(mesh->material < desc.materials.size(), "prototype '{}'", p.name);
                const std::size_t n = mesh->positions.size();
                for (const auto& tri : mesh->triangles) {
                    DS_CHECK(tri[0] < n && tri[1] < n && tri[2] < n, "prototype '{}'", p.name);
                }
                DS_CHECK(mesh->normals.empty() || mesh->normals.size() == n, "'{}'", p.name);
                DS_CHECK(mesh->colors.empty() || mesh->colors.size() == n, "'{}'", p.name);
                for (const auto& uv : mesh->texcoords) {
                    DS_CHECK(uv.empty() || uv.size() == n, "'{}'", p.name);
                }
            } else {
                DS_CHECK(std::get<Sphere>(g).material < desc.materials.size(), "'{}'", p.name);
            }
        }
    }
}

Vec3d face_toward(const Vec3d& n, const Vec3d& direction) {
    return n.dot(direction) > 0.0 ? Vec3d(-n) : n;
}

// The ray parameter and barycentrics of a triangle hit.
struct TriangleSolution {
    double t;
    double b1;
    double b2;
};

// Möller–Trumbore in double precision for the ray o + t d and the triangle (p0,
// p0 + e1, p0 + e2), all in one frame; Embree's float answer where the double one
// is ill-conditioned or off the triangle Embree reported.
inline TriangleSolution refine_triangle(const Vec3d& o, const Vec3d& d, const Vec3d& p0,
                                        const Vec3d& e1, const Vec3d& e2, const RayHit& hit) {
    const Vec3d pvec = d.cross(e2);
    const double det = e1.dot(pvec);
    // A ray within ~1e-9 rad of the triangle's plane gives an ill-conditioned
    // solution; keep Embree's answer there. |det| > 1e-9 |e1| |e2| |d|, squared so
    // that it costs no square root.
    const double bound = 1e-18 * e1.squaredNorm() * e2.squaredNorm() * d.squaredNorm();
    if (!(det * det > bound) || !std::isfinite(det)) return {hit.t, hit.b1, hit.b2};
    const double inv = 1.0 / det;
    const Vec3d tvec = o - p0;
    const Vec3d qvec = tvec.cross(e1);
    const double t = e2.dot(qvec) * inv;
    const double r1 = tvec.dot(pvec) * inv;
    const double r2 = d.dot(qvec) * inv;
    // The exact hit must lie on the triangle Embree reported, up to float
    // rounding at its edges (barycentric error ~1e-7; 1e-4 is generous, and
    // near an edge the plane's t is still right to second order). The test is
    // scale-free, so it holds far from the world origin too.
    constexpr double kEdge = 1e-4;
    if (r1 >= -kEdge && r2 >= -kEdge && r1 + r2 <= 1.0 + kEdge && std::isfinite(t)) {
        return {t, r1, r2};
    }
    return {hit.t, hit.b1, hit.b2};
}

}  // namespace

Scene::Scene(SceneDesc desc)
    : m_shared(std::make_shared<const SceneDesc>(std::move(desc))), m_desc(*m_shared) {
    validate(m_desc);
    for (const Prototype& prototype : m_desc.prototypes) {
        m_deforms.push_back(prototype.deforms());
        m_prototypes.push_back(&prototype);
    }
    m_moving = std::any_of(m_desc.instances.begin(), m_desc.instances.end(),
                           [&](const Instance& instance) {
                               return instance.moving() || m_deforms[instance.prototype];
                           });
    std::vector<Affine3d> placements;
    for (const Instance& instance : m_desc.instances) {
        placements.push_back(instance.world_from_object);
    }
    set_frames(placements);
    m_tracer = std::make_unique<RayTracer>(m_desc);
    m_emitters = std::make_unique<Emitters>(m_desc);
}

Scene::Scene(const Scene& base, double time_s)
    : m_shared(base.m_shared),
      m_desc(*m_shared),
      m_time_s(time_s),
      m_moving(base.m_moving),
      m_deforms(base.m_deforms) {
    const std::vector<Affine3d> placements = placements_at(m_desc, time_s);
    set_frames(placements);
    const double times[] = {time_s};
    const std::vector<PosedPrototype> posed = pose_prototypes(times);
    m_tracer = std::make_unique<RayTracer>(*base.m_tracer, m_desc, placements, posed);
    m_emitters = std::make_unique<Emitters>(m_desc, placements, m_prototypes);
}

Scene::Scene(const Scene& base, double t0, double t1, int steps)
    : m_shared(base.m_shared),
      m_desc(*m_shared),
      m_time_s(0.5 * (t0 + t1)),
      m_span(t1 - t0),
      m_moving(base.m_moving),
      m_deforms(base.m_deforms) {
    const std::vector<Affine3d> placements = placements_at(m_desc, m_time_s);
    set_frames(placements);
    std::vector<double> times;
    for (int k = 0; k < steps; ++k) times.push_back(t0 + (t1 - t0) * k / (steps - 1));
    const std::vector<PosedPrototype> posed = pose_prototypes(times);
    m_tracer = std::make_unique<RayTracer>(*base.m_tracer, m_desc, t0, t1, steps, posed);
    m_emitters = std::make_unique<Emitters>(m_desc, placements, m_prototypes);
}

std::vector<PosedPrototype> Scene::pose_prototypes(std::span<const double> times) {
    m_prototypes.clear();
    for (const Prototype& prototype : m_desc.prototypes) m_prototypes.push_back(&prototype);
    std::vector<PosedPrototype> out;
    if (times.size() > 1) m_steps.assign(m_desc.prototypes.size(), {});
    for (std::size_t i = 0; i < m_desc.prototypes.size(); ++i) {
        if (!m_deforms[i]) continue;
        const Prototype& rest = m_desc.prototypes[i];
        PosedPrototype posed{static_cast<std::uint32_t>(i), {}};
        for (double t : times) {
            m_poses.push_back(std::make_shared<const Prototype>(rest.skin->posed(rest, t)));
            posed.steps.push_back(m_poses.back().get());
        }
        if (times.size() > 1) {
            m_steps[i] = posed.steps;
            m_poses.push_back(std::make_shared<const Prototype>(rest.skin->posed(rest, m_time_s)));
            m_prototypes[i] = m_poses.back().get();
        } else {
            m_prototypes[i] = posed.steps.front();
        }
        out.push_back(std::move(posed));
    }
    return out;
}

std::unique_ptr<Scene> Scene::during(double t0, double t1) const {
    DS_CHECK(std::isfinite(t0) && std::isfinite(t1) && t1 >= t0, "[{}, {}]", t0, t1);
    if (!m_moving || !(t1 > t0)) return posed(0.5 * (t0 + t1));
    // Constant velocity is exact between two steps (linear translation, slerped rotation
    // at constant rate); keyframed motion and deformation are followed at 17 steps over the
    // interval.
    const bool uniform = std::all_of(
        m_desc.instances.begin(), m_desc.instances.end(), [&](const Instance& instance) {
            return (!instance.moving() || instance.trajectory->constant_velocity()) &&
                   !m_deforms[instance.prototype];
        });
    return std::unique_ptr<Scene>(new Scene(*this, t0, t1, uniform ? 2 : 17));
}

Scene::InstanceFrames Scene::frames_at(const Instance& instance, double time_s) const {
    const Affine3d placement = instance.world_from_object_at(time_s);
    return {placement, placement.inverse(), placement.linear().inverse().transpose()};
}

std::unique_ptr<Scene> Scene::posed(double time_s) const {
    DS_CHECK(std::isfinite(time_s), "time {}", time_s);
    return std::unique_ptr<Scene>(new Scene(*this, time_s));
}

void Scene::set_frames(std::span<const Affine3d> world_from_object) {
    m_frames.clear();
    m_frames.reserve(world_from_object.size());
    for (const Affine3d& placement : world_from_object) {
        m_frames.push_back(
            {placement, placement.inverse(), placement.linear().inverse().transpose()});
    }
}

Scene::~Scene() = default;

std::optional<SurfaceHit> Scene::intersect(const Ray& ray) const {
    const RayHit hit = m_tracer->intersect(ray);
    if (!hit.hit()) return std::nullopt;
    return surface(ray, hit);
}

SurfaceHit Scene::surface(const Ray& ray, const RayHit& hit, SurfaceDetail detail) const {
    DS_CHECK(hit.hit() && hit.instance < m_desc.instances.size(), "instance {}", hit.instance);
    const Instance& instance = m_desc.instances[hit.instance];
    const Prototype& prototype = *m_prototypes[instance.prototype];
    DS_CHECK(hit.geometry < prototype.geometries.size(), "geometry {}", hit.geometry);
    const Geometry& geometry = prototype.geometries[hit.geometry];
    // Over an exposure, a moving instance is where its trajectory puts it at the ray's time.
    std::optional<InstanceFrames> at_ray_time;
    if (m_span > 0.0 && instance.moving()) at_ray_time = frames_at(instance, ray.time_s);
    const InstanceFrames& frames = at_ray_time ? *at_ray_time : m_frames[hit.instance];
    SurfaceHit out;
    if (const auto* mesh = std::get_if<TriangleMesh>(&geometry)) {
        if (m_span > 0.0 && m_deforms[instance.prototype]) {
            // The two time steps around the ray's time, weighted as Embree weights them.
            const auto& steps = m_steps[instance.prototype];
            const double t0 = m_time_s - 0.5 * m_span;
            const double f = std::clamp((ray.time_s - t0) / m_span, 0.0, 1.0) *
                             static_cast<double>(steps.size() - 1);
            const std::size_t k = std::min(static_cast<std::size_t>(f), steps.size() - 2);
            out = triangle_surface(
                ray, hit, std::get<TriangleMesh>(steps[k]->geometries[hit.geometry]), frames,
                detail, &std::get<TriangleMesh>(steps[k + 1]->geometries[hit.geometry]),
                f - static_cast<double>(k));
        } else {
            out = triangle_surface(ray, hit, *mesh, frames, detail);
        }
    } else {
        out = sphere_surface(ray, hit, std::get<Sphere>(geometry), frames);
    }
    out.instance = hit.instance;
    out.geometry = hit.geometry;
    out.primitive = hit.primitive;
    out.time_s = ray.time_s;
    return out;
}

std::optional<Vec3d> Scene::point_on(std::uint32_t instance, std::uint32_t geometry,
                                     std::uint32_t primitive, double b1, double b2) const {
    DS_CHECK(instance < m_desc.instances.size(), "instance {}", instance);
    const Prototype& prototype = *m_prototypes[m_desc.instances[instance].prototype];
    DS_CHECK(geometry < prototype.geometries.size(), "geometry {}", geometry);
    const auto* mesh = std::get_if<TriangleMesh>(&prototype.geometries[geometry]);
    if (mesh == nullptr) return std::nullopt;
    DS_CHECK(primitive < mesh->triangles.size(), "primitive {}", primitive);
    const auto& tri = mesh->triangles[primitive];
    const Vec3d object = (1.0 - b1 - b2) * mesh->positions[tri[0]].cast<double>() +
                         b1 * mesh->positions[tri[1]].cast<double>() +
                         b2 * mesh->positions[tri[2]].cast<double>();
    return m_frames[instance].world_from_object * object;
}

// Möller–Trumbore in double precision in the object frame. An affine map keeps the
// ray parameter, so t found there is t in the world. Embree's float t is only used
// to find the triangle; the distance written to ground truth comes from here.
// Which side was hit is also decided in the object frame: with n' = M^-T n and
// d' = M d, n'.d' = n.d, so no world-space normal is needed for it.
SurfaceHit Scene::triangle_surface(const Ray& ray, const RayHit& hit, const TriangleMesh& mesh,
                                   const InstanceFrames& frames, SurfaceDetail detail,
                                   const TriangleMesh* later, double blend) const {
    const auto& tri = mesh.triangles[hit.primitive];
    const auto position = [&](std::uint32_t v) {
        const Vec3d p = mesh.positions[v].cast<double>();
        return later ? Vec3d((1.0 - blend) * p + blend * later->positions[v].cast<double>()) : p;
    };
    const auto normal = [&](std::uint32_t v) {
        const Vec3d n = mesh.normals[v].cast<double>();
        return later ? Vec3d((1.0 - blend) * n + blend * later->normals[v].cast<double>()) : n;
    };
    const Vec3d p0 = position(tri[0]);
    const Vec3d e1 = position(tri[1]) - p0;
    const Vec3d e2 = position(tri[2]) - p0;
    const Vec3d o = frames.object_from_world * ray.origin;
    const Vec3d d = frames.object_from_world.linear() * ray.direction;

    SurfaceHit out;
    const TriangleSolution solution = refine_triangle(o, d, p0, e1, e2, hit);
    const double t = solution.t;
    const double b1 = solution.b1;
    const double b2 = solution.b2;
    out.t = t;
    out.position = ray.origin + t * ray.direction;
    out.barycentric = {b1, b2};
    out.material = mesh.material;
    const double b0 = 1.0 - b1 - b2;

    // Object-frame face normal, turned toward the ray's origin; in the world, not
    // normalized (only its direction matters unless the full detail is asked for).
    Vec3d n_face = e1.cross(e2);
    if (n_face.dot(d) > 0.0) n_face = -n_face;
    const Vec3d ng_world = frames.world_normal_from_object * n_face;
    const bool full = detail == SurfaceDetail::kFull;
    if (full || mesh.normals.empty()) {
        Vec3d ng = ng_world.normalized();
        if (!ng.allFinite()) ng = -ray.direction.normalized();
        out.geometric_normal = ng;
        out.shading_normal = ng;
    }
    if (!mesh.normals.empty()) {
        const Vec3d n_obj = b0 * normal(tri[0]) + b1 * normal(tri[1]) + b2 * normal(tri[2]);
        Vec3d ns = (frames.world_normal_from_object * n_obj).normalized();
        if (!ns.allFinite()) ns = ng_world.normalized();
        // On the side of the face the ray hit (surfaces are two-sided).
        out.shading_normal = ns.dot(ng_world) < 0.0 ? Vec3d(-ns) : ns;
        if (!full) out.geometric_normal = out.shading_normal;
    }
    const int texcoord_sets = full ? 2 : 1;
    for (int k = 0; k < texcoord_sets; ++k) {
        const auto& uv = mesh.texcoords[k];
        out.texcoords[k] =
            uv.empty() ? Vec2d(kNaN, kNaN)
                       : Vec2d(b0 * uv[tri[0]].cast<double>() + b1 * uv[tri[1]].cast<double>() +
                               b2 * uv[tri[2]].cast<double>());
    }
    if (full && !mesh.colors.empty()) {
        out.vertex_color = b0 * mesh.colors[tri[0]].cast<double>() +
                           b1 * mesh.colors[tri[1]].cast<double>() +
                           b2 * mesh.colors[tri[2]].cast<double>();
    }
    return out;
}

// Analytic ray-sphere intersection in double precision in the object frame, with
// the root closest to Embree's float answer (front or back face).
SurfaceHit Scene::sphere_surface(const Ray& ray, const RayHit& hit, const Sphere& sphere,
                                 const InstanceFrames& frames) const {
    const Vec3d o = frames.object_from_world * ray.origin - sphere.center;
    const Vec3d d = frames.object_from_world.linear() * ray.direction;
    const double a = d.squaredNorm();
    const double half_b = o.dot(d);
    const double c = o.squaredNorm() - sphere.radius * sphere.radius;
    const double disc = half_b * half_b - a * c;
    double t = hit.t;
    if (disc >= 0.0 && a > 0.0) {
        // Numerically stable roots (no cancellation): q = -(half_b + sign * sqrt(disc)).
        const double q = -(half_b + std::copysign(std::sqrt(disc), half_b));
        const double r0 = q / a;
        const double r1 = q != 0.0 ? c / q : r0;
        const double nearest = std::fabs(r0 - hit.t) < std::fabs(r1 - hit.t) ? r0 : r1;
        // Embree's float answer is off by float rounding of the coordinates it
        // saw (~6e-8 of their magnitude, even 10 km from the origin); accept the
        // exact root within 100 times that.
        const double scale = std::max(
            {1.0, ray.origin.cwiseAbs().maxCoeff(),
             (frames.world_from_object * sphere.center).cwiseAbs().maxCoeff() + sphere.radius});
        const double tolerance = 1e-4 * std::fabs(hit.t) + 1e-5 * scale / ray.direction.norm();
        if (std::fabs(nearest - hit.t) <= tolerance) t = nearest;
    }
    SurfaceHit out;
    out.t = t;
    out.position = ray.origin + t * ray.direction;
    const Vec3d n_obj = (o + t * d) / sphere.radius;
    Vec3d ng = (frames.world_normal_from_object * n_obj).normalized();
    ng = face_toward(ng, ray.direction);
    out.geometric_normal = ng;
    out.shading_normal = ng;
    // Spherical texture coordinates: u around +y from +x, v = 0 at the +y pole.
    const Vec3d n = n_obj.normalized();
    const double u = 0.5 - std::atan2(n.z(), n.x()) / (2.0 * kPi);
    const double v = std::acos(std::clamp(n.y(), -1.0, 1.0)) / kPi;
    out.texcoords = {Vec2d(u, v), Vec2d(u, v)};
    out.primitive = 0;
    out.material = sphere.material;
    return out;
}

Vec3d Scene::texture_point(const SurfaceHit& hit, TextureSpace space) const {
    switch (space) {
        case TextureSpace::kWorld:
            return hit.position;
        case TextureSpace::kObject:
            if (m_span > 0.0 && m_desc.instances[hit.instance].moving()) {
                return frames_at(m_desc.instances[hit.instance], hit.time_s).object_from_world *
                       hit.position;
            }
            return m_frames[hit.instance].object_from_world * hit.position;
        case TextureSpace::kUv:
        default:
            return Vec3d(hit.texcoords[0].x(), hit.texcoords[0].y(), 0.0);
    }
}

SurfaceMaterial Scene::material_at(const SurfaceHit& hit) const {
    const Material& m = m_desc.materials[hit.material];
    const auto lookup = [&](const TextureRef& ref) {
        return sample_texture(m_desc.textures[ref.texture], ref, hit.texcoords[ref.texcoord]);
    };
    Vec4d base = m.base_color;
    double roughness = m.roughness;
    double nir_reflectance = m.nir_reflectance;
    if (m.procedural.active()) {
        const ProceduralTexture& p = m.procedural;
        const double t = procedural_value(p, texture_point(hit, p.space));
        base.head<3>() = (1.0 - t) * p.color0 + t * p.color1;
        if (p.mix_roughness) roughness = (1.0 - t) * p.roughness.x() + t * p.roughness.y();
        if (p.mix_nir)
            nir_reflectance = (1.0 - t) * p.nir_reflectance.x() + t * p.nir_reflectance.y();
    }
    base = base.cwiseProduct(hit.vertex_color);
    if (m.base_color_texture.valid()) base = base.cwiseProduct(lookup(m.base_color_texture));
    SurfaceMaterial out;
    out.bsdf.model = m.model;
    out.bsdf.base_color = make_spectrum(base.x(), base.y(), base.z(), 0.0);
    out.bsdf.base_color[kNir] =
        std::isnan(nir_reflectance) ? luminance(out.bsdf.base_color) : nir_reflectance;
    out.alpha = base.w();
    out.bsdf.metallic = m.metallic;
    out.bsdf.roughness = roughness;
    if (m.metallic_roughness_texture.valid()) {
        const Vec4d mr = lookup(m.metallic_roughness_texture);
        out.bsdf.roughness *= mr.y();
        out.bsdf.metallic *= mr.z();
    }
    out.emission = emitted_radiance(m_desc, m, hit.texcoords);
    return out;
}

}  // namespace depthsim::sim
