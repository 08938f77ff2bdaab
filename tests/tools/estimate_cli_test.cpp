// `depthsim estimate tof` as a user runs it: render a small tof_cw scene with `depthsim
// render`, estimate, check the files, the values against the input's ground truth and
// the stdout summary; identical bytes with 1 and 2 threads; the EXR-header metadata
// fallback; and every bad-input case (exit status 2, one line "error: FILE: /json/path:
// expectation, got value", no output files).

#include "sim/exr_io.h"
#include "sim/frame.h"
#include "tests/support/test_scenes.h"
#include "tests/support/test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>

namespace depthsim::testing {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::StartsWith;
using json = nlohmann::json;

// The wall and ball of tests/support/test_scenes.h, direct light only.
const std::string kScene = tof_wall_and_ball_scene(1);

// One render shared by every test of the suite (rendering is the slow part).
class EstimateCli : public ::testing::Test {
  protected:
    static void SetUpTestSuite() {
        s_dir = std::make_unique<ScratchDir>();
        const CommandResult r = render_into(*s_dir, kScene);
        ASSERT_EQ(r.exit_code, 0) << r.err;
    }
    static void TearDownTestSuite() { s_dir.reset(); }

    static fs::path input() { return s_dir->path() / "out/tof/000000.exr"; }
    static json input_sidecar() {
        return json::parse(read_file(s_dir->path() / "out/tof/000000.json"));
    }

