#include "tests/bench/raw_embree_trace.h"

#include "sensors/camera/ground_truth_render.h"
#include "sim/error.h"
#include "sim/ray_tracer.h"

#include <embree3/rtcore.h>
#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <limits>

namespace depthsim::bench {

namespace {

constexpr float kInfF = std::numeric_limits<float>::infinity();
// trace_raw reports a miss as Embree's invalid id, which must read as sim::kNoId.
static_assert(RTC_INVALID_GEOMETRY_ID == sim::kNoId);

// The output of one tile; kIds says whether instance ids are wanted, so that the
// timed loops (no ids) carry no test for it per ray.
struct Output {
    std::span<float> t;
    std::span<std::uint32_t> instance;
};

// A tile of the image: pixels [i0, i1) x [j0, j1).
struct Tile {
    int i0, i1, j0, j1;
};

template <bool kIds>
inline void store(const Output& out, std::size_t index, float tfar, unsigned inst) {
    out.t[index] = tfar;  // Embree leaves tfar at +inf when nothing is hit
    if constexpr (kIds) out.instance[index] = inst;
}

RTCIntersectContext coherent_context() {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    return context;
}

// Sets one AoS ray exactly as sim::RayTracer's set_ray_hit does.
inline void set_ray_hit(const FloatRays& rays, std::size_t index, RTCRayHit& rh) {
    rh.ray.org_x = rays.origin[0];
    rh.ray.org_y = rays.origin[1];
    rh.ray.org_z = rays.origin[2];
    rh.ray.dir_x = rays.dir_x[index];
    rh.ray.dir_y = rays.dir_y[index];
    rh.ray.dir_z = rays.dir_z[index];
    rh.ray.tnear = 0.0f;
    rh.ray.tfar = kInfF;
    rh.ray.time = 0.0f;
    rh.ray.mask = 0xFFFFFFFFu;
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
}

template <int K>
struct Packet;
template <>
struct Packet<8> {
    using RayHit = RTCRayHit8;
    static void intersect(const int* valid, RTCScene scene, RTCIntersectContext* context,
                          RayHit* rh) {
        rtcIntersect8(valid, scene, context, rh);
    }
};
template <>
struct Packet<16> {
    using RayHit = RTCRayHit16;
    static void intersect(const int* valid, RTCScene scene, RTCIntersectContext* context,
                          RayHit* rh) {
        rtcIntersect16(valid, scene, context, rh);
    }
};

// One packet of kRows x kCols pixels with its top-left pixel at (i0, j0), clipped to
// the tile [i0, i_end) x [j0, j_end); lanes outside the tile or without a ray are
// inactive.
template <int kRows, int kCols, bool kIds>
void trace_block(RTCScene scene, RTCIntersectContext& context, const FloatRays& rays, int i0,
                 int j0, int i_end, int j_end, const Output& out) {
    constexpr int K = kRows * kCols;
    using P = Packet<K>;
    alignas(64) typename P::RayHit rh;
    alignas(64) int valid[K];
    std::size_t index[K];
    for (int k = 0; k < K; ++k) {
        const int i = i0 + k % kCols;
        const int j = j0 + k / kCols;
        const bool inside = i < i_end && j < j_end;
        index[k] = inside ? static_cast<std::size_t>(j) * rays.width + i : 0;
        valid[k] = inside && rays.valid[index[k]] ? -1 : 0;
        rh.ray.org_x[k] = rays.origin[0];
        rh.ray.org_y[k] = rays.origin[1];
        rh.ray.org_z[k] = rays.origin[2];
        rh.ray.dir_x[k] = rays.dir_x[index[k]];
        rh.ray.dir_y[k] = rays.dir_y[index[k]];
        rh.ray.dir_z[k] = rays.dir_z[index[k]];
        rh.ray.tnear[k] = 0.0f;
        rh.ray.tfar[k] = kInfF;
        rh.ray.time[k] = 0.0f;
        rh.ray.mask[k] = 0xFFFFFFFFu;
        rh.ray.id[k] = 0;
        rh.ray.flags[k] = 0;
        rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
        rh.hit.primID[k] = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
    }
    P::intersect(valid, scene, &context, &rh);
    for (int k = 0; k < K; ++k) {
        if (valid[k]) store<kIds>(out, index[k], rh.ray.tfar[k], rh.hit.instID[0][k]);
    }
}

template <int kRows, int kCols, bool kIds>
void trace_tile_packets(RTCScene scene, const FloatRays& rays, const Tile& tile,
                        const Output& out) {
    RTCIntersectContext context = coherent_context();
    for (int j = tile.j0; j < tile.j1; j += kRows) {
        for (int i = tile.i0; i < tile.i1; i += kCols) {
            trace_block<kRows, kCols, kIds>(scene, context, rays, i, j, tile.i1, tile.j1, out);
        }
    }
}

// One rtcIntersect1M call for the whole tile, rays in row-major order or, if kBlocks,
// in 4x4 blocks (so that Embree's repacking of consecutive rays into packets gets the
// same square footprints as rtcIntersect16 on 4x4 blocks).
template <bool kBlocks, bool kIds>
void trace_tile_stream(RTCScene scene, const FloatRays& rays, const Tile& tile, const Output& out) {
    RTCIntersectContext context = coherent_context();
    alignas(64) RTCRayHit batch[sensors::kTileSize * sensors::kTileSize];
    std::size_t index[sensors::kTileSize * sensors::kTileSize];
    unsigned n = 0;
    const auto add = [&](int i, int j) {
        const std::size_t p = static_cast<std::size_t>(j) * rays.width + i;
        if (!rays.valid[p]) return;
        set_ray_hit(rays, p, batch[n]);
        index[n++] = p;
    };
    if constexpr (kBlocks) {
        for (int bj = tile.j0; bj < tile.j1; bj += 4) {
            for (int bi = tile.i0; bi < tile.i1; bi += 4) {
                for (int j = bj; j < std::min(bj + 4, tile.j1); ++j) {
                    for (int i = bi; i < std::min(bi + 4, tile.i1); ++i) add(i, j);
                }
            }
        }
    } else {
        for (int j = tile.j0; j < tile.j1; ++j) {
            for (int i = tile.i0; i < tile.i1; ++i) add(i, j);
        }
    }
    rtcIntersect1M(scene, &context, batch, n, sizeof(RTCRayHit));
    for (unsigned k = 0; k < n; ++k) {
        store<kIds>(out, index[k], batch[k].ray.tfar, batch[k].hit.instID[0]);
    }
}

template <bool kIds>
void trace_tile_single(RTCScene scene, const FloatRays& rays, const Tile& tile, const Output& out) {
    RTCIntersectContext context = coherent_context();
    for (int j = tile.j0; j < tile.j1; ++j) {
        for (int i = tile.i0; i < tile.i1; ++i) {
            const std::size_t p = static_cast<std::size_t>(j) * rays.width + i;
            if (!rays.valid[p]) continue;
            alignas(16) RTCRayHit rh;
            set_ray_hit(rays, p, rh);
            rtcIntersect1(scene, &context, &rh);
            store<kIds>(out, p, rh.ray.tfar, rh.hit.instID[0]);
        }
    }
}

template <bool kIds>
void trace_tile(RTCScene scene, const FloatRays& rays, RawMethod method, const Tile& tile,
                const Output& out) {
    switch (method) {
        case RawMethod::kPacket8:
            return trace_tile_packets<2, 4, kIds>(scene, rays, tile, out);
        case RawMethod::kPacket16:
            return trace_tile_packets<4, 4, kIds>(scene, rays, tile, out);
        case RawMethod::kStream:
            return trace_tile_stream<false, kIds>(scene, rays, tile, out);
        case RawMethod::kStreamBlocks:
            return trace_tile_stream<true, kIds>(scene, rays, tile, out);
        case RawMethod::kSingle:
            return trace_tile_single<kIds>(scene, rays, tile, out);
    }
}

}  // namespace

FloatRays make_float_rays(const sim::CameraModel& model, const sim::Affine3d& world_from_camera) {
    FloatRays rays;
    rays.width = model.width();
    rays.height = model.height();
    const sim::Vec3d origin = world_from_camera.translation();
    for (int c = 0; c < 3; ++c) rays.origin[c] = static_cast<float>(origin[c]);
    const sim::Mat3d rotation = world_from_camera.linear();
    const std::size_t n = model.pixel_rays().size();
    rays.dir_x.assign(n, 0.0f);
    rays.dir_y.assign(n, 0.0f);
    rays.dir_z.assign(n, 1.0f);
    rays.valid.assign(n, 0);
    for (std::size_t p = 0; p < n; ++p) {
        const sim::Vec3d& d_cam = model.pixel_rays()[p];
        if (!d_cam.allFinite()) continue;
        // The same expression as render_ground_truth's direction, rounded as RayTracer does.
        const sim::Vec3d d = rotation * d_cam;
        rays.dir_x[p] = static_cast<float>(d.x());
        rays.dir_y[p] = static_cast<float>(d.y());
        rays.dir_z[p] = static_cast<float>(d.z());
        rays.valid[p] = 1;
        ++rays.valid_count;
    }
    return rays;
}

std::string_view raw_method_name(RawMethod method) {
    switch (method) {
        case RawMethod::kPacket8:
            return "raw rtcIntersect8, 2x4 packets";
        case RawMethod::kPacket16:
            return "raw rtcIntersect16, 4x4 packets";
        case RawMethod::kStream:
            return "raw rtcIntersect1M, 256-ray tiles, row order";
        case RawMethod::kStreamBlocks:
            return "raw rtcIntersect1M, 256-ray tiles, 4x4 order";
        case RawMethod::kSingle:
            return "raw rtcIntersect1, one by one";
    }
    return "?";
}

std::string embree_description(void* native_scene) {
    // rtcGetSceneDevice adds a reference to the device; released below.
    RTCDevice device = rtcGetSceneDevice(static_cast<RTCScene>(native_scene));
    const auto yes_no = [&](RTCDeviceProperty p) {
        return rtcGetDeviceProperty(device, p) ? "yes" : "no";
    };
    std::string text = std::string("Embree ") + RTC_VERSION_STRING + ", native packets 4/8/16: " +
                       yes_no(RTC_DEVICE_PROPERTY_NATIVE_RAY4_SUPPORTED) + "/" +
                       yes_no(RTC_DEVICE_PROPERTY_NATIVE_RAY8_SUPPORTED) + "/" +
                       yes_no(RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED);
    rtcReleaseDevice(device);
    return text;
}

void trace_raw(void* native_scene, const FloatRays& rays, RawMethod method, std::span<float> t,
               std::span<std::uint32_t> instance) {
    const std::size_t n = static_cast<std::size_t>(rays.width) * rays.height;
    DS_CHECK(t.size() == n && (instance.empty() || instance.size() == n), "{} {} {}", n, t.size(),
             instance.size());
    auto* scene = static_cast<RTCScene>(native_scene);
    const Output out{t, instance};
    // A fixed grid of kTileSize x kTileSize tiles, one task each, as render_ground_truth
    // splits the image (it runs the same tiles through a 1-D range).
    constexpr int kTile = sensors::kTileSize;
    const int tiles_x = (rays.width + kTile - 1) / kTile;
    const int tiles_y = (rays.height + kTile - 1) / kTile;
    const auto body = [&](const tbb::blocked_range2d<int>& tiles) {
        for (int ty = tiles.rows().begin(); ty < tiles.rows().end(); ++ty) {
            for (int tx = tiles.cols().begin(); tx < tiles.cols().end(); ++tx) {
                const Tile tile{tx * kTile, std::min(rays.width, (tx + 1) * kTile), ty * kTile,
                                std::min(rays.height, (ty + 1) * kTile)};
                if (instance.empty()) {
                    trace_tile<false>(scene, rays, method, tile, out);
                } else {
                    trace_tile<true>(scene, rays, method, tile, out);
                }
            }
        }
    };
    tbb::parallel_for(tbb::blocked_range2d<int>(0, tiles_y, 1, 0, tiles_x, 1), body,
                      tbb::simple_partitioner());
}

}  // namespace depthsim::bench
