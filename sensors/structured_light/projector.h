#pragma once
// A projector carried by a sensor (structured light, an active stereo rig's dot
// projector): an inverse camera with its resolution, intrinsics, distortion and pose
// relative to the sensor's camera, its power and band, an optional thin-lens
// defocus and an optional pixel blur (the optics' point-spread function). The block reader is in projector.cpp with its parameter table; the
// emission model is sim::ProjectorLight (sim/scene_desc.h, sim/emitters.h).

#include "sensors/emission.h"
#include "sim/camera_model.h"
#include "sim/math.h"
#include "sim/params.h"
#include "sim/scene_desc.h"
#include "sim/spectrum.h"

#include <nlohmann/json.hpp>

#include <memory>
#include <string>
#include <vector>

namespace depthsim::sensors {

struct Projector {
    int width = 0;
    int height = 0;
    sim::Intrinsics intrinsics;
    sim::Distortion distortion;
    /// Maps projector-frame points to camera-frame points (both OpenCV frames).
    sim::Affine3d camera_from_projector = sim::Affine3d::Identity();
    double power_w = 1.0;                          // radiant power of an all-white pattern, W
    std::string band = "visible";                  // "visible" or "nir"
    sim::Vec3d color{1.0, 1.0, 1.0};               // visible band: relative power in R, G, B
    double wavelength_nm = 850.0;                  // nir band
    double aperture_diameter_m = 0.0;              // 0: pinhole (no defocus)
    double focus_distance_m = sim::kInf;           // z-depth in focus, projector frame, m
    double psf_sigma_px = 0.0;                     // Gaussian pixel blur, px; 0: box pixels
    std::shared_ptr<const sim::CameraModel> lens;  // the pinhole model of the above
    bool seen_by_others = true;                    // the scene's other sensors see its light
    FrameSelection on_frames;                      // the frames it is on

    /// Power per band of an all-white pattern (W).
    sim::Spectrum power_spectrum() const;
    /// The projector as an emitter showing `pattern` (width x height values in [0, 1],
    /// row-major, top row first), for the camera at `world_from_camera`.
    sim::ProjectorLight light(const sim::Affine3d& world_from_camera,
                              std::vector<float> pattern) const;
    /// The resolved block for sidecars: size, intrinsics, distortion, the poses
    /// camera_from_projector and world_from_projector (4x4 row-major), power, band,
    /// defocus, psf.
    nlohmann::json to_json(const sim::Affine3d& world_from_camera) const;
};

/// Reads a "projector" block (parameter table in projector.cpp); finishes it.
/// Throws ConfigError naming the JSON path.
Projector read_projector(const sim::Params& block);

}  // namespace depthsim::sensors
