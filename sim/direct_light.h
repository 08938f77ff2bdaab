#pragma once
// Direct light at the first hits of a packet of camera rays: what trace_path (sim/path_tracer.h)
// computes with max_bounces = 1 where no ray can hit emission, traced as Embree packets — one
// for the camera rays, one per light strategy for the shadow rays — instead of one ray at a
// time. Each lane's contributions are those trace_path reports for the same ray and the same
// random numbers, in the same order and from the same shading code (the BSDF, the emitters'
// sampling, the double-precision surface); only Embree's packet traversal stands in for its
// single-ray one (tests/sim/direct_light_test.cpp compares the two).

#include "sim/math.h"
#include "sim/path_tracer.h"
#include "sim/ray_tracer.h"
#include "sim/sampler.h"

#include <cstdint>
#include <span>

namespace depthsim::sim {

class Emitters;
class Scene;

/// True if trace_path with `settings` on `scene` only gathers direct light at the camera ray's
/// first hit: one bounce, and no emissive surface or environment that a ray could hit (which
/// would ask for the BSDF-sampled continuation ray and emission at the hit).
bool direct_light_only(const Scene& scene, const PathTracerSettings& settings);

/// The uniform numbers that next-event estimation at the first vertex uses: for every light
/// strategy of `scene_emitters` and then of `sensor_emitters` (may be null), in that order,
/// the strategy's sample_dimensions() numbers, drawn from `sequence` (from dimension
/// sample_dim::kPath on) as trace_path draws them;
/// written to u[3 s .. 3 s + 2] for strategy s of the two sets in turn (the rest 0). The one
/// place trace_direct_packet's random numbers come from.
void draw_light_numbers(const Emitters& scene_emitters, const Emitters* sensor_emitters,
                        SampleSequence& sequence, std::span<double> u);

/// How many numbers draw_light_numbers() writes for these emitters (3 a strategy).
std::size_t light_number_count(const Emitters& scene_emitters, const Emitters* sensor_emitters);

/// True if any strategy of the two sets draws numbers.
bool light_sampling_draws(const Emitters& scene_emitters, const Emitters* sensor_emitters);

/// One camera ray of a packet: where its contributions go and its light numbers
/// (draw_light_numbers; may be empty when light_sampling_draws() is false).
struct DirectLightRay {
    Ray ray;
    PathRecorder* recorder = nullptr;
    std::span<const double> light_numbers;
};

/// Sees the packets trace_direct_packet traces (for benchmarks that trace the same rays with
/// raw Embree calls).
class PacketObserver {
  public:
    virtual ~PacketObserver() = default;
    /// One packet: camera rays (`occlusion` false) or one light's shadow rays, those with a
    /// 0 in `active` not traced.
    virtual void traced(bool occlusion, std::span<const Ray> rays,
                        std::span<const std::uint8_t> active) = 0;
};

/// trace_path(scene, ray, ..., max_bounces 1, {recorder, sensor_emitters}) for up to
/// RayTracer::kPacketSize camera rays, where direct_light_only() holds: every contribution
/// goes to its ray's recorder (record(), with its optical length, bounces 1 and source).
/// Counts the rays it traces into `stats`; `observer`, if given, sees each packet. Thread-safe.
void trace_direct_packet(const Scene& scene, std::span<const DirectLightRay> rays,
                         const Emitters* sensor_emitters, PathStats& stats,
                         PacketObserver* observer = nullptr);

}  // namespace depthsim::sim
