// depthsim estimate stereo --method {bm,sgm,asw} --left L --right R --max-disp N [--out D.pfm]
//     [--cost C] [--window N] [--census-window WxH] [--aggregation box|gaussian] [--sigma S]
//     [--truncation T] [--p1 P] [--p2 P] [--p2-gradient G] [--paths 8|5] [--gamma-c G] [--gamma-p
//     G]
//     [--subpixel none|parabola|equiangular] [--refine-window N] [--refine-cost sad|ssd|zsad|zncc]
//     [--uniqueness U] [--lr-mode forward|diagonal] [--lr-tolerance T] [--no-lr-check] [--fill]
//     [--channel NAME] [--threads N]
//
// Reads a rectified pair (PNG or any image OpenImageIO reads, or depthsim frame EXRs, see
// estimators/stereo/stereo_input.h), matches it (estimators/stereo/stereo_matcher.h) and
// writes D.pfm or D.exr with D.json and D_preview.png, all or none (default D: the left
// view's <stem>_disparity.pfm beside it). When the left view carries the ground-truth
// `disparity` channel, bad-0.5/1/2/4 and the average error over `mask.nonocc` go into D.json
// ("error_vs_ground_truth") and onto stdout. Every check runs before anything is written.

#include "tools/estimate_stereo.h"

#include "estimators/stereo/disparity_error.h"
#include "estimators/stereo/stereo_files.h"
#include "estimators/stereo/stereo_input.h"
#include "estimators/stereo/stereo_matcher.h"
#include "sim/error.h"

#include <fmt/format.h>
#include <tbb/global_control.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>

