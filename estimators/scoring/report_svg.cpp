#include "estimators/scoring/report_svg.h"

#include "estimators/scoring/report_text.h"
#include "sim/error.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace depthsim::estimators::scoring {

namespace {

// Plot geometry in SVG user units (CSS px): the plotting area is inside the margins.
constexpr double kWidth = 480.0;
constexpr double kHeight = 300.0;
constexpr double kLeft = 70.0;
constexpr double kRight = 16.0;
constexpr double kTop = 40.0;
constexpr double kBottom = 50.0;
constexpr double kPlotWidth = kWidth - kLeft - kRight;
constexpr double kPlotHeight = kHeight - kTop - kBottom;

// Coordinates with two decimals: exact enough on screen, and the same bytes everywhere.
std::string px(double v) { return format_fixed(v, 2); }

// A tick label with as many decimals as the step needs (0.5 -> 1, 0.02 -> 2, 5 -> 0).
std::string tick_label(double value, double step) {
    if (!(step > 0.0) || std::abs(value) >= 1e7) return format_number(value, 6);
    const int decimals = step >= 1.0 ? 0 : static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
    return format_fixed(value, decimals);
}

// A linear map from [lo, hi] onto [a, b]; lo == hi maps everything to the middle.
struct Scale {
    double lo, hi, a, b;
    double operator()(double v) const {
        return hi > lo ? a + (v - lo) / (hi - lo) * (b - a) : 0.5 * (a + b);
    }
};

std::string svg_open(double width, double height, const std::string& aria_label) {
    return fmt::format(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" "
        "viewBox=\"0 0 {0} {1}\" role=\"img\" aria-label=\"{2}\" font-family=\"sans-serif\" "
        "font-size=\"12\">\n",
        px(width), px(height), html_escape(aria_label));
}

std::string text(double x, double y, const std::string& anchor, const std::string& content,
                 const std::string& extra = "") {
    return fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"{}\"{}>{}</text>\n", px(x), px(y),
                       anchor, extra, html_escape(content));
}

// Frame, title, axis labels and the ticks of both axes.
std::string axes(const PlotLabels& labels, const Scale& x, const std::vector<double>& x_ticks,
                 const Scale& y, const std::vector<double>& y_ticks) {
    std::string s = fmt::format(
        "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"#ffffff\" "
        "stroke=\"#444444\"/>\n",
        px(kLeft), px(kTop), px(kPlotWidth), px(kPlotHeight));
    s += text(kWidth / 2, 18, "middle", labels.title, " font-weight=\"bold\" font-size=\"14\"");
    s += text(kLeft + kPlotWidth / 2, kHeight - 10, "middle", labels.x_label);
    s += fmt::format(
        "<text x=\"16\" y=\"{0}\" text-anchor=\"middle\" "
        "transform=\"rotate(-90 16 {0})\">{1}</text>\n",
        px(kTop + kPlotHeight / 2), html_escape(labels.y_label));
    const double x_step = x_ticks.size() > 1 ? x_ticks[1] - x_ticks[0] : 0.0;
    for (const double t : x_ticks) {
        const double u = x(t);
        s += fmt::format("<line x1=\"{0}\" y1=\"{1}\" x2=\"{0}\" y2=\"{2}\" stroke=\"#444444\"/>\n",
                         px(u), px(kTop + kPlotHeight), px(kTop + kPlotHeight + 5));
        s += text(u, kTop + kPlotHeight + 18, "middle", tick_label(t, x_step));
    }
    const double y_step = y_ticks.size() > 1 ? y_ticks[1] - y_ticks[0] : 0.0;
    for (const double t : y_ticks) {
        const double v = y(t);
        s += fmt::format("<line x1=\"{0}\" y1=\"{1}\" x2=\"{2}\" y2=\"{1}\" stroke=\"#444444\"/>\n",
                         px(kLeft - 5), px(v), px(kLeft));
        s += fmt::format("<line x1=\"{0}\" y1=\"{1}\" x2=\"{2}\" y2=\"{1}\" stroke=\"#dddddd\"/>\n",
                         px(kLeft), px(v), px(kLeft + kPlotWidth));
        s += text(kLeft - 8, v + 4, "end", tick_label(t, y_step));
    }
    return s;
}

// [lo, hi] widened to whole multiples of its nice step (a point range gets a margin first).
std::pair<double, double> rounded_out(double lo, double hi) {
    if (lo == hi) {
        const double pad = lo == 0.0 ? 1.0 : 0.1 * std::abs(lo);
        lo -= pad;
        hi += pad;
    }
    const double step = nice_step(lo, hi, 6);
    return {std::floor(lo / step + 1e-9) * step, std::ceil(hi / step - 1e-9) * step};
}

