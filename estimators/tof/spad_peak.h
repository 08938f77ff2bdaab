#pragma once
// Direct ToF from a SPAD/TDC histogram: pile-up correction and sub-bin peak finding.
//
// Coates correction (P. B. Coates, "The correction for photon 'pile-up' in the
// measurement of radiative lifetimes", J. Phys. E 1, 1968), generalised to a dead time
// of D bins (sensors/tof/spad_counting.h): of N cycles, n_b = N - sum_{j=b-D}^{b-1} h_j
// were armed at bin b, and a fraction q_b = 1 - exp(-lambda_b) of them detected, so
//   lambda_b = -ln(1 - h_b / n_b)
// estimates the mean photons per cycle in bin b free of pile-up (D = bins: the
// classic n_b = N - sum_{j<b} h_j). A bin with h_b >= n_b (every armed cycle fired)
// gets -ln(0.5 / n_b), the estimate for half a miss.
//
// Peak: the background (ambient + dark, flat once pile-up is undone) is the median of
// the bins; over the background-subtracted y_b the peak bin p = argmax y_b, refined
//   parabolic: p + (y_{p-1} - y_{p+1}) / (2 (y_{p-1} - 2 y_p + y_{p+1})), clamped to
//              +-0.5 (exact for a parabola; biased for a narrow pulse),
//   centroid:  sum (b + 1/2) y_b / sum y_b over b in [p - W, p + W] (bin centres), with
//              W = ceil(half-extent of the jittered pulse / bin) + 1 — unbiased for a
//              symmetric pulse when the window holds it,
// and the arrival time t = start + (refined + 1/2) dt, so the delay is t minus the
// pulse centre (sensors/tof/pulse_shape.h).

#include <cstdint>
#include <span>
#include <vector>

namespace depthsim::estimators::tof {

enum class PeakRefinement { kNone, kParabolic, kCentroid };

/// lambda_b from counts `h` over `cycles` with `dead_bins` (see above) into `out`;
/// if `variance` is not empty, also the binomial variance of each estimate,
/// q / (n_b (1 - q)) = h_b / (n_b (n_b - h_b)) (delta method).
void coates_correction(std::span<const double> h, double cycles, int dead_bins,
                       std::span<double> out, std::span<double> variance = {});

struct HistogramPeak {
    int bin = -1;             ///< argmax of the background-subtracted histogram
    double position = 0.0;    ///< refined peak, in bins (bin centres at b + 1/2)
    double sigma = 0.0;       ///< std of `position` (bins), from the bins' variances
    double signal = 0.0;      ///< background-subtracted sum over the window
    double background = 0.0;  ///< per bin (the median)
};

/// The peak of `y` (a histogram, or lambda after Coates) with `half_window` bins
/// either side for the centroid; `variance` holds the variance of each y_b (counts:
/// the counts themselves, Poisson).
HistogramPeak find_peak(std::span<const double> y, std::span<const double> variance,
                        PeakRefinement refinement, int half_window);

}  // namespace depthsim::estimators::tof
