#pragma once
// bm, sgm and asw as registered estimators (estimators/estimator.h): a rectified pair of
// views in, the left view's disparity out. One parameter table serves the three (the
// pipeline's options, stereo_matcher.h); resolve() refuses what a method does not take.

#include "estimators/estimator.h"
#include "estimators/registry.h"

namespace depthsim::estimators::stereo {

const EstimatorInfo& bm_estimator();
const EstimatorInfo& sgm_estimator();
const EstimatorInfo& asw_estimator();
/// "stereo": bm, sgm or asw by "method" (default sgm).
const EstimatorFamily& stereo_family();

}  // namespace depthsim::estimators::stereo
