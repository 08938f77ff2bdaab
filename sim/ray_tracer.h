#pragma once
// Ray queries. The one place Embree appears: everything Embree-specific is in
// ray_tracer.cpp, and no RTC type leaks out of this header.
//
// The BVH is two-level: each sim::Prototype is one Embree scene (one geometry per
// TriangleMesh or Sphere), and each sim::Instance is an Embree instance of it, so
// shared meshes are never copied. Embree traces in float; sim::Scene refines hits
// in double precision (see Scene::surface).

#include "sim/math.h"

#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <vector>

namespace depthsim::sim {

struct SceneDesc;
struct Prototype;
class TraceClock;

/// A prototype whose geometry a tracer replaces (a skinned mesh at another time): its
/// index in SceneDesc::prototypes and its poses, one (the tracer's time) or several evenly
/// spread over the tracer's interval, which Embree interpolates linearly at each ray's time.
/// Every pose has the same geometries, vertex counts and triangles as the prototype.
struct PosedPrototype {
    std::uint32_t index = 0;
    std::vector<const Prototype*> steps;
};

/// A ray in the world frame. The direction need not be unit length; `t` is then
/// in units of its length.
struct Ray {
    Ray() = default;
    Ray(const Vec3d& origin_, const Vec3d& direction_, double t_min_ = 0.0, double t_max_ = kInf,
        double time_s_ = 0.0)
        : origin(origin_), direction(direction_), t_min(t_min_), t_max(t_max_), time_s(time_s_) {}

    Vec3d origin{0.0, 0.0, 0.0};
    Vec3d direction{0.0, 0.0, 1.0};
    double t_min = 0.0;
    double t_max = kInf;
    /// Scene time of the ray (s): where moving instances are when it is traced in a tracer
    /// over an interval (Scene::during); ignored by a tracer at one time.
    double time_s = 0.0;
};

inline constexpr std::uint32_t kNoId = std::numeric_limits<std::uint32_t>::max();

/// Embree's answer for one ray: float distance, barycentrics and ids.
struct RayHit {
    float t = kInfF;
    float b1 = 0.0f;                  // barycentric weight of vertex 1 (Embree's u)
    float b2 = 0.0f;                  // barycentric weight of vertex 2 (Embree's v)
    std::uint32_t instance = kNoId;   // index into SceneDesc::instances
    std::uint32_t geometry = kNoId;   // index into the prototype's geometries
    std::uint32_t primitive = kNoId;  // triangle index (0 for spheres)
    bool hit() const { return instance != kNoId; }
};

/// Coherent rays from one origin (a camera tile), structure of arrays, `count` long:
/// float directions exactly as Embree traces them, in groups of 16 consecutive rays
/// (order them in 4x4 pixel blocks). Lanes with `valid[k] == 0` trace nothing (Embree's
/// convention: -1 traces); a null `valid` traces every lane.
struct CoherentRays {
    std::size_t count = 0;
    const float* dir_x = nullptr;
    const float* dir_y = nullptr;
    const float* dir_z = nullptr;
    const std::int32_t* valid = nullptr;
};

/// Embree's answers for CoherentRays, structure of arrays, as RayHit's fields; a ray
/// that hit nothing (or traced nothing) has t = +inf and instance kNoId.
struct CoherentHits {
    float* t = nullptr;
    float* b1 = nullptr;
    float* b2 = nullptr;
    std::uint32_t* instance = nullptr;
    std::uint32_t* geometry = nullptr;
    std::uint32_t* primitive = nullptr;
};

class RayTracer {
  public:
    /// Builds the BVH for `scene`; throws IoError naming the Embree operation on failure.
    explicit RayTracer(const SceneDesc& scene);
    /// The instances of `scene` placed by `world_from_object` (one per instance), over the
    /// prototype BVHs `base` built for the same `scene` (shared, not rebuilt) except those
    /// of `posed` (built from their one pose each): the scene at another time.
    RayTracer(const RayTracer& base, const SceneDesc& scene,
              std::span<const Affine3d> world_from_object,
              std::span<const PosedPrototype> posed = {});
    /// The same over the scene-time interval [t0, t1]: every moving instance carries
    /// `steps` (2..129) transforms evenly spread over it, which Embree interpolates at each
    /// ray's time_s (translation, scale and shear linearly, rotation by slerp); still
    /// instances are placed once. The prototypes of `posed` are built from their poses, as
    /// time steps of their meshes when there are several.
    RayTracer(const RayTracer& base, const SceneDesc& scene, double t0, double t1, int steps,
              std::span<const PosedPrototype> posed = {});
    ~RayTracer();
    RayTracer(const RayTracer&) = delete;
    RayTracer& operator=(const RayTracer&) = delete;

    /// Closest hit of one ray.
    RayHit intersect(const Ray& ray) const;
    /// Closest hits of a batch; `coherent` marks rays with similar origins and
    /// directions (a camera tile), which Embree traces as packets.
    void intersect(std::span<const Ray> rays, std::span<RayHit> hits, bool coherent) const;
    /// Closest hits of coherent rays from one `origin` with t in [0, inf) (a camera
    /// tile), traced as Embree packets of 16 consecutive rays; order them in 4x4
    /// pixel blocks. Each ray is rounded to float exactly as the other overloads do.
    void intersect_coherent(const Vec3d& origin, std::span<const Vec3d> directions,
                            std::span<RayHit> hits) const;
    /// The same for structure-of-arrays rays with t in [0, inf), written to `hits`
    /// (each array `rays.count` long); no conversion per ray.
    void intersect_coherent(const Vec3d& origin, const CoherentRays& rays,
                            const CoherentHits& hits) const;
    /// True if anything blocks the ray between t_min and t_max.
    bool occluded(const Ray& ray) const;

    /// Times every query into `clock` from now on (each opens with a TraceClock::Scope on
    /// it; sim/trace_clock.h), or stops timing when it is null. Not thread-safe: call it
    /// before tracing starts.
    void set_trace_clock(TraceClock* clock);

    /// Rays in one Embree packet (rtcIntersect16 / rtcOccluded16).
    static constexpr std::size_t kPacketSize = 16;
    /// Closest hits of up to kPacketSize rays as one Embree packet; rays whose `active` entry
    /// is 0 are not traced (their hit is a miss). `coherent` marks rays with similar origins
    /// and directions (a camera block). Each ray is rounded to
    /// float exactly as intersect() rounds it.
    void intersect_packet(std::span<const Ray> rays, std::span<const std::uint8_t> active,
                          std::span<RayHit> hits, bool coherent) const;
    /// occluded() of up to kPacketSize rays as one packet: `blocked` is 1 where an active
    /// ray is blocked, else 0. Traced with Embree's incoherent context: with the coherent one,
    /// Embree 3.13.5's rtcOccluded16 looped forever on one packet of shadow rays toward a
    /// point light (tests/sensors/tof, the moving sensor's test, run after another test).
    void occluded_packet(std::span<const Ray> rays, std::span<const std::uint8_t> active,
                         std::span<std::uint8_t> blocked) const;

    /// The top-level RTCScene, for benchmarks that compare with raw Embree calls.
    void* native_scene() const;

  private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

}  // namespace depthsim::sim
