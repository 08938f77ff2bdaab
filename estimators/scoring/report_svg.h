#pragma once
// Inline SVG plots for the HTML report, drawn by our code: an error histogram, line plots
// (error vs distance) and colour bars, each with axes, ticks and labels. Every function is a
// pure function of its input (coordinates written with fixed decimals), so the same data give
// the same bytes. All text is escaped.

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace depthsim::estimators::scoring {

/// Counts of values in `counts.size()` equal bins over [lo, hi]: bin i holds
/// lo + i w <= v < lo + (i + 1) w with w = (hi - lo) / bins, and the last bin also holds v = hi.
struct Histogram {
    double lo = 0.0;
    double hi = 0.0;
    std::vector<std::int64_t> counts;
    std::int64_t below = 0;  // finite values < lo
    std::int64_t above = 0;  // finite values > hi
};

/// The histogram of the finite `values` (NaN and infinities are skipped) over [lo, hi] in
/// `bins` bins; requires bins >= 1 and lo < hi, both finite (InternalError otherwise).
Histogram make_histogram(std::span<const float> values, double lo, double hi, int bins);

/// Evenly spaced "nice" axis ticks: the step is 1, 2 or 5 times a power of ten, the smallest
/// such that at most `max_ticks` (>= 2) ticks lie in [lo, hi]; every returned tick is a whole
/// multiple of the step inside [lo, hi] (a tick within 1e-9 steps of 0 is exactly 0). For
/// lo == hi, {lo}. Requires finite lo <= hi.
std::vector<double> nice_ticks(double lo, double hi, int max_ticks = 6);

/// The step nice_ticks(lo, hi, max_ticks) uses (0 for lo == hi).
double nice_step(double lo, double hi, int max_ticks = 6);

/// Titles of a plot; units belong in the axis labels ("error (m)").
struct PlotLabels {
    std::string title;
    std::string x_label;
    std::string y_label;
};

/// One line of a line plot: points (x[i], y[i]) joined in order, a marker at each; a
/// non-finite y breaks the line (no marker). `colour` is a CSS colour such as "#1f77b4".
struct PlotSeries {
    std::string name;
    std::string colour;
    std::vector<double> x;
    std::vector<double> y;
};

/// An <svg> bar chart of `histogram` (x: its [lo, hi] with nice ticks; y: counts from 0),
/// noting values outside [lo, hi] under the title when there are any.
std::string svg_histogram(const Histogram& histogram, const PlotLabels& labels);

/// An <svg> line plot of `series` with a legend; the axes span every finite point (y always
/// includes 0) rounded out to nice ticks. With no finite point it says "no data".
std::string svg_line_plot(std::span<const PlotSeries> series, const PlotLabels& labels);

/// An <svg> horizontal colour bar: `stops` sampled evenly from `lo` (left) to `hi` (right),
/// drawn as a linear gradient, with nice ticks between them and `label` below. `id` must be
/// unique in the page (it names the gradient).
std::string svg_colour_bar(std::span<const std::array<std::uint8_t, 3>> stops, double lo, double hi,
                           const std::string& label, const std::string& id);

}  // namespace depthsim::estimators::scoring
