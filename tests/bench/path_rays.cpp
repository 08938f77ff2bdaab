#include "tests/bench/path_rays.h"

#include "sensors/camera/ground_truth_render.h"
#include "sim/error.h"
#include "sim/rng.h"
#include "sim/sampling.h"

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace depthsim::bench {

namespace {

using sim::Vec3d;

enum class Kind : std::uint8_t { kCamera, kBounce, kToLight, kToSky };

// A list of rays with what each one is, so that the mix can be reported after thinning.
struct RayList {
    std::vector<RawRay> rays;
    std::vector<Kind> kinds;
    void push(const Vec3d& origin, const Vec3d& direction, double t_max, Kind kind) {
        // Rounded component by component, as sim::RayTracer's set_ray rounds a sim::Ray.
        rays.push_back({{static_cast<float>(origin.x()), static_cast<float>(origin.y()),
                         static_cast<float>(origin.z())},
                        0.0f,
                        {static_cast<float>(direction.x()), static_cast<float>(direction.y()),
                         static_cast<float>(direction.z())},
                        static_cast<float>(t_max)});
        kinds.push_back(kind);
    }
    void append(RayList&& other) {
        rays.insert(rays.end(), other.rays.begin(), other.rays.end());
        kinds.insert(kinds.end(), other.kinds.begin(), other.kinds.end());
    }
};

struct TileRays {
    RayList closest;
    RayList shadow;
};

// As sim/path_tracer.cpp: new rays start 1e-5 relative (at least 1e-5 m) off the surface.
double ray_offset(const Vec3d& p) { return 1e-5 * std::max(1.0, p.cwiseAbs().maxCoeff()); }

// Next-event rays at one vertex: toward the point light if it is above the surface, and a
// cosine direction about the shading normal toward the sky (the ambient strategy).
void add_shadow_rays(const sim::SurfaceHit& hit, const Vec3d& light, sim::RandomSequence& rng,
                     RayList& shadow) {
    const double offset = ray_offset(hit.position);
    const Vec3d origin = hit.position + offset * hit.geometric_normal;
    const Vec3d to = light - hit.position;
    const double distance = to.norm();
    const Vec3d wi = to / distance;
    if (wi.dot(hit.geometric_normal) > 0.0 && wi.dot(hit.shading_normal) > 0.0 &&
        distance > 2.0 * offset) {
        shadow.push(origin, wi, distance - 2.0 * offset, Kind::kToLight);
    }
    const double u1 = rng.uniform();
    const double u2 = rng.uniform();
    const Vec3d sky =
        sim::Frame3(hit.shading_normal).to_world(sim::sample_cosine_hemisphere(u1, u2));
    if (sky.dot(hit.geometric_normal) > 0.0) shadow.push(origin, sky, sim::kInf, Kind::kToSky);
}

// One Lambertian path from the camera: its closest-hit and occlusion rays.
void simulate_path(const sim::Scene& scene, sim::Ray ray, const PathRayRequest& request,
                   sim::RandomSequence& rng, TileRays& out) {
    for (int bounce = 0;; ++bounce) {
        out.closest.push(ray.origin, ray.direction, sim::kInf,
                         bounce == 0 ? Kind::kCamera : Kind::kBounce);
        const std::optional<sim::SurfaceHit> hit = scene.intersect(ray);
        if (!hit || bounce >= request.max_bounces) return;
        add_shadow_rays(*hit, request.light_position, rng, out.shadow);
        const double u1 = rng.uniform();
        const double u2 = rng.uniform();
        const Vec3d wi = sim::Frame3(hit->shading_normal)
                             .to_world(sim::sample_cosine_hemisphere(u1, u2))
                             .normalized();
        if (wi.dot(hit->geometric_normal) <= 0.0) return;
        ray = sim::Ray{hit->position + ray_offset(hit->position) * hit->geometric_normal, wi, 0.0,
                       sim::kInf};
    }
}

// Pass `pass` over one 16x16 tile of the image: every pixel's samples in render_image's
// order. The camera jitter uses render_image's own key, so pass 0's camera rays are the
// ones depthsim traces.
TileRays simulate_tile(const sim::Scene& scene, const sim::CameraModel& model,
                       const sim::Affine3d& world_from_camera, const PathRayRequest& request,
                       int tile, int pass) {
    constexpr int kTile = sensors::kTileSize;
    const int tiles_x = (model.width() + kTile - 1) / kTile;
    const int x0 = (tile % tiles_x) * kTile;
    const int y0 = (tile / tiles_x) * kTile;
    TileRays out;
    for (int j = y0; j < std::min(y0 + kTile, model.height()); ++j) {
        for (int i = x0; i < std::min(x0 + kTile, model.width()); ++i) {
            const auto pixel = static_cast<std::uint32_t>(j * model.width() + i);
            for (int s = 0; s < request.samples_per_pixel; ++s) {
                const auto sample =
                    static_cast<std::uint32_t>(pass * request.samples_per_pixel + s);
                sim::RandomSequence camera_rng(request.seed, 0, 0, sim::RngPurpose::kPixelSamples,
                                               pixel, sample);
                const double du = camera_rng.uniform();
                const double dv = camera_rng.uniform();
                const auto chief = model.ray(sim::Vec2d(i + du - 0.5, j + dv - 0.5));
                if (!chief) continue;
                sim::RandomSequence path_rng(request.seed, 0, 0, sim::RngPurpose::kPathTracing,
                                             pixel, sample);
                const sim::Ray ray{world_from_camera.translation(),
                                   world_from_camera.linear() * *chief, 0.0, sim::kInf};
                simulate_path(scene, ray, request, path_rng, out);
            }
        }
    }
    return out;
}

// Keeps exactly `target` of the list's rays, spread evenly over it (ray k survives where
// floor(k * target / n) steps), so the kept set covers the whole image.
void keep_evenly(RayList& list, std::size_t target) {
    const std::size_t n = list.rays.size();
    DS_CHECK(target <= n, "{} of {}", target, n);
    std::size_t w = 0;
    for (std::size_t k = 0; k < n; ++k) {
        if ((k + 1) * target / n > k * target / n) {
            list.rays[w] = list.rays[k];
            list.kinds[w] = list.kinds[k];
            ++w;
        }
    }
    DS_CHECK(w == target, "{} {}", w, target);
    list.rays.resize(target);
    list.kinds.resize(target);
}

std::size_t count(const RayList& list, Kind kind) {
    return static_cast<std::size_t>(std::count(list.kinds.begin(), list.kinds.end(), kind));
}

// Rays per chunk of the raw loops: a fixed grid, independent of the thread count.
constexpr std::size_t kChunk = 4096;
constexpr unsigned kStreamBatch = 64;

inline void set_ray(const RawRay& in, RTCRay& r) {
    r.org_x = in.org[0];
    r.org_y = in.org[1];
    r.org_z = in.org[2];
    r.tnear = in.tnear;
    r.dir_x = in.dir[0];
    r.dir_y = in.dir[1];
    r.dir_z = in.dir[2];
    r.time = 0.0f;
    r.tfar = in.tfar;
    r.mask = 0xFFFFFFFFu;
    r.id = 0;
    r.flags = 0;
}

inline void set_ray_hit(const RawRay& in, RTCRayHit& rh) {
    set_ray(in, rh.ray);
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
}

RTCIntersectContext incoherent_context() {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
    return context;
}

std::size_t closest_chunk(RTCScene scene, std::span<const RawRay> rays, RawCall call) {
    RTCIntersectContext context = incoherent_context();
    std::size_t hits = 0;
    if (call == RawCall::kSingle) {
        for (const RawRay& ray : rays) {
            alignas(16) RTCRayHit rh;
            set_ray_hit(ray, rh);
            rtcIntersect1(scene, &context, &rh);
            hits += rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
        }
        return hits;
    }
    alignas(64) RTCRayHit batch[kStreamBatch];
    for (std::size_t start = 0; start < rays.size(); start += kStreamBatch) {
        const auto n =
            static_cast<unsigned>(std::min<std::size_t>(kStreamBatch, rays.size() - start));
        for (unsigned k = 0; k < n; ++k) set_ray_hit(rays[start + k], batch[k]);
        rtcIntersect1M(scene, &context, batch, n, sizeof(RTCRayHit));
        for (unsigned k = 0; k < n; ++k) hits += batch[k].hit.geomID != RTC_INVALID_GEOMETRY_ID;
    }
    return hits;
}

// Embree marks an occluded ray by setting its tfar to -inf.
std::size_t shadow_chunk(RTCScene scene, std::span<const RawRay> rays, RawCall call) {
    RTCIntersectContext context = incoherent_context();
    std::size_t blocked = 0;
    if (call == RawCall::kSingle) {
        for (const RawRay& ray : rays) {
            alignas(16) RTCRay r;
            set_ray(ray, r);
            rtcOccluded1(scene, &context, &r);
            blocked += r.tfar < 0.0f;
        }
        return blocked;
    }
    alignas(64) RTCRay batch[kStreamBatch];
    for (std::size_t start = 0; start < rays.size(); start += kStreamBatch) {
        const auto n =
            static_cast<unsigned>(std::min<std::size_t>(kStreamBatch, rays.size() - start));
        for (unsigned k = 0; k < n; ++k) set_ray(rays[start + k], batch[k]);
        rtcOccluded1M(scene, &context, batch, n, sizeof(RTCRay));
        for (unsigned k = 0; k < n; ++k) blocked += batch[k].tfar < 0.0f;
    }
    return blocked;
}

template <class Body>
std::size_t over_chunks(std::span<const RawRay> rays, const Body& body) {
    const std::size_t chunks = (rays.size() + kChunk - 1) / kChunk;
    std::vector<std::size_t> counts(chunks, 0);
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, chunks, 1),
        [&](const tbb::blocked_range<std::size_t>& r) {
            for (std::size_t c = r.begin(); c < r.end(); ++c) {
                const std::size_t begin = c * kChunk;
                counts[c] = body(rays.subspan(begin, std::min(kChunk, rays.size() - begin)));
            }
        },
        tbb::simple_partitioner());
    return std::accumulate(counts.begin(), counts.end(), std::size_t{0});
}

}  // namespace

