#include "sim/direct_light.h"

#include "sim/bsdf.h"
#include "sim/emitters.h"
#include "sim/error.h"
#include "sim/sampling.h"
#include "sim/scene.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>

namespace depthsim::sim {

namespace {

constexpr std::size_t kLanes = RayTracer::kPacketSize;

// As sim/path_tracer.cpp: new rays start this far (relative to the point's magnitude, at
// least 1e-5 m) off the surface, above float self-intersection error in Embree.
double ray_offset(const Vec3d& p) { return 1e-5 * std::max(1.0, p.cwiseAbs().maxCoeff()); }

// A lane's first vertex: the hit and its BSDF, where light is gathered (not for a miss, a
// black or a delta surface: trace_path's next-event estimation skips those).
struct Vertex {
    SurfaceHit hit;
    std::optional<Bsdf> bsdf;
    Vec3d wo{0.0, 0.0, 1.0};
    Vec3d origin{0.0, 0.0, 0.0};  // of shadow rays
    double length_m = 0.0;        // camera -> hit
};

// A light sample waiting for its shadow ray: what the contribution needs of it. No default
// member values, so that a packet's array of them is not cleared on every call.
struct Pending {
    Vec3d wi;
    double distance;
    Spectrum radiance;
    double pdf;
    bool delta;
    std::int64_t emitter_pixel;
    Vec2d emitter_uv;
    Spectrum f;
    double bsdf_pdf;
};

// The first vertices of the packet's camera rays (one rtcIntersect16).
void first_vertices(const Scene& scene, std::span<const DirectLightRay> rays,
                    std::array<std::optional<Vertex>, kLanes>& vertices, PathStats& stats,
                    PacketObserver* observer) {
    const std::size_t n = rays.size();
    std::array<Ray, kLanes> camera;
    std::array<std::uint8_t, kLanes> active{};
    std::array<RayHit, kLanes> hits;
    for (std::size_t k = 0; k < n; ++k) {
        camera[k] = rays[k].ray;
        active[k] = 1;
    }
    scene.tracer().intersect_packet(std::span(camera).first(n), std::span(active).first(n),
                                    std::span(hits).first(n), true);
    if (observer != nullptr) {
        observer->traced(false, std::span(camera).first(n), std::span(active).first(n));
    }
    stats.rays += n;
    for (std::size_t k = 0; k < n; ++k) {
        vertices[k].reset();
        if (!hits[k].hit()) continue;
        const Ray& ray = camera[k];
        Vertex& v = vertices[k].emplace();
        v.hit = scene.surface(ray, hits[k]);
        const SurfaceMaterial material = scene.material_at(v.hit);
        v.bsdf.emplace(material.bsdf, v.hit.shading_normal, v.hit.geometric_normal);
        if (v.bsdf->is_black() || v.bsdf->is_delta()) {
            vertices[k].reset();
            continue;
        }
        v.length_m = v.hit.t * ray.direction.norm();
        v.wo = -ray.direction;
        v.origin = v.hit.position + ray_offset(v.hit.position) * v.hit.geometric_normal;
    }
}

// Strategy `s` of `emitters` (numbers at u[3 * number_index]) for every lane: the light
// samples, one rtcOccluded16 for their shadow rays, and the unblocked contributions, exactly
// as trace_path's sample_lights computes and reports them.
void gather_strategy(const Scene& scene, const Emitters& emitters, bool sensor_owned, int s,
                     std::size_t number_index, std::span<const DirectLightRay> rays,
                     const std::array<std::optional<Vertex>, kLanes>& vertices, PathStats& stats,
                     PacketObserver* observer) {
    const std::size_t n = rays.size();
    std::array<Ray, kLanes> shadow;
    std::array<std::uint8_t, kLanes> active{}, blocked{};
    std::array<Pending, kLanes> pending;
    std::size_t count = 0;
    for (std::size_t k = 0; k < n; ++k) {
        if (!vertices[k]) continue;
        const Vertex& v = *vertices[k];
        double u[3] = {0.0, 0.0, 0.0};
        if (!rays[k].light_numbers.empty()) {
            for (int d = 0; d < 3; ++d) u[d] = rays[k].light_numbers[3 * number_index + d];
        }
        const auto light =
            emitters.sample(s, v.hit.position, v.hit.shading_normal, u[0], u[1], u[2]);
        if (!light || light->wi.dot(v.hit.geometric_normal) <= 0.0) continue;
        Pending& p = pending[k];
        // As trace_path: a delta light needs no BSDF density.
        p.bsdf_pdf = 0.0;
        p.f = light->delta ? v.bsdf->eval(v.wo, light->wi)
                           : v.bsdf->eval(v.wo, light->wi, p.bsdf_pdf);
        if (p.f.maxCoeff() <= 0.0) continue;
        const double t_max = std::isfinite(light->distance)
                                 ? light->distance - 2.0 * ray_offset(v.hit.position)
                                 : kInf;
        if (t_max <= 0.0) continue;
        p.wi = light->wi;
        p.distance = light->distance;
        p.radiance = light->radiance;
        p.pdf = light->pdf;
        p.delta = light->delta;
        p.emitter_pixel = light->emitter_pixel;
        p.emitter_uv = light->emitter_uv;
        shadow[k] = Ray{v.origin, light->wi, 0.0, t_max, v.hit.time_s};
        active[k] = 1;
        ++count;
    }
    if (count == 0) return;
    scene.tracer().occluded_packet(std::span(shadow).first(n), std::span(active).first(n),
                                   std::span(blocked).first(n));
    if (observer != nullptr) {
        observer->traced(true, std::span(shadow).first(n), std::span(active).first(n));
    }
    stats.shadow_rays += count;
    const int source = sensor_owned ? sensor_source(s) : emitters.strategy_source(s);
    for (std::size_t k = 0; k < n; ++k) {
        if (!active[k] || blocked[k]) continue;
        const Vertex& v = *vertices[k];
        const Pending& p = pending[k];
        const double weight = p.delta ? 1.0 : power_heuristic(p.pdf, p.bsdf_pdf);
        const Spectrum contribution = Spectrum::Ones() * p.f * p.radiance *
                                      (std::fabs(v.hit.shading_normal.dot(p.wi)) * weight / p.pdf);
        if (rays[k].recorder == nullptr || !(contribution.maxCoeff() > 0.0)) continue;
        const double length_m = v.length_m + p.distance;
        if (p.emitter_pixel >= 0) {
            rays[k].recorder->record_projected(contribution, length_m, 1, source, p.emitter_pixel,
                                               p.emitter_uv);
        } else {
            rays[k].recorder->record(contribution, length_m, 1, source);
        }
    }
}

}  // namespace

bool direct_light_only(const Scene& scene, const PathTracerSettings& settings) {
    return settings.max_bounces == 1 && !scene.emitters().has_hittable_emission();
}

std::size_t light_number_count(const Emitters& scene_emitters, const Emitters* sensor_emitters) {
    const int strategies = scene_emitters.strategy_count() +
                           (sensor_emitters != nullptr ? sensor_emitters->strategy_count() : 0);
    return 3 * static_cast<std::size_t>(strategies);
}

bool light_sampling_draws(const Emitters& scene_emitters, const Emitters* sensor_emitters) {
    for (const Emitters* e : {&scene_emitters, sensor_emitters}) {
        if (e == nullptr) continue;
        for (int s = 0; s < e->strategy_count(); ++s) {
            if (e->sample_dimensions(s) > 0) return true;
        }
    }
    return false;
}

void draw_light_numbers(const Emitters& scene_emitters, const Emitters* sensor_emitters,
                        SampleSequence& sequence, std::span<double> u) {
    DS_CHECK(u.size() == light_number_count(scene_emitters, sensor_emitters), "{} numbers",
             u.size());
    // The first bounce's dimensions, laid out as trace_path lays them out.
    sequence.skip_to(sample_dim::kPath);
    std::size_t index = 0;
    for (const Emitters* e : {&scene_emitters, sensor_emitters}) {
        if (e == nullptr) continue;
        for (int s = 0; s < e->strategy_count(); ++s, ++index) {
            const std::array<double, 3> numbers = draw_strategy_numbers(*e, s, sequence);
            std::copy(numbers.begin(), numbers.end(), u.begin() + 3 * index);
        }
    }
}

void trace_direct_packet(const Scene& scene, std::span<const DirectLightRay> rays,
                         const Emitters* sensor_emitters, PathStats& stats,
                         PacketObserver* observer) {
    DS_CHECK(rays.size() <= kLanes, "{} rays in a packet", rays.size());
    if (rays.empty()) return;
    std::array<std::optional<Vertex>, kLanes> vertices;
    first_vertices(scene, rays, vertices, stats, observer);
    const Emitters& emitters = scene.emitters();
    std::size_t index = 0;
    for (int s = 0; s < emitters.strategy_count(); ++s, ++index) {
        gather_strategy(scene, emitters, false, s, index, rays, vertices, stats, observer);
    }
    if (sensor_emitters != nullptr) {
        for (int s = 0; s < sensor_emitters->strategy_count(); ++s, ++index) {
            gather_strategy(scene, *sensor_emitters, true, s, index, rays, vertices, stats,
                            observer);
        }
    }
}

}  // namespace depthsim::sim
