// A leaderboard run (see leaderboard.h).

#include "tools/pipeline/leaderboard/leaderboard.h"

#include "estimators/scoring/score.h"
#include "sim/atomic_file.h"
#include "sim/error.h"
#include "sim/frame_io.h"
#include "sim/interrupt.h"
#include "sim/params.h"
#include "sim/pfm_io.h"
#include "tools/pipeline/leaderboard/external.h"
#include "tools/pipeline/leaderboard/scene_truth.h"
#include "tools/pipeline/leaderboard/suite_estimator.h"
#include "tools/pipeline/render_scene.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <limits>
#include <memory>
#include <numeric>
#include <set>
#include <sstream>

namespace depthsim::pipeline::leaderboard {

namespace fs = std::filesystem;
namespace scoring = estimators::scoring;

namespace {

// The built-in rows in the order they first appear in the suite.
std::vector<std::string> builtin_ids(const Suite& suite) {
    std::vector<std::string> ids;
    for (const SuiteScene& s : suite.scenes) {
        for (const EstimatorSpec& e : s.estimators) {
            if (std::find(ids.begin(), ids.end(), e.id) == ids.end()) ids.push_back(e.id);
        }
    }
    return ids;
}

// --estimators a,b,c: a subset of the suite's built-in rows ("" = all; "none" = only the
// external rows).
std::vector<std::string> selected_ids(const std::string& list, const Suite& suite) {
    const std::vector<std::string> all = builtin_ids(suite);
    if (list.empty()) return all;
    if (list == "none") return {};
    std::vector<std::string> chosen;
    std::stringstream in(list);
    for (std::string id; std::getline(in, id, ',');) {
        if (std::find(all.begin(), all.end(), id) == all.end()) {
            throw sim::UsageError(fmt::format(
                "--estimators {}: unknown estimator \"{}\", expected a comma-separated list of: "
                "{} (or none)",
                list, id, fmt::join(all, ", ")));
        }
        if (std::find(chosen.begin(), chosen.end(), id) == chosen.end()) chosen.push_back(id);
    }
    return chosen;
}

std::vector<ExternalRow> read_externals(const std::vector<std::string>& specs, const Suite& suite) {
    const std::vector<std::string> builtin = builtin_ids(suite);
    std::set<std::string> names(builtin.begin(), builtin.end());
    std::vector<ExternalRow> rows;
    for (const std::string& spec : specs) {
        auto [name, dir] = parse_external_spec(spec);
        if (!names.insert(name).second) {
            throw sim::UsageError(
                fmt::format("--external {}: the name {} is already a row (built-in: {})", spec,
                            name, fmt::join(builtin, ", ")));
        }
        rows.push_back(read_external(name, dir, suite));
    }
    return rows;
}

// The unambiguous range c / (2 gcd f) of a CW-ToF frame's frequencies (integer Hz), from
// its sidecar; 0 when it is not a CW frame.
double ambiguity_range_m(const SuiteScene& scene, const fs::path& frames_dir) {
    if (scene.sensor_type != "tof_cw") return 0.0;
    fs::path sidecar = truth_frame_path(scene, frames_dir, 0);
    sidecar.replace_extension(".json");
    const nlohmann::json meta = sim::read_json_file(sidecar.string());
    std::uint64_t gcd = 0;
    for (const nlohmann::json& f : meta.at("tof").at("modulation_hz")) {
        gcd = std::gcd(gcd, static_cast<std::uint64_t>(std::llround(f.get<double>())));
    }
    const double c = meta["tof"].value("speed_of_light_m_s", 299792458.0);
    return gcd == 0 ? 0.0 : c / (2.0 * static_cast<double>(gcd));
}

// The largest disparity searched by the scene's estimators (their max_disp option), for the
// score's columns a matcher cannot see.
scoring::ScoreOptions score_options(const SuiteScene& scene, const fs::path& frames_dir) {
    scoring::ScoreOptions options;
    options.kind = scene.kind;
    for (const EstimatorSpec& e : scene.estimators) {
        const nlohmann::json& d = e.options.value("max_disp", nlohmann::json());
        if (d.is_number_integer()) {
            options.max_disparity = std::max(options.max_disparity, d.get<int>());
        }
    }
    options.ambiguity_range_m = ambiguity_range_m(scene, frames_dir);
    return options;
}

// Scores one prediction into `cell` (frames[], running sums of the main metrics in main).
void add_score(Cell& cell, const SuiteScene& scene, std::int64_t frame,
               const scoring::ScoreMap& pred, const SceneTruth& truth,
               const scoring::ScoreOptions& options) {
    const scoring::ScoreResult result = scoring::score(pred, truth.gt, truth.masks, options);
    cell.status = "ok";
    cell.frames.push_back({{"frame", frame}, {"prediction", pred.source}, {"score", result.json}});
    const nlohmann::json& masks = result.json.at("masks");
    for (const std::string& metric : main_metrics(scene.kind)) {
        const nlohmann::json* v = nullptr;
        if (masks.contains(scene.main_mask) && masks[scene.main_mask].contains(metric)) {
            v = &masks[scene.main_mask][metric];
        }
        const double value = v != nullptr && v->is_number()
                                 ? v->get<double>()
                                 : std::numeric_limits<double>::quiet_NaN();
        cell.main[metric] += value;
    }
}

// Sums -> means over the scene's frames; a cell with a missing frame is "missing".
void finish_cell(Cell& cell, const SuiteScene& scene, bool any_missing) {
    if (any_missing) {
        cell.status = "missing";
        cell.main.clear();
        return;
    }
    for (auto& [metric, value] : cell.main) value /= static_cast<double>(scene.frames);
    if (cell.seconds_per_frame) *cell.seconds_per_frame /= static_cast<double>(scene.frames);
}

std::string relative_to(const fs::path& p, const fs::path& base) {
    return p.lexically_relative(base).generic_string();
}

// One run's state: what to run, the rows so far, and the progress count.
struct Run {
    const Suite& suite;
    fs::path out;
    std::vector<std::string> ids;
    std::vector<ExternalRow>& externals;
    Board board;
    const LeaderboardStep& on_step;
    std::int64_t total = 0;
    std::int64_t done = 0;