namespace depthsim::tools {

namespace fs = std::filesystem;
namespace stereo = estimators::stereo;

namespace {

struct StereoArgs {
    std::string left, right, out, channel;
    std::string method = "sgm";
    std::string cost, census_window = "9x7", aggregation = "box", subpixel, refine_cost;
    std::string lr_mode;
    int max_disp = 0;
    int window = 0, p1 = 0, p2 = 0, paths = 8, refine_window = 0, threads = 0;
    double sigma = 0.0, truncation = 40.0, p2_gradient = 10.0, gamma_c = 10.0, gamma_p = 0.0;
    double uniqueness = 0.0, lr_tolerance = 1.0;
    bool no_lr_check = false, fill = false;
    CLI::Option *window_opt = nullptr, *p1_opt = nullptr, *p2_opt = nullptr, *paths_opt = nullptr,
                *gamma_p_opt = nullptr, *refine_opt = nullptr;
};

const std::map<std::string, stereo::StereoMethod> kMethods = {{"bm", stereo::StereoMethod::kBm},
                                                              {"asw", stereo::StereoMethod::kAsw},
                                                              {"sgm", stereo::StereoMethod::kSgm}};
const std::map<std::string, stereo::MatchingCost> kCosts = {
    {"ad", stereo::MatchingCost::kAd},
    {"bt", stereo::MatchingCost::kBt},
    {"sad", stereo::MatchingCost::kSad},
    {"ncc", stereo::MatchingCost::kNcc},
    {"census", stereo::MatchingCost::kCensus}};
const std::map<std::string, stereo::Subpixel> kSubpixel = {
    {"none", stereo::Subpixel::kNone},
    {"parabola", stereo::Subpixel::kParabola},
    {"equiangular", stereo::Subpixel::kEquiangular}};
const std::map<std::string, stereo::RefinementCost> kRefineCosts = {
    {"sad", stereo::RefinementCost::kSad},
    {"ssd", stereo::RefinementCost::kSsd},
    {"zsad", stereo::RefinementCost::kZsad},
    {"zncc", stereo::RefinementCost::kZncc}};
const std::map<std::string, stereo::LrMode> kLrModes = {{"forward", stereo::LrMode::kForward},
                                                        {"diagonal", stereo::LrMode::kDiagonal}};

std::pair<int, int> parse_window(const std::string& text) {
    int w = 0, h = 0;
    char x = 0, extra = 0;
    if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || x != 'x') {
        throw sim::UsageError(
            fmt::format("--census-window: must be WxH (e.g. 9x7), got \"{}\"", text));
    }
    return {w, h};
}

stereo::StereoOptions options_from(const StereoArgs& a, int width) {
    stereo::StereoOptions o;
    o.method = kMethods.at(a.method);
    if (a.max_disp < 1 || a.max_disp > width) {
        throw sim::UsageError(fmt::format(
            "--max-disp: must be in [1, {}] (the image width), got {}", width, a.max_disp));
    }
    o.max_disparity = a.max_disp;
    if (!a.cost.empty()) o.cost = kCosts.at(a.cost);
    if (a.window_opt->count() > 0) o.window = a.window;
    std::tie(o.census_width, o.census_height) = parse_window(a.census_window);
    o.aggregation =
        a.aggregation == "gaussian" ? stereo::Aggregation::kGaussian : stereo::Aggregation::kBox;
    o.gaussian_sigma_px = a.sigma;
    o.truncation = static_cast<float>(a.truncation);
    if (a.p1_opt->count() > 0) o.p1 = a.p1;
    if (a.p2_opt->count() > 0) o.p2 = a.p2;
    o.p2_gradient = a.p2_gradient;
    if (a.paths_opt->count() > 0) o.paths = a.paths;
    o.asw_gamma_c = a.gamma_c;
    if (a.gamma_p_opt->count() > 0) o.asw_gamma_p = a.gamma_p;
    if (!a.subpixel.empty()) o.subpixel = kSubpixel.at(a.subpixel);
    if (a.refine_opt->count() > 0) o.refine_window = a.refine_window;
    if (!a.refine_cost.empty()) o.refine_cost = kRefineCosts.at(a.refine_cost);
    if (!a.lr_mode.empty()) o.lr_mode = kLrModes.at(a.lr_mode);
    o.uniqueness = a.uniqueness;
    o.lr_check = !a.no_lr_check;
    o.lr_tolerance_px = a.lr_tolerance;
    o.fill = a.fill;
    return stereo::resolve(o);
}

bool same_file(const fs::path& a, const fs::path& b) {
    std::error_code ec;
    return fs::weakly_canonical(a, ec) == fs::weakly_canonical(b, ec);
}

fs::path output_path(const StereoArgs& a) {
    const fs::path out = a.out.empty() ? stereo::default_disparity_path(a.left) : fs::path(a.out);
    if ((out.extension() != ".pfm" && out.extension() != ".exr") || out.stem().empty()) {
        throw sim::UsageError(
            fmt::format("--out {}: must be a file name ending in .pfm or .exr", a.out));
    }
    for (const fs::path& p : stereo::disparity_file_paths(out)) {
        for (const std::string& in : {a.left, a.right}) {
            fs::path sidecar = in;
            sidecar.replace_extension(".json");
            if (same_file(p, in) || same_file(p, sidecar)) {
                throw sim::UsageError(
                    fmt::format("--out {}: would overwrite the input {} (choose another name)",
                                out.string(), p.string()));
            }
        }
    }
    return out;
}

nlohmann::json input_json(const stereo::StereoView& v) {
    nlohmann::json j = {{"path", v.path}, {"format", v.format}};
    if (!v.channel.empty()) j["channel"] = v.channel;
    if (v.metadata.is_object()) {
        for (const char* key : {"frame", "seed", "sensor_type", "intrinsics", "distortion",
                                "world_from_camera", "adc_max_dn", "rig"}) {
            if (v.metadata.contains(key)) j[key] = v.metadata[key];
        }
    }
    return j;
}

void run(const StereoArgs& a) {
    std::optional<tbb::global_control> threads;
    if (a.threads > 0) {
        threads.emplace(tbb::global_control::max_allowed_parallelism,
                        static_cast<std::size_t>(a.threads));
    }
    const fs::path out = output_path(a);
    stereo::StereoView left = stereo::read_stereo_view(a.left, a.channel);
    stereo::StereoView right = stereo::read_stereo_view(a.right, a.channel);
    if (left.image.width != right.image.width || left.image.height != right.image.height) {
        throw sim::UsageError(
            fmt::format("--right {}: is {} x {}, the left view {} is {} x {}; a "
                        "rectified pair has one size",
                        a.right, right.image.width, right.image.height, a.left, left.image.width,
                        left.image.height));
    }
    stereo::scale_to_grey(left, right);
    const stereo::StereoOptions options = options_from(a, left.image.width);
    const stereo::StereoResult result = stereo::match_stereo(left.image, right.image, options);

    std::size_t valid = 0;
    for (std::uint8_t v : result.valid) valid += v;
    nlohmann::json meta = {{"estimate_type", "stereo_disparity"},
                           {"width", result.width},
                           {"height", result.height},
                           {"method", a.method},
                           {"parameters", stereo::to_json(options)},
                           {"input", {{"left", input_json(left)}, {"right", input_json(right)}}},
                           {"statistics",
                            {{"pixels", result.disparity.size()},
                             {"valid_pixels", valid},
                             {"lr_rejected_pixels", result.lr_rejected},
                             {"filled_pixels", result.filled}}},
                           {"units", {{"disparity", "px"}}},
                           {"conventions", "left reference: x_right = x_left - disparity"},
                           {"program", {{"name", "depthsim"}, {"version", DEPTHSIM_VERSION}}}};
    std::optional<stereo::DisparityErrorStats> stats;
    if (left.truth_disparity) {
        const std::vector<float> none;
        const std::vector<float>& mask = left.truth_nonocc ? *left.truth_nonocc : none;
        stats = stereo::score_disparity(result.disparity, *left.truth_disparity, mask);
        nlohmann::json scored = stereo::to_json(*stats);
        scored["truth_channel"] = "disparity";
        scored["mask_channel"] = left.truth_nonocc ? "mask.nonocc" : "none (all pixels)";
        meta["error_vs_ground_truth"] = scored;
    }
    stereo::write_disparity_files(result, meta, out);

    std::string files;
    for (const fs::path& p : stereo::disparity_file_paths(out))
        files += (files.empty() ? "" : ", ") + p.string();
    std::printf("depthsim: %s disparity of %s / %s (%d x %d, %zu valid pixels) into %s\n",
                a.method.c_str(), a.left.c_str(), a.right.c_str(), result.width, result.height,
                valid, files.c_str());
    if (stats) {
        std::printf("  vs ground-truth disparity on %s: %s\n",
                    left.truth_nonocc ? "mask.nonocc" : "all pixels",
                    stereo::summary(*stats).c_str());
    }
}

std::vector<std::string> keys(const auto& map) {
    std::vector<std::string> out;
    for (const auto& [k, v] : map) out.push_back(k);
    return out;
}

}  // namespace

