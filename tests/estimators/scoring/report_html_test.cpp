#include "estimators/scoring/report_html.h"

#include "estimators/scoring/report_data.h"
#include "estimators/scoring/report_images.h"
#include "estimators/scoring/report_text.h"
#include "estimators/scoring/score.h"
#include "sim/atomic_file.h"
#include "sim/error.h"
#include "sim/preview.h"
#include "tests/estimators/scoring/report_case.h"
#include "tests/support/test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <regex>
#include <string>
#include <vector>

namespace depthsim::estimators::scoring {
namespace {

namespace fs = std::filesystem;
using depthsim::testing::count_of;
using depthsim::testing::ReportCase;
using depthsim::testing::ScratchDir;
using ::testing::HasSubstr;
using ::testing::Not;

// The src of the <img> with this id.
std::string image_src(const std::string& html, const std::string& id) {
    const std::regex img("<img class=\"map\" id=\"" + id + "\"[^>]* src=\"([^\"]*)\">");
    std::smatch m;
    return std::regex_search(html, m, img) ? m[1].str() : "";
}

std::vector<std::uint8_t> bgr_to_rgb(const cv::Mat& bgr) {
    std::vector<std::uint8_t> rgb;
    for (int y = 0; y < bgr.rows; ++y) {
        for (int x = 0; x < bgr.cols; ++x) {
            const cv::Vec3b c = bgr.at<cv::Vec3b>(y, x);
            rgb.insert(rgb.end(), {c[2], c[1], c[0]});
        }
    }
    return rgb;
}

TEST(ReportHtml, HasEveryPictureSectionAndPlot) {
    const ReportCase c;
    const std::string html = render_report_html(c.inputs);
    EXPECT_THAT(html, ::testing::StartsWith("<!DOCTYPE html>"));
    for (const char* id : {"img-input", "img-pred", "img-gt", "img-error"}) {
        EXPECT_THAT(image_src(html, id), ::testing::StartsWith("data:image/png;base64,")) << id;
    }
    EXPECT_EQ(count_of(html, "<img "), 4);
    // Colour bars of prediction, ground truth and error, the histogram and error vs distance.
    EXPECT_EQ(count_of(html, "<svg "), 5);
    for (const char* id : {"bar-pred", "bar-gt", "bar-error"}) {
        EXPECT_EQ(count_of(html, std::string("id=\"") + id + "\""), 1) << id;  // unique ids
    }
    for (const char* heading :
         {"<h2>Pictures</h2>", "<h2>Error</h2>", "<h2>Metrics</h2>",
          "<h2>Sources and settings</h2>", ">Error histogram<", ">Error vs distance<"}) {
        EXPECT_THAT(html, HasSubstr(heading));
    }
    const auto [lo, hi] = value_range(c.gt.values);
    // The ramp's 1st and 99th percentile of 1488 known values: column 0 holds the 32 smallest
    // (1 m), more than the 15 below the 1st percentile, and column 47 the 26 largest (3 m).
    EXPECT_EQ(lo, 1.0);
    EXPECT_EQ(hi, 3.0);
    EXPECT_THAT(html,
                HasSubstr("colour range " + format_number(lo) + " to " + format_number(hi) + " m"));
    EXPECT_EQ(render_report_html(c.inputs), html);  // the same bytes every time
}

TEST(ReportHtml, PicturesDecodeToTheColourMappedData) {
    const ReportCase c;
    const std::string html = render_report_html(c.inputs);
    const cv::Mat error = depthsim::testing::decode_png_data_uri(image_src(html, "img-error"));
    ASSERT_EQ(error.cols, ReportCase::kWidth);
    ASSERT_EQ(error.rows, ReportCase::kHeight);
    // The bands' +-0.3 m are the 99th percentile of |error|: the map's saturated ends.
    const float limit = static_cast<float>(error_limit(c.result.signed_error));
    // pred = gt + 0.3 f and the difference are rounded to float at up to 3.3 m: ulp 2.4e-7 each.
    EXPECT_NEAR(limit, ReportCase::kBandError_m, 1e-6);
    EXPECT_EQ(bgr_to_rgb(error), sim::error_preview(c.result.signed_error, ReportCase::kWidth,
                                                    ReportCase::kHeight, limit));
    const cv::Mat pred = depthsim::testing::decode_png_data_uri(image_src(html, "img-pred"));
    ASSERT_EQ(pred.type(), CV_8UC3);
    EXPECT_EQ(pred.at<cv::Vec3b>(2, 3), cv::Vec3b(0, 0, 0));  // no estimate: black
    const cv::Mat input = depthsim::testing::decode_png_data_uri(image_src(html, "img-input"));
    EXPECT_EQ(input.at<cv::Vec3b>(0, 0)[1], sim::srgb_encode8(0.1));
    // Shown magnified to at least 256 px wide with whole-pixel scaling: 48 px x 6.
    EXPECT_THAT(html, HasSubstr("id=\"img-pred\" alt=\"prediction\" width=\"288\" height=\"192\""));
}

TEST(ReportHtml, EscapesEveryTextFromTheInputs) {
    ReportCase c;
    c.inputs.title = "<script>alert(1)</script>";
    c.pred.source = "pred/\"><img src=x onerror=alert(2)>.pfm";
    c.inputs.settings = {{"mask", "a&b"}};
    c.result.json["masks"]["<bad>"] = {{"mae_m", 1.0}};
    const std::string html = render_report_html(c.inputs);
    EXPECT_THAT(html, Not(HasSubstr("<script")));
    EXPECT_THAT(html, Not(HasSubstr("<img src=x")));
    EXPECT_THAT(html, Not(HasSubstr("<bad>")));
    EXPECT_THAT(html, HasSubstr("<title>&lt;script&gt;alert(1)&lt;/script&gt;</title>"));
    EXPECT_THAT(html, HasSubstr("pred/&quot;&gt;&lt;img src=x onerror=alert(2)&gt;.pfm"));
    EXPECT_THAT(html, HasSubstr("<td class=\"text\">a&amp;b</td>"));
    EXPECT_THAT(html, HasSubstr("<th>&lt;bad&gt;</th>"));
}

TEST(ReportHtml, FetchesNothing) {
    const ReportCase c;
    const std::string html = render_report_html(c.inputs);
    EXPECT_THAT(
        html, HasSubstr("Content-Security-Policy\" content=\"default-src 'none'; img-src data:;"));
    // The only URL is the SVG namespace name, which is never fetched.
    std::string without_namespace =
        std::regex_replace(html, std::regex("xmlns=\"http://www.w3.org/2000/svg\""), "");
    EXPECT_THAT(without_namespace, Not(HasSubstr("http:")));
    EXPECT_THAT(without_namespace, Not(HasSubstr("https:")));
    EXPECT_THAT(html, Not(HasSubstr("<script")));
    EXPECT_THAT(html, Not(HasSubstr("<link")));
    EXPECT_EQ(count_of(html, " src=\""), count_of(html, " src=\"data:image/png;base64,"));
}

TEST(ReportHtml, MetricsTableHasOneColumnPerMaskAllFirst) {
    ReportCase c;
    c.result.json["masks"]["disc"] = {{"mae_m", 0.125}, {"extra", 7}};
    const std::string html = render_report_html(c.inputs);
    EXPECT_THAT(html,
                HasSubstr("<tr><th>metric</th><th>all</th><th>disc</th><th>nonocc</th></tr>"));
    const std::string mae =
        fmt::format("{:.5g}", c.result.json["masks"]["all"]["mae_m"].get<double>());
    EXPECT_THAT(html, HasSubstr("<tr><td>mae_m</td><td>" + mae + "</td><td>0.125</td><td>" + mae));
    EXPECT_THAT(
        html, HasSubstr("<tr><td>abs_rel</td><td>-</td><td></td><td>-</td></tr>"));  // null, absent
    EXPECT_THAT(html, HasSubstr("<tr><td>extra</td><td></td><td>7</td><td></td></tr>"));
    EXPECT_THAT(html, HasSubstr("<td>pixels</td><td>1488</td>"));  // 48 x 32 - 8 x 6 unknown
}

TEST(ReportHtml, ListsSourcesAndSettings) {
    const ReportCase c;
    const std::string html = render_report_html(c.inputs);
    for (const char* row :
         {"<tr><td>prediction</td><td class=\"text\">pred/000000.pfm</td></tr>",
          "<tr><td>ground truth</td><td class=\"text\">gt/000000.exr:depth</td></tr>",
          "<tr><td>input image</td><td class=\"text\">left/000000.png</td></tr>",
          "<tr><td>settings.border</td><td class=\"text\">0</td></tr>",
          "<tr><td>score.kind</td><td class=\"text\">depth</td></tr>"}) {
        EXPECT_THAT(html, HasSubstr(row));
    }
}

TEST(ReportHtml, WithoutInputImageOrScoreBinsUsesTheGroundTruthForDistance) {
    ReportCase c;
    c.inputs.image.clear();
    c.result.json.erase("error_vs_distance");
    c.inputs.kind = MapKind::kDisparity;
    const std::string html = render_report_html(c.inputs);
    EXPECT_EQ(count_of(html, "<img "), 3);
    EXPECT_THAT(html, Not(HasSubstr("input image")));
    EXPECT_THAT(html, HasSubstr(">ground-truth disparity (px)<"));
    EXPECT_THAT(html, HasSubstr(">error (px)<"));
    EXPECT_EQ(count_of(html, "<polyline"), 3);  // 10 bins, none empty: one line per series
}

TEST(ReportHtml, InconsistentInputsAreInternalErrors) {
    {
        ReportCase c;
        c.pred.values.pop_back();
        EXPECT_THROW(render_report_html(c.inputs), sim::InternalError);
    }
    {
        ReportCase c;
        c.inputs.result = nullptr;
        EXPECT_THROW(render_report_html(c.inputs), sim::InternalError);
    }
    {
        ReportCase c;
        c.inputs.image_channels = 3;  // the samples are for 1 channel
        EXPECT_THROW(render_report_html(c.inputs), sim::InternalError);
    }
}

TEST(ReportHtml, ShowsEveryMetricOfARealScore) {
    ReportCase c;
    // The left half as a mask, so the table has two columns.
    ScoreMask left{"left", std::vector<std::uint8_t>(c.gt.values.size(), 0)};
    for (std::size_t i = 0; i < left.include.size(); ++i)
        left.include[i] = i % ReportCase::kWidth < 24;
    const std::vector<ScoreMask> masks = {left};
    c.result = score(c.pred, c.gt, masks, ScoreOptions{});
    const std::string html = render_report_html(c.inputs);
    ASSERT_TRUE(c.result.json["masks"].contains("left"));
    EXPECT_THAT(html, HasSubstr("<tr><th>metric</th><th>all</th><th>left</th></tr>"));
    for (const auto& [metric, value] : c.result.json["masks"]["all"].items()) {
        EXPECT_THAT(html, HasSubstr("<tr><td>" + html_escape(metric) + "</td>")) << metric;
    }
    // The score's own error-vs-distance bins are plotted, on the ground truth's axis.
    const std::vector<DistanceBin> bins = distance_bins_from_json(c.result.json);
    ASSERT_FALSE(bins.empty());
    EXPECT_EQ(bins.front().from, 1.0);  // the ramp's nearest value
    EXPECT_THAT(html, HasSubstr(">ground-truth depth (m)<"));
    EXPECT_EQ(count_of(html, "<circle"), 3 * static_cast<int>(bins.size()));  // none empty
    // The error map is drawn from the score's signed error.
    const cv::Mat error = depthsim::testing::decode_png_data_uri(image_src(html, "img-error"));
    EXPECT_EQ(bgr_to_rgb(error),
              sim::error_preview(c.result.signed_error, ReportCase::kWidth, ReportCase::kHeight,
                                 static_cast<float>(error_limit(c.result.signed_error))));
}

// A real score's table follows the score's own order: regions as given (not alphabetical),
// metrics as in its CSV (pixels first, completeness last).
TEST(ReportHtml, MetricsTableKeepsTheScoresOrder) {
    ReportCase c;
    std::vector<ScoreMask> masks;
    for (const char* name : {"zeta", "alpha"}) {
        masks.push_back({name, std::vector<std::uint8_t>(c.gt.values.size(), 1)});
    }
    c.result = score(c.pred, c.gt, masks, ScoreOptions{});
    const std::string html = render_report_html(c.inputs);
    EXPECT_THAT(html, HasSubstr("<tr><th>metric</th><th>all</th><th>zeta</th><th>alpha</th></tr>\n"
                                "<tr><td>pixels</td>"));
    const std::size_t table = html.find("<table id=\"metrics\">");
    ASSERT_NE(table, std::string::npos);
    const std::size_t end = html.find("</table>", table);
    EXPECT_LT(html.find("<td>valid_pixels</td>", table), html.find("<td>mae_m</td>", table));
    EXPECT_LT(html.find("<td>mae_m</td>", table), html.find("<td>completeness</td>", table));
    EXPECT_LT(html.find("<td>completeness</td>", table), end);
}

TEST(ReportHtml, DisparityScoresPlotErrorAgainstGroundTruthDisparity) {
    ReportCase c;
    for (float& v : c.gt.values) v = std::isfinite(v) ? 60.0f / v : v;  // 20 .. 60 px
    for (float& v : c.pred.values) v = std::isfinite(v) ? 60.0f / v : v;
    ScoreOptions options;
    options.kind = MapKind::kDisparity;
    c.result = score(c.pred, c.gt, {}, options);
    c.inputs.kind = MapKind::kDisparity;
    const std::string html = render_report_html(c.inputs);
    const std::vector<DistanceBin> bins = distance_bins_from_json(c.result.json);
    ASSERT_FALSE(bins.empty());
    EXPECT_NEAR(bins.front().from, 20.0, 1e-5);  // px, not NaN: disparity bins have no "_m" keys
    EXPECT_THAT(html, HasSubstr(">ground-truth disparity (px)<"));
    EXPECT_THAT(html, Not(HasSubstr(">no data<")));
    EXPECT_THAT(html, HasSubstr("<tr><td>bad_1.0</td>"));
}

TEST(WriteReport, CreatesTheDirectoryAndWritesOnlyReportHtml) {
    const ReportCase c;
    ScratchDir dir;
    const fs::path path = write_report(dir / "a/b", c.inputs);
    EXPECT_EQ(path, dir / "a/b/report.html");
    EXPECT_EQ(depthsim::testing::read_file(path), render_report_html(c.inputs));
    EXPECT_EQ(dir.file_count(), 1);  // no temporary left behind
}

TEST(StageReport, AppearsOnlyWhenCommittedWithItsSet) {
    const ReportCase c;
    ScratchDir dir;
    {
        std::vector<std::unique_ptr<sim::AtomicFile>> files;
        files.push_back(stage_report(dir / "r", c.inputs));
        EXPECT_FALSE(fs::exists(dir / "r/report.html"));
        EXPECT_TRUE(fs::exists(files[0]->temp_path()));
        sim::commit_all(files);
    }
    EXPECT_EQ(depthsim::testing::read_file(dir / "r/report.html"), render_report_html(c.inputs));
    ScratchDir other;
    { const auto abandoned = stage_report(other / "r", c.inputs); }  // never committed
    EXPECT_EQ(other.file_count(), 0);
}

TEST(WriteReport, UnwritableDirectoryThrowsNamingTheFileAndWritesNothing) {
    const ReportCase c;
    ScratchDir dir;
    dir.write("blocker", "a file where the directory should be");
    try {
        write_report(dir / "blocker", c.inputs);
        FAIL() << "no error";
    } catch (const sim::IoError& e) {
        EXPECT_THAT(e.what(), HasSubstr((dir / "blocker").string())) << e.what();
    }
    EXPECT_EQ(dir.file_count(), 1);
}

}  // namespace
}  // namespace depthsim::estimators::scoring
