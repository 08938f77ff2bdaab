// Scoring a prediction against ground truth (see run_score.h).

#include "tools/pipeline/run_score.h"

#include "estimators/scoring/report_html.h"
#include "estimators/scoring/score.h"
#include "estimators/scoring/score_calibration.h"
#include "estimators/scoring/score_masks.h"
#include "estimators/scoring/score_output.h"
#include "sim/atomic_file.h"
#include "sim/error.h"
#include "tools/pipeline/score_report_image.h"

#include <fmt/format.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <numeric>
#include <optional>
#include <string>
#include <vector>

namespace depthsim::pipeline {

namespace fs = std::filesystem;
namespace scoring = estimators::scoring;

namespace {

std::string lower_ext(const std::string& file) {
    std::string e = fs::path(file).extension().string();
    for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return e;
}

// --pred-scale / --gt-scale, or none (0): the file format's convention.
std::optional<double> scale_of(double option) {
    return option > 0.0 ? std::optional<double>(option) : std::nullopt;
}

scoring::MapKind gt_kind(const ScoreRequest& a) {
    if (!a.kind.empty()) return *scoring::parse_map_kind(a.kind);
    return lower_ext(scoring::parse_map_spec(a.gt).file) == ".pfm" ? scoring::MapKind::kDisparity
                                                                   : scoring::MapKind::kDepth;
}

// The prediction and its kind: --pred-kind; else, for an EXR, the kind whose default channel
// it has (the GT's kind first) or that its :channel names; else the GT's kind.
std::pair<scoring::ScoreMap, scoring::MapKind> read_prediction(const ScoreRequest& a,
                                                               scoring::MapKind target) {
    if (!a.pred_kind.empty()) {
        const scoring::MapKind k = *scoring::parse_map_kind(a.pred_kind);
        return {scoring::read_score_map(a.pred, k, scale_of(a.pred_scale)), k};
    }
    const scoring::MapSpec spec = scoring::parse_map_spec(a.pred);
    if (lower_ext(spec.file) != ".exr")
        return {scoring::read_score_map(a.pred, target, scale_of(a.pred_scale)), target};
    if (!spec.channel.empty()) {
        scoring::MapKind k = target;
        for (scoring::MapKind c :
             {scoring::MapKind::kDisparity, scoring::MapKind::kDepth, scoring::MapKind::kRange}) {
            for (const std::string& name : scoring::default_channels(c)) {
                if (name == spec.channel) k = c;
            }
        }
        return {scoring::read_score_map(a.pred, k, scale_of(a.pred_scale)), k};
    }
    scoring::ScoreMap map = scoring::read_score_map(a.pred, target, scale_of(a.pred_scale));
    return {std::move(map), target};
}

std::pair<scoring::ScoreMap, scoring::MapKind> read_prediction_any(const ScoreRequest& a,
                                                                   scoring::MapKind target) {
    try {
        return read_prediction(a, target);
    } catch (const sim::ConfigError&) {
        const scoring::MapSpec spec = scoring::parse_map_spec(a.pred);
        if (!a.pred_kind.empty() || !spec.channel.empty() || lower_ext(spec.file) != ".exr") throw;
        for (scoring::MapKind k :
             {scoring::MapKind::kDisparity, scoring::MapKind::kDepth, scoring::MapKind::kRange}) {
            if (k == target) continue;
            try {
                return {scoring::read_score_map(a.pred, k, scale_of(a.pred_scale)), k};
            } catch (const sim::ConfigError&) {
            }
        }
        throw;
    }
}

// --calib, else the first of the GT's and the prediction's sidecars that has what converting
// `from` to `to` needs (else the first with any calibration, for its ndisp / message).
scoring::ScoreCalibration calibration(const ScoreRequest& a, const scoring::ScoreMap& gt,
                                      const scoring::ScoreMap& pred, scoring::MapKind from,
                                      scoring::MapKind to) {
    if (!a.calib.empty()) return scoring::read_calibration_file(a.calib);
    const bool stereo =
        from != to && (from == scoring::MapKind::kDisparity || to == scoring::MapKind::kDisparity);
    const bool camera =
        from != to && (from == scoring::MapKind::kRange || to == scoring::MapKind::kRange);
    std::optional<scoring::ScoreCalibration> first;
    for (const scoring::ScoreMap* m : {&gt, &pred}) {
        auto c = scoring::calibration_from_sidecar(m->sidecar, m->source, m->width, m->height);
        if (!c) continue;
        if ((!stereo || c->has_stereo) && (!camera || c->has_camera)) return *c;
        if (!first) first = c;
    }
    return first ? *first : scoring::ScoreCalibration{};
}

// --ambiguity-range, else the estimate's parameters.unambiguous_range_m, else c / (2 gcd f)
// of the ground-truth frame's tof.modulation_hz (frequencies rounded to whole hertz).
double ambiguity_range(const ScoreRequest& a, const scoring::ScoreMap& gt,
                       const scoring::ScoreMap& pred) {
    if (a.ambiguity_m >= 0.0) return a.ambiguity_m;
    const nlohmann::json& p = pred.sidecar;
    if (p.is_object() && p.contains("parameters") && p["parameters"].is_object() &&
        p["parameters"].contains("unambiguous_range_m") &&
        p["parameters"]["unambiguous_range_m"].is_number()) {
        return p["parameters"]["unambiguous_range_m"].get<double>();
    }
    for (const nlohmann::json* j : {&gt.sidecar, &pred.sidecar}) {
        if (!j->is_object() || !j->contains("tof") || !(*j)["tof"].is_object()) continue;
        const nlohmann::json& f = (*j)["tof"].value("modulation_hz", nlohmann::json());
        if (!f.is_array() || f.empty()) continue;
        long long g = 0;
        for (const nlohmann::json& v : f) {
            if (!v.is_number()) return 0.0;
            g = std::gcd(g, std::llround(v.get<double>()));
        }
        if (g > 0) return sim::kSpeedOfLight / (2.0 * static_cast<double>(g));
    }
    return 0.0;
}

// The options that shape the scores, for the report's settings table.
nlohmann::json report_settings(const ScoreRequest& a, scoring::MapKind kind,
                               scoring::MapKind pred_kind, const scoring::ScoreMap& pred,
                               const scoring::ScoreMap& gt) {
    nlohmann::json s = nlohmann::json::object();
    s["--kind"] = scoring::to_string(kind);
    s["--pred-kind"] = scoring::to_string(pred_kind);
    if (pred.scale != 1.0) s["--pred-scale"] = pred.scale;
    if (gt.scale != 1.0) s["--gt-scale"] = gt.scale;
    if (!a.calib.empty()) s["--calib"] = a.calib;
    if (!a.masks.empty()) s["--mask"] = a.masks;
    if (a.border_px > 0) s["--border"] = a.border_px;
    if (a.max_disp > 0) s["--max-disp"] = a.max_disp;
    if (a.clip_disp > 0.0) s["--clip-disp"] = a.clip_disp;
    if (a.round_disp) s["--round-disp"] = true;
    s["--bad"] = a.bad;
    return s;
}

// The options that only make sense together.
void check_options(const ScoreRequest& a) {
    for (std::size_t i = 1; i < a.bin_edges.size(); ++i) {
        if (!(a.bin_edges[i] > a.bin_edges[i - 1])) {
            throw sim::UsageError(fmt::format("--bin-edges: must increase, got {} after {}",
                                              a.bin_edges[i], a.bin_edges[i - 1]));
        }
    }
    if (a.bin_edges.size() == 1) throw sim::UsageError("--bin-edges: needs at least 2 edges");
    if (!a.image.empty() && a.report_dir.empty()) {
        throw sim::UsageError("--image: only used with --report DIR");
    }
}

// The score's options from the request, the calibration and the maps.
scoring::ScoreOptions score_options(const ScoreRequest& a, scoring::MapKind kind,
                                    const scoring::ScoreCalibration& calib,
                                    const scoring::ScoreMap& gt, const scoring::ScoreMap& pred) {
    scoring::ScoreOptions o;
    o.kind = kind;
    o.bad_thresholds_px = a.bad;
    o.border_px = a.border_px;
    o.max_disparity = a.max_disp;
    o.clip_disparity_px = a.clip_disp > 0.0 ? a.clip_disp : calib.ndisp;
    o.round_disparity = a.round_disp;
    o.distance_bin_edges_m = a.bin_edges;
    o.distance_bins = a.bins;
    o.wrap_tolerance_m = a.wrap_tolerance_m;
    o.flying_edge_gap_m = a.flying_edge_m;
    o.flying_tolerance_m = a.flying_tolerance_m;
    if (kind != scoring::MapKind::kDisparity) o.ambiguity_range_m = ambiguity_range(a, gt, pred);
    return o;
}

// The files the request asks for, each on its temporary name: --json, --csv, the stored
// score beside the prediction, the report.
std::vector<std::unique_ptr<sim::AtomicFile>> stage_outputs(
    const ScoreRequest& a, const scoring::ScoreResult& result, const scoring::ScoreMap& pred,
    const scoring::ScoreMap& gt, scoring::MapKind kind, scoring::MapKind pred_kind) {
    std::vector<std::unique_ptr<sim::AtomicFile>> files;
    const std::string json_text = result.json.dump(2) + "\n";
    if (!a.json_out.empty()) files.push_back(std::make_unique<sim::AtomicFile>(a.json_out));
    if (!a.json_out.empty()) files.back()->write(json_text);
    if (!a.csv_out.empty()) {
        files.push_back(std::make_unique<sim::AtomicFile>(a.csv_out));
        files.back()->write(result.csv_header + "\n" + result.csv_row + "\n");
    }
    if (!a.no_store) {
        files.push_back(std::make_unique<sim::AtomicFile>(
            scoring::stored_score_path(scoring::parse_map_spec(a.pred).file)));
        files.back()->write(json_text);
    }
    if (!a.report_dir.empty()) {
        scoring::ReportInputs in;
        in.title = fmt::format("{} against {}", pred.source, gt.source);
        in.kind = kind;
        in.pred = &pred;
        in.gt = &gt;
        in.result = &result;
        add_report_image(in, a.image, gt);
        in.settings = report_settings(a, kind, pred_kind, pred, gt);
        files.push_back(scoring::stage_report(a.report_dir, in));
    }
    return files;
}

}  // namespace

std::string run_score(const ScoreRequest& a) {
    check_options(a);
    const scoring::MapKind kind = gt_kind(a);
    scoring::ScoreMap gt = scoring::read_score_map(a.gt, kind, scale_of(a.gt_scale));
    auto [pred, pred_kind] = read_prediction_any(a, kind);
    scoring::check_same_size(pred, gt);  // before the calibration reads both maps
    const scoring::ScoreCalibration calib = calibration(a, gt, pred, pred_kind, kind);
    scoring::convert_map(pred, pred_kind, kind, calib, "--pred " + pred.source);
    scoring::MaskOptions mask_options;
    mask_options.mpi_direct_fraction = a.mpi_threshold;
    std::vector<scoring::ScoreMask> masks;
    for (const std::string& m : a.masks) {
        masks.push_back(scoring::make_mask(m, gt, pred, mask_options));
    }
    scoring::ScoreResult result =
        scoring::score(pred, gt, masks, score_options(a, kind, calib, gt, pred));
    result.json["prediction_kind"] = scoring::to_string(pred_kind);
    if (pred_kind != kind) result.json["calibration"] = calib.source;
    if (pred.scale != 1.0 || gt.scale != 1.0) {
        result.json["scale"] = {{"prediction", pred.scale}, {"ground_truth", gt.scale}};
    }
    std::vector<std::unique_ptr<sim::AtomicFile>> files =
        stage_outputs(a, result, pred, gt, kind, pred_kind);
    sim::commit_all(files);
    return scoring::score_table(result.json);
}

}  // namespace depthsim::pipeline
