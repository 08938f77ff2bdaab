#pragma once
// The leaderboard's results and the three files they are written as:
//
//   leaderboard.json  {"suite": {...}, "rows": [{name, kind, source}], "scores": {row:
//                     {scene: {status, main_mask, main: {metric: value}, frames: [{frame,
//                     prediction, score}]}}}, "timing": {row: {scene: {seconds_per_frame}}}}
//                     "scores" holds everything that is deterministic; run times are only in
//                     "timing".
//   leaderboard.md    one Markdown table per kind (disparity, depth, range): rows are
//                     estimators, columns scene x main metric, plus ms per frame per scene
//   leaderboard.html  the same tables, one self-contained page (no scripts, no fetches)
//
// A cell is "ok" (scored), "missing" (an external row without a file for some frame of
// the scene) or "n/a" (the estimator does not run on that scene's sensor).

#include "estimators/scoring/score_map.h"
#include "tools/pipeline/leaderboard/suite.h"

#include <nlohmann/json.hpp>

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace depthsim::pipeline::leaderboard {

struct Cell {
    std::string status = "n/a";
    std::map<std::string, double> main;  ///< the table's metrics, mean over the frames
    nlohmann::json frames = nlohmann::json::array();
    std::optional<double> seconds_per_frame;  ///< built-in estimators only
};

struct Row {
    std::string name;
    bool external = false;
    std::string source;                 ///< "built-in" or the external folder as given
    std::map<std::string, Cell> cells;  ///< by scene name
};

struct Board {
    std::vector<Row> rows;
};

/// The table's metrics for a kind, in column order: disparity bad_1.0, avgerr, invalid;
/// depth and range abs_rel, mae_m, completeness.
std::vector<std::string> main_metrics(estimators::scoring::MapKind kind);

/// True when a larger value of `metric` is better (completeness, delta_*).
bool higher_is_better(const std::string& metric);

nlohmann::json board_json(const Suite& suite, const Board& board);
std::string board_markdown(const Suite& suite, const Board& board);
std::string board_html(const Suite& suite, const Board& board);

}  // namespace depthsim::pipeline::leaderboard
