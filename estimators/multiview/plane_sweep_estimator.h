#pragma once
// Plane-sweep stereo as a registered estimator (estimators/estimator.h): N calibrated
// camera frames in, the reference view's z-depth out.

#include "estimators/estimator.h"

namespace depthsim::estimators {

const EstimatorInfo& plane_sweep_estimator();

}  // namespace depthsim::estimators
