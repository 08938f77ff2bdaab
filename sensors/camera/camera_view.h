#pragma once
// One camera view: the camera block's settings (everything but the sensor type)
// and the rendering of one frame of it — image, raw DN, ground truth and the
// camera sidecar keys. Shared by the "camera" sensor and every view of a
// "stereo" rig (sensors/stereo/stereo_sensor.cpp).

#include "sensors/camera/camera_block.h"
#include "sensors/camera/ground_truth_render.h"
#include "sensors/memory_estimate.h"
#include "sensors/pixel/pixel_model.h"
#include "sensors/sensor.h"
#include "sim/camera_model.h"
#include "sim/frame.h"
#include "sim/math.h"
#include "sim/params.h"
#include "sim/pose.h"
#include "sim/scene.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <vector>

namespace depthsim::sensors {

/// A camera block read into values (sensors/camera/camera_sensor.cpp lists the keys).
struct CameraSettings : CameraBlock {
    bool render_image = true;
    bool ground_truth = true;
    /// The ground-truth channels rendered when ground_truth is on (a camera sensor's
    /// "ground_truth_channels"; every view of a rig renders them all).
    GroundTruthChannels ground_truth_channels = GroundTruthChannels::all();
    bool fpn_maps = false;
    /// How the camera moves from camera.world_from_camera at t = 0 (a camera sensor's
    /// "motion"); every frame is rendered at the pose of its time.
    sim::Motion motion;
    /// The camera's place on the rig that carries it (a stereo rig's view; identity: the
    /// camera moves by itself): the rig moves by `motion`, rotating about its own origin.
    sim::Affine3d mount = sim::Affine3d::Identity();
    /// Also write the flow channels (sensors/camera/flow_ground_truth.h; a camera
    /// sensor's "flow").
    bool flow = false;
    /// Rolling shutter (a camera sensor's "readout_s"): row j's exposure starts
    /// j * readout_s / height after the frame's time, and its ground truth is of its own
    /// exposure's middle; 0 is a global shutter.
    double readout_s = 0.0;
    /// Also write mask.motion_blur (a camera sensor's "motion_blur_mask").
    bool motion_blur_mask = false;
};

/// Reads every key of a camera block except "type" (read_camera_block()'s, then image,
/// ground_truth, fpn_maps), recording the defaults; the caller reads its own keys and
/// calls finish(). Throws ConfigError.
CameraSettings read_camera_settings(const sim::Params& block);

/// Renders frames of one camera at a fixed pose. Immutable; thread-safe.
/// What a CameraView of `settings` allocates, built and rendering: the image (radiance in
/// doubles and floats, signal, raw, electrons) and the ground-truth planes, each if on.
MemoryEstimate camera_memory_estimate(const CameraSettings& settings);

class CameraView {
  public:
    /// `settings.camera.world_from_camera` is the view's pose; `settings.pixel`'s
    /// serial number keys its fixed-pattern noise.
    explicit CameraView(CameraSettings settings);

    const CameraSettings& settings() const { return m_s; }
    const sim::CameraModel& model() const { return m_model; }
    const sim::Affine3d& world_from_camera() const { return m_s.camera.world_from_camera; }
    /// The view's pose at scene time `time_s`.
    sim::Affine3d pose_at(double time_s) const {
        if (!m_s.motion.moving()) return m_s.camera.world_from_camera;
        return m_s.motion.at(world_from_rig(), time_s) * m_s.mount;
    }
    /// Where what moves is at t = 0: the rig (or the camera itself).
    sim::Affine3d world_from_rig() const {
        return m_s.camera.world_from_camera * m_s.mount.inverse();
    }
    std::uint32_t max_dn() const { return m_pixel_model.max_dn(); }

    /// Renders the view's frame: radiance, raw and electrons (if the image is on) with
    /// every random number drawn from `stream` (a sensor's stream id, sim/rng.h), and
    /// ground truth (if on), filling `points_cam` with each pixel's camera-frame surface
    /// point in double precision (+inf where none) when given. `sensor_emitters`, if
    /// given, light the image besides the scene's lights (a rig's own projector).
    sim::Frame render(const sim::Scene& scene, const FrameRequest& request, std::uint32_t stream,
                      std::vector<sim::Vec3d>* points_cam = nullptr,
                      const sim::Emitters* sensor_emitters = nullptr) const;

    /// Writes the camera sidecar keys (sensor_type "camera"; the caller may change it).
    void describe(const FrameRequest& request, nlohmann::json& meta) const;

  private:
    // The middle of frame `request`'s exposure [time_s, time_s + exposure_s] (row 0's).
    double exposure_mid_s(const FrameRequest& request) const;
    // How much later than row 0 row j + 1 starts (rolling shutter; 0: global).
    double row_delay_s() const { return m_s.readout_s / m_s.camera.height; }
    // True if the rows see different moments: a rolling shutter and something that moves.
    bool rolling(const sim::Scene& scene) const {
        return m_s.readout_s > 0.0 && (scene.moving() || m_s.motion.moving());
    }
    // mask.motion_blur: 1 where the pixel centre's ray meets more than one surface (or a
    // surface and none) at 9 times evenly spread over the pixel's exposure window.
    void add_motion_blur_mask(const sim::Scene& scene, const FrameRequest& request,
                              sim::Frame& frame) const;
    // The ground truth (and flow) of a rolling shutter: each row with the scene and the
    // camera at the middle of its own exposure.
    void add_rolling_ground_truth(const sim::Scene& scene, const FrameRequest& request,
                                  GroundTruthOptions options, sim::Frame& frame) const;
    void add_image(const sim::Scene& scene, const FrameRequest& request, std::uint32_t stream,
                   const sim::Emitters* sensor_emitters, sim::Frame& frame) const;

    CameraSettings m_s;
    sim::CameraModel m_model;
    PixelModel m_pixel_model;
};

}  // namespace depthsim::sensors
