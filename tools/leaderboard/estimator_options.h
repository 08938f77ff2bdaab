#pragma once
// The "estimators" entries of a suite manifest: {id, type, options} -> EstimatorSpec.

#include "sim/params.h"
#include "tools/leaderboard/suite.h"

namespace depthsim::tools::leaderboard {

/// Parses one estimator entry of `scene` (whose sensor_type, kind and size are already
/// known); throws sim::ConfigError naming the manifest and JSON path when the type does
/// not fit the scene's sensor or kind, or an option is out of range.
EstimatorSpec parse_estimator(const sim::Params& block, const SuiteScene& scene);

}  // namespace depthsim::tools::leaderboard