RawRaySet make_path_rays(const sim::Scene& scene, const sim::CameraModel& model,
                         const sim::Affine3d& world_from_camera, const PathRayRequest& request) {
    constexpr int kTile = sensors::kTileSize;
    const int tiles =
        ((model.width() + kTile - 1) / kTile) * ((model.height() + kTile - 1) / kTile);
    TileRays all;
    RayMix mix;
    // Lambertian paths without Russian roulette give at least as many rays as depthsim's
    // in one pass, as a rule; more passes cover the exceptions.
    constexpr int kMaxPasses = 16;
    for (int pass = 0; all.closest.rays.size() < request.closest_rays ||
                       all.shadow.rays.size() < request.shadow_rays;
         ++pass) {
        DS_CHECK(pass < kMaxPasses, "{} passes gave {} and {} rays of {} and {}", pass,
                 all.closest.rays.size(), all.shadow.rays.size(), request.closest_rays,
                 request.shadow_rays);
        std::vector<TileRays> per_tile(static_cast<std::size_t>(tiles));
        tbb::parallel_for(0, tiles, [&](int t) {
            per_tile[t] = simulate_tile(scene, model, world_from_camera, request, t, pass);
        });
        for (TileRays& t : per_tile) {
            all.closest.append(std::move(t.closest));
            all.shadow.append(std::move(t.shadow));
        }
        mix.generated_paths +=
            static_cast<std::size_t>(model.width()) * model.height() * request.samples_per_pixel;
    }
    keep_evenly(all.closest, request.closest_rays);
    keep_evenly(all.shadow, request.shadow_rays);
    mix.camera = count(all.closest, Kind::kCamera);
    mix.bounce = count(all.closest, Kind::kBounce);
    mix.to_light = count(all.shadow, Kind::kToLight);
    mix.to_sky = count(all.shadow, Kind::kToSky);
    return RawRaySet{std::move(all.closest.rays), std::move(all.shadow.rays), mix};
}

