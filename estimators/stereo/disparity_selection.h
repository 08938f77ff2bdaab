#pragma once
// Winner-takes-all disparity selection with sub-pixel refinement, peak-ratio confidence and
// the uniqueness test, and the right view's disparity from the same volume for the
// left-right check.
//
// Sub-pixel refinement fits a curve through the costs at d* - 1, d*, d* + 1 and takes its
// minimum, clamped to d* +/- 0.5:
//   parabola     delta = (c- - c+) / (2 (c- - 2 c0 + c+)): exact for costs quadratic in the
//                shift (SSD-like, and smooth textures where SAD/census costs are locally
//                quadratic); on V-shaped costs it pulls towards the integer ("pixel locking",
//                Shimizu and Okutomi, "Sub-pixel estimation error cancellation on area-based
//                matching", IJCV 2005).
//   equiangular  delta = (c- - c+) / (2 (max(c-, c+) - c0)): exact for costs linear in |shift|
//                (SAD on sharp textures).
// Parabola is the default: the aggregated costs of SGM and of windows over smooth textures
// are rounded near their minimum. At d* = 0 or D - 1 (or the last disparity still inside the
// other image) no refinement is done.

#include "estimators/stereo/cost_volume.h"
#include "sim/simd.h"

#include <algorithm>
#include <cstddef>
#include <vector>

namespace depthsim::estimators::stereo {

/// How the integer winner is refined.
enum class Subpixel { kNone, kParabola, kEquiangular };

/// The offset of the fitted minimum from the middle of three costs c(d*-1), c(d*), c(d*+1),
/// clamped to [-0.5, 0.5]; 0 for kNone or a degenerate fit. Inline: it runs once per pixel.
inline double subpixel_offset(double cm, double c0, double cp, Subpixel mode) {
    double delta = 0.0;
    if (mode == Subpixel::kParabola) {
        const double den = cm - 2.0 * c0 + cp;
        if (den > 0.0) delta = (cm - cp) / (2.0 * den);
    } else if (mode == Subpixel::kEquiangular) {
        const double den = std::max(cm, cp) - c0;
        if (den > 0.0) delta = (cm - cp) / (2.0 * den);
    }
    return std::clamp(delta, -0.5, 0.5);
}

/// The winner-takes-all result per pixel, row-major.
struct DisparityMap {
    int width = 0;
    int height = 0;
    /// Disparity, px; +inf where invalid.
    std::vector<float> disparity;
    /// Peak-ratio confidence 1 - c_best / c_second in [0, 1] (0: ambiguous, e.g. textureless);
    /// c_second is the lowest cost at least 2 disparities from the winner. 0 where the
    /// costs are all 0.
    std::vector<float> confidence;
};

/// Selection options.
struct SelectionOptions {
    Subpixel subpixel = Subpixel::kParabola;
    /// A pixel is invalid unless c_best < (1 - uniqueness) c_second (so a tie, e.g. all costs
    /// 0 on a textureless patch, is invalid); 0 disables the test.
    double uniqueness = 0.0;
};

/// The left view's disparity: for each pixel the lowest-cost d among those whose match
/// x - d is inside the right image (ties: the smaller d). The same bits on every `level`.
template <typename T>
DisparityMap select_disparity(const Volume<T>& volume, const SelectionOptions& options,
                              sim::SimdLevel level);

/// The right view's disparity from the left-reference volume: for right pixel x the d
/// minimising S(x + d, d) with x + d inside the left image (Hirschmueller 2008, 3.5), refined
/// like the left view's along that diagonal.
template <typename T>
std::vector<float> right_view_disparity(const Volume<T>& volume, Subpixel subpixel);

/// Optional by-products of select_row, per pixel (for the forward left-right check): the
/// integer winner (-1 where the pixel is invalid) and its cost (0 there).
struct WinnerRow {
    int* winner = nullptr;
    double* cost = nullptr;
};

/// select_disparity on one row: `row` + x * stride holds the D = `disparities` costs of
/// pixel x; writes `width` disparities and confidences, and the by-products `winners` points
/// to (both or neither). On uint16 costs at kAvx512, 32 pixels at a time; float costs and
/// the other levels run the scalar loop (the compiler's vectorisation for the baseline).
template <typename T>
void select_row(const T* row, std::size_t stride, int width, int disparities,
                const SelectionOptions& options, sim::SimdLevel level, float* disparity,
                float* confidence, const WinnerRow& winners = {});

/// right_view_disparity on one row laid out as for select_row.
template <typename T>
void right_view_row(const T* row, std::size_t stride, int width, int disparities, Subpixel subpixel,
                    float* disparity);

}  // namespace depthsim::estimators::stereo
