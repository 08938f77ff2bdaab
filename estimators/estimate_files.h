#pragma once
// The files an estimate is written as, all or none:
//
//   OUT.exr           every channel of the estimate (float32, flags uint32)
//   OUT.json          its metadata (the sidecar) plus the channel list
//   OUT_preview.png   colour-mapped depth or range (near red, far blue; invalid black)
//
// Shared by the ToF, structured-light and plane-sweep estimators.

#include "sim/frame.h"

#include <filesystem>
#include <string>
#include <vector>

namespace depthsim::estimators {

/// The default output for `input` (a frame EXR or a folder, "dir/" meaning "dir"):
/// <stem><suffix>.exr beside it, e.g. suffix "_tof_estimate".
std::filesystem::path default_estimate_path(const std::filesystem::path& input,
                                            const std::string& suffix);

/// The files written for an estimate at `exr_path`: the EXR, its sidecar <stem>.json and
/// the range preview <stem>_preview.png, in that order.
std::vector<std::filesystem::path> estimate_file_paths(const std::filesystem::path& exr_path);

/// Writes `estimate` (which must have the float channel `preview_channel`, a depth or
/// range in metres, colour-mapped for the preview) as
/// estimate_file_paths(exr_path), first recording its channel list in its metadata. Every
/// file goes to a temporary name first and all are renamed into place only when all are
/// complete; if a rename fails, those already renamed are removed, so all or none exist.
/// Throws sim::IoError naming the file.
void write_estimate_files(sim::Frame& estimate, const std::filesystem::path& exr_path,
                          const std::string& preview_channel = "range");

}  // namespace depthsim::estimators
