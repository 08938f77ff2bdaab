#pragma once
// Frames as OpenEXR files: one scanline part, ZIP compression, float channels as
// 32-bit FLOAT and uint32 channels as UINT, so every value (inf, NaN, -0, ids)
// survives exactly. The header carries nothing that varies between runs, so the
// same frame always gives the same bytes.
//
// Besides the standard attributes the header holds, as strings:
//   depthsim/metadata               frame.metadata().dump()
//   depthsim/unit/<channel>         the channel's unit (non-empty units only)
//   depthsim/description/<channel>  the channel's description (non-empty only)
// and the string vector depthsim/channels, the channel names in frame order
// (OpenEXR itself lists channels alphabetically).

#include "sim/frame.h"

#include <filesystem>

namespace depthsim::sim {

/// Writes `frame` to `path` atomically (temporary + rename; parent directories are created);
/// throws IoError "PATH: cannot write: REASON" or "PATH: cannot write EXR: REASON".
void write_exr(const Frame& frame, const std::filesystem::path& path);

/// Reads every channel of the EXR at `path` (HALF and FLOAT as float32, UINT as uint32) and
/// restores metadata, units, descriptions and channel order from the depthsim attributes
/// when present (otherwise: empty metadata, alphabetical order). The frame is the data
/// window, which must start at (0, 0); a data window elsewhere or of more than 2^28 pixels or
/// 2^30 samples (checked before allocating), subsampled channels, deep or unreadable files
/// throw IoError "PATH: cannot read EXR: REASON".
Frame read_exr(const std::filesystem::path& path);

}  // namespace depthsim::sim
