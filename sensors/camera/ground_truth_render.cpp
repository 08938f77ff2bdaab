#include "sensors/camera/ground_truth_render.h"

#include "sim/error.h"
#include "sim/parallel.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <limits>
#include <span>
#include <string>

namespace depthsim::sensors {

using sim::kInfF;
using sim::kNaNF;
using sim::Vec3d;

namespace {

constexpr int kTilePixels = kTileSize * kTileSize;

// The channels (ground_truth_render.h), in the order they are added.
constexpr int kZ = 0, kRange = 1, kPx = 2, kPy = 3, kPz = 4, kNx = 5, kNy = 6, kNz = 7, kU = 8,
              kV = 9, kFloatPlanes = 10;
constexpr int kInstance = 0, kMaterial = 1, kIdPlanes = 2;

struct PlaneSpec {
    const char* name;
    const char* unit;
    const char* description;
    float fill;  // "no surface"
};

constexpr std::array<PlaneSpec, kFloatPlanes> kFloatSpecs{{
    {"Z", "m", "z-depth along the optical axis", kInfF},
    {"range", "m", "distance from the camera centre", kInfF},
    {"P.X", "m", "surface point, camera frame x (right)", kInfF},
    {"P.Y", "m", "surface point, camera frame y (down)", kInfF},
    {"P.Z", "m", "surface point, camera frame z (forward)", kInfF},
    {"N.X", "", "unit surface normal facing the camera, x", kNaNF},
    {"N.Y", "", "unit surface normal facing the camera, y", kNaNF},
    {"N.Z", "", "unit surface normal facing the camera, z", kNaNF},
    {"u", "", "texture coordinate u (TEXCOORD_0)", kNaNF},
    {"v", "", "texture coordinate v (TEXCOORD_0)", kNaNF},
}};
constexpr std::array<PlaneSpec, kIdPlanes> kIdSpecs{{
    {"instance", "id", "1-based instance id, 0 = no surface", 0.0f},
    {"material", "id", "1-based material id, 0 = no surface", 0.0f},
}};

// The group (GroundTruthChannel) each plane belongs to: float planes, then id planes.
constexpr std::array<GroundTruthChannel, kFloatPlanes + kIdPlanes> kPlaneGroup{
    GroundTruthChannel::kZ,      GroundTruthChannel::kRange,    GroundTruthChannel::kPoint,
    GroundTruthChannel::kPoint,  GroundTruthChannel::kPoint,    GroundTruthChannel::kNormal,
    GroundTruthChannel::kNormal, GroundTruthChannel::kNormal,   GroundTruthChannel::kUv,
    GroundTruthChannel::kUv,     GroundTruthChannel::kInstance, GroundTruthChannel::kMaterial};

// The frame's ground-truth planes that were asked for (nullptr: not asked for). Each
// render writes every pixel of every plane asked for, so
// planes already in the frame (a frame reused for the next render) are overwritten in
// place; missing ones are allocated, one TBB task each, so that with N threads the first
// touch of their pages is spread over N cores.
struct Planes {
    std::array<float*, kFloatPlanes> f{};
    std::array<std::uint32_t*, kIdPlanes> id{};
};

Planes frame_planes(sim::Frame& frame, GroundTruthChannels which) {
    const std::size_t n = frame.pixel_count();
    std::array<sim::Channel, kFloatPlanes + kIdPlanes> fresh;
    std::array<bool, kFloatPlanes + kIdPlanes> missing{};
    for (int c = 0; c < kFloatPlanes + kIdPlanes; ++c) {
        if (!which.has(kPlaneGroup[c])) continue;
        const PlaneSpec& spec = c < kFloatPlanes ? kFloatSpecs[c] : kIdSpecs[c - kFloatPlanes];
        const sim::Channel* existing = frame.find(spec.name);
        const sim::ChannelType type =
            c < kFloatPlanes ? sim::ChannelType::kFloat32 : sim::ChannelType::kUint32;
        DS_CHECK(existing == nullptr || existing->type() == type, "channel '{}' has another type",
                 spec.name);
        missing[c] = existing == nullptr;
    }
    sim::parallel_for(0, kFloatPlanes + kIdPlanes, [&](int c) {
        if (!missing[c]) return;
        if (c < kFloatPlanes) {
            const PlaneSpec& s = kFloatSpecs[c];
            fresh[c] = {s.name, s.unit, s.description, std::vector<float>(n, s.fill)};
        } else {
            const PlaneSpec& s = kIdSpecs[c - kFloatPlanes];
            fresh[c] = {s.name, s.unit, s.description, std::vector<std::uint32_t>(n, 0u)};
        }
    });
    Planes planes;
    for (int c = 0; c < kFloatPlanes + kIdPlanes; ++c) {
        if (!which.has(kPlaneGroup[c])) continue;
        const PlaneSpec& spec = c < kFloatPlanes ? kFloatSpecs[c] : kIdSpecs[c - kFloatPlanes];
        if (missing[c]) frame.add(std::move(fresh[c]));
        sim::Channel& channel = *frame.find(spec.name);
        if (c < kFloatPlanes) {
            planes.f[c] = std::get<std::vector<float>>(channel.data).data();
        } else {
            planes.id[c - kFloatPlanes] = std::get<std::vector<std::uint32_t>>(channel.data).data();
        }
    }
    return planes;
}

// A tile's rays, one lane per pixel, in 4x4-pixel blocks in row order within the tile
// and pixels in row order within a block: the tracer packs 16 consecutive lanes into
// one packet, and square blocks are more coherent than row strips. Lanes outside the
// image, or whose pixel no ray maps onto, trace nothing and read as misses.
constexpr int kLanes = kTileSize * kTileSize;
constexpr int kBlocksPerRow = kTileSize / 4;
static_assert(kTileSize % 4 == 0);

constexpr int lane_x(int k) { return (k / 16 % kBlocksPerRow) * 4 + k % 4; }
constexpr int lane_y(int k) { return (k / 16 / kBlocksPerRow) * 4 + k % 16 / 4; }
// The first lane of the 4 pixels (x, y), (x + 1, y), ... of a tile, x a multiple of 4.
constexpr int row_lane(int x, int y) { return ((y / 4) * kBlocksPerRow + x / 4) * 16 + y % 4 * 4; }

// One tile's work, structure of arrays by lane.
struct TileWork {
    // The pixel's ray: camera frame and world frame in double, and as traced in float.
    alignas(64) double cam_x[kLanes], cam_y[kLanes], cam_z[kLanes];
    alignas(64) double world_x[kLanes], world_y[kLanes], world_z[kLanes];
    alignas(64) float ray_x[kLanes], ray_y[kLanes], ray_z[kLanes];
    alignas(64) std::int32_t valid[kLanes];  // -1: trace the lane (Embree's convention)
    // Embree's hits.
    alignas(64) float hit_t[kLanes], hit_b1[kLanes], hit_b2[kLanes];
    alignas(64) std::uint32_t hit_instance[kLanes], hit_geometry[kLanes], hit_primitive[kLanes];
    // The completed hits.
    alignas(64) double t[kLanes], nx[kLanes], ny[kLanes], nz[kLanes], u[kLanes], v[kLanes];
    alignas(64) std::uint32_t instance[kLanes], material[kLanes];
    // The channels, by lane.
    alignas(64) float f[kFloatPlanes][kLanes];
    alignas(64) std::uint32_t id[kIdPlanes][kLanes];
};

// What every tile of one render reads and where it writes.
struct GroundTruthPass {
    const sim::Scene& scene;
    const std::vector<Vec3d>& pixel_rays;  // camera frame
    Vec3d origin;                          // the camera centre, world frame
    double world_from_camera[9];           // rotation, row-major
    sim::Mat3d camera_from_world_rotation;
    int width = 0;
    sim::SimdLevel simd = sim::SimdLevel::kScalar;
    bool channels = false;               // write the channels asked for
    bool normals = false;                // complete the shading normals (N asked for)
    bool texcoords = false;              // complete the texture coordinates (uv asked for)
    Planes planes{};                     // written when `channels`
    Vec3d* points = nullptr;             // camera-frame points, if asked for
    std::uint32_t* instances = nullptr;  // their instances (with points), if asked for
};

// Sets every lane's ray: the pixel's camera-frame ray, rotated to the world (the three
// products of each row summed left to right) and rounded to float for Embree. Lanes
// outside the image or whose pixel no ray maps onto (NaN in the table) trace nothing.
void gather_rays(const GroundTruthPass& pass, const PixelTile& t, TileWork& w) {
    constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
    for (int y = 0; y < kTileSize; ++y) {
        const int j = t.y0 + y;
        const std::size_t row_start = j < t.y1 ? static_cast<std::size_t>(j) * pass.width : 0;
        const Vec3d* row = pass.pixel_rays.data() + row_start;
        // The next tile of the row is most likely this thread's next: its rays are
        // fetched from memory while this tile is traced.
        if (j < t.y1 && t.x1 + kTileSize <= pass.width) {
            const double* next = row[t.x1].data();
            for (int q = 0; q < 3 * kTileSize; q += 8) __builtin_prefetch(next + q);
        }
        for (int x = 0; x < kTileSize; ++x) {
            const int k = row_lane(x & ~3, y) + (x & 3);
            const bool inside = t.x0 + x < t.x1 && j < t.y1;
            const Vec3d d = inside ? row[t.x0 + x] : Vec3d::Constant(kNaN);
            w.cam_x[k] = d.x(), w.cam_y[k] = d.y(), w.cam_z[k] = d.z();
        }
    }
    // Local copies: the compiler need not assume the stores below change them.
    const auto [r0, r1, r2, r3, r4, r5, r6, r7, r8] = pass.world_from_camera;
    constexpr double kMax = std::numeric_limits<double>::max();
    for (int k = 0; k < kLanes; ++k) {
        // Finite as |x| <= max (false for NaN), with `&` and selects: the loop vectorises.
        const bool active = (std::fabs(w.cam_x[k]) <= kMax) & (std::fabs(w.cam_y[k]) <= kMax) &
                            (std::fabs(w.cam_z[k]) <= kMax);
        const double cx = active ? w.cam_x[k] : 0.0, cy = active ? w.cam_y[k] : 0.0,
                     cz = active ? w.cam_z[k] : 1.0;
        const double wx = r0 * cx + r1 * cy + r2 * cz;
        const double wy = r3 * cx + r4 * cy + r5 * cz;
        const double wz = r6 * cx + r7 * cy + r8 * cz;
        w.cam_x[k] = cx, w.cam_y[k] = cy, w.cam_z[k] = cz;
        w.world_x[k] = wx, w.world_y[k] = wy, w.world_z[k] = wz;
        w.ray_x[k] = static_cast<float>(wx);
        w.ray_y[k] = static_cast<float>(wy);
        w.ray_z[k] = static_cast<float>(wz);
        w.valid[k] = active ? -1 : 0;
    }
}

// The channels of every lane. The ray has unit length, so its parameter is the range;
// the point t * ray lies exactly on the pixel's ray, whatever the rounding of t. A miss
// has instance and material kNoId, so their 1-based ids are 0 there.
void convert_lanes(const GroundTruthPass& pass, TileWork& w) {
    for (int k = 0; k < kLanes; ++k) {
        const bool hit = w.instance[k] != sim::kNoId;
        const double t = w.t[k];
        w.f[kZ][k] = hit ? static_cast<float>(t * w.cam_z[k]) : kInfF;
        w.f[kRange][k] = hit ? static_cast<float>(t) : kInfF;
        w.f[kPx][k] = hit ? static_cast<float>(t * w.cam_x[k]) : kInfF;
        w.f[kPy][k] = hit ? static_cast<float>(t * w.cam_y[k]) : kInfF;
        w.f[kPz][k] = w.f[kZ][k];
        w.id[kInstance][k] = w.instance[k] + 1;
        w.id[kMaterial][k] = w.material[k] + 1;
    }
    if (pass.normals) {
        for (int k = 0; k < kLanes; ++k) {
            const bool hit = w.instance[k] != sim::kNoId;
            w.f[kNx][k] = hit ? static_cast<float>(w.nx[k]) : kNaNF;
            w.f[kNy][k] = hit ? static_cast<float>(w.ny[k]) : kNaNF;
            w.f[kNz][k] = hit ? static_cast<float>(w.nz[k]) : kNaNF;
        }
    }
    if (pass.texcoords) {
        for (int k = 0; k < kLanes; ++k) {
            const bool hit = w.instance[k] != sim::kNoId;
            w.f[kU][k] = hit ? static_cast<float>(w.u[k]) : kNaNF;
            w.f[kV][k] = hit ? static_cast<float>(w.v[k]) : kNaNF;
        }
    }
}

// Copies the tile's channels into the frame's planes, 4 pixels (one block row) at a time.
void store_lanes(const TileWork& w, const Planes& planes, int width, const PixelTile& t) {
    for (int y = 0; y < t.y1 - t.y0; ++y) {
        const std::size_t row = static_cast<std::size_t>(t.y0 + y) * width + t.x0;
        for (int x = 0; x < t.x1 - t.x0; x += 4) {
            const int lane = row_lane(x, y);
            const std::size_t to = row + x;
            const int count = std::min(4, t.x1 - t.x0 - x);
            for (int c = 0; c < kFloatPlanes; ++c) {
                if (planes.f[c] == nullptr) continue;
                if (count == 4) {  // a constant length: an inlined vector move, no call
                    std::memcpy(planes.f[c] + to, w.f[c] + lane, 4 * sizeof(float));
                } else {
                    std::copy_n(w.f[c] + lane, count, planes.f[c] + to);
                }
            }
            for (int c = 0; c < kIdPlanes; ++c) {
                if (planes.id[c] == nullptr) continue;
                if (count == 4) {
                    std::memcpy(planes.id[c] + to, w.id[c] + lane, 4 * sizeof(std::uint32_t));
                } else {
                    std::copy_n(w.id[c] + lane, count, planes.id[c] + to);
                }
            }
        }
    }
}

// The camera-frame point of every pixel of the tile, +inf where no surface.
void store_points(const TileWork& w, Vec3d* points, std::uint32_t* instances, int width,
                  const PixelTile& t) {
    for (int k = 0; k < kLanes; ++k) {
        const int i = t.x0 + lane_x(k);
        const int j = t.y0 + lane_y(k);
        if (i >= t.x1 || j >= t.y1) continue;
        const bool hit = w.instance[k] != sim::kNoId;
        const std::size_t index = static_cast<std::size_t>(j) * width + i;
        points[index] = hit ? Vec3d(w.t[k] * w.cam_x[k], w.t[k] * w.cam_y[k], w.t[k] * w.cam_z[k])
                            : Vec3d::Constant(sim::kInf);
        if (instances != nullptr) instances[index] = w.instance[k];
    }
}

// Traces one tile's rays, completes their hits, and writes the tile's channels and points.
void render_tile(const GroundTruthPass& pass, const PixelTile& t) {
    TileWork w;
    gather_rays(pass, t, w);
    const sim::CoherentHits hits{w.hit_t,        w.hit_b1,       w.hit_b2,
                                 w.hit_instance, w.hit_geometry, w.hit_primitive};
    pass.scene.tracer().intersect_coherent(
        pass.origin, sim::CoherentRays{kLanes, w.ray_x, w.ray_y, w.ray_z, w.valid}, hits);
    if (!pass.channels && pass.points == nullptr) return;
    const sim::GroundTruthHits out{w.t,
                                   pass.normals ? w.nx : nullptr,
                                   pass.normals ? w.ny : nullptr,
                                   pass.normals ? w.nz : nullptr,
                                   pass.texcoords ? w.u : nullptr,
                                   pass.texcoords ? w.v : nullptr,
                                   w.instance,
                                   w.material};
    pass.scene.ground_truth_hits(
        pass.origin, sim::GroundTruthRays{kLanes, w.world_x, w.world_y, w.world_z, hits},
        pass.camera_from_world_rotation, out, pass.simd);
    if (pass.channels) {
        convert_lanes(pass, w);
        store_lanes(w, pass.planes, pass.width, t);
    }
    if (pass.points) store_points(w, pass.points, pass.instances, pass.width, t);
}

}  // namespace

void render_ground_truth(const sim::Scene& scene, const sim::CameraModel& model,
                         const sim::Affine3d& world_from_camera, const GroundTruthOptions& options,
                         sim::Frame& frame) {
    const int width = model.width();
    const int height = model.height();
    DS_CHECK(frame.width() == width && frame.height() == height, "frame {}x{}, camera {}x{}",
             frame.width(), frame.height(), width, height);
    GroundTruthPass pass{
        .scene = scene,
        .pixel_rays = model.pixel_rays(),
        .origin = world_from_camera.translation(),
        .world_from_camera = {},
        .camera_from_world_rotation = world_from_camera.linear().transpose(),
        .width = width,
        .simd = options.simd ? *options.simd : sim::simd_level(),
        .channels = options.channels,
        .normals = options.channels && options.which.has(GroundTruthChannel::kNormal),
        .texcoords = options.channels && options.which.has(GroundTruthChannel::kUv)};
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) {
            pass.world_from_camera[3 * r + c] = world_from_camera.linear()(r, c);
        }
    }
    if (options.channels) pass.planes = frame_planes(frame, options.which);
    // Every pixel is written by the tiles; resize() leaves Eigen vectors uninitialised,
    // so the pages are first touched by the tiles, in parallel.
    // (Vectors of the right size are not touched: renders of other rows may share them.)
    if (options.points_cam) {
        if (options.points_cam->size() != frame.pixel_count()) {
            options.points_cam->resize(frame.pixel_count());
        }
        pass.points = options.points_cam->data();
        if (options.instances) {
            if (options.instances->size() != frame.pixel_count()) {
                options.instances->resize(frame.pixel_count());
            }
            pass.instances = options.instances->data();
        }
    }
    // Pixels are independent, so the order tiles run in cannot change any result.
    const int row_end = options.row_end < 0 ? height : options.row_end;
    DS_CHECK(options.row_begin >= 0 && options.row_begin <= row_end && row_end <= height,
             "rows [{}, {}) of {}", options.row_begin, row_end, height);
    if (options.row_begin == 0 && row_end == height) {
        for_each_tile(width, height, [&](const PixelTile& tile) { render_tile(pass, tile); });
        return;
    }
    // The tiles of the rows, clipped to them: the same rays and the same bits per pixel.
    for_each_tile(width, row_end - options.row_begin, [&](PixelTile tile) {
        tile.y0 += options.row_begin;
        tile.y1 += options.row_begin;
        render_tile(pass, tile);
    });
}

std::optional<GroundTruthChannel> ground_truth_channel(std::string_view name) {
    for (int c = 0; c < kGroundTruthChannelCount; ++c) {
        if (name == kGroundTruthChannelNames[c]) return static_cast<GroundTruthChannel>(c);
    }
    return std::nullopt;
}

void add_circle_of_confusion(const Lens& lens, double pitch_m, sim::Frame& frame) {
    const auto z = frame.floats("Z");
    std::vector<float> coc(z.size());
    for (std::size_t i = 0; i < z.size(); ++i) {
        coc[i] = static_cast<float>(circle_of_confusion_px(lens, pitch_m, z[i]));
    }
    frame.add(sim::Channel{"coc_px", "px",
                           "thin-lens circle-of-confusion diameter at the ground-truth depth",
                           std::move(coc)});
}

}  // namespace depthsim::sensors
