// `depthsim render --stats`, `--stats-json FILE` and `--realtime` as a user runs them: the
// table and the JSON (a row per frame and sensor, splits that are non-negative and within
// the total), the late-frame warnings and summary, the same output bytes with and without
// them, and the bad input each refuses. No test asserts a time beyond its sanity.

#include "tests/support/test_support.h"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <set>
#include <sstream>
#include <string>
#include <utility>

namespace depthsim::testing {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::StartsWith;

// Three frames of a camera and a CW-ToF camera looking at a ball before a wall.
std::string two_sensor_scene(const std::string& rate_hz) {
    return fmt::format(R"({{
  "seed": 4,
  "frames": {{"count": 3, "rate_hz": {}}},
  "objects": [
    {{"shape": "plane", "size_m": [20, 20], "transform": {{"translation_m": [0, 0, 4]}}}},
    {{"shape": "sphere", "radius_m": 0.4, "transform": {{"translation_m": [0.3, 0, 2]}}}}],
  "lights": [{{"type": "point", "position_m": [0, 1, 0], "power_w": 10}}],
  "sensors": [
    {{"name": "cam", "type": "camera", "width": 32, "height": 24,
      "intrinsics": {{"fx": 30, "fy": 30, "cx": 15.5, "cy": 11.5}},
      "pose": {{"position_m": [0, 0, 0], "look_at_m": [0, 0, 1]}},
      "render": {{"samples_per_pixel": 2}}}},
    {{"name": "tof", "type": "tof_cw", "width": 16, "height": 12,
      "intrinsics": {{"fx": 15, "fy": 15, "cx": 7.5, "cy": 5.5}},
      "pose": {{"position_m": [0, 0, 0], "look_at_m": [0, 0, 1]}},
      "render": {{"samples_per_pixel": 1}}}}]
}})",
                       rate_hz);
}

const char* kSplits[] = {"trace_s",        "shade_s", "ground_truth_s",
                         "sensor_model_s", "write_s", "other_s"};

TEST(RenderStats, TheJsonHasARowPerFrameAndSensorWithSplitsWithinTheTotal) {
    ScratchDir dir;
    const fs::path scene = dir.write("scene.json", two_sensor_scene("30"));
    const CommandResult r =
        run_depthsim(fmt::format("render {} --out {} --stats-json {} --threads 2", quoted(scene),
                                 quoted(dir / "out"), quoted(dir / "stats" / "run.json")));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_THAT(r.out, ::testing::Not(HasSubstr("stats:")));  // the table only with --stats

    const nlohmann::json j = nlohmann::json::parse(read_file(dir / "stats" / "run.json"));
    EXPECT_EQ(j.at("threads"), 2);
    EXPECT_EQ(j.at("frames").at("begin"), 0);
    EXPECT_EQ(j.at("frames").at("end"), 3);
    ASSERT_EQ(j.at("captures").size(), 6u);
    std::set<std::pair<int, std::string>> seen;
    for (const nlohmann::json& c : j.at("captures")) {
        seen.emplace(c.at("frame").get<int>(), c.at("sensor").get<std::string>());
        const double total = c.at("total_s");
        EXPECT_GT(total, 0.0);
        double sum = 0.0;
        for (const char* key : kSplits) {
            EXPECT_GE(c.at(key).get<double>(), 0.0) << key << " of " << c.dump();
            sum += c.at(key).get<double>();
        }
        // The splits are disjoint parts of the total; 1 ns allows for rounding.
        EXPECT_LE(sum, total + 1e-9) << c.dump();
        EXPECT_GT(c.at("trace_s").get<double>(), 0.0) << "every capture traces rays";
        EXPECT_GE(c.at("trace_thread_s").get<double>(), 0.0);
    }
    EXPECT_EQ(seen.size(), 6u) << "one row per frame and sensor";
    ASSERT_EQ(j.at("sensors").size(), 2u);
    for (const nlohmann::json& s : j.at("sensors")) {
        EXPECT_EQ(s.at("captures"), 3);
        const nlohmann::json& t = s.at("total_s");
        EXPECT_LE(t.at("min").get<double>(), t.at("median").get<double>());
        EXPECT_LE(t.at("median").get<double>(), t.at("max").get<double>());
        EXPECT_GT(s.at("fps").get<double>(), 0.0);
    }
    EXPECT_FALSE(j.contains("realtime"));
}

