#pragma once
// Flying (mixed) pixels: a pixel on a depth edge sees part of the foreground and part of
// the background, and a CW-ToF pixel then measures the phase of the sum of the two
// returns, a range between the two surfaces where there is no surface at all.
//
// Rule, per valid pixel p with range r: p is flying if, for one of the four lines through
// it (horizontal, vertical, the two diagonals), both opposite neighbours a, b are valid and
//
//     min(a, b) + T < r < max(a, b) - T,
//
// i.e. r jumps by more than T to both sides, towards a nearer and a farther surface. A
// straight edge gives a line of mixed pixels, each between a near and a far neighbour
// across the line, so the whole line goes; surfaces whose range changes by less than T per
// pixel, thin foreground objects (nearer than both neighbours) and isolated returns stay.
// The rule reads only the unfiltered ranges, so the result does not depend on the order
// pixels are visited.
//
// Failure modes: a surface seen so obliquely that its range changes by more than T per
// pixel on both sides is removed as well (as angle-based jump-edge filters remove grazing
// surfaces), and so is a real surface at most one pixel wide lying between two others; a
// mixed pixel within T of either surface, or with an invalid neighbour on every line, is
// kept.

#include <cstdint>
#include <span>
#include <vector>

namespace depthsim::estimators::tof {

/// 1 for the valid pixels (valid[p] != 0) of a row-major width x height image of ranges
/// `range_m` (m) that the rule above marks as flying at threshold `threshold_m` (m, > 0),
/// 0 elsewhere.
std::vector<std::uint8_t> find_flying_pixels(std::span<const double> range_m,
                                             std::span<const std::uint8_t> valid, int width,
                                             int height, double threshold_m);

}  // namespace depthsim::estimators::tof
