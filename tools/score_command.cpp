// depthsim score --pred PRED --gt GT [--mask M]... [--kind depth|range|disparity]
//     [--pred-kind K] [--pred-scale S] [--gt-scale S] [--calib FILE] [--border N]
//     [--max-disp N] [--clip-disp N] [--round-disp] [--bad D,...] [--ambiguity-range M]
//     [--wrap-tolerance M] [--mpi-threshold F] [--flying-edge M] [--flying-tolerance M]
//     [--bins N | --bin-edges E,...] [--json OUT.json] [--csv OUT.csv] [--no-store]
//     [--report DIR [--image IMG]]
//
// Scores a prediction against ground truth and prints a table: the work is
// tools/pipeline/run_score.h; docs/cli/score.md is the reference.

#include "tools/commands.h"
#include "tools/pipeline/cli_glue.h"
#include "tools/pipeline/run_score.h"

#include <cstdio>
#include <memory>

namespace depthsim::tools {

namespace {

// The maps and how to read them.
void add_map_options(CLI::App& cmd, pipeline::ScoreRequest& a) {
    cmd.add_option("--pred,-p", a.pred, "Prediction: F.pfm, F.exr[:channel], F.png, F.npy")
        ->required();
    cmd.add_option("--gt,-g", a.gt, "Ground truth: F.pfm, F.exr[:channel], F.png, F.npy")
        ->required();
    cmd.add_option("--mask,-m", a.masks,
                   "Region: a GT channel name (nonocc, disc, proj_shadow, mpi, saturated, "
                   "low_signal, ...) or a mask file; repeatable");
    cmd.add_option("--kind", a.kind,
                   "What the ground truth is (default: disparity for .pfm, "
                   "else depth)")
        ->check(CLI::IsMember({"depth", "range", "disparity"}));
    cmd.add_option("--pred-kind", a.pred_kind,
                   "What the prediction is (default: see docs/cli/score.md)")
        ->check(CLI::IsMember({"depth", "range", "disparity"}));
    cmd.add_option("--pred-scale", a.pred_scale,
                   "Divide the prediction by S (default: 256 for a 16-bit PNG, KITTI's "
                   "convention; else 1)")
        ->check(CLI::PositiveNumber);
    cmd.add_option("--gt-scale", a.gt_scale,
                   "Divide the ground truth by S (Middlebury v2 PNG: 4; default as --pred-scale)")
        ->check(CLI::PositiveNumber);
    cmd.add_option("--calib", a.calib, "Calibration: Middlebury calib.txt or a sidecar .json");
}

// What is scored and how.
void add_metric_options(CLI::App& cmd, pipeline::ScoreRequest& a) {
    cmd.add_option("--border", a.border_px, "Exclude N px on every side")
        ->check(CLI::Range(0, 1 << 20));
    cmd.add_option("--max-disp", a.max_disp,
                   "Also score without the left N columns (a matcher cannot see them)")
        ->check(CLI::Range(0, 1 << 20));
    cmd.add_option("--clip-disp", a.clip_disp,
                   "Clip valid disparities to [0, N] (evaldisp's maxdisp; default calib.txt "
                   "ndisp, else 99999)")
        ->check(CLI::NonNegativeNumber);
    cmd.add_flag("--round-disp", a.round_disp, "Round disparities first (evaldisp's rounddisp)");
    cmd.add_option("--bad", a.bad, "Bad-pixel thresholds (px)")
        ->delimiter(',')
        ->check(CLI::PositiveNumber);
    cmd.add_option("--ambiguity-range", a.ambiguity_m,
                   "ToF ambiguity range (m) for wrap-around errors; 0 = off (default: sidecars)")
        ->check(CLI::NonNegativeNumber);
    cmd.add_option("--wrap-tolerance", a.wrap_tolerance_m,
                   "|error| within this of k * ambiguity is a wrap-around (m; default 5 %)")
        ->check(CLI::PositiveNumber);
    cmd.add_option("--mpi-threshold", a.mpi_threshold,
                   "mpi mask: tof.direct_fraction below this (default 0.9)")
        ->check(CLI::Range(0.0, 1.0));
    cmd.add_option("--flying-edge", a.flying_edge_m, "Depth-edge gap for flying pixels (m)")
        ->check(CLI::PositiveNumber);
    cmd.add_option("--flying-tolerance", a.flying_tolerance_m,
                   "Flying pixel: farther than this from every GT neighbour (m)")
        ->check(CLI::PositiveNumber);
    cmd.add_option("--bins", a.bins, "Equal error-vs-distance bins (default 8)")
        ->check(CLI::Range(1, 1000));
    cmd.add_option("--bin-edges", a.bin_edges, "Error-vs-distance bin edges, increasing")
        ->delimiter(',');
}

// The files written.
void add_output_options(CLI::App& cmd, pipeline::ScoreRequest& a) {
    cmd.add_option("--json", a.json_out, "Write the scores as JSON");
    cmd.add_option("--csv", a.csv_out, "Write a CSV header and one row");
    cmd.add_flag("--no-store", a.no_store, "Do not write <pred stem>.score.json beside PRED");
    cmd.add_option("--report", a.report_dir,
                   "Write DIR/report.html: images, error map, histogram, error vs distance, "
                   "metrics");
    cmd.add_option("--image", a.image,
                   "--report: the input image to show (default: the GT frame's R, G, B)")
        ->check(CLI::ExistingFile);
}

}  // namespace

void add_score_command(CLI::App& app, int& exit_code) {
    auto a = std::make_shared<pipeline::ScoreRequest>();
    CLI::App* cmd = app.add_subcommand(
        "score", "Score a depth, range or disparity map against ground truth (any algorithm's)");
    add_map_options(*cmd, *a);
    add_metric_options(*cmd, *a);
    add_output_options(*cmd, *a);
    pipeline::add_memory_limit_option(*cmd);
    cmd->callback([a, &exit_code] {
        std::fputs(pipeline::run_score(*a).c_str(), stdout);
        exit_code = 0;
    });
}

}  // namespace depthsim::tools
