#pragma once
// The files a structured-light estimate is written as, all or none:
//
//   OUT.exr           every channel of the estimate (float32, flags uint32)
//   OUT.json          its metadata (the sidecar) plus the channel list
//   OUT_preview.png   colour-mapped Z (near red, far blue; invalid pixels black)

#include "sim/frame.h"

#include <filesystem>
#include <vector>

namespace depthsim::estimators::structured_light {

/// The default output for `input` (a frame EXR or a folder): <stem>_sl_estimate.exr beside it.
std::filesystem::path default_estimate_path(const std::filesystem::path& input);

/// The EXR, its sidecar <stem>.json and the preview <stem>_preview.png, in that order.
std::vector<std::filesystem::path> estimate_file_paths(const std::filesystem::path& exr_path);

/// Writes `estimate` (with a float `Z` channel) as estimate_file_paths(exr_path): every file
/// to a temporary first, all renamed only when all are complete; if a rename fails those
/// already renamed are removed. Throws sim::IoError naming the file.
void write_estimate_files(sim::Frame& estimate, const std::filesystem::path& exr_path);

}  // namespace depthsim::estimators::structured_light
