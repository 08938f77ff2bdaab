#pragma once
// The path benchmark's raw Embree baseline: a fixed set of incoherent rays shaped
// like a path tracer's (camera rays jittered over each pixel, cosine-distributed
// bounce rays from the surfaces they hit, shadow rays toward a point light and
// toward the sky), generated once before timing, and loops that do nothing but
// hand them to Embree on the RTCScene that sim::RayTracer built.

#include "sim/camera_model.h"
#include "sim/direct_light.h"
#include "sim/math.h"
#include "sim/scene.h"

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

namespace depthsim::bench {

/// One ray in Embree's float precision, world frame; tfar = +inf for an unbounded ray.
struct RawRay {
    float org[3];
    float tnear;
    float dir[3];
    float tfar;
};

/// What kind of ray each generated ray is, for the report.
struct RayMix {
    std::size_t camera = 0;           // closest-hit: from the camera through the pixel
    std::size_t bounce = 0;           // closest-hit: cosine direction from a surface
    std::size_t to_light = 0;         // occlusion: segment toward the point light
    std::size_t to_sky = 0;           // occlusion: unbounded cosine direction (ambient light)
    std::size_t generated_paths = 0;  // pixel samples simulated to produce the set
};

/// Closest-hit and occlusion rays of a path-traced frame.
struct RawRaySet {
    std::vector<RawRay> closest;
    std::vector<RawRay> shadow;
    RayMix mix;
};

/// What make_path_rays() imitates: a pinhole camera's frame of `samples_per_pixel`
/// paths per pixel with `max_bounces` surface interactions, next-event estimation
/// toward `light_position` (world, m) and toward a uniform sky at every vertex.
struct PathRayRequest {
    int samples_per_pixel = 1;
    int max_bounces = 1;
    sim::Vec3d light_position{0.0, 0.0, 0.0};
    std::size_t closest_rays = 0;  // exactly this many closest-hit rays
    std::size_t shadow_rays = 0;   // exactly this many occlusion rays
    std::uint64_t seed = 0;
};

/// Simulates Lambertian paths through the benchmark camera (model at world_from_camera)
/// on `scene` (using sim::Scene's own queries, untimed), pixel by pixel in 16x16 tiles,
/// and keeps an evenly spread subset of exactly the requested numbers of rays (repeating
/// the frame with new samples if it produced too few). Ray origins are offset off the
/// surface as sim/path_tracer.cpp offsets them.
RawRaySet make_path_rays(const sim::Scene& scene, const sim::CameraModel& model,
                         const sim::Affine3d& world_from_camera, const PathRayRequest& request);

/// How the raw loops hand rays to Embree.
enum class RawCall {
    kSingle,    // rtcIntersect1 / rtcOccluded1, one ray at a time
    kStream64,  // rtcIntersect1M / rtcOccluded1M, 64 rays a call, INCOHERENT context
};

std::string_view raw_call_name(RawCall call, bool shadow);

/// Traces `rays` for their closest hits on `native_scene` (RayTracer::native_scene())
/// in fixed chunks under tbb::parallel_for; returns how many hit a surface.
std::size_t trace_closest_raw(void* native_scene, std::span<const RawRay> rays, RawCall call);

/// Traces `rays` for occlusion only; returns how many are blocked.
std::size_t trace_shadow_raw(void* native_scene, std::span<const RawRay> rays, RawCall call);

/// The packets of depthsim's direct-light pass (sim/direct_light.h) as it traced them, in
/// Embree's float precision: camera packets (closest hit) and shadow packets (occlusion),
/// in the pass's order, for a raw Embree loop that traces the same rays the same way.
class RawPacketSet final : public sim::PacketObserver {
  public:
    struct Packet {
        bool occlusion = false;
        int valid[16] = {};
        RawRay rays[16] = {};
    };
    /// Keeps a copy of one traced packet (call from one thread at a time).
    void traced(bool occlusion, std::span<const sim::Ray> rays,
                std::span<const std::uint8_t> active) override;
    const std::vector<Packet>& packets() const { return m_packets; }
    /// The rays of each kind that are traced (active lanes).
    std::size_t closest_rays() const { return m_closest; }
    std::size_t shadow_rays() const { return m_shadow; }

  private:
    std::vector<Packet> m_packets;
    std::size_t m_closest = 0;
    std::size_t m_shadow = 0;
};

/// Traces every packet of `set` with rtcIntersect16 (coherent context, as depthsim traces
/// camera packets) or rtcOccluded16 (incoherent, as depthsim traces shadow packets) on
/// `native_scene`, in fixed chunks of packets under tbb::parallel_for; returns how many
/// rays hit or are blocked.
std::size_t trace_packets_raw(void* native_scene, const RawPacketSet& set);

}  // namespace depthsim::bench