std::string series_path(const PlotSeries& series, const Scale& x, const Scale& y) {
    std::string s;
    std::string points;
    const auto flush = [&] {
        if (!points.empty()) {
            s += fmt::format(
                "<polyline fill=\"none\" stroke=\"{}\" stroke-width=\"2\" "
                "points=\"{}\"/>\n",
                html_escape(series.colour), points);
        }
        points.clear();
    };
    for (std::size_t i = 0; i < series.x.size(); ++i) {
        if (!std::isfinite(series.x[i]) || !std::isfinite(series.y[i])) {
            flush();
            continue;
        }
        if (!points.empty()) points += ' ';
        points += px(x(series.x[i])) + "," + px(y(series.y[i]));
        s += fmt::format("<circle cx=\"{}\" cy=\"{}\" r=\"3\" fill=\"{}\"/>\n", px(x(series.x[i])),
                         px(y(series.y[i])), html_escape(series.colour));
    }
    flush();
    return s;
}

std::string legend(std::span<const PlotSeries> series) {
    std::string s;
    double y = kTop + 14;
    for (const PlotSeries& one : series) {
        const double x = kLeft + kPlotWidth - 110;
        s += fmt::format("<rect x=\"{}\" y=\"{}\" width=\"14\" height=\"4\" fill=\"{}\"/>\n", px(x),
                         px(y - 6), html_escape(one.colour));
        s += text(x + 20, y, "start", one.name);
        y += 16;
    }
    return s;
}

}  // namespace

Histogram make_histogram(std::span<const float> values, double lo, double hi, int bins) {
    DS_CHECK(bins >= 1 && std::isfinite(lo) && std::isfinite(hi) && lo < hi,
             "histogram of {} bins over [{}, {}]", bins, lo, hi);
    Histogram h;
    h.lo = lo;
    h.hi = hi;
    h.counts.assign(static_cast<std::size_t>(bins), 0);
    for (const float value : values) {
        const double v = value;
        if (!std::isfinite(v)) continue;
        if (v < lo) {
            ++h.below;
        } else if (v > hi) {
            ++h.above;
        } else {
            const auto bin = static_cast<std::size_t>((v - lo) / (hi - lo) * bins);
            ++h.counts[std::min(bin, h.counts.size() - 1)];  // v == hi goes to the last bin
        }
    }
    return h;
}

double nice_step(double lo, double hi, int max_ticks) {
    DS_CHECK(std::isfinite(lo) && std::isfinite(hi) && lo <= hi && max_ticks >= 2,
             "ticks over [{}, {}], at most {}", lo, hi, max_ticks);
    if (lo == hi) return 0.0;
    // Start a decade below the average spacing and take the first candidate that fits.
    int exponent = static_cast<int>(std::floor(std::log10((hi - lo) / max_ticks))) - 1;
    for (;; ++exponent) {
        const double decade =
            exponent >= 0 ? std::pow(10.0, exponent) : 1.0 / std::pow(10.0, -exponent);
        for (const double mantissa : {1.0, 2.0, 5.0}) {
            const double step = mantissa * decade;
            const double first = std::ceil(lo / step - 1e-9);
            const double last = std::floor(hi / step + 1e-9);
            if (last - first + 1.0 <= max_ticks) return step;
        }
    }
}

std::vector<double> nice_ticks(double lo, double hi, int max_ticks) {
    const double step = nice_step(lo, hi, max_ticks);
    if (step == 0.0) return {lo};
    std::vector<double> ticks;
    const double first = std::ceil(lo / step - 1e-9);
    const double last = std::floor(hi / step + 1e-9);
    for (double k = first; k <= last; k += 1.0) {
        const double t = std::abs(k) < 1e-9 ? 0.0 : k * step;
        ticks.push_back(std::clamp(t, lo, hi));  // a multiple a rounding error outside
    }
    return ticks;
}

std::string svg_histogram(const Histogram& histogram, const PlotLabels& labels) {
    DS_CHECK(!histogram.counts.empty() && histogram.lo < histogram.hi, "empty histogram");
    const std::int64_t max_count =
        *std::max_element(histogram.counts.begin(), histogram.counts.end());
    // Counts are whole numbers: the y step is at least 1 and the axis ends on a tick.
    const double top_count = static_cast<double>(std::max<std::int64_t>(max_count, 1));
    const double y_step = std::max(1.0, nice_step(0.0, top_count, 6));
    const double y_hi = std::ceil(top_count / y_step) * y_step;
    std::vector<double> y_ticks;
    for (double t = 0.0; t <= y_hi; t += y_step) y_ticks.push_back(t);
    const Scale x{histogram.lo, histogram.hi, kLeft, kLeft + kPlotWidth};
    const Scale y{0.0, y_hi, kTop + kPlotHeight, kTop};
    std::string s = svg_open(kWidth, kHeight, labels.title);
    s += axes(labels, x, nice_ticks(histogram.lo, histogram.hi, 7), y, y_ticks);
    const double w = (histogram.hi - histogram.lo) / static_cast<double>(histogram.counts.size());
    for (std::size_t i = 0; i < histogram.counts.size(); ++i) {
        if (histogram.counts[i] == 0) continue;
        const double left = x(histogram.lo + static_cast<double>(i) * w);
        const double right = x(histogram.lo + static_cast<double>(i + 1) * w);
        const double top = y(static_cast<double>(histogram.counts[i]));
        s += fmt::format(
            "<rect class=\"bar\" x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" "
            "fill=\"#4c72b0\"><title>{}</title></rect>\n",
            px(left), px(top), px(right - left), px(kTop + kPlotHeight - top), histogram.counts[i]);
    }
    if (histogram.below > 0 || histogram.above > 0) {
        s += text(
            kWidth / 2, 33, "middle",
            fmt::format("{} below {}, {} above {} (not drawn)", histogram.below,
                        format_number(histogram.lo), histogram.above, format_number(histogram.hi)),
            " font-size=\"11\" fill=\"#555555\"");
    }
    return s + "</svg>\n";
}

