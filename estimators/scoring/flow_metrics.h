#pragma once
// Optical-flow error metrics of the field's benchmarks, over one region of pixels:
// - Middlebury (Baker et al., "A database and evaluation methodology for optical flow",
//   IJCV 2011): the end-point error EPE = |w - w_gt| and the angular error, the angle in
//   degrees between (u, v, 1) and (u_gt, v_gt, 1); the shares of pixels with EPE above
//   1 and 3 px (R1.0, R3.0);
// - KITTI 2015 (Menze and Geiger): Fl, the share of pixels whose EPE exceeds 3 px and 5 %
//   of the ground truth's length.
// A prediction that is not finite counts as an outlier in the shares and is left out of
// the mean errors (its share is `missing`); a pixel whose ground truth is not finite is not
// evaluated.

#include <cstddef>
#include <cstdint>
#include <span>

namespace depthsim::estimators::scoring {

struct FlowMetrics {
    std::size_t pixels = 0;    // evaluated: in the region with finite ground truth
    double missing = 0.0;      // share of those without a finite prediction
    double epe = 0.0;          // mean end-point error (px) over the predicted ones
    double angular_deg = 0.0;  // mean angular error (deg) over the predicted ones
    double r1 = 0.0;           // share with EPE > 1 px (missing ones included)
    double r3 = 0.0;           // share with EPE > 3 px
    double fl = 0.0;           // KITTI Fl: EPE > 3 px and > 5 % of |w_gt|
};

/// The metrics of the prediction (u, v) against the ground truth (gu, gv), all of one size,
/// over the pixels where `region` (empty: every pixel) is non-zero.
FlowMetrics flow_metrics(std::span<const float> u, std::span<const float> v,
                         std::span<const float> gu, std::span<const float> gv,
                         std::span<const std::uint8_t> region = {});

}  // namespace depthsim::estimators::scoring