std::string_view raw_call_name(RawCall call, bool shadow) {
    switch (call) {
        case RawCall::kSingle:
            return shadow ? "raw rtcOccluded1, one by one" : "raw rtcIntersect1, one by one";
        case RawCall::kStream64:
            return shadow ? "raw rtcOccluded1M, 64 incoherent"
                          : "raw rtcIntersect1M, 64 incoherent";
    }
    return "?";
}

std::size_t trace_closest_raw(void* native_scene, std::span<const RawRay> rays, RawCall call) {
    auto* scene = static_cast<RTCScene>(native_scene);
    return over_chunks(
        rays, [&](std::span<const RawRay> chunk) { return closest_chunk(scene, chunk, call); });
}

std::size_t trace_shadow_raw(void* native_scene, std::span<const RawRay> rays, RawCall call) {
    auto* scene = static_cast<RTCScene>(native_scene);
    return over_chunks(
        rays, [&](std::span<const RawRay> chunk) { return shadow_chunk(scene, chunk, call); });
}

void RawPacketSet::traced(bool occlusion, std::span<const sim::Ray> rays,
                          std::span<const std::uint8_t> active) {
    Packet p;
    p.occlusion = occlusion;
    for (std::size_t k = 0; k < 16; ++k) {
        // Lanes past the end repeat lane 0, untraced, as sim::RayTracer fills them.
        const sim::Ray& ray = rays[k < rays.size() ? k : 0];
        p.valid[k] = k < rays.size() && active[k] != 0 ? -1 : 0;
        p.rays[k] = {{static_cast<float>(ray.origin.x()), static_cast<float>(ray.origin.y()),
                      static_cast<float>(ray.origin.z())},
                     static_cast<float>(ray.t_min),
                     {static_cast<float>(ray.direction.x()), static_cast<float>(ray.direction.y()),
                      static_cast<float>(ray.direction.z())},
                     static_cast<float>(ray.t_max)};
        if (p.valid[k]) ++(occlusion ? m_shadow : m_closest);
    }
    m_packets.push_back(p);
}

