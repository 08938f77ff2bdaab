#pragma once
// Scoring a structured-light estimate against the frame's ground truth. Pixels scored:
// the lit ones, where mask.proj_shadow is 0 and proj.u and Z are finite.
//
//   gray_column_accuracy  share of lit pixels whose Gray-code column (proj.col) equals
//                         round(true proj.u); refused pixels count as wrong
//   column_accuracy       the same for round(estimated proj.u) (phase-refined if used)
//   valid_fraction        share of lit pixels with a valid Z
//   u_error_px            rms and max |estimated proj.u - true proj.u| over valid lit pixels
//   z_error               |Z - Z_true| / Z_true over valid lit pixels: mean, median, p99, max;
//                         rms |Z - Z_true| in m

#include "estimators/structured_light/sl_capture.h"
#include "sim/frame.h"

#include <nlohmann/json.hpp>

#include <string>

namespace depthsim::estimators::structured_light {

struct SlScore {
    std::size_t lit_pixels = 0;
    std::size_t valid_lit_pixels = 0;
    double gray_column_accuracy = 0.0;
    double column_accuracy = 0.0;
    double valid_fraction = 0.0;
    double u_rms_px = 0.0;
    double u_max_px = 0.0;
    double z_mean_rel = 0.0;
    double z_median_rel = 0.0;
    double z_p99_rel = 0.0;
    double z_max_rel = 0.0;
    double z_rms_m = 0.0;
};

/// Scores `estimate` (from estimate_structured_light) against `truth`.
SlScore score_structured_light(const sim::Frame& estimate, const SlTruth& truth);

nlohmann::json to_json(const SlScore& score);
/// One line for the terminal.
std::string summary(const SlScore& score);

}  // namespace depthsim::estimators::structured_light
