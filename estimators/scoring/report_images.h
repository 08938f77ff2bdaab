#pragma once
// The report's colour-mapped pictures: prediction and ground truth on one shared scale, the
// signed error, and the optional input image, as interleaved RGB8 (top row first), plus the
// colour-bar stops of each map.

#include "estimators/scoring/score_map.h"

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace depthsim::estimators::scoring {

using Rgb8 = std::array<std::uint8_t, 3>;

/// The colour of a depth, range or disparity value v on the scale [lo, hi], t = (v - lo) /
/// (hi - lo) clamped to [0, 1] (0.5 if lo == hi): Turbo with near red and far blue, i.e.
/// sim::turbo(1 - t) for depth and range (as sim::depth_preview) and sim::turbo(t) for
/// disparity (large disparity is near). Non-finite values (no estimate, unknown) are black.
Rgb8 value_colour(float v, MapKind kind, double lo, double hi);

/// value_colour of every value: 3 * values.size() bytes.
std::vector<std::uint8_t> colour_map_values(std::span<const float> values, MapKind kind, double lo,
                                            double hi);

/// The shared scale of prediction and ground truth: the 1st and 99th percentile of the finite
/// ground truth (sim::percentile); {NaN, NaN} if none is finite.
std::array<double, 2> value_range(std::span<const float> gt);

/// `count` (>= 2) colours of value_colour evenly from lo to hi (t = 0 to 1), for a colour bar.
std::vector<Rgb8> value_colour_stops(MapKind kind, int count = 33);

/// `count` (>= 2) colours of sim::diverging from -1 to 1 (the error map's scale).
std::vector<Rgb8> error_colour_stops(int count = 33);

/// An input image of 1 (grey) or 3 (RGB) interleaved linear channels in [0, 1] (clamped;
/// non-finite black) as sRGB-encoded RGB8 (sim::srgb_encode8).
std::vector<std::uint8_t> input_image_rgb(std::span<const float> image, int channels);

}  // namespace depthsim::estimators::scoring
