#include "estimators/scoring/report_html.h"

#include "estimators/scoring/report_data.h"
#include "estimators/scoring/report_images.h"
#include "estimators/scoring/report_png.h"
#include "estimators/scoring/report_svg.h"
#include "estimators/scoring/report_text.h"
#include "sim/atomic_file.h"
#include "sim/error.h"
#include "sim/preview.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace depthsim::estimators::scoring {

namespace {

// Error histogram bins over [-L, L]: odd, so that zero error is the middle of a bin.
constexpr int kHistogramBins = 41;
// Error-vs-distance bins when the score carries none.
constexpr int kDistanceBins = 10;

// No script, no fetch of any kind: pictures are data: URIs, the style is inline.
constexpr const char* kHead = R"(<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta http-equiv="Content-Security-Policy" content="default-src 'none'; img-src data:; style-src 'unsafe-inline'">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{}</title>
<style>
body {{ font-family: sans-serif; margin: 16px; color: #222222; background: #ffffff; }}
h1 {{ font-size: 20px; margin: 0 0 4px 0; }}
h2 {{ font-size: 16px; margin: 20px 0 8px 0; border-bottom: 1px solid #cccccc; }}
.row {{ display: flex; flex-wrap: wrap; gap: 16px; align-items: flex-start; }}
figure {{ margin: 0; padding: 8px; border: 1px solid #dddddd; }}
figcaption {{ font-size: 12px; max-width: 340px; overflow-wrap: anywhere; }}
img.map {{ display: block; image-rendering: pixelated; background: #000000; }}
table {{ border-collapse: collapse; font-size: 13px; }}
th, td {{ border: 1px solid #cccccc; padding: 2px 8px; text-align: right; }}
th:first-child, td:first-child {{ text-align: left; }}
td.text {{ text-align: left; overflow-wrap: anywhere; max-width: 720px; }}
.note {{ font-size: 12px; color: #555555; }}
</style>
</head>
<body>
)";

// Shown at least 256 CSS px wide (whole-number magnification, pixels kept sharp) and at most 512.
std::pair<int, int> display_size(int width, int height) {
    if (width < 256) {
        const int factor = (256 + width - 1) / width;
        return {width * factor, height * factor};
    }
    if (width > 512)
        return {512, std::max(1, static_cast<int>(std::lround(512.0 * height / width)))};
    return {width, height};
}

struct Picture {
    std::string id;       // the <img> id
    std::string heading;  // "prediction"
    std::string source;   // file it came from, may be empty
    int width = 0, height = 0;
    std::vector<std::uint8_t> rgb;
    std::string colour_bar;  // inline SVG, may be empty
    std::string note;        // the value range and what black means
};

std::string figure(const Picture& p) {
    const auto [w, h] = display_size(p.width, p.height);
    std::string s = "<figure>\n";
    s += fmt::format(
        "<img class=\"map\" id=\"{}\" alt=\"{}\" width=\"{}\" height=\"{}\" src=\"{}\">\n",
        html_escape(p.id), html_escape(p.heading), w, h, png_data_uri(p.width, p.height, 3, p.rgb));
    s += "<figcaption><b>" + html_escape(p.heading) + "</b>";
    if (!p.source.empty()) s += "<br>" + html_escape(p.source);
    s += "<br>" + fmt::format("{} x {} px", p.width, p.height) + "\n";
    s += p.colour_bar;
    if (!p.note.empty()) s += "<div class=\"note\">" + html_escape(p.note) + "</div>";
    return s + "</figcaption>\n</figure>\n";
}

std::string range_note(double lo, double hi, const std::string& unit, const std::string& basis) {
    if (!std::isfinite(lo) || !std::isfinite(hi)) return "no finite value; black: no value";
    return fmt::format("colour range {} to {} {} ({}); black: no value", format_number(lo),
                       format_number(hi), unit, basis);
}

std::vector<Picture> pictures(const ReportInputs& in, double error_limit_value) {
    const std::string unit = unit_of(in.kind);
    const std::string kind = to_string(in.kind);
    // Not a structured binding: clang 14 (the sanitizer builds) cannot capture one.
    const std::array<double, 2> range = value_range(in.gt->values);
    const double lo = range[0];
    const double hi = range[1];
    const std::vector<Rgb8> value_stops = value_colour_stops(in.kind);
    const std::vector<Rgb8> error_stops = error_colour_stops();
    // One bar each (the same scale), so that every gradient id in the page is unique.
    const auto value_bar = [&](const std::string& id) {
        return std::isfinite(lo) ? svg_colour_bar(value_stops, lo, hi, kind + " (" + unit + ")", id)
                                 : std::string();
    };
    std::vector<Picture> out;
    if (!in.image.empty()) {
        out.push_back({"img-input", "input image", in.image_source, in.image_width, in.image_height,
                       input_image_rgb(in.image, in.image_channels), "", ""});
    }
    const int w = in.gt->width, h = in.gt->height;
    const std::string basis = "1st to 99th percentile of the ground truth";
    out.push_back({"img-pred", "prediction", in.pred->source, w, h,
                   colour_map_values(in.pred->values, in.kind, lo, hi), value_bar("bar-pred"),
                   range_note(lo, hi, unit, basis)});
    out.push_back({"img-gt", "ground truth", in.gt->source, w, h,
                   colour_map_values(in.gt->values, in.kind, lo, hi), value_bar("bar-gt"),
                   range_note(lo, hi, unit, basis)});
    out.push_back(
        {"img-error", "signed error (prediction - ground truth)", "", w, h,
         sim::error_preview(in.result->signed_error, w, h, static_cast<float>(error_limit_value)),
         svg_colour_bar(error_stops, -error_limit_value, error_limit_value,
                        "error (" + unit + "), blue: too small, red: too large", "bar-error"),
         range_note(-error_limit_value, error_limit_value, unit,
                    "99th percentile of |error|, clamped beyond")});
    return out;
}

std::string plots(const ReportInputs& in, double limit) {
    const std::string unit = unit_of(in.kind);
    std::string s = "<h2>Error</h2>\n<div class=\"row\">\n";
    const Histogram histogram =
        make_histogram(in.result->signed_error, -limit, limit, kHistogramBins);
    s += svg_histogram(histogram,
                       {"Error histogram", "prediction - ground truth (" + unit + ")", "pixels"});
    std::vector<DistanceBin> bins = distance_bins_from_json(in.result->json);
    if (bins.empty()) bins = distance_bins(in.gt->values, in.result->signed_error, kDistanceBins);
    const std::string x_label = "ground-truth " + to_string(in.kind) + " (" + unit + ")";
    std::vector<PlotSeries> series = {
        {"MAE", "#1f77b4", {}, {}}, {"bias", "#d62728", {}, {}}, {"RMSE", "#2ca02c", {}, {}}};
    for (const DistanceBin& bin : bins) {
        const double x = 0.5 * (bin.from + bin.to);
        const double values[3] = {bin.mae, bin.bias, bin.rmse};
        for (int k = 0; k < 3; ++k) {
            series[k].x.push_back(x);
            series[k].y.push_back(bin.pixels > 0 ? values[k] : std::nan(""));
        }
    }
    s += svg_line_plot(series, {"Error vs distance", x_label, "error (" + unit + ")"});
    return s + "</div>\n";
}

// A JSON value as table text: integers exactly, other numbers to 5 digits, null as "-".
std::string cell_text(const nlohmann::json& v) {
    if (v.is_null()) return "-";
    if (v.is_number_integer()) return v.dump();
    if (v.is_number()) return format_number(v.get<double>(), 5);
    if (v.is_string()) return v.get<std::string>();
    return v.dump();
}

// The metrics of region "all" in the CSV header's order ("all.<metric>" columns).
std::vector<std::string> csv_metric_order(const std::string& csv_header) {
    std::vector<std::string> out;
    std::size_t begin = 0;
    while (begin <= csv_header.size()) {
        const std::size_t end = std::min(csv_header.find(',', begin), csv_header.size());
        const std::string column = csv_header.substr(begin, end - begin);
        if (column.rfind("all.", 0) == 0) out.push_back(column.substr(4));
        begin = end + 1;
    }
    return out;
}

// One row per metric (in the CSV's order, then any others), one column per region (in the
// score's "mask_order", "all" first).
std::string metrics_table(const nlohmann::json& score_json, const std::string& csv_header) {
    const auto masks = score_json.is_object() ? score_json.find("masks") : score_json.end();
    if (!score_json.is_object() || masks == score_json.end() || !masks->is_object() ||
        masks->empty()) {
        return "<p>No metrics.</p>\n";
    }
    std::vector<std::string> names;  // "all" first, then mask_order, then any others
    if (masks->contains("all")) names.push_back("all");
    const auto add_name = [&](const std::string& name) {
        if (masks->contains(name) && std::find(names.begin(), names.end(), name) == names.end()) {
            names.push_back(name);
        }
    };
    if (score_json.contains("mask_order") && score_json["mask_order"].is_array()) {
        for (const auto& n : score_json["mask_order"]) {
            if (n.is_string()) add_name(n.get<std::string>());
        }
    }
    for (const auto& [name, value] : masks->items()) add_name(name);
    std::vector<std::string> metrics;  // the CSV's order, then in order of first appearance
    for (const std::string& m : csv_metric_order(csv_header)) {
        if (std::find(metrics.begin(), metrics.end(), m) == metrics.end()) metrics.push_back(m);
    }
    for (const std::string& name : names) {
        for (const auto& [metric, value] : masks->at(name).items()) {
            if (std::find(metrics.begin(), metrics.end(), metric) == metrics.end())
                metrics.push_back(metric);
        }
    }
    std::string s = "<table id=\"metrics\">\n<tr><th>metric</th>";
    for (const std::string& name : names) s += "<th>" + html_escape(name) + "</th>";
    s += "</tr>\n";
    for (const std::string& metric : metrics) {
        s += "<tr><td>" + html_escape(metric) + "</td>";
        for (const std::string& name : names) {
            const nlohmann::json& mask = masks->at(name);
            s += "<td>" +
                 html_escape(mask.is_object() && mask.contains(metric) ? cell_text(mask.at(metric))
                                                                       : "") +
                 "</td>";
        }
        s += "</tr>\n";
    }
    return s + "</table>\n";
}

// Nested objects flattened to "a.b" keys, in the JSON's order.
void flatten(const nlohmann::json& v, const std::string& prefix,
             std::vector<std::pair<std::string, std::string>>& rows) {
    if (v.is_object() && !v.empty()) {
        for (const auto& [key, value] : v.items()) {
            flatten(value, prefix.empty() ? key : prefix + "." + key, rows);
        }
        return;
    }
    rows.emplace_back(prefix, cell_text(v));
}

std::string key_value_table(const std::string& id,
                            const std::vector<std::pair<std::string, std::string>>& rows) {
    std::string s = "<table id=\"" + id + "\">\n";
    for (const auto& [key, value] : rows) {
        s += "<tr><td>" + html_escape(key) + "</td><td class=\"text\">" + html_escape(value) +
             "</td></tr>\n";
    }
    return s + "</table>\n";
}

std::string sources_and_settings(const ReportInputs& in) {
    std::vector<std::pair<std::string, std::string>> rows = {{"prediction", in.pred->source},
                                                             {"ground truth", in.gt->source}};
    if (!in.image.empty()) rows.emplace_back("input image", in.image_source);
    rows.emplace_back("kind", to_string(in.kind));
    if (in.result->json.is_object()) {
        for (const auto& [key, value] : in.result->json.items()) {
            if (key != "masks" && key != "error_vs_distance") flatten(value, "score." + key, rows);
        }
    }
    if (!in.settings.is_null()) flatten(in.settings, "settings", rows);
    rows.emplace_back("written by", std::string("depthsim ") + DEPTHSIM_VERSION);
    return "<h2>Sources and settings</h2>\n" + key_value_table("settings", rows);
}

void check_inputs(const ReportInputs& in) {
    DS_CHECK(in.pred && in.gt && in.result, "report without prediction, ground truth or score");
    const std::size_t n = static_cast<std::size_t>(in.gt->width) * in.gt->height;
    DS_CHECK(in.gt->width > 0 && in.gt->height > 0 && in.gt->values.size() == n &&
                 in.pred->width == in.gt->width && in.pred->height == in.gt->height &&
                 in.pred->values.size() == n && in.result->signed_error.size() == n,
             "report of a {}x{} prediction, a {}x{} ground truth and {} errors", in.pred->width,
             in.pred->height, in.gt->width, in.gt->height, in.result->signed_error.size());
    if (!in.image.empty()) {
        DS_CHECK(in.image_width > 0 && in.image_height > 0 &&
                     (in.image_channels == 1 || in.image_channels == 3) &&
                     in.image.size() == static_cast<std::size_t>(in.image_width) * in.image_height *
                                            in.image_channels,
                 "input image {}x{}x{} with {} samples", in.image_width, in.image_height,
                 in.image_channels, in.image.size());
    }
}

}  // namespace

std::string render_report_html(const ReportInputs& in) {
    check_inputs(in);
    const std::string title = in.title.empty() ? "depthsim score report" : in.title;
    const double limit = error_limit(in.result->signed_error);
    std::string s = fmt::format(kHead, html_escape(title));
    s += "<h1>" + html_escape(title) + "</h1>\n";
    s += "<p class=\"note\">" +
         html_escape(fmt::format("{} scored against ground truth, {} x {} px; units: {}",
                                 to_string(in.kind), in.gt->width, in.gt->height,
                                 unit_of(in.kind))) +
         "</p>\n<h2>Pictures</h2>\n<div class=\"row\">\n";
    for (const Picture& p : pictures(in, limit)) s += figure(p);
    s += "</div>\n" + plots(in, limit);
    s += "<h2>Metrics</h2>\n" + metrics_table(in.result->json, in.result->csv_header);
    s += sources_and_settings(in);
    return s + "</body>\n</html>\n";
}

std::filesystem::path write_report(const std::filesystem::path& dir, const ReportInputs& in) {
    const std::unique_ptr<sim::AtomicFile> file = stage_report(dir, in);
    file->commit();
    return file->path();
}

std::unique_ptr<sim::AtomicFile> stage_report(const std::filesystem::path& dir,
                                              const ReportInputs& in) {
    const std::string html = render_report_html(in);  // everything that can fail, before writing
    auto file = std::make_unique<sim::AtomicFile>(dir / "report.html");
    file->write(html);
    return file;
}

}  // namespace depthsim::estimators::scoring
