#pragma once
// Optical flow files in the field's two formats.
//
// Middlebury .flo (Baker et al., "A Database and Evaluation Methodology for Optical
// Flow"): the float 202021.25 (the bytes "PIEH"), int32 width, int32 height, then the
// rows top to bottom of (u, v) float32 pairs, all little-endian. A component of
// magnitude above 1e9 marks unknown flow.
//
// KITTI flow PNG (Geiger et al., the 2012 and 2015 devkits): 16-bit RGB, R = u * 64 +
// 2^15, G = v * 64 + 2^15, B = 1 where the flow is valid and 0 elsewhere (R and G 0 there).

#include "sim/png_io.h"

#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

namespace depthsim::sim {

/// What .flo writes for flow that is not known (NaN on input).
inline constexpr float kUnknownFlow = 1e10f;

/// Writes a .flo atomically from the u and v planes (row-major, top row first); NaN
/// becomes kUnknownFlow. Throws IoError "PATH: cannot write: REASON".
void write_flo(const std::filesystem::path& path, int width, int height, std::span<const float> u,
               std::span<const float> v);

/// A flow field: u and v per pixel, row-major; unknown flow (|u| or |v| > 1e9) as NaN.
struct FlowField {
    int width = 0;
    int height = 0;
    std::vector<float> u;
    std::vector<float> v;
};

/// Reads a .flo; throws IoError "PATH: cannot read .flo: REASON" for a wrong tag, a side
/// outside 1 .. 2^28 or a file whose length is not what its header says (so nothing larger
/// than the file is ever allocated).
FlowField read_flo(const std::filesystem::path& path);

/// The KITTI flow PNG's samples (3 per pixel) of u and v where `valid` is non-zero, NaN
/// flow, or flow beyond what 16 bits hold (|u|, |v| >= 512 px), invalid.
std::vector<std::uint16_t> kitti_flow_samples(std::span<const float> u, std::span<const float> v,
                                              std::span<const float> valid);

}  // namespace depthsim::sim
