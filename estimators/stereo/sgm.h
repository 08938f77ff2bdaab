#pragma once
// Semi-global matching (Hirschmueller, "Stereo processing by semiglobal matching and mutual
// information", PAMI 2008): the matching cost summed with 8 path costs
//
//   L_r(p, d) = C(p, d) + min(L_r(p-r, d), L_r(p-r, d-1) + P1, L_r(p-r, d+1) + P1,
//                             min_k L_r(p-r, k) + P2) - min_k L_r(p-r, k)
//
// along r = the 4 horizontal/vertical and 4 diagonal directions; S(p, d) = sum_r L_r(p, d).
// Everything is 16-bit integer arithmetic (the recursion keeps L_r <= C_max + P2), so the
// result is the same bits on every machine. The 4 directions that come from above and the
// 4 that come from below are two independent sweeps, run in parallel; integer sums do not
// depend on their order, so the thread count does not change a bit.

#include "estimators/stereo/cost_volume.h"

#include <cstdint>

namespace depthsim::estimators::stereo {

/// SGM penalties; costs and penalties in the cost volume's integer units.
struct SgmParams {
    int p1 = 8;   ///< penalty for a disparity change of 1 between neighbours
    int p2 = 96;  ///< penalty for larger changes (>= p1)
    /// When > 0, P2 adapts to the intensity step along the path (Hirschmueller's
    /// P2 = P2' / |I(p) - I(p-r)|, kept finite): P2 (p) = max(P1, P2 G / (G + |dI|)), with
    /// G in grey levels; 0 keeps P2 constant.
    double p2_gradient = 0.0;
};

/// The largest C_max + P2 for which 8 path costs always fit the 16-bit sum.
inline constexpr int kMaxSgmCostPlusP2 = 8191;

/// S(p, d) for the cost volume `cost` (left reference) with penalties `params`; `left` is the
/// reference image (used only for the adaptive P2). Requires max cost + P2 <=
/// kMaxSgmCostPlusP2 and 0 <= P1 <= P2 (checked; InternalError otherwise).
CostVolume16 sgm_aggregate(const CostVolume16& cost, const GreyImage& left,
                           const SgmParams& params);

}  // namespace depthsim::estimators::stereo
