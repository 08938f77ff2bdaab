#include "sensors/camera/ground_truth_render.h"

#include "sim/error.h"
#include "sim/parallel.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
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

// The frame's ground-truth planes. Each render writes every pixel of every plane, so
// planes already in the frame (a frame reused for the next render) are overwritten
// in place; missing ones are allocated, one TBB task each, so that with N threads
// the first touch of their pages is spread over N cores.
struct Planes {
    std::array<float*, kFloatPlanes> f{};
    std::array<std::uint32_t*, kIdPlanes> id{};
};

Planes frame_planes(sim::Frame& frame) {
    const std::size_t n = frame.pixel_count();
    std::array<sim::Channel, kFloatPlanes + kIdPlanes> fresh;
    std::array<bool, kFloatPlanes + kIdPlanes> missing{};
    for (int c = 0; c < kFloatPlanes + kIdPlanes; ++c) {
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

// One tile's channels, row-major with rows of kTileSize, so that each plane row of
// the tile leaves as one contiguous copy (a cache line per plane row) instead of
// twelve scattered stores per pixel.
struct TilePlanes {
    alignas(64) float f[kFloatPlanes][kTilePixels];
    alignas(64) std::uint32_t id[kIdPlanes][kTilePixels];

    void clear() {
        for (int c = 0; c < kFloatPlanes; ++c) std::fill_n(f[c], kTilePixels, kFloatSpecs[c].fill);
        for (int c = 0; c < kIdPlanes; ++c) std::fill_n(id[c], kTilePixels, 0u);
    }
    // The ray has unit length, so its parameter is the range; the point lies exactly
    // on the pixel's ray, whatever the rounding of t.
    void set(int i, const sim::GroundTruthHit& hit, const Vec3d& p) {
        f[kZ][i] = static_cast<float>(p.z());
        f[kRange][i] = static_cast<float>(hit.t);
        f[kPx][i] = static_cast<float>(p.x());
        f[kPy][i] = static_cast<float>(p.y());
        f[kPz][i] = static_cast<float>(p.z());
        f[kNx][i] = static_cast<float>(hit.shading_normal.x());
        f[kNy][i] = static_cast<float>(hit.shading_normal.y());
        f[kNz][i] = static_cast<float>(hit.shading_normal.z());
        f[kU][i] = static_cast<float>(hit.texcoord.x());
        f[kV][i] = static_cast<float>(hit.texcoord.y());
        id[kInstance][i] = hit.instance + 1;
        id[kMaterial][i] = hit.material + 1;
    }
    // Copies the tile's rows into the frame's planes; the tile is [x0, x1) x [y0, y1).
    void store(const Planes& planes, int width, int x0, int x1, int y0, int y1) const {
        const std::size_t count = static_cast<std::size_t>(x1 - x0);
        for (int j = y0; j < y1; ++j) {
            const std::size_t to = static_cast<std::size_t>(j) * width + x0;
            const int from = (j - y0) * kTileSize;
            if (count == kTileSize) {  // a constant length: inlined vector moves, no call
                for (int c = 0; c < kFloatPlanes; ++c) {
                    std::memcpy(planes.f[c] + to, f[c] + from, sizeof(float) * kTileSize);
                }
                for (int c = 0; c < kIdPlanes; ++c) {
                    std::memcpy(planes.id[c] + to, id[c] + from, sizeof(std::uint32_t) * kTileSize);
                }
                continue;
            }
            for (int c = 0; c < kFloatPlanes; ++c)
                std::copy_n(f[c] + from, count, planes.f[c] + to);
            for (int c = 0; c < kIdPlanes; ++c) std::copy_n(id[c] + from, count, planes.id[c] + to);
        }
    }
};

// One tile's rays, hits and completed hits; `pixel[k]` is ray k's pixel index and
// `local[k]` its index in the tile.
struct TileWork {
    std::array<Vec3d, kTilePixels> directions;
    std::array<sim::RayHit, kTilePixels> hits;
    std::array<sim::GroundTruthHit, kTilePixels> truth;
    std::array<std::size_t, kTilePixels> pixel;
    std::array<int, kTilePixels> local;
    TilePlanes planes;
};

// What every tile of one render reads and where it writes.
struct GroundTruthPass {
    const sim::Scene& scene;
    const std::vector<Vec3d>& pixel_rays;  // camera frame
    Vec3d origin;                          // the camera centre, world frame
    sim::Mat3d world_from_camera_rotation;
    sim::Mat3d camera_from_world_rotation;
    int width = 0;
    bool channels = false;    // write the channels
    Planes planes{};          // written when `channels`
    Vec3d* points = nullptr;  // camera-frame points, if asked for
};

// Gathers the world rays of the tile's pixels that have one into `w`, in 4x4 blocks
// in row order within the tile: the tracer packs 16 consecutive rays into one packet,
// and square blocks are more coherent than row strips. Returns how many.
std::size_t gather_rays(const GroundTruthPass& pass, const PixelTile& t, TileWork& w) {
    std::size_t n = 0;
    for (int by = t.y0; by < t.y1; by += 4) {
        for (int bx = t.x0; bx < t.x1; bx += 4) {
            for (int j = by; j < std::min(by + 4, t.y1); ++j) {
                for (int i = bx; i < std::min(bx + 4, t.x1); ++i) {
                    const std::size_t index = static_cast<std::size_t>(j) * pass.width + i;
                    const Vec3d& d_cam = pass.pixel_rays[index];
                    if (!d_cam.allFinite()) {  // no ray maps onto this pixel
                        if (pass.points) pass.points[index] = Vec3d::Constant(sim::kInf);
                        continue;
                    }
                    w.directions[n] = pass.world_from_camera_rotation * d_cam;
                    w.pixel[n] = index;
                    w.local[n] = (j - t.y0) * kTileSize + (i - t.x0);
                    ++n;
                }
            }
        }
    }
    return n;
}

// Traces one tile's rays, completes their hits, and writes the tile's channels and points.
void render_tile(const GroundTruthPass& pass, const PixelTile& t) {
    TileWork w;
    const std::size_t n = gather_rays(pass, t, w);
    const std::span directions(w.directions.data(), n);
    const std::span hits(w.hits.data(), n);
    pass.scene.tracer().intersect_coherent(pass.origin, directions, hits);
    if (!pass.channels && pass.points == nullptr) return;
    const std::span truth(w.truth.data(), n);
    pass.scene.ground_truth_hits(pass.origin, directions, hits, pass.camera_from_world_rotation,
                                 truth);
    if (pass.channels) w.planes.clear();
    for (std::size_t k = 0; k < n; ++k) {
        const std::size_t index = w.pixel[k];
        const bool hit = truth[k].instance != sim::kNoId;
        const Vec3d p = truth[k].t * pass.pixel_rays[index];
        if (pass.channels && hit) w.planes.set(w.local[k], truth[k], p);
        if (pass.points) pass.points[index] = hit ? p : Vec3d::Constant(sim::kInf);
    }
    if (pass.channels) w.planes.store(pass.planes, pass.width, t.x0, t.x1, t.y0, t.y1);
}

}  // namespace

void render_ground_truth(const sim::Scene& scene, const sim::CameraModel& model,
                         const sim::Affine3d& world_from_camera, const GroundTruthOptions& options,
                         sim::Frame& frame) {
    const int width = model.width();
    const int height = model.height();
    DS_CHECK(frame.width() == width && frame.height() == height, "frame {}x{}, camera {}x{}",
             frame.width(), frame.height(), width, height);
    GroundTruthPass pass{.scene = scene,
                         .pixel_rays = model.pixel_rays(),
                         .origin = world_from_camera.translation(),
                         .world_from_camera_rotation = world_from_camera.linear(),
                         .camera_from_world_rotation = world_from_camera.linear().transpose(),
                         .width = width,
                         .channels = options.channels};
    if (options.channels) pass.planes = frame_planes(frame);
    // Every pixel is written by the tiles; resize() leaves Eigen vectors uninitialised,
    // so the pages are first touched by the tiles, in parallel.
    if (options.points_cam) {
        options.points_cam->resize(frame.pixel_count());
        pass.points = options.points_cam->data();
    }
    // Pixels are independent, so the order tiles run in cannot change any result.
    for_each_tile(width, height, [&](const PixelTile& tile) { render_tile(pass, tile); });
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
