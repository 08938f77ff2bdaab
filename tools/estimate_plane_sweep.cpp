// depthsim estimate plane-sweep --views REF.exr OTHER.exr [...] --depth-min M --depth-max M
//     [--reference K] [--planes N] [--window-radius R] [--cost ncc|sad] [--normal X,Y,Z]...
//     [--max-cost C] [--channel raw] [--out DEPTH.exr] [--threads N]
//
// Reference-view depth from N calibrated views (estimators/multiview/plane_sweep.h), each
// one of our camera frames with its sidecar (estimators/multiview/view_file.h). Writes
// DEPTH.exr (Z, cost, normal_index, invalid_reason, valid), DEPTH.json and
// DEPTH_preview.png, all or none (default DEPTH: <reference stem>_plane_sweep.exr beside
// the reference view). When the reference view has ground-truth `Z`, the error statistics
// go into DEPTH.json ("error_vs_ground_truth") and onto stdout. Every check runs before
// anything is written.

#include "estimators/estimate_files.h"
#include "estimators/multiview/plane_sweep.h"
#include "estimators/multiview/view_file.h"
#include "estimators/tof/range_error.h"
#include "sim/error.h"
#include "tools/commands.h"

#include <fmt/format.h>
#include <tbb/global_control.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace depthsim::tools {

namespace fs = std::filesystem;

namespace {

struct PlaneSweepArgs {
    std::vector<std::string> views;
    std::size_t reference = 0;
    std::string out;
    std::string channel = "raw";
    std::string cost = "ncc";
    std::vector<std::string> normals;
    estimators::PlaneSweepOptions options;
    int threads = 0;
};

sim::Vec3d parse_normal(const std::string& text) {
    std::istringstream in(text);
    sim::Vec3d n;
    char c1 = 0, c2 = 0;
    if (!(in >> n.x() >> c1 >> n.y() >> c2 >> n.z()) || c1 != ',' || c2 != ',' || !in.eof()) {
        throw sim::UsageError(fmt::format("--normal {}: must be three numbers X,Y,Z", text));
    }
    return n;
}

fs::path output_path(const PlaneSweepArgs& args) {
    const fs::path ref(args.views.at(args.reference));
    fs::path out = args.out.empty() ? ref.parent_path() / (ref.stem().string() + "_plane_sweep.exr")
                                    : fs::path(args.out);
    if (out.extension() != ".exr" || out.stem().empty()) {
        throw sim::UsageError(
            fmt::format("--out {}: must be a file name ending in .exr", args.out));
    }
    std::error_code ec;
    for (const std::string& v : args.views) {
        fs::path sidecar(v);
        sidecar.replace_extension(".json");
        for (const fs::path& p : estimators::estimate_file_paths(out)) {
            if (fs::weakly_canonical(p, ec) == fs::weakly_canonical(v, ec) ||
                fs::weakly_canonical(p, ec) == fs::weakly_canonical(sidecar, ec)) {
                throw sim::UsageError(
                    fmt::format("--out {}: would overwrite the input {} (choose another name)",
                                out.string(), p.string()));
            }
        }
    }
    return out;
}

void run_plane_sweep(PlaneSweepArgs args) {
    if (args.views.size() < 2) {
        throw sim::UsageError(
            fmt::format("--views: needs at least 2 frames, got {}", args.views.size()));
    }
    if (args.reference >= args.views.size()) {
        throw sim::UsageError(fmt::format("--reference: must be in [0, {}], got {}",
                                          args.views.size() - 1, args.reference));
    }
    args.options.cost =
        args.cost == "sad" ? estimators::SweepCost::kSad : estimators::SweepCost::kNcc;
    if (!args.normals.empty()) {
        args.options.normals.clear();
        for (const std::string& n : args.normals) args.options.normals.push_back(parse_normal(n));
    }
    const fs::path out = output_path(args);
    std::optional<tbb::global_control> threads;
    if (args.threads > 0) {
        threads.emplace(tbb::global_control::max_allowed_parallelism,
                        static_cast<std::size_t>(args.threads));
    }
    std::vector<estimators::CalibratedView> views;
    std::optional<std::vector<float>> truth;
    for (std::size_t v = 0; v < args.views.size(); ++v) {
        estimators::ViewFile file = estimators::read_view_file(args.views[v], args.channel);
        if (v == args.reference) truth = std::move(file.ground_truth_z_m);
        views.push_back(std::move(file.view));
    }
    const estimators::PlaneSweepResult result =
        estimators::plane_sweep(views, args.reference, args.options);

    sim::Frame frame(result.width, result.height);
    frame.add(sim::Channel{"Z", "m", "z-depth in the reference camera; +inf where invalid",
                           result.depth_m});
    frame.add(sim::Channel{"cost", "", "best matching cost (1 - NCC, or SAD in image units)",
                           result.cost});
    frame.add(sim::Channel{"normal_index", "id", "index of the winning plane normal",
                           result.normal_index});
    frame.add(sim::Channel{
        "invalid_reason", "id",
        "0 valid, 1 no view, 2 textureless, 3 cost too high, 4 outside the sweep", result.invalid});
    std::vector<std::uint32_t> valid(result.invalid.size());
    std::size_t valid_pixels = 0;
    for (std::size_t p = 0; p < valid.size(); ++p) {
        valid[p] = result.invalid[p] == 0;
        valid_pixels += valid[p];
    }
    frame.add(sim::Channel{"valid", "", "1 where Z is estimated", std::move(valid)});
    nlohmann::json& meta = frame.metadata();
    meta["estimator"] = "plane_sweep";
    meta["views"] = args.views;
    meta["reference"] = args.reference;
    nlohmann::json normals = nlohmann::json::array();
    for (const sim::Vec3d& n : args.options.normals) normals.push_back({n.x(), n.y(), n.z()});
    meta["options"] = {{"depth_min_m", args.options.depth_min_m},
                       {"depth_max_m", args.options.depth_max_m},
                       {"planes", args.options.planes},
                       {"window_radius", args.options.window_radius},
                       {"cost", args.cost},
                       {"normals", normals},
                       {"max_cost", args.options.max_cost},
                       {"channel", args.channel}};
    meta["statistics"] = {{"valid_pixels", valid_pixels}};
    std::optional<estimators::tof::RangeErrorStats> stats;
    if (truth) {
        stats = estimators::tof::score_range(result.depth_m, *truth);
        nlohmann::json scored = estimators::tof::to_json(*stats);
        scored["truth_channel"] = "Z";
        meta["error_vs_ground_truth"] = scored;
    }
    estimators::write_estimate_files(frame, out, "Z");
    std::printf(
        "depthsim: plane-sweep depth of %s from %zu views (%d x %d, %zu valid pixels) "
        "into %s\n",
        args.views[args.reference].c_str(), args.views.size(), result.width, result.height,
        valid_pixels, out.string().c_str());
    if (stats) {
        std::printf("  vs ground-truth Z: %s\n", estimators::tof::summary(*stats).c_str());
    }
}

}  // namespace

