#pragma once
// Portable float maps as Middlebury uses them for disparity: a text header
// "Pf" (1 channel) or "PF" (3 channels), "<width> <height>", and a scale whose
// sign gives the byte order (negative: little-endian), then 32-bit floats with
// the rows stored bottom to top. +inf marks unknown disparity.

#include "sim/png_io.h"

#include <filesystem>
#include <span>

namespace depthsim::sim {

/// Writes a little-endian PFM (header "Pf\n<w> <h>\n-1\n") from `pixels` given top row
/// first, interleaved, with 1 or 3 channels, atomically; throws IoError
/// "PATH: cannot write: REASON".
void write_pfm(const std::filesystem::path& path, int width, int height, int channels,
               std::span<const float> pixels);

/// Reads a PFM of either byte order and returns it top row first with bits = 32; the scale's
/// magnitude is ignored (values as stored). Throws IoError "PATH: cannot read PFM: REASON"
/// naming what is wrong with a malformed header or a pixel-data size mismatch.
ImageF read_pfm(const std::filesystem::path& path);

}  // namespace depthsim::sim
