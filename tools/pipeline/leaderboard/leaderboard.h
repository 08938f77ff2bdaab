#pragma once
// A leaderboard run (`depthsim leaderboard`): renders every scene of a versioned suite
// (suite.h) into OUT/frames/<scene>/, runs every built-in estimator the suite lists on it
// (suite_estimator.h), writes each prediction as OUT/predictions/<estimator>/<scene>/
// <frame:06d>.pfm (the external folder layout, so a row can be re-scored as an external),
// scores it with scoring::score against the frame's ground truth and masks, scores the
// external folders likewise (external.h), and writes OUT/leaderboard.json, .md and .html
// (tables.h), all or none. Every check (suite, options, external folders and their files,
// scene files) runs before anything is rendered or written.

#include "estimators/registry.h"
#include "tools/pipeline/leaderboard/tables.h"

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace depthsim::pipeline::leaderboard {

struct LeaderboardRequest {
    std::string suite = "v1";  ///< a built-in suite name or a suite.json
    std::filesystem::path out;
    std::vector<std::string> externals;  ///< "NAME=DIR"
    /// Comma-separated built-in rows to run ("" = all; "none" = only the external rows).
    std::string estimators;
};

/// Called after each step with the steps done, of `total`, and what was done.
using LeaderboardStep =
    std::function<void(std::int64_t done, std::int64_t total, const std::string& detail)>;

/// What was made.
struct LeaderboardRun {
    Suite suite;
    Board board;
};

/// Runs `request` with the estimators of `registry`. Throws sim::UsageError for a bad
/// option, sim::ConfigError naming the manifest or a file, sim::IoError for a file that
/// cannot be written.
LeaderboardRun run_leaderboard(const LeaderboardRequest& request,
                               const estimators::EstimatorRegistry& registry,
                               const LeaderboardStep& on_step = {});

}  // namespace depthsim::pipeline::leaderboard
