#pragma once
// The "estimators" entries of a suite manifest, {id, type, options}, resolved through the
// estimator registry, and running one on a rendered frame the way `depthsim estimate` runs
// it on files, handing back its map in the scene's kind.
//
//   type     a registry name ("sgm", "tof_cw") or a family: "stereo" picks bm, sgm or asw
//            by options.method; "tof" picks by the scene sensor's type
//   options  the estimator's parameter block (the same keys as `depthsim estimate`), plus,
//            under an input's name, the rig views it reads ("views": ["left", "right"]);
//            an input not named reads its default view, or the sensor's frame

#include "estimators/registry.h"
#include "sim/params.h"
#include "tools/pipeline/leaderboard/suite.h"

#include <cstdint>
#include <filesystem>
#include <vector>

namespace depthsim::pipeline::leaderboard {

/// Parses one estimator entry of `scene` (whose sensor type, kind and size are known);
/// throws sim::ConfigError naming the manifest and JSON path when the type does not fit the
/// scene's sensor or kind, an option is out of range, or the estimate would not be of the
/// scored view.
EstimatorSpec parse_estimator(const sim::Params& block, const SuiteScene& scene,
                              const estimators::EstimatorRegistry& registry);

/// The files `spec` reads for frame `frame` of `scene` rendered into `frames_dir`.
estimators::EstimateInputs suite_inputs(const EstimatorSpec& spec, const SuiteScene& scene,
                                        const std::filesystem::path& frames_dir,
                                        std::int64_t frame);

/// An estimate in the scene's kind (disparity px, depth m or range m), row-major, top row
/// first; a non-finite value is "no estimate".
struct Prediction {
    int width = 0;
    int height = 0;
    std::vector<float> values;
    double seconds = 0.0;  ///< the estimator's own run time (reading files excluded)
};

/// Runs `spec` on frame `frame` (the files a real sensor would have written: raw channels
/// and sidecars; ground truth is never read). Throws the readers' and estimator's errors.
Prediction run_estimator(const EstimatorSpec& spec, const SuiteScene& scene,
                         const std::filesystem::path& frames_dir, std::int64_t frame);

}  // namespace depthsim::pipeline::leaderboard