    // Marks one unit done, then stops with sim::Interrupted if SIGINT/SIGTERM arrived
    // (every file written so far is complete; the next run writes the same bytes).
    void step(const std::string& detail) {
        ++done;
        if (on_step) on_step(done, total, detail);
        sim::check_interrupt();
    }
};

// Runs a built-in estimator on one frame, writes its prediction file and scores it.
void run_builtin(Run& run, const SuiteScene& scene, const EstimatorSpec& spec, std::int64_t f,
                 const fs::path& frames_dir, const SceneTruth& truth,
                 const scoring::ScoreOptions& options, Cell& cell) {
    Prediction p = run_estimator(spec, scene, frames_dir, f);
    for (float& v : p.values) {
        if (!std::isfinite(v)) v = std::numeric_limits<float>::infinity();
    }
    const fs::path file =
        run.out / "predictions" / spec.id / scene.name / (sim::frame_stem(f) + ".pfm");
    sim::write_pfm(file, p.width, p.height, 1, p.values);
    scoring::ScoreMap pred;
    pred.width = p.width;
    pred.height = p.height;
    pred.values = std::move(p.values);
    pred.source = relative_to(file, run.out);
    add_score(cell, scene, f, pred, truth, options);
    cell.seconds_per_frame = cell.seconds_per_frame.value_or(0.0) + p.seconds;
    run.step(scene.name + " " + spec.id);
}

void run_scene(Run& run, const SuiteScene& scene, LoadedScene loaded) {
    const fs::path frames_dir = run.out / "frames" / scene.name;
    const std::uint64_t seed = loaded.file.seed;
    render_scene(std::move(loaded), frames_dir, 0, scene.frames, seed);
    run.step(scene.name + " rendered");
    const scoring::ScoreOptions options = score_options(scene, frames_dir);
    const std::size_t builtin = run.ids.size();
    std::vector<bool> missing(run.board.rows.size(), false);
    for (std::int64_t f = 0; f < scene.frames; ++f) {
        const fs::path truth_file = truth_frame_path(scene, frames_dir, f);
        const SceneTruth truth =
            read_scene_truth(scene, frames_dir, f, relative_to(truth_file, run.out));
        for (const EstimatorSpec& spec : scene.estimators) {
            const auto it = std::find(run.ids.begin(), run.ids.end(), spec.id);
            if (it == run.ids.end()) continue;
            Cell& cell = run.board.rows[it - run.ids.begin()].cells[scene.name];
            run_builtin(run, scene, spec, f, frames_dir, truth, options, cell);
        }
        for (std::size_t e = 0; e < run.externals.size(); ++e) {
            const auto& maps = run.externals[e].maps;
            const auto scene_maps = maps.find(scene.name);
            if (scene_maps == maps.end() || scene_maps->second.count(f) == 0) {
                missing[builtin + e] = true;
                continue;
            }
            add_score(run.board.rows[builtin + e].cells[scene.name], scene, f,
                      scene_maps->second.at(f), truth, options);
        }
    }
    for (std::size_t r = 0; r < run.board.rows.size(); ++r) {
        Cell& cell = run.board.rows[r].cells[scene.name];  // "n/a" when never scored
        if (cell.status == "ok" || missing[r]) finish_cell(cell, scene, missing[r]);
    }
}

void write_outputs(const Suite& suite, const Board& board, const fs::path& out) {
    std::vector<std::unique_ptr<sim::AtomicFile>> files;
    const std::pair<const char*, std::string> contents[] = {
        {"leaderboard.json", board_json(suite, board).dump(2) + "\n"},
        {"leaderboard.md", board_markdown(suite, board)},
        {"leaderboard.html", board_html(suite, board)}};
    for (const auto& [name, text] : contents) {
        files.push_back(std::make_unique<sim::AtomicFile>(out / name));
        files.back()->write(text);
    }
    sim::commit_all(files);
}

std::int64_t step_count(const Suite& suite, const std::vector<std::string>& ids) {
    std::int64_t total = 0;
    for (const SuiteScene& s : suite.scenes) {
        std::int64_t runs = 0;
        for (const EstimatorSpec& e : s.estimators) {
            runs += std::find(ids.begin(), ids.end(), e.id) != ids.end();
        }
        total += 1 + s.frames * runs;
    }
    return total;
}

}  // namespace

LeaderboardRun run_leaderboard(const LeaderboardRequest& request,
                               const estimators::EstimatorRegistry& registry,
                               const LeaderboardStep& on_step) {
    LeaderboardRun result{load_suite(suite_manifest(request.suite), registry), {}};
    const Suite& suite = result.suite;
    const std::vector<std::string> ids = selected_ids(request.estimators, suite);
    std::vector<LoadedScene> loaded;
    for (const SuiteScene& s : suite.scenes) loaded.push_back(load_scene(s.file));
    std::vector<ExternalRow> externals = read_externals(request.externals, suite);
    Run run{suite, request.out, ids, externals, {}, on_step, step_count(suite, ids)};
    for (const std::string& id : ids) run.board.rows.push_back({id, false, "built-in", {}});
    for (const ExternalRow& e : externals) {
        run.board.rows.push_back({e.name, true, e.dir.string(), {}});
    }
    for (std::size_t i = 0; i < suite.scenes.size(); ++i) {
        run_scene(run, suite.scenes[i], std::move(loaded[i]));
    }
    write_outputs(suite, run.board, run.out);
    result.board = std::move(run.board);
    return result;
}

}  // namespace depthsim::pipeline::leaderboard
