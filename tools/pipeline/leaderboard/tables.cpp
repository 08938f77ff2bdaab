// The leaderboard's JSON, Markdown and HTML (see tables.h).

#include "tools/pipeline/leaderboard/tables.h"

#include "estimators/scoring/report_text.h"

#include <fmt/format.h>

#include <cmath>
#include <limits>

namespace depthsim::pipeline::leaderboard {

namespace scoring = estimators::scoring;
using scoring::html_escape;

namespace {

constexpr scoring::MapKind kKinds[] = {scoring::MapKind::kDisparity, scoring::MapKind::kDepth,
                                       scoring::MapKind::kRange};

std::string kind_title(scoring::MapKind kind) {
    switch (kind) {
        case scoring::MapKind::kDisparity:
            return "Disparity (stereo; px)";
        case scoring::MapKind::kDepth:
            return "Depth (camera z-depth; m)";
        case scoring::MapKind::kRange:
            return "Range (distance from the camera centre; m)";
        case scoring::MapKind::kFlow:
            return "Optical flow (px)";
    }
    return "";
}

std::vector<const SuiteScene*> scenes_of(const Suite& suite, scoring::MapKind kind) {
    std::vector<const SuiteScene*> out;
    for (const SuiteScene& s : suite.scenes) {
        if (s.kind == kind) out.push_back(&s);
    }
    return out;
}

const Cell* cell_of(const Row& row, const std::string& scene) {
    const auto it = row.cells.find(scene);
    return it == row.cells.end() ? nullptr : &it->second;
}

// Rows with at least one cell that is not "n/a" among `scenes`.
std::vector<const Row*> rows_of(const Board& board, const std::vector<const SuiteScene*>& scenes) {
    std::vector<const Row*> out;
    for (const Row& row : board.rows) {
        for (const SuiteScene* s : scenes) {
            const Cell* c = cell_of(row, s->name);
            if (c != nullptr && c->status != "n/a") {
                out.push_back(&row);
                break;
            }
        }
    }
    return out;
}

double metric_value(const Cell* cell, const std::string& metric) {
    if (cell == nullptr || cell->status != "ok") return std::numeric_limits<double>::quiet_NaN();
    const auto it = cell->main.find(metric);
    return it == cell->main.end() ? std::numeric_limits<double>::quiet_NaN() : it->second;
}

// The best finite value of a column (NaN when none).
double best_of(const std::vector<const Row*>& rows, const std::string& scene,
               const std::string& metric) {
    double best = std::numeric_limits<double>::quiet_NaN();
    for (const Row* row : rows) {
        const double v = metric_value(cell_of(*row, scene), metric);
        if (!std::isfinite(v)) continue;
        if (!std::isfinite(best) || (higher_is_better(metric) ? v > best : v < best)) best = v;
    }
    return best;
}

struct CellText {
    std::string text;
    bool best = false;
};

CellText metric_text(const Cell* cell, const std::string& metric, double best) {
    if (cell == nullptr || cell->status == "n/a") return {"", false};
    if (cell->status == "missing") return {"missing", false};
    const double v = metric_value(cell, metric);
    if (!std::isfinite(v)) return {"–", false};
    return {fmt::format("{:.4g}", v), v == best};
}

std::string time_text(const Cell* cell) {
    if (cell == nullptr || !cell->seconds_per_frame) return "";
    return fmt::format("{:.1f}", *cell->seconds_per_frame * 1e3);
}

// "Scored A on mask `m`, B on mask `n`." with the mask names between `open` and `close`
// (Markdown backticks or HTML <code>), then the units of the kind's metrics.
std::string main_mask_note(const std::vector<const SuiteScene*>& scenes, scoring::MapKind kind,
                           const std::string& open, const std::string& close) {
    std::string note;
    for (const SuiteScene* s : scenes) {
        note += fmt::format("{}{} on mask {}{}{}", note.empty() ? "Scored " : ", ", s->name, open,
                            s->main_mask, close);
    }
    note += kind == scoring::MapKind::kDisparity
                ? ". bad_1.0 and invalid in % of the mask's pixels with known ground truth, "
                  "avgerr in px"
                : ". abs_rel as a fraction, mae_m in m, completeness in % of the pixels with "
                  "known ground truth";
    return note + "; best value per column in bold; ms = estimator time per frame.";
}

void markdown_table(const Board& board, const std::vector<const SuiteScene*>& scenes,
                    scoring::MapKind kind, std::string& out) {
    const std::vector<const Row*> rows = rows_of(board, scenes);
    const std::vector<std::string> metrics = main_metrics(kind);
    out += fmt::format("\n## {}\n\n{}\n\n| estimator |", kind_title(kind),
                       main_mask_note(scenes, kind, "`", "`"));
    std::string rule = "\n| --- |";
    for (const SuiteScene* s : scenes) {
        for (const std::string& m : metrics) out += fmt::format(" {} {} |", s->name, m);
        out += fmt::format(" {} ms |", s->name);
        for (std::size_t i = 0; i <= metrics.size(); ++i) rule += " ---: |";
    }
    out += rule + "\n";
    for (const Row* row : rows) {
        out += fmt::format("| {}{} |", row->name, row->external ? " (external)" : "");
        for (const SuiteScene* s : scenes) {
            const Cell* c = cell_of(*row, s->name);
            for (const std::string& m : metrics) {
                const CellText t = metric_text(c, m, best_of(rows, s->name, m));
                out += t.best ? fmt::format(" **{}** |", t.text) : fmt::format(" {} |", t.text);
            }
            out += fmt::format(" {} |", time_text(c));
        }
        out += "\n";
    }
}

void html_table(const Board& board, const std::vector<const SuiteScene*>& scenes,
                scoring::MapKind kind, std::string& out) {
    const std::vector<const Row*> rows = rows_of(board, scenes);
    const std::vector<std::string> metrics = main_metrics(kind);
    out += fmt::format(
        "<h2>{}</h2>\n<p>{}</p>\n<table>\n<tr><th rowspan=\"2\">"
        "estimator</th>",
        html_escape(kind_title(kind)), main_mask_note(scenes, kind, "<code>", "</code>"));
    for (const SuiteScene* s : scenes) {
        out += fmt::format("<th colspan=\"{}\">{}</th>", metrics.size() + 1, html_escape(s->name));
    }
    out += "</tr>\n<tr>";
    for (std::size_t i = 0; i < scenes.size(); ++i) {
        for (const std::string& m : metrics) out += fmt::format("<th>{}</th>", html_escape(m));
        out += "<th>ms</th>";
    }
    out += "</tr>\n";
    for (const Row* row : rows) {
        out += fmt::format("<tr><th class=\"row\">{}{}</th>", html_escape(row->name),
                           row->external ? " <small>(external)</small>" : "");
        for (const SuiteScene* s : scenes) {
            const Cell* c = cell_of(*row, s->name);
            for (const std::string& m : metrics) {
                const CellText t = metric_text(c, m, best_of(rows, s->name, m));
                out += t.best ? fmt::format("<td><b>{}</b></td>", t.text)
                              : fmt::format("<td>{}</td>", t.text);
            }
            out += fmt::format("<td class=\"time\">{}</td>", time_text(c));
        }
        out += "</tr>\n";
    }
    out += "</table>\n";
}

nlohmann::json suite_json(const Suite& suite) {
    nlohmann::json scenes = nlohmann::json::array();
    for (const SuiteScene& s : suite.scenes) {
        nlohmann::json estimators = nlohmann::json::array();
        for (const EstimatorSpec& e : s.estimators) {
            estimators.push_back({{"id", e.id}, {"type", e.type}, {"options", e.options}});
        }
        scenes.push_back({{"name", s.name},
                          {"file", s.file.filename().string()},
                          {"sensor", s.sensor},
                          {"sensor_type", s.sensor_type},
                          {"kind", scoring::to_string(s.kind)},
                          {"width", s.width},
                          {"height", s.height},
                          {"frames", s.frames},
                          {"main_mask", s.main_mask},
                          {"masks", s.masks},
                          {"estimators", estimators}});
    }
    return {{"name", suite.name},
            {"version", suite.version},
            {"description", suite.description},
            {"scenes", scenes}};
}

}  // namespace

std::vector<std::string> main_metrics(scoring::MapKind kind) {
    if (kind == scoring::MapKind::kDisparity) return {"bad_1.0", "avgerr", "invalid"};
    return {"abs_rel", "mae_m", "completeness"};
}

bool higher_is_better(const std::string& metric) {
    return metric == "completeness" || metric.starts_with("delta_");
}

nlohmann::json board_json(const Suite& suite, const Board& board) {
    nlohmann::json rows = nlohmann::json::array();
    nlohmann::json scores = nlohmann::json::object();
    nlohmann::json timing = nlohmann::json::object();
    for (const Row& row : board.rows) {
        rows.push_back({{"name", row.name},
                        {"kind", row.external ? "external" : "built-in"},
                        {"source", row.source}});
        for (const auto& [scene, cell] : row.cells) {
            nlohmann::json main = nlohmann::json::object();
            for (const auto& [metric, value] : cell.main) main[metric] = value;
            scores[row.name][scene] = {
                {"status", cell.status}, {"main", main}, {"frames", cell.frames}};
            if (cell.seconds_per_frame) {
                timing[row.name][scene] = {{"seconds_per_frame", *cell.seconds_per_frame}};
            }
        }
    }
    return {{"suite", suite_json(suite)},
            {"program", {{"name", "depthsim"}, {"version", DEPTHSIM_VERSION}}},
            {"rows", rows},
            {"scores", scores},
            {"timing", timing}};
}

std::string board_markdown(const Suite& suite, const Board& board) {
    std::string out = fmt::format("# depthsim leaderboard: suite {} (version {})\n\n{}\n",
                                  suite.name, suite.version, suite.description);
    for (scoring::MapKind kind : kKinds) {
        const std::vector<const SuiteScene*> scenes = scenes_of(suite, kind);
        if (!scenes.empty()) markdown_table(board, scenes, kind, out);
    }
    return out;
}

std::string board_html(const Suite& suite, const Board& board) {
    std::string out = fmt::format(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
        "<title>depthsim leaderboard: suite {0} (version {1})</title>\n<style>\n"
        "body {{ font-family: sans-serif; margin: 2em; }}\n"
        "table {{ border-collapse: collapse; margin-bottom: 2em; }}\n"
        "th, td {{ border: 1px solid #bbb; padding: 0.25em 0.6em; }}\n"
        "td {{ text-align: right; font-variant-numeric: tabular-nums; }}\n"
        "th.row {{ text-align: left; }}\n td.time {{ color: #666; }}\n"
        "</style>\n</head>\n<body>\n<h1>depthsim leaderboard: suite {0} (version {1})</h1>\n"
        "<p>{2}</p>\n",
        html_escape(suite.name), suite.version, html_escape(suite.description));
    for (scoring::MapKind kind : kKinds) {
        const std::vector<const SuiteScene*> scenes = scenes_of(suite, kind);
        if (!scenes.empty()) html_table(board, scenes, kind, out);
    }
    out += "</body>\n</html>\n";
    return out;
}

}  // namespace depthsim::pipeline::leaderboard