std::string svg_line_plot(std::span<const PlotSeries> series, const PlotLabels& labels) {
    double x_lo = std::numeric_limits<double>::infinity(), x_hi = -x_lo;
    double y_lo = 0.0, y_hi = 0.0;  // y always shows 0 (a bias changes sign there)
    bool any = false;
    for (const PlotSeries& one : series) {
        DS_CHECK(one.x.size() == one.y.size(), "series {}: {} x, {} y", one.name, one.x.size(),
                 one.y.size());
        for (std::size_t i = 0; i < one.x.size(); ++i) {
            if (!std::isfinite(one.x[i]) || !std::isfinite(one.y[i])) continue;
            any = true;
            x_lo = std::min(x_lo, one.x[i]);
            x_hi = std::max(x_hi, one.x[i]);
            y_lo = std::min(y_lo, one.y[i]);
            y_hi = std::max(y_hi, one.y[i]);
        }
    }
    std::string s = svg_open(kWidth, kHeight, labels.title);
    if (!any) {
        x_lo = 0.0;
        x_hi = 1.0;
    }
    std::tie(x_lo, x_hi) = rounded_out(x_lo, x_hi);
    std::tie(y_lo, y_hi) = rounded_out(y_lo, y_hi);
    const Scale x{x_lo, x_hi, kLeft, kLeft + kPlotWidth};
    const Scale y{y_lo, y_hi, kTop + kPlotHeight, kTop};
    s += axes(labels, x, nice_ticks(x_lo, x_hi, 7), y, nice_ticks(y_lo, y_hi, 6));
    if (!any)
        return s + text(kLeft + kPlotWidth / 2, kTop + kPlotHeight / 2, "middle", "no data") +
               "</svg>\n";
    if (y_lo < 0.0 && y_hi > 0.0) {
        s += fmt::format(
            "<line x1=\"{0}\" y1=\"{1}\" x2=\"{2}\" y2=\"{1}\" stroke=\"#888888\" "
            "stroke-dasharray=\"4 3\"/>\n",
            px(kLeft), px(y(0.0)), px(kLeft + kPlotWidth));
    }
    for (const PlotSeries& one : series) s += series_path(one, x, y);
    return s + legend(series) + "</svg>\n";
}

std::string svg_colour_bar(std::span<const std::array<std::uint8_t, 3>> stops, double lo, double hi,
                           const std::string& label, const std::string& id) {
    DS_CHECK(stops.size() >= 2, "a colour bar needs 2 stops, got {}", stops.size());
    constexpr double kBarWidth = 300.0, kBarLeft = 20.0, kBarHeight = 16.0;
    std::string s = svg_open(kBarWidth + 2 * kBarLeft, 58.0, label);
    s += fmt::format("<defs><linearGradient id=\"{}\" x1=\"0\" y1=\"0\" x2=\"1\" y2=\"0\">\n",
                     html_escape(id));
    for (std::size_t i = 0; i < stops.size(); ++i) {
        s += fmt::format("<stop offset=\"{}%\" stop-color=\"rgb({},{},{})\"/>\n",
                         format_fixed(100.0 * static_cast<double>(i) / (stops.size() - 1), 3),
                         stops[i][0], stops[i][1], stops[i][2]);
    }
    s += "</linearGradient></defs>\n";
    s += fmt::format(
        "<rect x=\"{}\" y=\"2\" width=\"{}\" height=\"{}\" fill=\"url(#{})\" "
        "stroke=\"#444444\"/>\n",
        px(kBarLeft), px(kBarWidth), px(kBarHeight), html_escape(id));
    if (std::isfinite(lo) && std::isfinite(hi) && lo <= hi) {
        const Scale x{lo, hi, kBarLeft, kBarLeft + kBarWidth};
        const std::vector<double> ticks = nice_ticks(lo, hi, 5);
        const double step = ticks.size() > 1 ? ticks[1] - ticks[0] : 0.0;
        for (const double t : ticks) {
            s += fmt::format(
                "<line x1=\"{0}\" y1=\"{1}\" x2=\"{0}\" y2=\"{2}\" "
                "stroke=\"#444444\"/>\n",
                px(x(t)), px(2 + kBarHeight), px(6 + kBarHeight));
            s += text(x(t), 19 + kBarHeight, "middle",
                      step > 0.0 ? tick_label(t, step) : format_number(t));
        }
    }
    s += text(kBarLeft + kBarWidth / 2, 36 + kBarHeight, "middle", label);
    return s + "</svg>\n";
}

}  // namespace depthsim::estimators::scoring
