#pragma once
// Depth from a captured structured-light pattern stack: Gray-code decoding, phase-shift
// refinement, camera-projector triangulation.
//
// Output channels (float32 unless noted; NaN where not measured):
// | channel        | unit | meaning                                                        |
// |----------------|------|----------------------------------------------------------------|
// | Z              | m    | camera z-depth of the triangulated point                       |
// | proj.u         | px   | decoded projector column coordinate (phase-refined if the     |
// |                |      | stack has column phase shifts, else the Gray-code column)      |
// | proj.v         | px   | the same for rows (NaN when the stack codes no rows, the row  |
// |                |      | is refused, or use_rows is off)                                |
// | proj.col       | px   | the Gray-code column index                                     |
// | proj.row       | px   | the Gray-code row index                                        |
// | valid          | 1    | uint32: 1 where Z is valid                                     |
// | decode.reason  |      | uint32 DecodeReason: 0 valid, 1 low contrast (shadow), 2       |
// |                |      | ambiguous bit, 3 out of range, 4 low fringe modulation, 5      |
// |                |      | phase/Gray mismatch, 6 no ray intersection                     |
//
// Triangulation is ray-ray where the pixel's row is decoded too and `use_rows` is set,
// otherwise ray-sheet from the column alone. See triangulation.h.

#include "estimators/structured_light/gray_decoder.h"
#include "estimators/structured_light/phase_decoder.h"
#include "estimators/structured_light/sl_calibration.h"
#include "sim/frame.h"

#include <span>

namespace depthsim::estimators::structured_light {

struct SlEstimatorOptions {
    GrayDecodeOptions gray;
    PhaseDecodeOptions phase;
    bool use_phase = true;  ///< refine with the phase-shift images when the stack has them
    bool use_rows = true;   ///< triangulate ray-ray when rows are decoded too
};

/// Decodes `planes` (the captured stack, stack order, camera width * height DN each) with
/// `calibration` and returns the estimate frame (channels above, metadata "statistics").
/// Throws sim::Error when the plane count or size does not match the calibration.
sim::Frame estimate_structured_light(std::span<const std::span<const float>> planes,
                                     const SlCalibration& calibration,
                                     const SlEstimatorOptions& options);

}  // namespace depthsim::estimators::structured_light
