#include "sim/path_tracer.h"

#include "sim/bsdf.h"
#include "sim/sampling.h"
#include "sim/scene.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace depthsim::sim {

namespace {

// New rays start this far (relative to the point's magnitude, at least 1e-5 m) off
// the surface, above float self-intersection error in Embree.
double ray_offset(const Vec3d& p) { return 1e-5 * std::max(1.0, p.cwiseAbs().maxCoeff()); }

struct PathState {
    Spectrum beta = Spectrum::Ones();  // throughput
    double length_m = 0.0;             // optical length from the ray origin so far
    bool after_delta = true;           // previous vertex was a delta lobe (or the camera)
    double bsdf_pdf = 0.0;             // density of the direction that led here
    Vec3d previous_normal{0, 0, 1};    // shading normal of the previous vertex
};

void add(Spectrum& total, const Spectrum& contribution, double length_m, int bounces, int source,
         PathRecorder* recorder, std::int64_t pattern_pixel = -1,
         const Vec2d& pattern_uv = Vec2d::Zero()) {
    total += contribution;
    if (recorder != nullptr && contribution.maxCoeff() > 0.0) {
        if (pattern_pixel >= 0) {
            recorder->record_projected(contribution, length_m, bounces, source, pattern_pixel,
                                       pattern_uv);
        } else {
            recorder->record(contribution, length_m, bounces, source);
        }
    }
}

// Next-event estimation at one vertex: every light strategy once, MIS-weighted
// against BSDF sampling where the light is not a delta.
void sample_lights(const Scene& scene, const Emitters& emitters, bool sensor_owned,
                   const Bsdf& bsdf, const SurfaceHit& hit, const Vec3d& wo, const PathState& state,
                   int bounce, SampleSequence& rng, Spectrum& total, PathRecorder* recorder,
                   PathStats& stats) {
    const Vec3d origin = hit.position + ray_offset(hit.position) * hit.geometric_normal;
    for (int s = 0; s < emitters.strategy_count(); ++s) {
        const std::array<double, 3> u = draw_strategy_numbers(emitters, s, rng);
        const auto light = emitters.sample(s, hit.position, hit.shading_normal, u[0], u[1], u[2]);
        if (!light || light->wi.dot(hit.geometric_normal) <= 0.0) continue;
        // A delta light's weight is 1: no BSDF density (eval() gives the same f without it).
        double bsdf_pdf = 0.0;
        const Spectrum f =
            light->delta ? bsdf.eval(wo, light->wi) : bsdf.eval(wo, light->wi, bsdf_pdf);
        if (f.maxCoeff() <= 0.0) continue;
        const double t_max = std::isfinite(light->distance)
                                 ? light->distance - 2.0 * ray_offset(hit.position)
                                 : kInf;
        if (t_max <= 0.0) continue;
        ++stats.shadow_rays;
        if (scene.occluded(Ray{origin, light->wi, 0.0, t_max, hit.time_s})) continue;
        const double weight = light->delta ? 1.0 : power_heuristic(light->pdf, bsdf_pdf);
        const Spectrum contribution =
            state.beta * f * light->radiance *
            (std::fabs(hit.shading_normal.dot(light->wi)) * weight / light->pdf);
        add(total, contribution, state.length_m + light->distance, bounce + 1,
            sensor_owned ? sensor_source(s) : emitters.strategy_source(s), recorder,
            light->emitter_pixel, light->emitter_uv);
    }
}

// Light from the environment along a ray that left the scene, MIS-weighted against
// the environment's light sampling unless the ray left a delta lobe (or the camera).
void add_environment(const Emitters& emitters, const PathState& state, const Ray& ray, int bounce,
                     Spectrum& total, PathRecorder* recorder) {
    if (!emitters.has_environment()) return;
    const double weight =
        state.after_delta
            ? 1.0
            : power_heuristic(state.bsdf_pdf,
                              emitters.environment_pdf(state.previous_normal, ray.direction));
    add(total, state.beta * emitters.environment() * weight, kInf, bounce, kSourceEnvironment,
        recorder);
}

// Light emitted by the surface the ray hit, MIS-weighted against area-light sampling
// unless the ray left a delta lobe (or the camera).
void add_emission(const Emitters& emitters, const PathState& state, const SurfaceHit& hit,
                  const Spectrum& emission, const Ray& ray, int bounce, Spectrum& total,
                  PathRecorder* recorder) {
    if (!(emission.maxCoeff() > 0.0)) return;
    double weight = 1.0;
    if (!state.after_delta) {
        const double cos_light = std::fabs(hit.geometric_normal.dot(ray.direction));
        const double light_pdf =
            emitters.area_pdf(hit.instance, hit.geometry, hit.primitive, hit.t, cos_light);
        if (light_pdf > 0.0) weight = power_heuristic(state.bsdf_pdf, light_pdf);
    }
    add(total, state.beta * emission * weight, state.length_m, bounce, kSourceSurface, recorder);
}

// Samples the BSDF for the next ray from `hit` and updates the throughput, then plays
// Russian roulette; false when the path ends.
bool continue_path(const Bsdf& bsdf, const SurfaceHit& hit, const Vec3d& wo, int bounce,
                   const PathTracerSettings& settings, SampleSequence& rng, PathState& state,
                   Ray& ray) {
    const double u_lobe = rng.get1d();
    const auto u = rng.get2d();
    const std::optional<BsdfSample> next = bsdf.sample(wo, u_lobe, u[0], u[1]);
    if (!next) return false;
    state.beta *= next->weight;
    state.after_delta = next->delta;
    state.bsdf_pdf = next->pdf;
    state.previous_normal = hit.shading_normal;
    ray = Ray{hit.position + ray_offset(hit.position) * hit.geometric_normal, next->wi, 0.0, kInf,
              hit.time_s};
    if (settings.russian_roulette && bounce + 1 >= settings.roulette_after) {
        // Continue with probability q, reweighting survivors by 1/q (unbiased).
        const double q = std::min(0.95, state.beta.maxCoeff());
        if (!(q > 0.0) || rng.get1d() >= q) return false;
        state.beta /= q;
    }
    return true;
}

}  // namespace

