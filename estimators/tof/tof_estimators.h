#pragma once
// The CW and pulsed ToF range estimators as registered estimators (estimators/estimator.h):
// a ToF frame's raw channels and sidecar in, range out.

#include "estimators/estimator.h"
#include "estimators/registry.h"

namespace depthsim::estimators::tof {

const EstimatorInfo& tof_cw_estimator();
const EstimatorInfo& tof_pulsed_estimator();
/// "tof": tof_cw or tof_pulsed, by the input frame's sensor_type.
const EstimatorFamily& tof_family();

}  // namespace depthsim::estimators::tof