TEST(RenderStats, TheTableHasARowPerFrameAndSensorAndASummary) {
    ScratchDir dir;
    const fs::path scene = dir.write("scene.json", two_sensor_scene("30"));
    const CommandResult r = run_depthsim(
        fmt::format("render {} --out {} --stats --frames 1:3", quoted(scene), quoted(dir / "out")));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::istringstream lines(r.out.substr(r.out.find("stats:")));
    std::string line;
    std::getline(lines, line);
    EXPECT_THAT(line, HasSubstr("thread(s)"));
    std::getline(lines, line);
    EXPECT_THAT(line, StartsWith(" frame  sensor     total     trace     shade     truth     model"
                                 "     write     other"));
    std::multiset<std::string> rows;  // "<first column> <sensor>"
    while (std::getline(lines, line) && !line.starts_with("rate:")) {
        std::istringstream cells(line);
        std::string first, sensor;
        cells >> first >> sensor;
        rows.insert(first + " " + sensor);
        int numbers = 0;
        for (double v; cells >> v; ++numbers) EXPECT_GE(v, 0.0) << line;
        EXPECT_EQ(numbers, 7) << line;
    }
    EXPECT_EQ(rows, (std::multiset<std::string>{"1 cam", "1 tof", "2 cam", "2 tof", "median cam",
                                                "min cam", "max cam", "median tof", "min tof",
                                                "max tof"}));
    EXPECT_THAT(line, StartsWith("rate: cam "));
    EXPECT_THAT(line, HasSubstr("(2 frame(s) in "));
}

// Every file below `dir`, relative to it, with its bytes.
std::map<fs::path, std::string> contents(const fs::path& dir) {
    std::map<fs::path, std::string> out;
    for (const fs::path& p : files_in(dir)) {
        if (fs::is_regular_file(dir / p)) out[p] = read_file(dir / p);
    }
    return out;
}

TEST(RenderStats, StatsAndRealtimeChangeNoOutputByte) {
    ScratchDir dir;
    // 1 kHz: the pacer runs, and waits for at most a millisecond a frame.
    const fs::path scene = dir.write("scene.json", two_sensor_scene("1000"));
    const std::string base = "render " + quoted(scene) + " --out ";
    ASSERT_EQ(run_depthsim(base + quoted(dir / "plain")).exit_code, 0);
    ASSERT_EQ(run_depthsim(base + quoted(dir / "stats") + " --stats --stats-json " +
                           quoted(dir / "stats.json"))
                  .exit_code,
              0);
    ASSERT_EQ(run_depthsim(base + quoted(dir / "realtime") + " --realtime --stats").exit_code, 0);
    const auto plain = contents(dir / "plain");
    EXPECT_EQ(plain.size(), 3u * (5 + 4));  // exr, json and previews: 3 for cam, 2 for tof
    EXPECT_EQ(contents(dir / "stats"), plain);
    EXPECT_EQ(contents(dir / "realtime"), plain);
}

