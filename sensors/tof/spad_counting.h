#pragma once
// How a SPAD + TDC turns photon arrivals into histogram counts, per pixel.
//
// Per laser cycle, photons arrive in TDC bin b as a Poisson process of mean
//   lambda_b = returns_b + (ambient_rate + dark_count_rate) * bin_width
// (returns_b from spad_histogram_sink.h; ambient from the scene's other emitters,
// already through the PDE; dark counts flat). The detector is armed at the start of
// every cycle (synchronous gating), records the bin of a detection and is then dead
// for D whole bins (dead time rounded up to bins; non-paralysable: photons during the
// dead time are lost and do not extend it). A detection in bin b happens when the
// detector is armed at b and at least one photon arrives: probability
// q_b = 1 - exp(-lambda_b). The detector is armed at b unless it detected in one of
// the D bins before — mutually exclusive events, since two detections are at least
// D + 1 bins apart — so the expected detections per cycle are exactly
//
//   d_b = (1 - sum_{j = b - D}^{b - 1} d_j) * q_b.
//
// With dead time >= the cycle (D = bins: at most one detection per cycle) this is
// the first-photon (pile-up) distribution d_b = q_b prod_{j < b} exp(-lambda_j);
// an ambient-only histogram then decays geometrically. Expected counts over
// N cycles are N d_b.
//
// Noise: the counts are drawn exactly, bin by bin: given the counts k_j of the bins
// before, n_b = N - sum_{j = b - D}^{b - 1} k_j cycles are armed at b, each detecting
// independently with probability q_b, so k_b ~ Binomial(n_b, q_b) — for D = bins the
// multinomial of first-photon detections as a chain of conditional binomials.

#include "sim/rng.h"

#include <cstdint>
#include <span>

namespace depthsim::sensors {

/// Expected detections per cycle d_b (see above) from arrival means `lambda`;
/// `dead_bins` >= 0 (>= lambda.size(): one detection per cycle). Writes `out`.
void expected_detections(std::span<const double> lambda, int dead_bins, std::span<double> out);

/// One frame's counts over `cycles` cycles, drawn exactly (see above) from `rng`.
void sample_counts(std::span<const double> lambda, int dead_bins, std::uint64_t cycles,
                   sim::RandomSequence& rng, std::span<double> out);

/// A Binomial(n, p) deviate: inversion by sequential search when n min(p, 1-p) < 10,
/// else BTRS (W. Hörmann, "The generation of binomial random variates", J. Statist.
/// Comput. Simul. 46, 1993).
std::uint64_t binomial(sim::RandomSequence& rng, std::uint64_t n, double p);

}  // namespace depthsim::sensors
