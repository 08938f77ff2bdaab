// depthsim estimate structured-light --input FRAME.exr [--out DEPTH.exr]
// depthsim estimate structured-light --input DIR --calib CALIB.json [--out DEPTH.exr]
//     [--contrast-sigmas K] [--min-contrast DN] [--bit-sigmas K] [--min-bit-difference DN]
//     [--modulation-sigmas K] [--max-gray-mismatch PX] [--no-phase] [--columns-only]
//     [--threads N]
//
// Decodes a structured-light capture (a rendered frame with its sidecar, or a folder of
// pattern_<k:03d>.png plus a calibration file; estimators/structured_light/sl_capture.h)
// and writes DEPTH.exr, DEPTH.json and DEPTH_preview.png, all or none (default DEPTH:
// <input stem>_sl_estimate.exr beside the input). When the frame carries ground truth
// (proj.u, Z, mask.proj_shadow) the score goes into DEPTH.json ("error_vs_ground_truth")
// and onto stdout. Every check runs before anything is written.

#include "tools/estimate_structured_light.h"

#include "estimators/estimate_files.h"
#include "estimators/structured_light/sl_capture.h"
#include "estimators/structured_light/sl_estimator.h"
#include "estimators/structured_light/sl_score.h"
#include "sim/error.h"

#include <fmt/format.h>
#include <tbb/global_control.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

