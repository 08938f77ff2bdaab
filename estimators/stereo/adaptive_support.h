#pragma once
// Adaptive support-weight aggregation (Yoon and Kweon, "Adaptive support-weight approach for
// correspondence search", PAMI 2006), on grey images: for a left pixel p and its candidate
// match p_d = p - (d, 0),
//
//   E(p, d) = sum_q w(p, q) w(p_d, q_d) e(q, d) / sum_q w(p, q) w(p_d, q_d),
//   w(p, q) = exp(-(|I(p) - I(q)| / gamma_c + |p - q| / gamma_p)),
//
// over q in the window x window square around p (clipped at the border), with the raw cost
// e (AD or BT) from the volume and the weights of each image computed in that image. Each
// pixel's sum runs in a fixed order, so the thread count does not change a bit.

#include "estimators/stereo/cost_volume.h"

namespace depthsim::estimators::stereo {

/// ASW parameters; the paper's gamma_c = 5 (CIELab) and gamma_p = 17.5 at 35 x 35.
struct AswParams {
    int window = 21;        ///< odd, pixels
    double gamma_c = 10.0;  ///< grey levels
    double gamma_p = 10.5;  ///< pixels
};

/// The ASW-aggregated volume of `cost` (left reference; its raw per-pixel costs).
CostVolume asw_aggregate(const CostVolume& cost, const GreyImage& left, const GreyImage& right,
                         const AswParams& params);

}  // namespace depthsim::estimators::stereo
