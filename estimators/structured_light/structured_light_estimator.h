#pragma once
// The structured-light decoder as a registered estimator (estimators/estimator.h): a
// captured pattern stack in (a rendered frame, or a folder of PNGs with a calibration
// file), camera z-depth out.

#include "estimators/estimator.h"

namespace depthsim::estimators::structured_light {

const EstimatorInfo& structured_light_estimator();

}  // namespace depthsim::estimators::structured_light
