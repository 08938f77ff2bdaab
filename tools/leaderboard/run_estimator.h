#pragma once
// Running one built-in estimator of a suite on one rendered frame, the way the
// `depthsim estimate ...` commands do, and handing back its map in the scene's kind.

#include "tools/leaderboard/suite.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <vector>

namespace depthsim::tools::leaderboard {

/// An estimate in the scene's kind (disparity px, depth m or range m), row-major, top row
/// first; a non-finite value is "no estimate".
struct Prediction {
    int width = 0;
    int height = 0;
    std::vector<float> values;
    double seconds = 0.0;       ///< the estimator's own run time (reading files excluded)
    nlohmann::json statistics;  ///< the estimator's statistics (valid pixels ...), if any
};

/// Runs `spec` on frame `frame` of `scene` rendered into `frames_dir` (the files a real
/// sensor would have written: raw channels and sidecars; ground truth is never read).
/// Throws sim::Error subclasses from the readers and estimators.
Prediction run_estimator(const EstimatorSpec& spec, const SuiteScene& scene,
                         const std::filesystem::path& frames_dir, std::int64_t frame);

}  // namespace depthsim::tools::leaderboard