void add_plane_sweep_subcommand(CLI::App& estimate, int& exit_code) {
    auto args = std::make_shared<PlaneSweepArgs>();
    CLI::App* cmd = estimate.add_subcommand(
        "plane-sweep", "Reference-view depth from N calibrated camera frames by plane sweep");
    cmd->add_option("--views", args->views, "The frames: VIEW.exr (sidecar VIEW.json), 2 or more")
        ->required();
    cmd->add_option("--reference", args->reference, "Index of the reference view in --views")
        ->capture_default_str();
    cmd->add_option("--depth-min", args->options.depth_min_m, "Nearest plane (m, along the axis)")
        ->required();
    cmd->add_option("--depth-max", args->options.depth_max_m, "Farthest plane (m)")->required();
    cmd->add_option("--planes", args->options.planes, "Planes per normal, uniform in 1/depth")
        ->capture_default_str();
    cmd->add_option("--window-radius", args->options.window_radius,
                    "Matching window radius (px; window 2R+1 square)")
        ->capture_default_str();
    cmd->add_option("--cost", args->cost, "Matching cost")
        ->check(CLI::IsMember({"ncc", "sad"}))
        ->capture_default_str();
    cmd->add_option("--normal", args->normals,
                    "Plane normal X,Y,Z in the reference camera frame; repeat for several sweeps "
                    "(default 0,0,1: fronto-parallel)");
    cmd->add_option("--max-cost", args->options.max_cost, "Invalid above this best cost")
        ->capture_default_str();
    cmd->add_option("--min-texture", args->options.min_texture,
                    "Invalid where the reference window's standard deviation is below this")
        ->capture_default_str();
    cmd->add_option("--channel", args->channel, "Grey channel of the frames")
        ->capture_default_str();
    cmd->add_option("--out,-o", args->out,
                    "Output EXR; also writes <stem>.json and <stem>_preview.png "
                    "(default: REF_plane_sweep.exr beside the reference view)");
    cmd->add_option("--threads", args->threads, "Worker threads (default: all cores)")
        ->check(CLI::Range(1, 4096));
    cmd->callback([args, &exit_code] {
        run_plane_sweep(*args);
        exit_code = 0;
    });
}

}  // namespace depthsim::tools