    static std::unique_ptr<ScratchDir> s_dir;
};

std::unique_ptr<ScratchDir> EstimateCli::s_dir;

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const std::size_t m = v.size() / 2;
    return v.size() % 2 == 1 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

TEST_F(EstimateCli, EstimatesRangeAndScoresItAgainstTheGroundTruth) {
    ScratchDir dir;
    const fs::path out = dir / "est/depth.exr";
    const CommandResult r =
        run_depthsim("estimate tof --input " + quoted(input()) + " --out " + quoted(out));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (const fs::path& p : {out, dir / "est/depth.json", dir / "est/depth_preview.png"}) {
        EXPECT_TRUE(fs::is_regular_file(p)) << p;
        EXPECT_THAT(r.out, HasSubstr(p.string()));
    }
    // The three files and their folder, no temporaries left.
    EXPECT_EQ(files_in(dir.path()), (std::vector<fs::path>{"est", "est/depth.exr", "est/depth.json",
                                                           "est/depth_preview.png"}));
    EXPECT_THAT(r.out, StartsWith("depthsim: tof_cw range of " + input().string()));
    EXPECT_THAT(r.out, HasSubstr("vs ground-truth range: median |error| "));

    const sim::Frame estimate = sim::read_exr(out);
    const sim::Frame frame = sim::read_exr(input());
    for (const char* name :
         {"range", "range_sigma", "confidence", "amplitude", "intensity", "valid", "invalid_reason",
          "unwrap_residual", "f0.phase", "f0.range_wrapped", "f1.phase", "f1.range_wrapped",
          "f2.phase", "f2.range_wrapped"}) {
        EXPECT_NE(estimate.find(name), nullptr) << name;
    }
    EXPECT_EQ(estimate.find("range")->unit, "m");
    // Recompute the statistics from the two EXRs, independently of the program.
    const auto range = estimate.floats("range");
    const auto truth = frame.floats("range");
    std::vector<double> errors;
    for (std::size_t p = 0; p < range.size(); ++p) {
        if (std::isfinite(range[p])) errors.push_back(std::abs(range[p] - truth[p]));
    }
    ASSERT_GT(errors.size(), range.size() * 9 / 10);  // most pixels measured
    const json sidecar = json::parse(read_file(dir / "est/depth.json"));
    const json& scored = sidecar["error_vs_ground_truth"];
    EXPECT_EQ(scored["scored_pixels"], errors.size());
    EXPECT_NEAR(scored["median_abs_error_m"].get<double>(), median(errors), 1e-9);
    // Noise of 2-3 mm at these signal levels (sigma from range_sigma); mixed pixels at the
    // ball's edge are the large errors, so the median is the stable figure.
    EXPECT_LT(median(errors), 0.01);
    EXPECT_EQ(sidecar["statistics"]["valid_pixels"], errors.size());
    EXPECT_EQ(sidecar["input"]["sensor_type"], "tof_cw");
    EXPECT_EQ(sidecar["channels"].size(), estimate.channels().size());
    std::printf("[ figures  ] %s", r.out.c_str());
}

TEST_F(EstimateCli, FlyingPixelFilterRemovesEdgePixels) {
    ScratchDir dir;
    for (const char* option : {"", "--flying-pixels 0.1"}) {
        const fs::path out = dir / (std::string(*option ? "filtered" : "plain") + ".exr");
        const CommandResult r = run_depthsim("estimate tof -i " + quoted(input()) + " -o " +
                                             quoted(out) + " " + option);
        ASSERT_EQ(r.exit_code, 0) << r.err;
    }
    const json plain = json::parse(read_file(dir / "plain.json"));
    const json filtered = json::parse(read_file(dir / "filtered.json"));
    EXPECT_EQ(plain["statistics"]["invalid_pixels_by_reason"]["flying_pixel"], 0);
    const int removed = filtered["statistics"]["invalid_pixels_by_reason"]["flying_pixel"];
    EXPECT_GT(removed, 0);
    EXPECT_LT(removed, 60);  // the ball's rim, not the wall
    EXPECT_LE(filtered["error_vs_ground_truth"]["max_abs_error_m"].get<double>(),
              plain["error_vs_ground_truth"]["max_abs_error_m"].get<double>());
}

TEST_F(EstimateCli, DefaultOutputSitsBesideTheInput) {
    ScratchDir dir;
    fs::copy_file(input(), dir / "000000.exr");
    fs::copy_file(input().parent_path() / "000000.json", dir / "000000.json");
    const CommandResult r = run_depthsim("estimate tof --input " + quoted(dir / "000000.exr"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (const char* name : {"000000_tof_estimate.exr", "000000_tof_estimate.json",
                             "000000_tof_estimate_preview.png"}) {
        EXPECT_TRUE(fs::is_regular_file(dir / name)) << name;
    }
}

TEST_F(EstimateCli, OneAndTwoThreadsGiveIdenticalBytes) {
    ScratchDir dir;
    for (const char* threads : {"1", "2"}) {
        const CommandResult r = run_depthsim("estimate tof --input " + quoted(input()) + " --out " +
                                             quoted(dir / threads / "e.exr") + " --threads " +
                                             threads + " --flying-pixels 0.1");
        ASSERT_EQ(r.exit_code, 0) << r.err;
    }
    for (const char* name : {"e.exr", "e.json", "e_preview.png"}) {
        EXPECT_EQ(read_file(dir / "1" / name), read_file(dir / "2" / name)) << name;
    }
}

TEST_F(EstimateCli, ReadsTheMetadataFromTheExrHeaderWithoutASidecar) {
    ScratchDir dir;
    fs::copy_file(input(), dir / "alone.exr");
    const CommandResult r = run_depthsim("estimate tof --input " + quoted(dir / "alone.exr") +
                                         " --out " + quoted(dir / "e.exr"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json sidecar = json::parse(read_file(dir / "e.json"));
    EXPECT_THAT(sidecar["input"]["metadata"].get<std::string>(), HasSubstr("header"));
    // Same numbers as with the sidecar.
    ScratchDir with;
    ASSERT_EQ(
        run_depthsim("estimate tof --input " + quoted(input()) + " --out " + quoted(with / "e.exr"))
            .exit_code,
        0);
    const sim::Frame a = sim::read_exr(dir / "e.exr");
    const sim::Frame b = sim::read_exr(with / "e.exr");
    const auto ra = a.floats("range");
    const auto rb = b.floats("range");
    ASSERT_EQ(ra.size(), rb.size());
    for (std::size_t p = 0; p < ra.size(); ++p) {
        EXPECT_TRUE((std::isnan(ra[p]) && std::isnan(rb[p])) || ra[p] == rb[p]) << p;
    }
}

// A copy of the rendered frame in dir/<name>/ with the sidecar changed by `edit` (which may
// also change the copy's EXR); returns the copy's EXR path.
fs::path edited_case(const ScratchDir& dir, const fs::path& input, const json& sidecar,
                     const std::string& name, const std::function<void(json&)>& edit) {
    const fs::path exr = dir / (name + "/frame.exr");
    fs::create_directories(exr.parent_path());
    fs::copy_file(input, exr);
    json changed = sidecar;
    edit(changed);
    dir.write(name + "/frame.json", changed.dump(2));
    return exr;
}

// One case per kind of sidecar check (presence, type, range, sensor_type dispatch, size,
// the pixel block, the emitter's camera); every check is tested with its exact message in
// tests/estimators/tof/cw_tof_frame_test.cpp, without the cost of a process per case.
TEST_F(EstimateCli, RejectsBadSidecars) {
    ScratchDir dir;
    const json original = input_sidecar();
    struct Case {
        const char* name;
        std::function<void(json&)> edit;
        std::string message;
    };
    const std::vector<Case> cases = {
        {"no_type", [](json& j) { j.erase("sensor_type"); },
         "frame.json: /sensor_type: is required"},
        {"type_number", [](json& j) { j["sensor_type"] = 3; },
         "frame.json: /sensor_type: must be a string, got 3"},
        {"type_camera", [](json& j) { j["sensor_type"] = "camera"; },
         "frame.json: /sensor_type: must be a frame type that estimate tof takes (\"tof_cw\", "
         "\"tof_pulsed\"), got \"camera\""},
        {"type_pulsed", [](json& j) { j["sensor_type"] = "tof_pulsed"; }, "frame.json: /tof/"},
        {"no_tof", [](json& j) { j.erase("tof"); }, "frame.json: /tof: is required (an object)"},
        {"frequency_negative", [](json& j) { j["tof"]["modulation_hz"][1] = -1; },
         "frame.json: /tof/modulation_hz/1: must be > 0, got -1"},
        {"taps_two", [](json& j) { j["tof"]["taps"] = 2; },
         "frame.json: /tof/taps: must be an integer in [3, 64], got 2"},
        {"phases_short",
         [](json& j) {
             j["tof"]["tap_phase_deg"] = {0, 90};
         },
         "frame.json: /tof/tap_phase_deg: must be an array of 4 numbers, got [0,90]"},
        {"read_noise",
         [](json& j) {
             j["sensor"]["pixel"] = {{"read_noise_e", -1}};
         },
         "frame.json: /sensor/pixel/read_noise_e: must be >= 0, got -1"},
        {"width", [](json& j) { j["width"] = 16; },
         "frame.json: width x height 16 x 24 must equal the EXR's 32 x 24"},
        {"offset_no_intrinsics",
         [](json& j) {
             j["tof"]["emitter_offset_m"] = {0.05, 0, 0};
             j.erase("intrinsics");
         },
         "frame.json: /intrinsics: is required (an object)"},
    };
    for (const Case& c : cases) {
        const fs::path exr = edited_case(dir, input(), original, c.name, c.edit);
        expect_bad_input("estimate tof --input " + quoted(exr), c.message, dir.path());
    }
    // Not JSON at all: the parser's line and column.
    const fs::path exr = edited_case(dir, input(), original, "malformed", [](json&) {});
    dir.write("malformed/frame.json", "{\"sensor_type\": \"tof_cw\",\n  oops}");
    expect_bad_input("estimate tof --input " + quoted(exr), "frame.json", dir.path());
}

TEST_F(EstimateCli, RefusesOptionsOfThePulsedEstimators) {
    ScratchDir dir;
    expect_bad_input("estimate tof --input " + quoted(input()) + " --out " + quoted(dir / "e.exr") +
                         " --refine parabolic",
                     "--refine: does not apply to tof_cw frames", dir.path());
}

TEST_F(EstimateCli, RejectsMissingUnreadableAndWrongChannels) {
    ScratchDir dir;
    expect_bad_input("estimate tof --input " + quoted(dir / "nothere.exr"),
                     (dir / "nothere.exr").string() + ": cannot read EXR", dir.path());
    const fs::path text = dir.write("text/frame.exr", "not an EXR");
    dir.write("text/frame.json", input_sidecar().dump());
    expect_bad_input("estimate tof --input " + quoted(text), text.string() + ": cannot read EXR",
                     dir.path());

    // EXRs rewritten with one tap missing, one tap as float, one stray tap, no metadata.
    const sim::Frame frame = sim::read_exr(input());
    const auto rewrite = [&](const std::string& name, const std::function<void(sim::Frame&)>& edit,
                             bool sidecar) {
        sim::Frame changed(frame.width(), frame.height());
        for (const sim::Channel& c : frame.channels()) changed.add(c);
        if (sidecar) changed.metadata() = frame.metadata();
        edit(changed);
        const fs::path exr = dir / (name + "/frame.exr");
        sim::write_exr(changed, exr);
        if (sidecar) dir.write(name + "/frame.json", input_sidecar().dump());
        return exr;
    };
    const auto without = [](const char* channel) {
        return [channel](sim::Frame& f) {
            sim::Frame kept(f.width(), f.height());
            for (const sim::Channel& c : f.channels()) {
                if (c.name != channel) kept.add(c);
            }
            kept.metadata() = f.metadata();
            f = std::move(kept);
        };
    };
    expect_bad_input(
        "estimate tof --input " + quoted(rewrite("missing", without("tof.f1.tap2"), true)),
        "frame.exr: has no channel tof.f1.tap2 (", dir.path());
    expect_bad_input("estimate tof --input " + quoted(rewrite(
                                                   "float",
                                                   [&](sim::Frame& f) {
                                                       without("tof.f0.tap0")(f);
                                                       f.add_float("tof.f0.tap0", "DN", "", 100.0f);
                                                   },
                                                   true)),
                     "frame.exr: channel tof.f0.tap0 must be uint32 (DN), got float32", dir.path());
    expect_bad_input(
        "estimate tof --input " +
            quoted(rewrite(
                "stray", [](sim::Frame& f) { f.add_uint("tof.f5.tap0", "DN", ""); }, true)),
        "frame.exr: channel tof.f5.tap0 does not match the sidecar", dir.path());
    expect_bad_input("estimate tof --input " +
                         quoted(rewrite(
                             "bare", [](sim::Frame& f) { f.metadata() = json::object(); }, false)),
                     "frame.exr: has no metadata: expected the sidecar frame.json beside it",
                     dir.path());
}

TEST_F(EstimateCli, RejectsBadFlags) {
    ScratchDir dir;
    const std::string in =
        "estimate tof --input " + quoted(input()) + " --out " + quoted(dir / "e.exr");
    expect_bad_input(in + " --min-amplitude -1", "--min-amplitude: must be >= 0, got -1",
                     dir.path());
    expect_bad_input(in + " --min-amplitude abc", "--min-amplitude", dir.path());
    expect_bad_input(in + " --max-range 0", "--max-range 0: must be in (0, 18.737029] m",
                     dir.path());
    expect_bad_input(in + " --max-range 100", "--max-range 100: must be in (0, 18.737029] m",
                     dir.path());
    expect_bad_input(in + " --max-residual 0", "--max-residual 0: must be > 0 (metres)",
                     dir.path());
    expect_bad_input(in + " --flying-pixels 0", "--flying-pixels: must be > 0, got 0", dir.path());
    expect_bad_input(in + " --confidence-tolerance -1",
                     "--confidence-tolerance -1: must be > 0 (metres)", dir.path());
    expect_bad_input(in + " --threads 0", "--threads", dir.path());
    expect_bad_input("estimate tof --input " + quoted(input()) + " --out " + quoted(dir / "e.png"),
                     "must be a file name ending in .exr or .pfm", dir.path());
    expect_bad_input("estimate tof --input " + quoted(input()) + " --out " + quoted(input()),
                     "would overwrite the input", dir.path());
    // DEPTH.json of --out 000000.exr in another folder would be fine; the input's own
    // folder and stem is not.
    expect_bad_input("estimate tof --input " + quoted(input()) + " --out " +
                         quoted(input().parent_path() / "000000.exr"),
                     "would overwrite the input", dir.path());
    expect_bad_input("estimate tof --out " + quoted(dir / "e.exr"), "--input", dir.path());
    expect_bad_input(in + " --bogus 1", "--bogus", dir.path());
    expect_bad_input(in + " stray", "stray", dir.path());
    expect_bad_input("estimate",
                     "estimate: name an estimator (depthsim estimate --list shows them)",
                     dir.path());
    expect_bad_input("estimate sonar --input " + quoted(input()),
                     "unknown command \"estimate sonar\", expected one of: bm, sgm, asw",
                     dir.path());
    // exr, json, raw and depth previews
    EXPECT_EQ(files_in(input().parent_path()).size(), 4u) << "the render's own files are untouched";
}

}  // namespace
}  // namespace depthsim::testing

namespace depthsim::testing {
namespace {

// Pulsed frames through the same command: a gated and a direct (SPAD) camera 3 m from a
// matte plane, noise off, one bounce, every sample through the pixel centre. The gated
// estimate comes from FRAME.exr, the direct one from FRAME_histogram.exr, scored
// against FRAME.exr's ground truth beside it.
TEST(EstimateCliPulsed, EstimatesGatedAndDirectFramesAndScoresThem) {
    ScratchDir dir;
    const std::string camera = R"("width": 16, "height": 12,
        "intrinsics": {"fx": 20, "fy": 20, "cx": 7.5, "cy": 5.5},
        "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1]},
        "render": {"samples_per_pixel": 1, "max_bounces": 1, "pixel_filter": "point"},
        "emitter": {"power_w": 50, "fov_deg": 60})";
    const fs::path scene = dir.write("scene.json", R"({"seed": 5,
      "objects": [{"shape": "plane", "size_m": [40, 40], "transform": {"translation_m": [0, 0, 3]},
                   "material": {"base_color": [0.6, 0.6, 0.6], "roughness": 1}}],
      "sensors": [
        {"name": "gated", "type": "tof_pulsed", "mode": "gated", "repetitions": 5000, )" +
                                                       camera + R"(,
         "pixel": {"noise": false, "gain_dn_per_e": 1, "adc_bits": 32, "full_well_e": 1e12, "pitch_m": 100e-6}},
        {"name": "spad", "type": "tof_pulsed", "mode": "direct", "bins": 256, "bin_width_s": 1e-10,
         "cycles": 2000, "pixel": {"pitch_m": 100e-6}, "spad": {"noise": false}, )" +
                                                       camera + "}]}");
    const CommandResult render =
        run_depthsim("render " + quoted(scene) + " --out " + quoted(dir / "out"));
    ASSERT_EQ(render.exit_code, 0) << render.err;
    for (const auto& [input, name] : {std::pair{dir / "out/gated/000000.exr", "gated"},
                                      std::pair{dir / "out/spad/000000_histogram.exr", "direct"}}) {
        const fs::path out = dir / (std::string(name) + "_depth.exr");
        const CommandResult r =
            run_depthsim("estimate tof --input " + quoted(input) + " --out " + quoted(out));
        ASSERT_EQ(r.exit_code, 0) << r.err;
        EXPECT_THAT(r.out, HasSubstr("vs ground-truth range: median |error| ")) << name;
        // The CW estimator's options do not apply: refused, naming the flag.
        expect_bad_input("estimate tof --input " + quoted(input) + " --out " +
                             quoted(dir / "refused.exr") + " --flying-pixels 0.05",
                         "--flying-pixels: does not apply to tof_pulsed frames", dir.path());
        const sim::Frame estimate = sim::read_exr(out);
        const sim::Frame truth = sim::read_exr(
            dir / (std::string("out/") + (std::string(name) == "gated" ? "gated" : "spad") +
                   "/000000.exr"));
        const auto range = estimate.floats("range");
        const auto gt = truth.floats("range");
        int valid = 0;
        for (std::size_t i = 0; i < range.size(); ++i) {
            if (!std::isfinite(range[i])) continue;
            ++valid;
            // Noise-free: the gate ratio to DN rounding (~1e-5 m at ~1e5 e-), the SPAD
            // centroid to its window's truncation (~1e-5 m); 1 mm is the issue's bound.
            EXPECT_NEAR(range[i], gt[i], 1e-3) << name << " pixel " << i;
        }
        EXPECT_EQ(valid, 16 * 12) << name;
        const json sidecar = json::parse(read_file(dir / (std::string(name) + "_depth.json")));
        EXPECT_LT(sidecar["error_vs_ground_truth"]["rmse_m"].get<double>(), 1e-3) << name;
    }
}

}  // namespace
}  // namespace depthsim::testing