namespace {

template <typename R>
void set_packet(const RawPacketSet::Packet& p, R& r) {
    for (int k = 0; k < 16; ++k) {
        const RawRay& ray = p.rays[k];
        r.org_x[k] = ray.org[0];
        r.org_y[k] = ray.org[1];
        r.org_z[k] = ray.org[2];
        r.tnear[k] = ray.tnear;
        r.dir_x[k] = ray.dir[0];
        r.dir_y[k] = ray.dir[1];
        r.dir_z[k] = ray.dir[2];
        r.tfar[k] = ray.tfar;
        r.time[k] = 0.0f;
        r.mask[k] = 0xFFFFFFFFu;
        r.id[k] = 0;
        r.flags[k] = 0;
    }
}

std::size_t packet_chunk(RTCScene scene, std::span<const RawPacketSet::Packet> packets) {
    RTCIntersectContext coherent, incoherent;
    rtcInitIntersectContext(&coherent);
    coherent.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    rtcInitIntersectContext(&incoherent);
    incoherent.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
    std::size_t count = 0;
    for (const RawPacketSet::Packet& p : packets) {
        alignas(64) int valid[16];
        std::copy(std::begin(p.valid), std::end(p.valid), valid);
        if (p.occlusion) {
            alignas(64) RTCRay16 r;
            set_packet(p, r);
            rtcOccluded16(valid, scene, &incoherent, &r);
            for (int k = 0; k < 16; ++k) count += valid[k] && r.tfar[k] < 0.0f;
        } else {
            alignas(64) RTCRayHit16 rh;
            set_packet(p, rh.ray);
            for (int k = 0; k < 16; ++k) {
                rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
                rh.hit.primID[k] = RTC_INVALID_GEOMETRY_ID;
                rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
            }
            rtcIntersect16(valid, scene, &coherent, &rh);
            for (int k = 0; k < 16; ++k) {
                count += valid[k] && rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID;
            }
        }
    }
    return count;
}

}  // namespace

std::size_t trace_packets_raw(void* native_scene, const RawPacketSet& set) {
    // Chunks of 48 packets (about a 16 x 16 tile's camera and shadow packets), a fixed grid.
    constexpr std::size_t kPacketChunk = 48;
    auto* scene = static_cast<RTCScene>(native_scene);
    const std::span<const RawPacketSet::Packet> packets(set.packets());
    const std::size_t chunks = (packets.size() + kPacketChunk - 1) / kPacketChunk;
    std::vector<std::size_t> counts(chunks, 0);
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, chunks, 1),
        [&](const tbb::blocked_range<std::size_t>& r) {
            for (std::size_t c = r.begin(); c < r.end(); ++c) {
                const std::size_t begin = c * kPacketChunk;
                counts[c] = packet_chunk(
                    scene, packets.subspan(begin, std::min(kPacketChunk, packets.size() - begin)));
            }
        },
        tbb::simple_partitioner());
    return std::accumulate(counts.begin(), counts.end(), std::size_t{0});
}

}  // namespace depthsim::bench
