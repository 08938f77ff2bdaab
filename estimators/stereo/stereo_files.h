#pragma once
// The files a stereo estimate is written as, all or none:
//
//   D.pfm            disparity (px), Middlebury's PFM: rows bottom to top, +inf = unknown
//     or D.exr       channels `disparity` (float32 px, +inf unknown), `confidence` (float32),
//                    `valid` (uint32 1/0)
//   D.json           the sidecar: options, inputs, statistics, error vs ground truth
//   D_preview.png    colour-mapped disparity (near = large disparity red, far blue; unknown
//                    black)

#include "estimators/stereo/stereo_matcher.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <vector>

namespace depthsim::estimators::stereo {

/// The default output for the left view `left`: <dir>/<stem>_disparity.pfm beside it.
std::filesystem::path default_disparity_path(const std::filesystem::path& left);

/// The files written for `out` (ending in .pfm or .exr): out, <stem>.json and
/// <stem>_preview.png, in that order.
std::vector<std::filesystem::path> disparity_file_paths(const std::filesystem::path& out);

/// Writes `result` and `metadata` (the sidecar, to which the channel list is added) as
/// disparity_file_paths(out): temporaries first, renamed only when all are complete; if a
/// rename fails, those already renamed are removed. Throws sim::IoError naming the file.
void write_disparity_files(const StereoResult& result, nlohmann::json metadata,
                           const std::filesystem::path& out);

}  // namespace depthsim::estimators::stereo
