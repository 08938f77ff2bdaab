#pragma once
// Flying (mixed) pixels: a pixel on a depth edge sees part of the foreground and part of
// the background, and a CW-ToF pixel then measures the phase of the sum of the two
// returns, a range between the two surfaces where there is no surface at all.
//
// Rule, per valid pixel p with range r, over the valid pixels among its 8 neighbours
// (lo, hi: their smallest and largest range; med: the median of them and p):
//
//     flying  <=>  |r - med| > T  and  lo + T < r < hi - T.
//
// The first condition keeps smooth and slanted surfaces (r is near the median), the second
// keeps thin foreground objects and isolated returns (nothing nearer or farther than them
// by T on both sides), so only values lying between two surfaces separated by > 2 T go.
// The rule reads only the unfiltered ranges, so the result does not depend on the order
// pixels are visited. Pixels with fewer than two valid neighbours are kept.
//
// Failure modes: a real surface between two others that is at most one pixel wide (a thin
// wire in front of a wall in front of a far background) is removed; a mixed pixel within T
// of either surface, or one whose neighbours are invalid, is kept.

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