std::array<double, 3> draw_strategy_numbers(const Emitters& emitters, int strategy,
                                            SampleSequence& sequence) {
    // Each strategy owns 3 dimensions; it draws only those it uses (none for delta
    // lights): a 2-D pair for a point on a triangle, the environment or an aperture,
    // then a 1-D value to choose the triangle.
    const std::uint32_t first = sequence.dimension();
    std::array<double, 3> u{0.0, 0.0, 0.0};
    const int dimensions = emitters.sample_dimensions(strategy);
    if (dimensions >= 2) {
        const auto pair = sequence.get2d();
        u[0] = pair[0];
        u[1] = pair[1];
    }
    if (dimensions >= 3) u[2] = sequence.get1d();
    sequence.skip_to(first + 3);
    return u;
}

std::uint32_t path_dimensions_per_bounce(const Emitters& scene_emitters,
                                         const Emitters* sensor_emitters) {
    const int strategies = scene_emitters.strategy_count() +
                           (sensor_emitters != nullptr ? sensor_emitters->strategy_count() : 0);
    return static_cast<std::uint32_t>(3 * strategies + 4);
}

Spectrum trace_path(const Scene& scene, const Ray& camera_ray, SampleSequence& rng,
                    const PathTracerSettings& settings, const PathContext& context) {
    const Emitters& emitters = scene.emitters();
    const std::uint32_t stride = path_dimensions_per_bounce(emitters, context.sensor_emitters);
    PathRecorder* recorder = context.recorder;
    PathStats stats;
    Spectrum total = Spectrum::Zero();
    PathState state;
    Ray ray = camera_ray;
    for (int bounce = 0;; ++bounce) {
        rng.skip_to(sample_dim::kPath + static_cast<std::uint32_t>(bounce) * stride);
        const bool reuse = bounce == 0 && context.first_hit != nullptr;
        if (!reuse) ++stats.rays;
        const std::optional<SurfaceHit> hit =
            reuse ? std::optional<SurfaceHit>(*context.first_hit) : scene.intersect(ray);
        if (!hit) {
            add_environment(emitters, state, ray, bounce, total, recorder);
            break;
        }
        state.length_m += hit->t * ray.direction.norm();
        const SurfaceMaterial material = scene.material_at(*hit);
        add_emission(emitters, state, *hit, material.emission, ray, bounce, total, recorder);
        if (bounce >= settings.max_bounces) break;

        const Bsdf bsdf(material.bsdf, hit->shading_normal, hit->geometric_normal);
        if (bsdf.is_black()) break;
        const Vec3d wo = -ray.direction;
        if (!bsdf.is_delta()) {
            sample_lights(scene, emitters, false, bsdf, *hit, wo, state, bounce, rng, total,
                          recorder, stats);
            if (context.sensor_emitters != nullptr) {
                sample_lights(scene, *context.sensor_emitters, true, bsdf, *hit, wo, state, bounce,
                              rng, total, recorder, stats);
            }
        }

        // The last vertex's continuation can only add emission it hits (MIS with area
        // lights, emissive spheres, the environment); without any, it is not traced.
        if (bounce + 1 >= settings.max_bounces && !emitters.has_hittable_emission()) break;
        if (!continue_path(bsdf, *hit, wo, bounce, settings, rng, state, ray)) break;
    }
    if (context.stats != nullptr) {
        context.stats->rays += stats.rays;
        context.stats->shadow_rays += stats.shadow_rays;
    }
    return total;
}

}  // namespace depthsim::sim
