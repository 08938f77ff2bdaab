#pragma once
// The census transform (Zabih and Woodfill, "Non-parametric local transforms for computing
// visual correspondence", ECCV 1994) in one 64-bit word per pixel, and its Hamming-distance
// cost volume (left reference, see cost_volume.h).

#include "estimators/stereo/cost_volume.h"
#include "sim/simd.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace depthsim::estimators::stereo {

/// Largest number of neighbours a census window may compare: one 64-bit word.
inline constexpr int kMaxCensusBits = 64;

/// Per pixel, one bit per neighbour of the width x height window (both odd, width * height
/// - 1 <= 64), row-major without the centre: 1 where the neighbour is darker than the
/// centre. Neighbours outside the image repeat the border pixel. The same codes on every
/// `level` (AVX-512: 16 pixels at a time; AVX2 and scalar: the compiler's vectorisation of
/// the scalar loop for that level).
std::vector<std::uint64_t> census_transform(const GreyImage& image, int window_width,
                                            int window_height, sim::SimdLevel level);

/// census_transform into `out`, with `padded` as scratch (both resized; their memory is
/// kept by a caller that reuses them from frame to frame).
void census_transform(const GreyImage& image, int window_width, int window_height,
                      std::vector<std::uint64_t>& out, std::vector<float>& padded,
                      sim::SimdLevel level);

/// One row of census_cost from the rows' census codes (census_transform): `out` + x * stride
/// receives the `disparities` costs of pixel x. The same costs on every `level` (AVX-512
/// VPOPCNTQ, 8 disparities at a time; AVX2: the POPCNT instruction; scalar: bit slicing).
void census_cost_row(const std::uint64_t* left_codes, const std::uint64_t* right_codes, int width,
                     int disparities, std::uint16_t* out, std::size_t stride, sim::SimdLevel level);

/// Hamming distance popcount(census_L(x, y) xor census_R(x - d, y)), 0 .. 64.
CostVolume16 census_cost(const GreyImage& left, const GreyImage& right, int disparities,
                         int window_width, int window_height, sim::SimdLevel level);

}  // namespace depthsim::estimators::stereo
