// `depthsim render --stats`: how a capture's time is split (tracing apportioned by its share
// of thread time), the spreads, and the table and JSON made from them.

#include "tools/pipeline/render_stats.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

namespace depthsim::pipeline {
namespace {

using sensors::CapturePhase;
using sensors::CaptureTiming;
using ::testing::HasSubstr;

// Times in binary fractions of a second, so every split below is exact.
CaptureTiming timing(double render_s, double render_trace_s, double truth_s, double truth_trace_s,
                     double model_s) {
    CaptureTiming t;
    t[CapturePhase::kRender] = {render_s, render_trace_s};
    t[CapturePhase::kGroundTruth] = {truth_s, truth_trace_s};
    t[CapturePhase::kSensorModel] = {model_s, 0.0};
    return t;
}

double sum_of_splits(const CaptureStats& c) {
    return c.trace_s + c.shade_s + c.ground_truth_s + c.sensor_model_s + c.write_s + c.other_s;
}

TEST(SplitCapture, TracingTakesItsShareOfEachPhasesThreadTime) {
    // Render: 2 s on 2 threads = 4 thread-s, 2 of them in queries: half of the wall time.
    // Ground truth: 0.5 s, 1 thread-s in queries of 1: all of it.
    const CaptureStats c = split_capture(timing(2.0, 2.0, 0.5, 1.0, 0.25), 3.0, 0.5, 2);
    EXPECT_EQ(c.trace_s, 1.0 + 0.5);
    EXPECT_EQ(c.shade_s, 1.0);
    EXPECT_EQ(c.ground_truth_s, 0.0);
    EXPECT_EQ(c.sensor_model_s, 0.25);
    EXPECT_EQ(c.write_s, 0.5);
    EXPECT_EQ(c.other_s, 3.0 - 2.75);
    EXPECT_EQ(c.total_s, 3.5);
    EXPECT_EQ(c.trace_thread_s, 3.0);
    EXPECT_EQ(sum_of_splits(c), c.total_s);
}

TEST(SplitCapture, OneThreadGivesTracingItsThreadTime) {
    const CaptureStats c = split_capture(timing(1.0, 0.25, 0.0, 0.0, 0.0), 1.0, 0.0, 1);
    EXPECT_EQ(c.trace_s, 0.25);
    EXPECT_EQ(c.shade_s, 0.75);
}

TEST(SplitCapture, TracingNeverExceedsItsPhaseNorThePartsTheTotal) {
    // More thread time in queries than the phase had (clocks disagree by a rounding): capped.
    const CaptureStats capped = split_capture(timing(1.0, 3.0, 0.0, 0.0, 0.0), 1.0, 0.0, 2);
    EXPECT_EQ(capped.trace_s, 1.0);
    EXPECT_EQ(capped.shade_s, 0.0);
    // Phases measured a hair longer than the capture around them: nothing is negative and
    // the total covers the parts.
    const CaptureStats rounded = split_capture(timing(1.0, 0.0, 0.5, 0.0, 0.0), 1.25, 0.25, 1);
    EXPECT_EQ(rounded.other_s, 0.0);
    EXPECT_EQ(rounded.total_s, 1.5 + 0.25);
    EXPECT_EQ(sum_of_splits(rounded), rounded.total_s);
    // A sensor that marks no phase: its whole capture is "other".
    const CaptureStats none = split_capture(CaptureTiming{}, 0.5, 0.25, 4);
    EXPECT_EQ(none.other_s, 0.5);
    EXPECT_EQ(none.total_s, 0.75);
}

TEST(Spread, MedianMinMax) {
    const Spread odd = spread({3.0, 1.0, 2.0});
    EXPECT_EQ(odd.median, 2.0);
    EXPECT_EQ(odd.min, 1.0);
    EXPECT_EQ(odd.max, 3.0);
    EXPECT_EQ(spread({4.0, 1.0, 2.0, 3.0}).median, 2.5);
    EXPECT_EQ(spread({}).median, 0.0);
}

TEST(DurationText, MillisecondsThenSeconds) {
    EXPECT_EQ(duration_text(0.0413), "41.3 ms");
    EXPECT_EQ(duration_text(9.5), "9500.0 ms");
    EXPECT_EQ(duration_text(16.04), "16.0 s");
}

// Two sensors over frames 4 and 5.
RenderStats two_sensors() {
    RenderStats stats;
    stats.threads = 2;
    stats.frame_begin = 4;
    stats.frame_end = 6;
    stats.sensors = {"cam", "a_longer_name"};
    for (std::int64_t f = 4; f < 6; ++f) {
        for (const std::string& name : stats.sensors) {
            CaptureStats c = split_capture(timing(0.5, 0.5, 0.125, 0.0, 0.0625), 0.75,
                                           0.125 * static_cast<double>(f - 3), 2);
            c.frame = f;
            c.sensor = name;
            stats.captures.push_back(c);
        }
    }
    stats.elapsed_s = 2.0;
    return stats;
}

TEST(StatsTable, ARowPerCaptureThenTheSpreadPerSensorThenTheRates) {
    const std::string table = stats_table(two_sensors());
    EXPECT_THAT(table, HasSubstr("2 thread(s)"));
    EXPECT_THAT(table, HasSubstr(" frame  sensor            total     trace     shade     truth"
                                 "     model     write     other\n"));
    // Frame 5 of cam: 0.75 s capture + 0.25 s write; trace 0.25, shade 0.25, truth 0.125,
    // model 0.0625, other 0.0625 (ms, one decimal).
    EXPECT_THAT(table, HasSubstr("     5  cam              1000.0     250.0     250.0     125.0"
                                 "      62.5     250.0      62.5\n"));
    EXPECT_THAT(table, HasSubstr("median  a_longer_name     937.5"));
    EXPECT_THAT(table, HasSubstr("   min  a_longer_name     875.0"));
    EXPECT_THAT(table, HasSubstr("   max  cam              1000.0"));
    // cam: 2 captures in 1.875 s; both sensors: 2 frames in 2 s.
    EXPECT_THAT(table, HasSubstr("rate: cam 1.07 fps alone, a_longer_name 1.07 fps alone, every "
                                 "sensor 1 fps (2 frame(s) in 2000.0 ms)\n"));
}

TEST(StatsJson, EveryCaptureWithItsSplitsAndASummaryPerSensor) {
    RenderStats stats = two_sensors();
    const nlohmann::json j = stats_json(stats);
    EXPECT_EQ(j.at("threads"), 2);
    EXPECT_EQ(j.at("frames").at("begin"), 4);
    EXPECT_EQ(j.at("frames").at("end"), 6);
    EXPECT_EQ(j.at("elapsed_s"), 2.0);
    EXPECT_EQ(j.at("fps"), 1.0);
    ASSERT_EQ(j.at("captures").size(), 4u);
    const nlohmann::json& c = j.at("captures").at(3);
    EXPECT_EQ(c.at("frame"), 5);
    EXPECT_EQ(c.at("sensor"), "a_longer_name");
    EXPECT_EQ(c.at("total_s"), 1.0);
    EXPECT_EQ(c.at("trace_s"), 0.25);
    EXPECT_EQ(c.at("shade_s"), 0.25);
    EXPECT_EQ(c.at("ground_truth_s"), 0.125);
    EXPECT_EQ(c.at("sensor_model_s"), 0.0625);
    EXPECT_EQ(c.at("write_s"), 0.25);
    EXPECT_EQ(c.at("other_s"), 0.0625);
    EXPECT_EQ(c.at("trace_thread_s"), 0.5);
    ASSERT_EQ(j.at("sensors").size(), 2u);
    EXPECT_EQ(j.at("sensors").at(0).at("sensor"), "cam");
    EXPECT_EQ(j.at("sensors").at(0).at("captures"), 2);
    EXPECT_EQ(j.at("sensors").at(0).at("write_s").at("median"), 0.1875);
    EXPECT_EQ(j.at("sensors").at(0).at("write_s").at("max"), 0.25);
    EXPECT_FALSE(j.contains("realtime"));

    PaceSummary pace;
    pace.rate_hz = 4.0;
    pace.frames = 2;
    pace.late = 1;
    pace.worst_late_s = 0.125;
    pace.elapsed_s = 0.375;
    stats.pace = pace;
    PacedFrame late;
    late.index = 1;
    late.due_s = 0.25;
    late.ready_s = 0.375;
    late.released_s = 0.375;
    late.late_s = 0.125;
    late.interval_s = 0.375;
    stats.paced = {PacedFrame{}, late};
    const nlohmann::json r = stats_json(stats).at("realtime");
    EXPECT_EQ(r.at("rate_hz"), 4.0);
    EXPECT_EQ(r.at("late"), 1);
    EXPECT_EQ(r.at("worst_late_s"), 0.125);
    ASSERT_EQ(r.at("paced").size(), 2u);
    EXPECT_EQ(r.at("paced").at(1).at("frame"), 5);  // frame numbers, not pacer indices
    EXPECT_EQ(r.at("paced").at(1).at("late_s"), 0.125);
}

}  // namespace
}  // namespace depthsim::pipeline
