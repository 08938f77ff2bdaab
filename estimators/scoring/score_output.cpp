// Score tables and stored scores (see score_output.h).

#include "estimators/scoring/score_output.h"

#include "sim/params.h"

#include <fmt/format.h>

#include <vector>

namespace depthsim::estimators::scoring {

namespace fs = std::filesystem;

namespace {

std::vector<std::string> headline(const nlohmann::json& score) {
    if (score.value("kind", "") == "disparity") {
        std::vector<std::string> rows = {"pixels"};
        const nlohmann::json& all = score["masks"]["all"];
        for (auto it = all.begin(); it != all.end(); ++it) {
            if (it.key().rfind("bad_", 0) == 0) rows.push_back(it.key());
        }
        for (const char* k :
             {"invalid", "total_bad", "avgerr", "rms", "A50", "A90", "A95", "A99"}) {
            rows.push_back(k);
        }
        return rows;
    }
    std::vector<std::string> rows = {"pixels",       "completeness", "mae_m",    "rmse_m",
                                     "abs_rel",      "sq_rel_m",     "rmse_log", "delta_1.25",
                                     "delta_1.25^2", "delta_1.25^3", "bias_m",   "A50_m",
                                     "A90_m",        "flying_pixels"};
    if (score["masks"]["all"].contains("wrap_around")) rows.push_back("wrap_around");
    return rows;
}

std::string cell(const nlohmann::json& v) {
    if (v.is_null()) return "-";
    if (v.is_number_integer() || v.is_number_unsigned()) return v.dump();
    if (v.is_number()) return fmt::format("{:.4g}", v.get<double>());
    return v.dump();
}

std::string table_of(const nlohmann::json& masks, const std::vector<std::string>& order,
                     const std::vector<std::string>& rows) {
    std::string out = fmt::format("  {:<14}", "metric");
    for (const std::string& m : order) out += fmt::format(" {:>12}", m);
    out += "\n";
    for (const std::string& r : rows) {
        out += fmt::format("  {:<14}", r);
        for (const std::string& m : order) {
            out += fmt::format(" {:>12}", cell(masks[m].value(r, nlohmann::json())));
        }
        out += "\n";
    }
    return out;
}

}  // namespace

fs::path stored_score_path(const fs::path& pred) {
    fs::path out = pred;
    out.replace_filename(pred.stem().string() + ".score.json");
    return out;
}

std::string score_table(const nlohmann::json& score) {
    const std::vector<std::string> order = score["mask_order"].get<std::vector<std::string>>();
    const std::vector<std::string> rows = headline(score);
    std::string out = fmt::format("depthsim: {} of {} vs {} ({} x {}; shares in %, errors in {})\n",
                                  score.value("kind", ""), score.value("prediction", ""),
                                  score.value("ground_truth", ""), score.value("width", 0),
                                  score.value("height", 0), score.value("unit", ""));
    out += table_of(score["masks"], order, rows);
    if (score.contains("without_left_strip")) {
        out += fmt::format("without the left {} columns:\n",
                           score["without_left_strip"].value("columns", 0));
        out += table_of(score["without_left_strip"]["masks"], order, rows);
    }
    if (score.contains("tof")) out += "tof: " + score["tof"].dump() + "\n";
    return out;
}

std::string describe_stored_scores(const fs::path& pred) {
    std::string out;
    const fs::path stored = stored_score_path(pred);
    if (fs::exists(stored)) {
        const nlohmann::json score = sim::read_json_file(stored.string());
        out += fmt::format("scores stored in {}:\n", stored.string());
        if (score.is_object() && score.contains("masks") && score.contains("mask_order")) {
            out += score_table(score);
        } else {
            out += score.dump(2) + "\n";
        }
    }
    fs::path sidecar = pred;
    sidecar.replace_extension(".json");
    if (sidecar != pred && fs::exists(sidecar)) {
        const nlohmann::json meta = sim::read_json_file(sidecar.string());
        for (const char* key : {"score", "error_vs_ground_truth"}) {
            if (meta.is_object() && meta.contains(key)) {
                out += fmt::format("{} in {}:\n{}\n", key, sidecar.string(), meta[key].dump(2));
            }
        }
    }
    return out;
}

}  // namespace depthsim::estimators::scoring
