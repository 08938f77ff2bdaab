#include "estimators/scoring/report_svg.h"

#include "sim/error.h"
#include "tests/support/test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <regex>
#include <string>
#include <vector>

namespace depthsim::estimators::scoring {
namespace {

using depthsim::testing::count_of;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::Not;

// The height attribute of every histogram bar, in order.
std::vector<double> bar_heights(const std::string& svg) {
    const std::regex bar(R"re(class="bar" x="[^"]*" y="[^"]*" width="[^"]*" height="([^"]*)")re");
    std::vector<double> heights;
    for (auto it = std::sregex_iterator(svg.begin(), svg.end(), bar); it != std::sregex_iterator();
         ++it)
        heights.push_back(std::stod((*it)[1]));
    return heights;
}

TEST(Histogram, CountsEachValueInItsHalfOpenBin) {
    const float inf = std::numeric_limits<float>::infinity();
    const float nan = std::numeric_limits<float>::quiet_NaN();
    // Four bins of 0.5 over [-1, 1]; every edge value is exact in binary.
    const std::vector<float> values = {-1.0f, -0.5f, 0.0f, 0.49f, 0.5f, 1.0f,
                                       2.0f,  -3.0f, nan,  inf,   -inf};
    const Histogram h = make_histogram(values, -1.0, 1.0, 4);
    EXPECT_THAT(h.counts, ElementsAre(1, 1, 2, 2));  // 1.0 (= hi) is in the last bin
    EXPECT_EQ(h.below, 1);                           // -3; -inf is skipped, not "below"
    EXPECT_EQ(h.above, 1);                           // 2
    EXPECT_EQ(h.lo, -1.0);
    EXPECT_EQ(h.hi, 1.0);
}

TEST(Histogram, RejectsAnEmptyRangeOrNoBins) {
    const std::vector<float> values = {1.0f};
    EXPECT_THROW(make_histogram(values, 1.0, 1.0, 4), sim::InternalError);
    EXPECT_THROW(make_histogram(values, 0.0, 1.0, 0), sim::InternalError);
    EXPECT_THROW(make_histogram(values, 0.0, std::nan(""), 3), sim::InternalError);
}

TEST(NiceTicks, HandComputedRanges) {
    EXPECT_THAT(nice_ticks(0.0, 1.0, 6), ElementsAre(0.0, 0.2, 0.4, 0.6000000000000001, 0.8, 1.0));
    EXPECT_EQ(nice_step(-0.37, 0.37, 7), 0.1);  // -0.3 ... 0.3, seven ticks
    EXPECT_EQ(nice_ticks(-0.37, 0.37, 7).size(), 7u);
    EXPECT_THAT(nice_ticks(0.0, 37.0, 6), ElementsAre(0.0, 10.0, 20.0, 30.0));  // 5 gives 8 ticks
    EXPECT_THAT(nice_ticks(1.0, 3.0, 5), ElementsAre(1.0, 1.5, 2.0, 2.5, 3.0));
    EXPECT_THAT(nice_ticks(2.5, 2.5, 5), ElementsAre(2.5));
    EXPECT_EQ(nice_ticks(-1e-3, 1e-3, 6)[2], 0.0);  // exactly zero, not 1e-19
}

TEST(NiceTicks, EveryRangeGetsFewEvenlySpacedNiceTicksInside) {
    for (const double lo : {-1234.5, -3.0, -0.0071, 0.0, 0.25, 17.0}) {
        for (const double span : {1e-4, 0.3, 1.0, 7.7, 250.0, 9e5}) {
            const double hi = lo + span;
            const std::vector<double> ticks = nice_ticks(lo, hi, 6);
            const double step = nice_step(lo, hi, 6);
            ASSERT_GE(ticks.size(), 2u) << lo << " " << hi;  // 1-2-5 steps always fit two
            EXPECT_LE(ticks.size(), 6u) << lo << " " << hi;
            const double mantissa = step / std::pow(10.0, std::floor(std::log10(step) + 1e-12));
            EXPECT_TRUE(std::abs(mantissa - 1) < 1e-9 || std::abs(mantissa - 2) < 1e-9 ||
                        std::abs(mantissa - 5) < 1e-9)
                << step;
            // k * step is rounded once: within a few ulp of the tick's magnitude (1e-14 of it).
            const double tolerance = 1e-9 * step + 1e-14 * std::max(std::abs(lo), std::abs(hi));
            for (std::size_t i = 0; i < ticks.size(); ++i) {
                EXPECT_GE(ticks[i], lo);
                EXPECT_LE(ticks[i], hi);
                EXPECT_NEAR(ticks[i], std::round(ticks[i] / step) * step, tolerance);  // a multiple
                if (i > 0) {
                    EXPECT_NEAR(ticks[i] - ticks[i - 1], step, 2 * tolerance);
                }
            }
        }
    }
}

TEST(SvgHistogram, BarsAreProportionalToCountsWithTicksAndEscapedLabels) {
    const std::vector<float> values = {-1.0f, -0.5f, 0.0f, 0.49f, 0.5f, 1.0f, 2.0f, -3.0f};
    const std::string svg = svg_histogram(make_histogram(values, -1.0, 1.0, 4),
                                          {"Errors <a&b>", "error (m)", "pixels"});
    EXPECT_THAT(svg, HasSubstr("<svg xmlns=\"http://www.w3.org/2000/svg\""));
    EXPECT_THAT(svg, HasSubstr("Errors &lt;a&amp;b&gt;"));
    EXPECT_THAT(svg, Not(HasSubstr("<a&b>")));
    const std::vector<double> heights = bar_heights(svg);
    ASSERT_EQ(heights.size(), 4u);
    // Counts 1, 1, 2, 2 on a y axis from 0 to 2: the plot area (210 px) is full height at 2.
    EXPECT_NEAR(heights[0], 105.0, 0.01);  // coordinates have 2 decimals
    EXPECT_NEAR(heights[1], 105.0, 0.01);
    EXPECT_NEAR(heights[2], 210.0, 0.01);
    EXPECT_NEAR(heights[3], 210.0, 0.01);
    for (const char* tick : {">-1.0<", ">-0.5<", ">0.0<", ">0.5<", ">1.0<"})
        EXPECT_THAT(svg, HasSubstr(tick)) << "x tick " << tick;
    for (const char* tick : {">0<", ">1<", ">2<"}) EXPECT_THAT(svg, HasSubstr(tick)) << tick;
    EXPECT_THAT(svg, Not(HasSubstr(">1.5<")));  // whole counts only
    EXPECT_THAT(svg, HasSubstr(">error (m)<"));
    EXPECT_THAT(svg, HasSubstr(">pixels<"));
    EXPECT_THAT(svg, HasSubstr("1 below -1, 1 above 1 (not drawn)"));
    EXPECT_EQ(count_of(svg, "<svg"), 1);
    EXPECT_EQ(count_of(svg, "</svg>"), 1);
}

TEST(SvgLinePlot, NonFiniteValuesBreakTheLineAndTheLegendIsEscaped) {
    const double nan = std::nan("");
    const std::vector<PlotSeries> series = {
        {"MAE & co", "#1f77b4", {1, 2, 3, 4, 5}, {0.1, 0.2, nan, 0.4, 0.5}},
        {"bias", "#d62728", {1, 2, 3, 4, 5}, {-0.1, 0.0, 0.1, 0.2, 0.1}}};
    const std::string svg =
        svg_line_plot(series, {"Error vs distance", "distance (m)", "error (m)"});
    EXPECT_EQ(count_of(svg, "<polyline"), 3);  // the NaN splits the first series in two
    EXPECT_EQ(count_of(svg, "<circle"), 9);    // one marker per finite point
    EXPECT_THAT(svg, HasSubstr(">MAE &amp; co<"));
    EXPECT_THAT(svg, HasSubstr("stroke-dasharray"));  // the zero line: bias goes negative
    EXPECT_THAT(svg, HasSubstr(">distance (m)<"));
}

TEST(SvgLinePlot, SaysNoDataWithoutAFinitePoint) {
    const std::vector<PlotSeries> series = {{"MAE", "#000000", {1.0}, {std::nan("")}}};
    const std::string svg = svg_line_plot(series, {"t", "x", "y"});
    EXPECT_THAT(svg, HasSubstr(">no data<"));
    EXPECT_EQ(count_of(svg, "<polyline"), 0);
}

TEST(SvgColourBar, OneGradientStopPerColourFromLoToHi) {
    const std::vector<std::array<std::uint8_t, 3>> stops = {
        {59, 76, 192}, {221, 221, 221}, {180, 4, 38}};
    const std::string svg = svg_colour_bar(stops, -0.3, 0.3, "error (m)", "bar-1");
    EXPECT_EQ(count_of(svg, "<stop "), 3);
    EXPECT_THAT(svg, HasSubstr("offset=\"0.000%\" stop-color=\"rgb(59,76,192)\""));
    EXPECT_THAT(svg, HasSubstr("offset=\"50.000%\" stop-color=\"rgb(221,221,221)\""));
    EXPECT_THAT(svg, HasSubstr("offset=\"100.000%\" stop-color=\"rgb(180,4,38)\""));
    EXPECT_THAT(svg, HasSubstr("id=\"bar-1\""));
    EXPECT_THAT(svg, HasSubstr("url(#bar-1)"));
    // At most 5 ticks over [-0.3, 0.3]: steps of 0.2.
    for (const char* tick : {">-0.2<", ">0.0<", ">0.2<"}) EXPECT_THAT(svg, HasSubstr(tick)) << tick;
}

}  // namespace
}  // namespace depthsim::estimators::scoring
