#pragma once
// Presenting and storing scores: the short table `depthsim score` prints, and the score
// stored beside a prediction (`<pred stem>.score.json`) that `depthsim info PRED` shows.

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

namespace depthsim::estimators::scoring {

/// Where `depthsim score` stores the score of prediction file `pred`: <dir>/<stem>.score.json.
std::filesystem::path stored_score_path(const std::filesystem::path& pred);

/// The human-readable table of a score() JSON: one column per mask, one row per headline
/// metric of the kind (counts as integers, percentages and errors to 4 significant digits).
std::string score_table(const nlohmann::json& score);

/// The scores known for prediction file `pred`, for `depthsim info`: the stored
/// <stem>.score.json and any "score" or "error_vs_ground_truth" block of its sidecar
/// <stem>.json, as text ("" when there are none). Throws ConfigError for a malformed file.
std::string describe_stored_scores(const std::filesystem::path& pred);

}  // namespace depthsim::estimators::scoring
