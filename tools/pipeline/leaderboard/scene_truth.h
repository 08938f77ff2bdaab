#pragma once
// The ground truth a suite scene is scored against, and its masks, from a rendered frame.

#include "estimators/scoring/score_map.h"
#include "estimators/scoring/score_masks.h"
#include "tools/pipeline/leaderboard/suite.h"

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace depthsim::pipeline::leaderboard {

struct SceneTruth {
    estimators::scoring::ScoreMap gt;
    std::vector<estimators::scoring::ScoreMask> masks;  ///< the scene's masks ("all" is implicit)
};

/// Reads frame `frame` of `scene` under `frames_dir` (truth_frame_path): the channel of the
/// scene's kind (disparity, Z, range) and the scene's masks by name from the frame's
/// channels, as `depthsim score --mask NAME` builds them (scoring::make_mask: nonocc, disc,
/// proj_shadow, mpi). The map's `source` is `relative_name`, so that the scores do not
/// depend on where the output folder is. Throws sim::ConfigError naming a missing channel.
SceneTruth read_scene_truth(const SuiteScene& scene, const std::filesystem::path& frames_dir,
                            std::int64_t frame, const std::string& relative_name);

}  // namespace depthsim::pipeline::leaderboard
