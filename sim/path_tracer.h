#pragma once
// The path tracer: radiance along a ray in W/(m^2 sr) per band, by unidirectional
// path tracing with next-event estimation at every vertex and multiple importance
// sampling (power heuristic) between light sampling and BSDF sampling (Veach 1997,
// chapter 9), Russian roulette after a configurable depth. Every sample point
// comes from the caller's SampleSequence (sim/sampler.h), so a result is a pure
// function of the sequence's key. A path's dimensions have a fixed layout: bounce b
// starts at dimension sample_dim::kPath + b * path_dimensions_per_bounce(...), with
// 3 dimensions for each light-sampling strategy (the scene's, then the sensor's)
// and 4 for the BSDF (lobe, direction pair, Russian roulette), whatever a vertex
// actually draws.
//
// Optical path lengths: every contribution (emitter -> ... -> ray origin) can be
// reported with the length of its path, for time-of-flight sensors; when nobody
// listens the lengths cost nothing.

#include "sim/math.h"
#include "sim/ray_tracer.h"
#include "sim/sampler.h"
#include "sim/spectrum.h"

#include <array>
#include <cstdint>
#include <optional>

namespace depthsim::sim {

class Scene;
struct SurfaceHit;

struct PathTracerSettings {
    int max_bounces = 3;  // surface interactions per path (1 = direct light only)
    bool russian_roulette = true;
    int roulette_after = 3;                 // bounces before Russian roulette may end a path
    SamplerKind sampler = kDefaultSampler;  // where the sample points come from
};

/// Where a contribution's light came from: an index into SceneDesc::lights for
/// point, spot, directional and projector emitters, or one of these.
inline constexpr int kSourceEnvironment = -1;  // ambient light leaving the scene
inline constexpr int kSourceSurface = -2;      // an emissive surface (area light)
/// The source id of light i of a sensor's own emitters (PathContext::sensor_emitters).
inline constexpr int sensor_source(int i) { return -3 - i; }

/// Receives the contributions of a path, each with its optical length.
class PathRecorder {
  public:
    virtual ~PathRecorder() = default;
    /// `radiance` (the contribution to the estimate, W/(m^2 sr) per band) travelled
    /// `length_m` from its emitter `source` to the ray's origin (kInf: directional
    /// light or the environment) over `bounces` surface interactions.
    virtual void record(const Spectrum& radiance, double length_m, int bounces, int source) = 0;
    /// As record(), for light a projector sent from its pattern pixel `pattern_pixel`
    /// (row-major index) at the point `pattern_uv` (px) of its image (a blurred
    /// projector's light comes from the pixels around it, sim::pattern_footprint); by
    /// default forwarded to record().
    virtual void record_projected(const Spectrum& radiance, double length_m, int bounces,
                                  int source, std::int64_t pattern_pixel, const Vec2d& pattern_uv) {
        (void)pattern_pixel;
        (void)pattern_uv;
        record(radiance, length_m, bounces, source);
    }
};

/// Rays a path traced, for throughput figures.
struct PathStats {
    std::uint64_t rays = 0;         // closest-hit queries
    std::uint64_t shadow_rays = 0;  // occlusion queries
};

class Emitters;

/// Optional parts of a path-tracing call.
struct PathContext {
    PathRecorder* recorder = nullptr;       // receives every contribution with its length
    const SurfaceHit* first_hit = nullptr;  // the ray's closest hit, if known already
    PathStats* stats = nullptr;             // incremented with the rays traced
    /// Emitters a sensor carries (a ToF illuminator, a projector), sampled at every
    /// vertex in addition to the scene's lights; delta emitters only. Their
    /// contributions are reported with source sensor_source(i).
    const Emitters* sensor_emitters = nullptr;
};

/// One-sample estimate of the radiance arriving at `ray.origin` from direction
/// -ray.direction (unit).
/// `sequence` is read from dimension sample_dim::kPath on.
Spectrum trace_path(const Scene& scene, const Ray& ray, SampleSequence& sequence,
                    const PathTracerSettings& settings, const PathContext& context = {});

/// The numbers light strategy `strategy` of `emitters` draws at a vertex (u1, u2, u3 of
/// Emitters::sample; 0 where unused), from `sequence`'s current dimension, which it
/// leaves 3 dimensions on. trace_path and the direct-light packets (sim/direct_light.h)
/// both draw through it.
std::array<double, 3> draw_strategy_numbers(const Emitters& emitters, int strategy,
                                            SampleSequence& sequence);

/// Dimensions one bounce of a path reserves (see above).
std::uint32_t path_dimensions_per_bounce(const Emitters& scene_emitters,
                                         const Emitters* sensor_emitters);

}  // namespace depthsim::sim
