#pragma once
// The input image shown in `depthsim score --report`: --image FILE (any 8/16-bit image
// OpenImageIO reads; sRGB-encoded values are decoded to linear), else the ground-truth
// frame's own R, G, B radiance (exposed as the frame previews are: the 99th percentile of its
// luminance at 0.8), else none.

#include "estimators/scoring/report_html.h"
#include "estimators/scoring/score_map.h"

#include <string>

namespace depthsim::pipeline {

/// Fills in.image_* from `image_file` (when not empty) or from `gt`'s frame. Throws
/// sim::IoError naming the file if it cannot be read, sim::ConfigError if its size differs
/// from the ground truth's.
void add_report_image(estimators::scoring::ReportInputs& in, const std::string& image_file,
                      const estimators::scoring::ScoreMap& gt);

}  // namespace depthsim::pipeline
