#pragma once
// Scoring a prediction against ground truth, as `depthsim score` does
// (estimators/scoring/score.h): read both maps in any of the formats people exchange them
// in, convert the prediction to the ground truth's kind with a calibration, build the masks,
// score, and write the JSON, CSV, the stored score beside the prediction and the HTML
// report, all or none, after every check passed. docs/cli/score.md is the reference.

#include <string>
#include <vector>

namespace depthsim::pipeline {

/// The command's options (docs/cli/score.md names each flag).
struct ScoreRequest {
    std::string pred, gt, kind, pred_kind, calib, json_out, csv_out, report_dir, image;
    std::vector<std::string> masks;
    double pred_scale = 0.0, gt_scale = 0.0;  // 0: the file's convention (score_map.h)
    int border_px = 0, max_disp = 0, bins = 8;
    double clip_disp = 0.0;
    bool round_disp = false, no_store = false;
    std::vector<double> bad = {0.5, 1.0, 2.0, 4.0};
    std::vector<double> bin_edges;
    double ambiguity_m = -1.0, wrap_tolerance_m = 0.0, mpi_threshold = 0.9;
    double flying_edge_m = 0.1, flying_tolerance_m = 0.05;
};

/// Scores `request` and writes its outputs; returns the table to print. Throws
/// sim::UsageError for inconsistent options, sim::ConfigError / sim::IoError naming a file.
std::string run_score(const ScoreRequest& request);

}  // namespace depthsim::pipeline
