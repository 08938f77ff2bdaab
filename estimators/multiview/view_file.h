#pragma once
// A calibrated view read from one of our camera frames (a camera, stereo rig view, or
// any frame whose sidecar has the camera keys):
//
//   FRAME.exr   the grey channel (default `raw`, DN as uint32 or float); optional
//               ground-truth `Z` (m), kept for scoring only
//   FRAME.json  width, height, intrinsics, distortion (optional), world_from_camera
//               (4x4 row-major), adc_max_dn (optional: divides the grey values)
//
// Errors name the file and the JSON path or channel (sim::ConfigError), or the file
// (sim::IoError).

#include "estimators/multiview/plane_sweep.h"

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace depthsim::estimators {

struct ViewFile {
    CalibratedView view;
    std::string name;  ///< the EXR's path as given
    std::optional<std::vector<float>> ground_truth_z_m;
};

/// Reads the view at `exr_path`, its grey values from `channel`.
ViewFile read_view_file(const std::filesystem::path& exr_path, const std::string& channel);

}  // namespace depthsim::estimators
