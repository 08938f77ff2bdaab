// depthsim estimate tof --input FRAME.exr [--out DEPTH.exr] [--min-amplitude E]
//     [--max-range M] [--max-residual M] [--flying-pixels T] [--confidence-tolerance T]
//     [--threads N]
//
// Reads a ToF frame (FRAME.exr with its sidecar FRAME.json, else the EXR header's
// metadata), picks the estimator by the sidecar's sensor_type, and writes DEPTH.exr,
// DEPTH.json and DEPTH_preview.png, all or none (default DEPTH: FRAME_tof_estimate beside
// the input). When the input carries the ground-truth `range` channel, the error
// statistics over the valid pixels go into DEPTH.json ("error_vs_ground_truth") and onto
// stdout. Every check runs before anything is written.
//
// sensor_type dispatch: "tof_cw" -> estimators/tof/cw_tof_estimator.h; "tof_pulsed" ->
// estimators/tof/pulsed_tof_estimator.h (gated: FRAME.exr; direct: FRAME_histogram.exr,
// scored against the ground truth of FRAME.exr beside it); every other type is refused
// with a message naming /sensor_type.

#include "estimators/estimate_files.h"
#include "estimators/tof/cw_tof_estimator.h"
#include "estimators/tof/pulsed_tof_estimator.h"
#include "estimators/tof/range_error.h"
#include "estimators/tof/tof_frame.h"
#include "sim/error.h"
#include "tools/commands.h"
#include "tools/estimate_stereo.h"
#include "tools/estimate_structured_light.h"

#include <fmt/format.h>
#include <tbb/global_control.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace depthsim::tools {

namespace fs = std::filesystem;
namespace tof = estimators::tof;