void add_stereo_subcommand(CLI::App& estimate, int& exit_code) {
    auto a = std::make_shared<StereoArgs>();
    CLI::App* cmd = estimate.add_subcommand(
        "stereo", "Disparity of a rectified stereo pair (PNG images or depthsim frame EXRs)");
    cmd->add_option("--method", a->method, "bm, sgm or asw")
        ->check(CLI::IsMember(keys(kMethods)))
        ->capture_default_str();
    cmd->add_option("--left,-l", a->left, "Left (reference) view: image or FRAME.exr")->required();
    cmd->add_option("--right,-r", a->right, "Right view, the same size")->required();
    cmd->add_option("--max-disp", a->max_disp, "Disparities 0 .. N-1 are searched")->required();
    cmd->add_option("--out,-o", a->out,
                    "D.pfm or D.exr; also D.json and D_preview.png "
                    "(default: <left stem>_disparity.pfm beside the left view)");
    cmd->add_option("--cost", a->cost,
                    "bm: sad|ncc|census (sad); asw: ad|bt (bt); sgm: census|ad|bt (census)")
        ->check(CLI::IsMember(keys(kCosts)));
    a->window_opt = cmd->add_option("--window", a->window, "bm/asw window, odd px (bm 9, asw 21)");
    cmd->add_option("--census-window", a->census_window, "Census window WxH, odd, W*H-1 <= 64")
        ->capture_default_str();
    cmd->add_option("--aggregation", a->aggregation, "bm: box or gaussian")
        ->check(CLI::IsMember({"box", "gaussian"}))
        ->capture_default_str();
    cmd->add_option("--sigma", a->sigma, "bm gaussian sigma, px (default window / 4)")
        ->check(CLI::NonNegativeNumber);
    cmd->add_option("--truncation", a->truncation, "AD/BT truncation, grey levels")
        ->capture_default_str();
    a->p1_opt = cmd->add_option("--p1", a->p1, "sgm P1 (census 8, with --paths 5 16; ad/bt 4)");
    a->p2_opt = cmd->add_option("--p2", a->p2, "sgm P2 (census 96, with --paths 5 160; ad/bt 48)");
    cmd->add_option("--p2-gradient", a->p2_gradient,
                    "sgm: P2 G / (G + |dI|) along paths, grey levels (0: constant P2)")
        ->capture_default_str();
    a->paths_opt = cmd->add_option("--paths", a->paths,
                                   "sgm: 8 (two sweeps) or 5 (one pass from the top, no S volume)");
    cmd->add_option("--gamma-c", a->gamma_c, "asw colour gamma, grey levels")
        ->check(CLI::PositiveNumber)
        ->capture_default_str();
    a->gamma_p_opt =
        cmd->add_option("--gamma-p", a->gamma_p, "asw proximity gamma, px (window / 2)")
            ->check(CLI::PositiveNumber);
    cmd->add_option("--subpixel", a->subpixel,
                    "none, parabola or equiangular (default: equiangular; ncc: parabola)")
        ->check(CLI::IsMember(keys(kSubpixel)));
    a->refine_opt = cmd->add_option("--refine-window", a->refine_window,
                                    "Sub-pixel fit on the images' window cost, odd px; 0: on the "
                                    "aggregated costs (default: sgm 13, else 0)");
    cmd->add_option("--refine-cost", a->refine_cost,
                    "Window cost of that fit: sad, ssd, zsad (zero-mean SAD, default) or zncc "
                    "(gain-invariant; fitted with a parabola)")
        ->check(CLI::IsMember(keys(kRefineCosts)));
    cmd->add_option("--uniqueness", a->uniqueness, "Invalid unless best <= (1 - U) second best");
    cmd->add_option("--lr-mode", a->lr_mode,
                    "Right view of the left-right check: forward (the left winners mapped "
                    "across, as OpenCV's SGBM; the default) or diagonal (its own WTA; the "
                    "default with --fill)")
        ->check(CLI::IsMember(keys(kLrModes)));
    cmd->add_option("--lr-tolerance", a->lr_tolerance, "Left-right check tolerance, px")
        ->capture_default_str();
    cmd->add_flag("--no-lr-check", a->no_lr_check, "Skip the left-right check");
    cmd->add_flag("--fill", a->fill,
                  "Fill invalid pixels (background propagation + weighted median)");
    cmd->add_option("--channel", a->channel, "EXR channel to match (default raw)");
    cmd->add_option("--threads", a->threads, "Worker threads (default: all cores)")
        ->check(CLI::Range(1, 4096));
    cmd->callback([a, &exit_code] {
        run(*a);
        exit_code = 0;
    });
}

}  // namespace depthsim::tools
