#include "tools/pipeline/render_stats.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <utility>

namespace depthsim::pipeline {

namespace {

using sensors::CapturePhase;

// The columns of a capture, in table order: name in the table, key in the JSON, member.
struct Column {
    const char* label;
    const char* key;
    double CaptureStats::*member;
};
constexpr std::array<Column, 7> kColumns{{
    {"total", "total_s", &CaptureStats::total_s},
    {"trace", "trace_s", &CaptureStats::trace_s},
    {"shade", "shade_s", &CaptureStats::shade_s},
    {"truth", "ground_truth_s", &CaptureStats::ground_truth_s},
    {"model", "sensor_model_s", &CaptureStats::sensor_model_s},
    {"write", "write_s", &CaptureStats::write_s},
    {"other", "other_s", &CaptureStats::other_s},
}};

std::vector<const CaptureStats*> captures_of(const RenderStats& stats, const std::string& sensor) {
    std::vector<const CaptureStats*> out;
    for (const CaptureStats& c : stats.captures) {
        if (c.sensor == sensor) out.push_back(&c);
    }
    return out;
}

Spread column_spread(const std::vector<const CaptureStats*>& captures, const Column& column) {
    std::vector<double> values;
    for (const CaptureStats* c : captures) values.push_back(c->*column.member);
    return spread(std::move(values));
}

// The rate a sensor sustains alone: its captures over their summed time.
double sensor_fps(const std::vector<const CaptureStats*>& captures) {
    double sum = 0.0;
    for (const CaptureStats* c : captures) sum += c->total_s;
    return sum > 0.0 ? static_cast<double>(captures.size()) / sum : 0.0;
}

// Whole frames (every sensor) over the frame loop.
double frames_fps(const RenderStats& stats) {
    const auto frames = static_cast<double>(stats.frame_end - stats.frame_begin);
    return stats.elapsed_s > 0.0 ? frames / stats.elapsed_s : 0.0;
}

std::string table_row(const std::string& first, const std::string& sensor, std::size_t width,
                      const std::array<double, kColumns.size()>& ms) {
    std::string row = fmt::format("{:>6}  {:<{}}", first, sensor, width);
    for (double v : ms) row += fmt::format(" {:>9.1f}", v);
    return row + "\n";
}

nlohmann::json capture_json(const CaptureStats& c) {
    nlohmann::json j = {{"frame", c.frame}, {"sensor", c.sensor}};
    for (const Column& column : kColumns) j[column.key] = c.*column.member;
    j["trace_thread_s"] = c.trace_thread_s;
    return j;
}

nlohmann::json paced_json(const RenderStats& stats) {
    nlohmann::json frames = nlohmann::json::array();
    for (std::size_t i = 0; i < stats.paced.size(); ++i) {
        const PacedFrame& f = stats.paced[i];
        frames.push_back({{"frame", stats.frame_begin + f.index},
                          {"due_s", f.due_s},
                          {"ready_s", f.ready_s},
                          {"released_s", f.released_s},
                          {"late_s", f.late_s},
                          {"fps", f.fps()}});
    }
    const PaceSummary& p = *stats.pace;
    return {{"rate_hz", p.rate_hz},     {"frames", p.frames},
            {"late", p.late},           {"worst_late_s", p.worst_late_s},
            {"elapsed_s", p.elapsed_s}, {"fps", p.fps()},
            {"paced", frames}};
}

}  // namespace

CaptureStats split_capture(const sensors::CaptureTiming& timing, double capture_s, double write_s,
                           int threads) {
    CaptureStats s;
    std::array<double, sensors::kCapturePhaseCount> rest{};
    double phases_s = 0.0;
    const double thread_count = std::max(1, threads);
    for (std::size_t p = 0; p < sensors::kCapturePhaseCount; ++p) {
        const double wall = std::max(0.0, timing.phases[p].wall_s);
        const double in_queries = std::max(0.0, timing.phases[p].trace_thread_s);
        const double share = wall > 0.0 ? std::min(1.0, in_queries / (wall * thread_count)) : 0.0;
        s.trace_s += share * wall;
        rest[p] = wall - share * wall;
        phases_s += wall;
        s.trace_thread_s += in_queries;
    }
    s.shade_s = rest[static_cast<std::size_t>(CapturePhase::kRender)];
    s.ground_truth_s = rest[static_cast<std::size_t>(CapturePhase::kGroundTruth)];
    s.sensor_model_s = rest[static_cast<std::size_t>(CapturePhase::kSensorModel)];
    s.write_s = std::max(0.0, write_s);
    // The phases lie inside the capture; max() only guards against a clock's rounding.
    const double capture = std::max(capture_s, phases_s);
    s.other_s = capture - phases_s;
    s.total_s = capture + s.write_s;
    return s;
}

Spread spread(std::vector<double> values) {
    if (values.empty()) return {};
    std::sort(values.begin(), values.end());
    const std::size_t n = values.size();
    const double median = n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
    return {median, values.front(), values.back()};
}

std::string duration_text(double seconds) {
    return seconds < 10.0 ? fmt::format("{:.1f} ms", seconds * 1e3)
                          : fmt::format("{:.1f} s", seconds);
}

std::string stats_table(const RenderStats& stats) {
    std::size_t width = 6;  // "sensor"
    for (const std::string& name : stats.sensors) width = std::max(width, name.size());
    std::string out = fmt::format(
        "stats: wall-clock ms per capture, {} thread(s); trace is the share of thread time in "
        "ray-tracer queries (docs/cli/render.md#stats)\n",
        stats.threads);
    out += fmt::format("{:>6}  {:<{}}", "frame", "sensor", width);
    for (const Column& column : kColumns) out += fmt::format(" {:>9}", column.label);
    out += "\n";
    std::array<double, kColumns.size()> ms{};
    for (const CaptureStats& c : stats.captures) {
        for (std::size_t k = 0; k < kColumns.size(); ++k) ms[k] = 1e3 * (c.*kColumns[k].member);
        out += table_row(std::to_string(c.frame), c.sensor, width, ms);
    }
    std::string rates;
    for (const std::string& name : stats.sensors) {
        const auto captures = captures_of(stats, name);
        if (captures.empty()) continue;
        std::array<Spread, kColumns.size()> spreads;
        for (std::size_t k = 0; k < kColumns.size(); ++k) {
            spreads[k] = column_spread(captures, kColumns[k]);
        }
        constexpr std::array<std::pair<const char*, double Spread::*>, 3> kRows{
            {{"median", &Spread::median}, {"min", &Spread::min}, {"max", &Spread::max}}};
        for (const auto& [label, member] : kRows) {
            for (std::size_t k = 0; k < kColumns.size(); ++k) ms[k] = 1e3 * (spreads[k].*member);
            out += table_row(label, name, width, ms);
        }
        rates += fmt::format("{} {:.3g} fps alone, ", name, sensor_fps(captures));
    }
    out += fmt::format("rate: {}every sensor {:.3g} fps ({} frame(s) in {})\n", rates,
                       frames_fps(stats), stats.frame_end - stats.frame_begin,
                       duration_text(stats.elapsed_s));
    return out;
}

nlohmann::json stats_json(const RenderStats& stats) {
    nlohmann::json captures = nlohmann::json::array();
    for (const CaptureStats& c : stats.captures) captures.push_back(capture_json(c));
    nlohmann::json sensors = nlohmann::json::array();
    for (const std::string& name : stats.sensors) {
        const auto of = captures_of(stats, name);
        nlohmann::json s = {{"sensor", name}, {"captures", of.size()}, {"fps", sensor_fps(of)}};
        for (const Column& column : kColumns) {
            const Spread sp = column_spread(of, column);
            s[column.key] = {{"median", sp.median}, {"min", sp.min}, {"max", sp.max}};
        }
        sensors.push_back(std::move(s));
    }
    nlohmann::json j = {{"program", {{"name", "depthsim"}, {"version", DEPTHSIM_VERSION}}},
                        {"threads", stats.threads},
                        {"frames", {{"begin", stats.frame_begin}, {"end", stats.frame_end}}},
                        {"elapsed_s", stats.elapsed_s},
                        {"fps", frames_fps(stats)},
                        {"captures", std::move(captures)},
                        {"sensors", std::move(sensors)}};
    if (stats.pace) j["realtime"] = paced_json(stats);
    return j;
}

}  // namespace depthsim::pipeline