namespace {

struct TofArgs {
    std::string input;
    std::string out;
    double min_amplitude_e = tof::TofEstimatorOptions{}.min_amplitude_e;
    double max_range_m = 0.0;
    double max_residual_m = 0.0;
    double flying_pixels_m = 0.0;
    double confidence_tolerance_m = tof::TofEstimatorOptions{}.confidence_tolerance_m;
    int threads = 0;
    // tof_pulsed
    double min_signal = -1.0;  // < 0: the estimator's default for the mode
    bool no_pileup_correction = false;
    std::string refine = "centroid";
    int window_bins = 0;
    std::vector<CLI::Option*> cw_only;      // options of the CW estimator
    std::vector<CLI::Option*> pulsed_only;  // options of the pulsed estimators
    CLI::Option* max_range = nullptr;
    CLI::Option* max_residual = nullptr;
    CLI::Option* flying_pixels = nullptr;
};

// What an estimator hands back: the estimate frame, and the input's ground-truth range (if
// any) for scoring.
struct Estimate {
    sim::Frame frame;
    std::optional<std::vector<float>> truth_range_m;
};

std::optional<double> given(const CLI::Option* option, double value) {
    return option->count() > 0 ? std::optional<double>(value) : std::nullopt;
}

// Refuses options given that the frame's estimator does not take, naming the first.
void refuse(const std::vector<CLI::Option*>& options, const std::string& sensor_type) {
    for (const CLI::Option* o : options) {
        if (o->count() > 0) {
            throw sim::UsageError(
                fmt::format("{}: does not apply to {} frames", o->get_name(), sensor_type));
        }
    }
}

Estimate estimate_cw(tof::FrameFile file, const TofArgs& args) {
    refuse(args.pulsed_only, "tof_cw");
    tof::TofFrame frame = tof::make_tof_frame(std::move(file));
    tof::TofEstimatorOptions options;
    options.min_amplitude_e = args.min_amplitude_e;
    options.max_range_m = given(args.max_range, args.max_range_m);
    options.max_residual_m = given(args.max_residual, args.max_residual_m);
    options.flying_pixel_threshold_m = given(args.flying_pixels, args.flying_pixels_m);
    options.confidence_tolerance_m = args.confidence_tolerance_m;
    const tof::CwTofEstimator estimator(frame.calibration, options);
    return {estimator.estimate(frame), std::move(frame.ground_truth_range_m)};
}

// The ground-truth range of a pulsed frame: its own `range` channel, or for a direct-ToF
// histogram (FRAME_histogram.exr) that of FRAME.exr beside it, when there.
std::optional<std::vector<float>> pulsed_truth(const tof::FrameFile& file) {
    if (const sim::Channel* c = file.frame.find("range");
        c != nullptr && c->type() == sim::ChannelType::kFloat32) {
        const auto r = file.frame.floats("range");
        return std::vector<float>(r.begin(), r.end());
    }
    const fs::path input(file.exr_name);
    const std::string stem = input.stem().string();
    const std::string suffix = "_histogram";
    if (stem.size() <= suffix.size() ||
        stem.compare(stem.size() - suffix.size(), suffix.size(), suffix) != 0) {
        return std::nullopt;
    }
    const fs::path frame =
        input.parent_path() / (stem.substr(0, stem.size() - suffix.size()) + ".exr");
    std::error_code ec;
    if (!fs::exists(frame, ec)) return std::nullopt;
    const tof::FrameFile main = tof::read_frame_file(frame);
    const sim::Channel* c = main.frame.find("range");
    if (c == nullptr || c->type() != sim::ChannelType::kFloat32 ||
        main.frame.width() != file.frame.width() || main.frame.height() != file.frame.height()) {
        return std::nullopt;
    }
    const auto r = main.frame.floats("range");
    return std::vector<float>(r.begin(), r.end());
}

Estimate estimate_pulsed(tof::FrameFile file, const TofArgs& args) {
    refuse(args.cw_only, "tof_pulsed");
    tof::PulsedEstimatorOptions options;
    if (args.min_signal >= 0.0) {
        options.min_signal_e = args.min_signal;
        options.min_signal_counts = args.min_signal;
    }
    options.pileup_correction = !args.no_pileup_correction;
    options.refinement = args.refine == "none"        ? tof::PeakRefinement::kNone
                         : args.refine == "parabolic" ? tof::PeakRefinement::kParabolic
                                                      : tof::PeakRefinement::kCentroid;
    options.half_window_bins = args.window_bins;
    options.confidence_tolerance_m = args.confidence_tolerance_m;
    std::optional<std::vector<float>> truth = pulsed_truth(file);
    sim::Frame estimate =
        tof::estimate_pulsed(file.frame, file.metadata, file.metadata_name, options);
    return {std::move(estimate), std::move(truth)};
}

struct EstimatorEntry {
    const char* sensor_type;
    Estimate (*run)(tof::FrameFile, const TofArgs&);
};

// One entry per ToF sensor type that has an estimator.
constexpr EstimatorEntry kEstimators[] = {
    {"tof_cw", estimate_cw},
    {"tof_pulsed", estimate_pulsed},
};

Estimate dispatch(tof::FrameFile file, const TofArgs& args) {
    const std::string type = tof::sensor_type(file);
    for (const EstimatorEntry& e : kEstimators) {
        if (type == e.sensor_type) return e.run(std::move(file), args);
    }
    throw sim::ConfigError(file.metadata_name, "/sensor_type",
                           fmt::format("must be a ToF frame type with an estimator (\"tof_cw\", "
                                       "\"tof_pulsed\"), "
                                       "got \"{}\"",
                                       type));
}

bool same_file(const fs::path& a, const fs::path& b) {
    std::error_code ec;
    return fs::weakly_canonical(a, ec) == fs::weakly_canonical(b, ec);
}

// The output path, refusing one that would overwrite the input or its sidecar.
fs::path output_path(const TofArgs& args) {
    const fs::path input(args.input);
    const fs::path out = args.out.empty()
                             ? estimators::default_estimate_path(input, "_tof_estimate")
                             : fs::path(args.out);
    if (out.extension() != ".exr" || out.stem().empty()) {
        throw sim::UsageError(
            fmt::format("--out {}: must be a file name ending in .exr", args.out));
    }
    fs::path sidecar = input;
    sidecar.replace_extension(".json");
    for (const fs::path& p : estimators::estimate_file_paths(out)) {
        if (same_file(p, input) || same_file(p, sidecar)) {
            throw sim::UsageError(
                fmt::format("--out {}: would overwrite the input {} (choose another name)",
                            out.string(), p.string()));
        }
    }
    return out;
}

void run_estimate_tof(const TofArgs& args) {
    const fs::path out = output_path(args);
    std::optional<tbb::global_control> threads;
    if (args.threads > 0) {
        threads.emplace(tbb::global_control::max_allowed_parallelism,
                        static_cast<std::size_t>(args.threads));
    }
    Estimate estimate = dispatch(tof::read_frame_file(args.input), args);
    std::optional<tof::RangeErrorStats> stats;
    if (estimate.truth_range_m) {
        stats = tof::score_range(estimate.frame.floats("range"), *estimate.truth_range_m);
        nlohmann::json scored = tof::to_json(*stats);
        scored["truth_channel"] = "range";
        estimate.frame.metadata()["error_vs_ground_truth"] = scored;
    }
    estimators::write_estimate_files(estimate.frame, out);

    const nlohmann::json& statistics = estimate.frame.metadata()["statistics"];
    std::string files;
    for (const fs::path& p : estimators::estimate_file_paths(out)) {
        files += (files.empty() ? "" : ", ") + p.string();
    }
    std::printf("depthsim: estimated range of %s (%d x %d, %zu valid pixels) into %s\n",
                args.input.c_str(), estimate.frame.width(), estimate.frame.height(),
                statistics.value("valid_pixels", std::size_t{0}), files.c_str());
    if (stats) std::printf("  vs ground-truth range: %s\n", tof::summary(*stats).c_str());
}

void add_tof_subcommand(CLI::App& estimate, int& exit_code) {
    auto args = std::make_shared<TofArgs>();
    CLI::App* tof_cmd = estimate.add_subcommand(
        "tof", "Range from the raw data of a ToF frame (sensor_type tof_cw or tof_pulsed)");
    tof_cmd->add_option("--input,-i", args->input, "The frame: FRAME.exr (sidecar FRAME.json)")
        ->required();
    tof_cmd->add_option("--out,-o", args->out,
                        "Output EXR; also writes <stem>.json and <stem>_preview.png "
                        "(default: FRAME_tof_estimate.exr beside the input)");
    args->cw_only.push_back(tof_cmd
                                ->add_option("--min-amplitude", args->min_amplitude_e,
                                             "Invalid below this amplitude at any frequency (e-)")
                                ->capture_default_str());
    args->max_range = tof_cmd->add_option(
        "--max-range", args->max_range_m,
        "Largest half path unwrapped (m; default: the unambiguous range c/(2 gcd f))");
    args->max_residual = tof_cmd->add_option(
        "--max-residual", args->max_residual_m,
        "Invalid if the frequencies disagree by more (m; default: a quarter of the smallest "
        "wrong-unwrapping separation)");
    args->flying_pixels = tof_cmd->add_option(
        "--flying-pixels", args->flying_pixels_m,
        "Remove mixed pixels between surfaces more than 2 T apart (m; default: off)");
    args->cw_only.insert(args->cw_only.end(),
                         {args->max_range, args->max_residual, args->flying_pixels});
    tof_cmd
        ->add_option("--confidence-tolerance", args->confidence_tolerance_m,
                     "Confidence = probability that |error| <= this (m)")
        ->capture_default_str();
    args->pulsed_only.push_back(
        tof_cmd
            ->add_option("--min-signal", args->min_signal,
                         "tof_pulsed: invalid below this signal (gated: e- in the gate pair, "
                         "default 10; direct: counts above background in the peak, default 10)")
            ->check(CLI::NonNegativeNumber));
    args->pulsed_only.push_back(
        tof_cmd->add_flag("--no-pileup-correction", args->no_pileup_correction,
                          "tof_pulsed direct: skip Coates' pile-up correction"));
    args->pulsed_only.push_back(
        tof_cmd->add_option("--refine", args->refine, "tof_pulsed direct: sub-bin peak refinement")
            ->check(CLI::IsMember({"none", "parabolic", "centroid"}))
            ->capture_default_str());
    args->pulsed_only.push_back(
        tof_cmd
            ->add_option(
                "--window", args->window_bins,
                "tof_pulsed direct: centroid half window in bins (default: from the pulse)")
            ->check(CLI::Range(0, 1 << 20)));
    tof_cmd->add_option("--threads", args->threads, "Worker threads (default: all cores)")
        ->check(CLI::Range(1, 4096));
    tof_cmd->callback([args, &exit_code] {
        run_estimate_tof(*args);
        exit_code = 0;
    });
}

}  // namespace

void add_estimate_command(CLI::App& app, int& exit_code) {
    CLI::App* estimate =
        app.add_subcommand("estimate", "Estimate depth from a rendered frame's raw data");
    estimate->require_subcommand(1);
    add_tof_subcommand(*estimate, exit_code);
    add_plane_sweep_subcommand(*estimate, exit_code);
    add_stereo_subcommand(*estimate, exit_code);
    add_structured_light_subcommand(*estimate, exit_code);
}

}  // namespace depthsim::tools
