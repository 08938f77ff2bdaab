#pragma once
// Ground truth of one camera view: the ray through every pixel centre (through the
// distortion model, so ground truth lies on the same distorted grid as the image),
// traced in coherent 16x16 tiles as 4x4-pixel Embree packets, each hit completed in
// double precision (sim::Scene::ground_truth_hits). Channels (camera frame,
// sim/conventions.h):
//
//   Z              m    z-depth of the surface point; +inf where no surface
//   range          m    distance from the camera centre; +inf where no surface
//   P.X P.Y P.Z    m    surface point; +inf where no surface
//   N.X N.Y N.Z    1    unit shading normal facing the camera; NaN where no surface
//   u v            1    texture coordinates (TEXCOORD_0); NaN where none
//   instance       id   1-based instance index; 0 where no surface
//   material       id   1-based material index; 0 where no surface
//
// and, for a thin lens, add_circle_of_confusion()'s channel:
//
//   coc_px         px   circle-of-confusion diameter at the ground-truth depth Z

#include "sensors/camera/lens.h"
#include "sensors/camera/pixel_tiles.h"
#include "sim/camera_model.h"
#include "sim/frame.h"
#include "sim/math.h"
#include "sim/scene.h"
#include "sim/simd.h"

#include <array>
#include <optional>
#include <string_view>
#include <vector>

namespace depthsim::sensors {

/// The groups of ground-truth channels (listed above) a render may write; a camera's
/// scene-file key "ground_truth_channels" names them as kGroundTruthChannelNames does.
enum class GroundTruthChannel { kZ, kRange, kPoint, kNormal, kUv, kInstance, kMaterial };
inline constexpr int kGroundTruthChannelCount = 7;

/// The scene-file names of the groups, in GroundTruthChannel's order: "Z", "range", "P"
/// (P.X, P.Y, P.Z), "N" (N.X, N.Y, N.Z), "uv" (u, v), "instance", "material".
inline constexpr std::array<std::string_view, kGroundTruthChannelCount> kGroundTruthChannelNames{
    "Z", "range", "P", "N", "uv", "instance", "material"};

/// A set of GroundTruthChannel groups.
class GroundTruthChannels {
  public:
    /// Every group.
    static GroundTruthChannels all() {
        return GroundTruthChannels((1u << kGroundTruthChannelCount) - 1);
    }
    static GroundTruthChannels none() { return GroundTruthChannels(0); }
    bool has(GroundTruthChannel c) const { return (m_bits >> static_cast<int>(c) & 1u) != 0; }
    bool empty() const { return m_bits == 0; }
    void add(GroundTruthChannel c) { m_bits |= 1u << static_cast<int>(c); }
    bool operator==(const GroundTruthChannels&) const = default;

  private:
    explicit GroundTruthChannels(unsigned bits) : m_bits(bits) {}
    unsigned m_bits;
};

/// The group a scene file names `name` ("Z", "range", "P", "N", "uv", "instance",
/// "material"), or nullopt.
std::optional<GroundTruthChannel> ground_truth_channel(std::string_view name);

struct GroundTruthOptions {
    /// Write the channels of `which` (listed above) into the frame: channels it already
    /// has (a frame reused from the previous render) are overwritten in place, the
    /// others are added. The work a group needs alone (interpolating normals or texture
    /// coordinates) is skipped when it is not asked for.
    bool channels = true;
    GroundTruthChannels which = GroundTruthChannels::all();
    /// If set, receives the camera-frame surface point of every pixel in double
    /// precision (+inf where no surface), for tests and exact downstream use.
    std::vector<sim::Vec3d>* points_cam = nullptr;
    /// If set (with points_cam), receives the 0-based instance of every pixel's surface
    /// (sim::kNoId where none).
    std::vector<std::uint32_t>* instances = nullptr;
    /// The SIMD level of the kernels (all give the same bits); unset: sim::simd_level().
    std::optional<sim::SimdLevel> simd;
    /// Only the rows [row_begin, row_end) (-1: to the last), the others left as they are
    /// (a rolling shutter renders each row with the scene at its own time).
    int row_begin = 0;
    int row_end = -1;
};

/// Renders the ground truth of `model` at `world_from_camera` into `frame` (sized
/// like the model); every pixel of the options' rows of every channel written is set. Thread-safe; uses TBB.
/// Throws InternalError if the frame has a channel of that name of another type.
void render_ground_truth(const sim::Scene& scene, const sim::CameraModel& model,
                         const sim::Affine3d& world_from_camera, const GroundTruthOptions& options,
                         sim::Frame& frame);

/// Adds the thin-lens channel coc_px (px, photosites of `pitch_m` metres) from the
/// frame's ground-truth Z, which render_ground_truth() wrote.
void add_circle_of_confusion(const Lens& lens, double pitch_m, sim::Frame& frame);

}  // namespace depthsim::sensors
