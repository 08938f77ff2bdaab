#pragma once
// The files an estimate is written as, all or none:
//
//   OUT.exr           every channel of the estimate (float32, flags uint32)
//     or OUT.pfm      the map alone (Middlebury's PFM: rows bottom to top)
//   OUT.json          its sidecar (the estimate's metadata) plus the channel list
//   OUT_preview.png   the map colour-mapped: near red, far blue (for disparity: large red);
//                     invalid black

#include "estimators/estimator.h"

#include <filesystem>
#include <string_view>
#include <vector>

namespace depthsim::estimators {

/// The default output for `reference` (a file or a folder, "dir/" meaning "dir"):
/// <stem><suffix> beside it, e.g. suffix "_tof_estimate.exr".
std::filesystem::path default_estimate_path(const std::filesystem::path& reference,
                                            std::string_view suffix);

/// The files written for an estimate at `out`: out, its sidecar <stem>.json and the preview
/// <stem>_preview.png, in that order.
std::vector<std::filesystem::path> estimate_file_paths(const std::filesystem::path& out);

/// True when `out` names a file an estimate can be written as (*.exr or *.pfm, with a stem).
bool is_estimate_file_name(const std::filesystem::path& out);

/// Writes `estimate` as estimate_file_paths(out), first recording its channel list in its
/// sidecar. Every file goes to a temporary name first and all are renamed into place only
/// when all are complete; if a rename fails, those already renamed are removed, so all or
/// none exist. Throws sim::IoError naming the file.
void write_estimate_files(Estimate& estimate, const std::filesystem::path& out);

}  // namespace depthsim::estimators