namespace depthsim::tools {

namespace fs = std::filesystem;
namespace sl = estimators::structured_light;

namespace {

struct SlArgs {
    std::string input;
    std::string calib;
    std::string out;
    sl::SlEstimatorOptions options;
    bool no_phase = false;
    bool columns_only = false;
    int threads = 0;
};

bool same_file(const fs::path& a, const fs::path& b) {
    std::error_code ec;
    return fs::weakly_canonical(a, ec) == fs::weakly_canonical(b, ec);
}

// The output path, refusing one that would overwrite the input or its sidecar.
fs::path output_path(const SlArgs& args) {
    const fs::path input(args.input);
    const fs::path out = args.out.empty() ? estimators::default_estimate_path(input, "_sl_estimate")
                                          : fs::path(args.out);
    if (out.extension() != ".exr" || out.stem().empty()) {
        throw sim::UsageError(
            fmt::format("--out {}: must be a file name ending in .exr", args.out));
    }
    fs::path sidecar = input;
    sidecar.replace_extension(".json");
    for (const fs::path& p : estimators::estimate_file_paths(out)) {
        if (same_file(p, input) || same_file(p, sidecar) ||
            (!args.calib.empty() && same_file(p, args.calib))) {
            throw sim::UsageError(
                fmt::format("--out {}: would overwrite the input {} (choose another name)",
                            out.string(), p.string()));
        }
    }
    return out;
}

sl::SlInput read_input(const SlArgs& args) {
    std::error_code ec;
    if (fs::is_directory(args.input, ec)) {
        if (args.calib.empty()) {
            throw sim::UsageError(fmt::format(
                "--input {}: a folder of captures needs --calib CALIB.json", args.input));
        }
        return sl::read_sl_folder(args.input, args.calib);
    }
    if (!args.calib.empty()) {
        throw sim::UsageError(fmt::format(
            "--calib: applies to a folder of captures only (--input {} is a frame file; its "
            "calibration is its sidecar)",
            args.input));
    }
    if (!fs::exists(args.input, ec)) {
        throw sim::IoError(fmt::format("{}: no such file or folder", args.input));
    }
    return sl::read_sl_frame(args.input);
}

void run(SlArgs args) {
    const fs::path out = output_path(args);
    std::optional<tbb::global_control> threads;
    if (args.threads > 0) {
        threads.emplace(tbb::global_control::max_allowed_parallelism,
                        static_cast<std::size_t>(args.threads));
    }
    args.options.use_phase = !args.no_phase;
    args.options.use_rows = !args.columns_only;
    const sl::SlInput input = read_input(args);
    sim::Frame estimate;
    try {
        estimate =
            sl::estimate_structured_light(input.plane_spans(), input.calibration, args.options);
    } catch (const sim::InternalError&) {
        throw;
    } catch (const sim::Error& e) {
        throw sim::ConfigError(input.source, "", e.what());
    }
    estimate.metadata()["input"] = input.source;
    estimate.metadata()["calibration"] = input.metadata;
    std::optional<sl::SlScore> score;
    if (input.truth) {
        score = sl::score_structured_light(estimate, *input.truth);
        estimate.metadata()["error_vs_ground_truth"] = sl::to_json(*score);
    }
    estimators::write_estimate_files(estimate, out, "Z");
    std::string files;
    for (const fs::path& p : estimators::estimate_file_paths(out)) {
        files += (files.empty() ? "" : ", ") + p.string();
    }
    std::printf("depthsim: decoded %s (%d x %d, %zu valid pixels) into %s\n", input.source.c_str(),
                estimate.width(), estimate.height(),
                estimate.metadata()["statistics"].value("valid_pixels", std::size_t{0}),
                files.c_str());
    if (score) std::printf("  vs ground truth: %s\n", sl::summary(*score).c_str());
}

}  // namespace

void add_structured_light_subcommand(CLI::App& estimate, int& exit_code) {
    auto args = std::make_shared<SlArgs>();
    CLI::App* cmd = estimate.add_subcommand(
        "structured-light",
        "Depth from a structured-light capture (Gray code, phase shift, triangulation)");
    cmd->add_option("--input,-i", args->input,
                    "FRAME.exr (sidecar FRAME.json) or a folder of pattern_<k:03d>.png")
        ->required();
    cmd->add_option("--calib", args->calib,
                    "Calibration JSON for a folder input (the sidecar's camera, projector and "
                    "patterns keys)");
    cmd->add_option("--out,-o", args->out,
                    "Output EXR; also writes <stem>.json and <stem>_preview.png (default: "
                    "<input stem>_sl_estimate.exr beside the input)");
    cmd->add_option("--contrast-sigmas", args->options.gray.contrast_sigmas,
                    "Shadow: white - black below this many noise sigma")
        ->check(CLI::NonNegativeNumber)
        ->capture_default_str();
    cmd->add_option("--min-contrast", args->options.gray.min_contrast_dn,
                    "Shadow: white - black below this (DN)")
        ->check(CLI::NonNegativeNumber)
        ->capture_default_str();
    cmd->add_option(
           "--bit-sigmas", args->options.gray.bit_sigmas,
           "Ambiguous: |pattern - inverse| below this many noise sigma for any bit (0: off)")
        ->check(CLI::NonNegativeNumber)
        ->capture_default_str();
    cmd->add_option("--min-bit-difference", args->options.gray.min_bit_difference_dn,
                    "Ambiguous: |pattern - inverse| below this (DN) for any bit")
        ->check(CLI::NonNegativeNumber)
        ->capture_default_str();
    cmd->add_option("--modulation-sigmas", args->options.phase.modulation_sigmas,
                    "Phase shift: fringe amplitude below this many noise sigma is refused")
        ->check(CLI::NonNegativeNumber)
        ->capture_default_str();
    cmd->add_option("--max-gray-mismatch", args->options.phase.max_gray_mismatch_px,
                    "Phase shift: refuse where the unwrapped coordinate is further from the "
                    "Gray-code index (projector px)")
        ->check(CLI::PositiveNumber)
        ->capture_default_str();
    cmd->add_flag("--no-phase", args->no_phase, "Ignore phase-shift images (Gray code only)");
    cmd->add_flag("--columns-only", args->columns_only,
                  "Triangulate from columns only (ray-sheet) even when rows are decoded");
    cmd->add_option("--threads", args->threads, "Worker threads (default: all cores)")
        ->check(CLI::Range(1, 4096));
    cmd->callback([args, &exit_code] {
        run(*args);
        exit_code = 0;
    });
}

}  // namespace depthsim::tools
