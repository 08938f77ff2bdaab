#pragma once
// `depthsim render --stats`: where each capture's time went, and a summary
// (docs/cli/render.md#stats). Every time is wall clock, in seconds.
//
// Tracing is measured, not estimated: the ray tracer adds the time spent in each of its
// queries to a per-thread counter (sim/trace_clock.h), read at the start and end of every
// phase of a capture (sensors/capture_timing.h). That is thread time; a phase's wall time is
// shared out as: trace = wall x min(1, thread time in queries / (wall x threads)), i.e. the
// fraction of the phase's thread time spent in queries, with every thread counted busy for
// the whole phase (the phases are parallel loops over pixel tiles). The rest of the phase is
// its own column: shading for the render, ground truth, sensor model.

#include "sensors/capture_timing.h"
#include "tools/pipeline/frame_pacer.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace depthsim::pipeline {

/// One capture of one sensor. The splits are disjoint and sum to total_s.
struct CaptureStats {
    std::int64_t frame = 0;
    std::string sensor;
    double total_s = 0.0;         // the capture and the writing of its files
    double trace_s = 0.0;         // ray-tracer queries, apportioned as above, in every phase
    double shade_s = 0.0;         // the render phase apart from its tracing
    double ground_truth_s = 0.0;  // the ground-truth phase apart from its tracing
    double sensor_model_s = 0.0;  // the sensor-model phase apart from its tracing
    double write_s = 0.0;         // encoding and writing the frame's files and exports
    double other_s = 0.0;         // the rest of the capture (buffers into channels, metadata)
    double trace_thread_s = 0.0;  // time in ray-tracer queries, summed over threads
};

/// Splits a capture that took `capture_s` and whose files took `write_s` to write, from the
/// phase times it recorded on `threads` threads.
CaptureStats split_capture(const sensors::CaptureTiming& timing, double capture_s, double write_s,
                           int threads);

/// The stats of one render.
struct RenderStats {
    int threads = 1;               // worker threads the render ran on
    std::int64_t frame_begin = 0;  // frames [frame_begin, frame_end)
    std::int64_t frame_end = 0;
    std::vector<std::string> sensors;    // in the scene's order
    std::vector<CaptureStats> captures;  // frame by frame, sensors in the scene's order
    double elapsed_s = 0.0;              // the whole frame loop, pacing included
    std::optional<PaceSummary> pace;     // with --realtime
    std::vector<PacedFrame> paced;       // with --realtime, one per frame
};

/// Median (of an even count: the mean of the middle two), minimum and maximum.
struct Spread {
    double median = 0.0, min = 0.0, max = 0.0;
};
/// The spread of `values` (all zero when empty).
Spread spread(std::vector<double> values);

/// The table `depthsim render --stats` prints: a row per capture, then the median, minimum and
/// maximum of every column per sensor, then the rates; in milliseconds.
std::string stats_table(const RenderStats& stats);

/// The same as JSON (docs/output-files.md#render-stats).
nlohmann::json stats_json(const RenderStats& stats);

/// "41.3 ms" below 10 s, "16.0 s" from there.
std::string duration_text(double seconds);

}  // namespace depthsim::pipeline
