#pragma once
// The left-right consistency check, in two forms.
//
// Diagonal (Hirschmueller 2008, 3.5): the right view's disparity d_R is a winner-takes-all of
// its own (along the diagonals of the left-reference volume, disparity_selection.h), and a
// left pixel keeps its disparity d only if |d - d_R(round(x - d))| <= tolerance. It refuses
// occluded pixels, and also visible ones wherever the right view's own WTA goes wrong (its
// costs were aggregated along the left view's paths and with the left image's P2 gradient
// adaptation, so it is noisier than the left view's, mostly beside depth edges).
//
// Forward (as OpenCV's StereoSGBM, disp12MaxDiff): the right view's disparity is made from the
// left view's integer winners: right pixel x - d takes the winner d of the lowest-cost left
// pixel mapping onto it (none: -1). A left pixel is refused only if both floor(d) and ceil(d)
// fail, each candidate c failing when d_R(x - c) >= 0 and |d_R(x - c) - c| > tolerance, i.e.
// when a better left pixel already claims the right pixel with another disparity (the
// uniqueness constraint of a one-to-one matching). A left pixel occluded in the right view
// has no true partner; its winner lands on a right pixel that the visible surface claims
// at a lower cost, so it is refused; a visible pixel is refused only where a better-matching
// pixel disagrees with it.

#include <vector>

namespace depthsim::estimators::stereo {

/// Sets to +inf the left disparities (width x height, +inf = invalid) that fail the diagonal
/// check against `right` (the right view's disparities, same size); returns how many it
/// removed.
int left_right_check(std::vector<float>& left, const std::vector<float>& right, int width,
                     int height, double tolerance_px);

/// The right view's integer disparities (-1: no left pixel maps there) from the left view's
/// integer winners `winner` (-1: none) and their aggregated costs `cost` (both width x
/// height): right pixel (x - d, y) takes d = winner(x, y) of the left pixel with the lowest
/// cost (ties: the largest x, as OpenCV's right-to-left scan). Rows in parallel.
std::vector<int> forward_right_view(const std::vector<int>& winner, const std::vector<double>& cost,
                                    int width, int height);

/// forward_right_view into `right` (resized; its memory is kept for the next call).
void forward_right_view(const std::vector<int>& winner, const std::vector<double>& cost, int width,
                        int height, std::vector<int>& right);

/// One row of each, for a caller that checks rows as they become ready: the same results.
/// forward_right_view_row needs `best`, width doubles of scratch.
int left_right_check_row(float* left, const float* right, int width, double tolerance_px);
void forward_right_view_row(const int* winner, const double* cost, int width, int* right,
                            double* best);
int forward_left_right_check_row(float* left, const int* right, int width, double tolerance_px);

/// Sets to +inf the left disparities that fail the forward check against `right` (from
/// forward_right_view); returns how many it removed.
int forward_left_right_check(std::vector<float>& left, const std::vector<int>& right, int width,
                             int height, double tolerance_px);

}  // namespace depthsim::estimators::stereo
