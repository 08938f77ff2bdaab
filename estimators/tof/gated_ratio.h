#pragma once
// Indirect (gated) pulsed ToF: the delay of the return from the ratio of
// background-subtracted gates.
//
// Gate k collects Q_k = R (a O_k(tau) + A width_k) electrons (O_k: the overlap of the
// pulse delayed by tau with the gate, sensors/tof/pulse_shape.h) and the background
// exposure, emitter off, B = R A width_bg. Background subtraction removes the ambient
// and dark charge: Q'_k = Q_k - B width_k / width_bg = R a O_k(tau).
//
// Two gates, rectangular pulse of width w, gates [g, g + w) and [g + w, g + 2w):
//   tau = g + w Q'_1 / (Q'_0 + Q'_1),     valid for tau in [g, g + w],
// i.e. ranges c g / 2 ... c (g + w) / 2 (outside it one gate is empty and the ratio
// saturates at 0 or 1). General case (N gates, any pulse shape, any gate widths):
// the adjacent pair (j, j + 1) with the largest Q'_j + Q'_{j+1} is used, and tau
// solves r(tau) = O_{j+1}(tau) / (O_j(tau) + O_{j+1}(tau)) = Q'_{j+1} / (Q'_j + Q'_{j+1})
// by bisection (r is non-decreasing in tau; for the rectangular case it is the line
// above, so both agree). Valid while 0 < ratio < 1 strictly — for the rectangular
// case tau in (g_j, g_j + w); wider for a smooth pulse whose tails reach both gates —
// and, for N back-to-back gates, the union over the pairs: tau in (g_0, g_{N-1}).
//
// Noise: shot noise var Q_k = Q_k and var B = B (electrons), plus DN quantisation
// 1 / (12 K^2) on each; propagated to the ratio and through d tau / d r. Read noise is
// not in the sidecar and not included.

#include "estimators/tof/pulsed_calibration.h"

#include <span>

namespace depthsim::estimators::tof {

struct GatedEstimate {
    double delay_s = 0.0;   ///< tau, s (NaN if not in a window)
    double sigma_s = 0.0;   ///< its standard deviation, s
    double signal_e = 0.0;  ///< Q'_j + Q'_{j+1}, e-
    int pair = -1;          ///< j
    bool in_window = false;
};

/// r(tau) of gate pair (j, j + 1); 0 before both gates see the pulse, 1 after.
double gate_ratio_model(const PulsedCalibration& cal, std::size_t j, double delay_s);

/// The delay from gate electrons `gates_e` (one per gate) and background electrons
/// `background_e`; `quantisation_var_e2` = 1 / (12 K^2).
GatedEstimate gated_delay(std::span<const double> gates_e, double background_e,
                          const PulsedCalibration& cal, double quantisation_var_e2);

}  // namespace depthsim::estimators::tof
