#pragma once
// Writing a frame as the files a render produces (docs/output-files.md):
//
//   DIR/<frame:06d>.exr                 every channel (float32, ids uint32)
//   DIR/<frame:06d>.json                sidecar: metadata + channel list
//   DIR/<frame:06d>_preview.png         the image (R, G, B), 8-bit sRGB
//   DIR/<frame:06d>_raw_preview.png     raw DN / ADC maximum, sRGB grey (the channel
//                                       named by metadata "preview_raw_channel", else "raw")
//   DIR/<frame:06d>_depth_preview.png   colour-mapped Z (near red, far blue)
//
// A suffix ("_transient") names a frame's extra files: DIR/<frame:06d><suffix>.exr/.json.
// Every file is written to a temporary name and renamed into place.

#include "sim/frame.h"

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace depthsim::sim {

/// The file stem of a frame: its index zero-padded to 6 digits.
std::string frame_stem(std::int64_t frame_index);

/// The channel list recorded in sidecars: name, type, unit, description.
nlohmann::json channel_list_json(const Frame& frame);

/// Writes `frame` into `dir` (created if needed), first recording its channel list
/// in its metadata: the EXR, the JSON sidecar and the previews, all or none (each is
/// written to a temporary, and they are renamed into place together, sim/atomic_file.h);
/// returns the paths written. Throws IoError naming the file that could not be written.
std::vector<std::filesystem::path> write_frame_files(Frame& frame, const std::filesystem::path& dir,
                                                     std::int64_t frame_index,
                                                     const std::string& suffix = "");

}  // namespace depthsim::sim