TEST(RenderStats, RealtimeWarnsOfEachLateFrameAndSumsUp) {
    ScratchDir dir;
    // 1 MHz: a frame every microsecond, far less than a capture takes, so frames 1 and 2 are
    // late (the first starts the schedule and is never late).
    const fs::path scene = dir.write("scene.json", two_sensor_scene("1e6"));
    const CommandResult r =
        run_depthsim(fmt::format("render {} --out {} --realtime --stats-json {}", quoted(scene),
                                 quoted(dir / "out"), quoted(dir / "stats.json")));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(count_of(r.err, "warning: realtime: "), 2) << r.err;
    for (const char* frame : {"frame 1 was ", "frame 2 was "}) {
        EXPECT_THAT(r.err, HasSubstr(std::string("warning: realtime: ") + frame)) << r.err;
    }
    EXPECT_THAT(r.err, HasSubstr(" late: sensor \""));
    EXPECT_THAT(r.err, HasSubstr("(the slowest of 2, "));
    EXPECT_THAT(r.err, HasSubstr(" fps against the scene's 1e+06 Hz\n"));
    EXPECT_THAT(r.out, HasSubstr("depthsim: realtime at 1e+06 Hz: 2 of 3 frames missed their time "
                                 "(the worst by "));
    EXPECT_THAT(r.out, HasSubstr("; sustained "));

    const nlohmann::json pace = nlohmann::json::parse(read_file(dir / "stats.json")).at("realtime");
    EXPECT_EQ(pace.at("frames"), 3);
    EXPECT_EQ(pace.at("late"), 2);
    ASSERT_EQ(pace.at("paced").size(), 3u);
    EXPECT_EQ(pace.at("paced").at(0).at("late_s"), 0.0);
    for (int k = 1; k < 3; ++k) {
        const nlohmann::json& f = pace.at("paced").at(k);
        EXPECT_EQ(f.at("frame"), k);
        EXPECT_GT(f.at("late_s").get<double>(), 0.0);
        EXPECT_GE(f.at("released_s").get<double>(), f.at("ready_s").get<double>());
    }
}

TEST(RenderStats, RealtimeOfOneFrameHasNothingToPace) {
    ScratchDir dir;
    const fs::path scene = dir.write("scene.json", two_sensor_scene("30"));
    const CommandResult r = run_depthsim(fmt::format("render {} --out {} --realtime --frames 0",
                                                     quoted(scene), quoted(dir / "out")));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_THAT(r.out, HasSubstr("depthsim: realtime at 30 Hz: one frame, nothing to pace\n"));
    EXPECT_THAT(r.err, ::testing::Not(HasSubstr("warning: realtime")));
}

TEST(RenderStats, RealtimeRefusesARateTooSlowToPace) {
    ScratchDir dir;
    const fs::path scene = dir.write("scene.json", two_sensor_scene("1e-5"));
    expect_bad_input(
        fmt::format("render {} --out {} --realtime", quoted(scene), quoted(dir / "out")),
        "scene.json: /frames/rate_hz: --realtime needs at least 0.001 Hz (a frame "
        "every 1000 s), got 1e-05",
        dir.path());
    // Without --realtime the rate is only the scene's clock.
    EXPECT_EQ(run_depthsim(
                  fmt::format("render {} --out {} --frames 0", quoted(scene), quoted(dir / "out")))
                  .exit_code,
              0);
}

// A command that must fail because an output cannot be written: status 1, one line, no
// frame rendered.
void expect_output_error(const std::string& args, const std::string& message, const fs::path& out) {
    const CommandResult r = run_depthsim(args);
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_THAT(r.err, StartsWith("error: "));
    EXPECT_THAT(r.err, HasSubstr(message));
    EXPECT_EQ(count_of(r.err, "\n"), 1) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_FALSE(fs::exists(out)) << "checked before rendering";
}

TEST(RenderStats, AStatsFileThatCannotBeWrittenIsRefusedBeforeRendering) {
    ScratchDir dir;
    const fs::path scene = dir.write("scene.json", two_sensor_scene("30"));
    const fs::path file = dir.write("file.txt", "a file, not a folder");
    const std::string base = "render " + quoted(scene) + " --out " + quoted(dir / "out");
    expect_output_error(base + " --stats-json " + quoted(file / "stats.json"),
                        (file / "stats.json").string() + ": cannot write: cannot create directory",
                        dir / "out");
    fs::create_directory(dir / "folder");
    expect_output_error(base + " --stats-json " + quoted(dir / "folder"),
                        (dir / "folder").string() + ": cannot write: is a directory", dir / "out");
    expect_bad_input(base + " --stats-json " + quoted(scene), "would overwrite the input",
                     dir.path());
    // Among the frames, it could replace one of them.
    expect_bad_input(base + " --stats-json " + quoted(dir / "out" / "tof" / "000000.json"),
                     "/out/tof, where the frames of sensor \"tof\" go (choose another place)",
                     dir.path());
    EXPECT_EQ(files_in(dir.path()), (std::vector<fs::path>{"file.txt", "folder", "scene.json"}))
        << "no temporary left behind";
}

}  // namespace
}  // namespace depthsim::testing
