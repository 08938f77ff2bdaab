#pragma once
// The fixed-point path of refine_on_images (subpixel_refinement.h) for the SAD and ZSAD
// window costs: both images in int16 sixteenths of a grey level, window sums and costs in
// exact integer arithmetic (AVX-512BW, AVX2 or scalar, the same bits), four times the
// throughput of the float lanes on the CPUs measured (integer vector pipes).
//
// The AVX2 loop runs one pixel at a time over its window rows, 16 columns per vector, and
// sums as many window rows in int16 lanes as the images' span allows before widening (4 rows
// for 8-bit images). The AVX-512 loop runs 32 pixels at a time, one per lane, so a small
// window (7 x 7) wastes no lanes and needs no horizontal sums; its setup and fit are
// vectorised too. The quantisation moves a value by at most 1/32 grey level, and the
// zero-mean offset (m_l - m_r) is rounded to a whole sixteenth: far below the pixel noise of
// any camera model, and deterministic. It applies when every pixel is finite, within +/-
// kFixedPointLimit, and the images span at most kFixedPointRange grey levels, so that no
// value or difference overflows int16; otherwise the float path runs.

#include "estimators/stereo/cost_volume.h"
#include "estimators/stereo/disparity_selection.h"
#include "sim/simd.h"

#include <cstdint>
#include <vector>

namespace depthsim::estimators::stereo {

/// Sixteenths of a grey level per unit.
inline constexpr int kFixedPointScale = 16;
/// The largest span (max - min over both images) of the fixed-point path, grey levels:
/// |l - r - offset| <= 2 * 16 * 1000 < 32767.
inline constexpr float kFixedPointRange = 1000.0f;
/// The largest |grey level| of the fixed-point path (16 x 2000 < 32767).
inline constexpr float kFixedPointLimit = 2000.0f;

/// The fixed-point path's buffers, kept between calls.
struct FixedPointScratch {
    std::vector<std::int16_t> left, right;          // quantised, columns padded
    std::vector<std::int32_t> sum_left, sum_right;  // window sums per pixel
};

/// The grey levels both images span.
struct FixedPointRange {
    float minimum = 0.0f;
    float maximum = 0.0f;
};

/// Whether the fixed-point path applies to the pair; sets `range` where all pixels are
/// finite. `level`: AVX-512 scans 16 pixels at a time, any other level the scalar loop.
bool fixed_point_applies(const GreyImage& left, const GreyImage& right, FixedPointRange& range,
                         sim::SimdLevel level);

/// The fixed-point refinement of one frame, prepared (images quantised, window sums).
struct FixedPointPlan {
    const FixedPointScratch* scratch = nullptr;
    int width = 0, height = 0, radius = 0, chunks = 0, pad = 0, flush = 1, flush_lanes = 1;
    bool zero_mean = false;
    Subpixel fit = Subpixel::kEquiangular;
    sim::SimdLevel level = sim::SimdLevel::kScalar;
};

/// Prepares refine_on_images for SAD (zero_mean false) or ZSAD (true) in fixed point, in
/// `scratch`; the images must pass fixed_point_applies with `range`.
FixedPointPlan prepare_fixed_point(const GreyImage& left, const GreyImage& right,
                                   const FixedPointRange& range, int window, bool zero_mean,
                                   Subpixel fit, FixedPointScratch& scratch, sim::SimdLevel level);

/// Refines row y (`disparity`: its width values) in place.
void refine_fixed_point_row(const FixedPointPlan& plan, int y, float* disparity);

}  // namespace depthsim::estimators::stereo
