// `depthsim estimate structured-light` as a user runs it, on a synthetic frame (EXR +
// sidecar with ground truth, tests/support/sl_synthetic.h) and on a folder of PNG captures
// with a calibration file: the files written, the score printed and stored, and every
// bad-input case (exit status 2, one line naming the file and what was expected, no output).

#include "sim/exr_io.h"
#include "sim/frame.h"
#include "sim/png_io.h"
#include "tests/support/sl_synthetic.h"
#include "tests/support/test_support.h"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace depthsim::testing {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::StartsWith;
using json = nlohmann::json;

std::string quoted(const fs::path& p) {
    std::string out = "'";
    out += p.string();
    out += "'";
    return out;
}

SlRig small_rig() {
    SlRig rig;
    rig.patterns = json::parse(
        R"([{"type": "gray_code"}, {"type": "phase_shift", "periods_px": [16], "axes": "both"}])");
    return rig;
}

// Writes FRAME.exr + FRAME.json as the structured_light sensor would.
fs::path write_frame(const ScratchDir& dir, const SlRig& rig, const SlSynthetic& capture,
                     int drop_pattern = -1) {
    sim::Frame frame(rig.width, rig.height);
    for (std::size_t k = 0; k < capture.planes.size(); ++k) {
        if (static_cast<int>(k) == drop_pattern) continue;
        frame.add(sim::Channel{fmt::format("pattern.{}", k), "DN", "", capture.planes[k]});
    }
    frame.add(sim::Channel{"Z", "m", "", capture.z_m});
    frame.add(sim::Channel{"proj.u", "px", "", capture.proj_u});
    frame.add(sim::Channel{"proj.v", "px", "", capture.proj_v});
    frame.add(sim::Channel{"mask.proj_shadow", "", "", capture.shadow});
    const fs::path exr = dir / "000000.exr";
    sim::write_exr(frame, exr);
    dir.write("000000.json", rig.sidecar().dump(2));
    return exr;
}

// Writes the captures as 16-bit PNGs pattern_000.png ... and the calibration file.
fs::path write_folder(const ScratchDir& dir, const SlRig& rig, const SlSynthetic& capture) {
    const fs::path folder = dir / "captures";
    fs::create_directories(folder);
    for (std::size_t k = 0; k < capture.planes.size(); ++k) {
        std::vector<std::uint16_t> pixels(capture.planes[k].size());
        for (std::size_t p = 0; p < pixels.size(); ++p) {
            pixels[p] = static_cast<std::uint16_t>(std::lround(capture.planes[k][p]));
        }
        sim::write_png(folder / fmt::format("pattern_{:03d}.png", k), rig.width, rig.height, 1,
                       std::span<const std::uint16_t>(pixels));
    }
    json calib = rig.sidecar();
    calib.erase("sensor_type");
    dir.write("calib.json", calib.dump(2));
    return folder;
}

int count_lines(const std::string& s) {
    return static_cast<int>(std::count(s.begin(), s.end(), '\n'));
}

TEST(EstimateStructuredLightCli, FrameIsDecodedScoredAndWrittenAllTogether) {
    ScratchDir dir;
    const SlRig rig = small_rig();
    SlNoise noise;
    noise.enabled = true;
    const fs::path exr = write_frame(dir, rig, render_plane(rig, noise));
    const CommandResult r = run_depthsim("estimate structured-light --input " + quoted(exr) +
                                         " --out " + quoted(dir / "est.exr"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_THAT(r.out, HasSubstr("vs ground truth:"));
    for (const char* f : {"est.exr", "est.json", "est_preview.png"})
        EXPECT_TRUE(fs::exists(dir / f)) << f;
    const json meta = json::parse(read_file(dir / "est.json"));
    const json& score = meta["error_vs_ground_truth"];
    // Same bounds as the library tests
    // (tests/estimators/structured_light/structured_light_estimator_test.cpp).
    EXPECT_GE(score["gray_column_accuracy"].get<double>(), 0.99);
    EXPECT_LT(score["z_median_abs_rel"].get<double>(), 1e-3);
    const sim::Frame est = sim::read_exr(dir / "est.exr");
    for (const char* c :
         {"Z", "proj.u", "proj.v", "proj.col", "proj.row", "valid", "decode.reason"}) {
        EXPECT_NE(est.find(c), nullptr) << c;
    }
}

TEST(EstimateStructuredLightCli, FolderOfPngsWithCalibration) {
    ScratchDir dir;
    const SlRig rig = small_rig();
    SlNoise noise;
    noise.enabled = true;
    const fs::path folder = write_folder(dir, rig, render_plane(rig, noise));
    const CommandResult r = run_depthsim("estimate structured-light --input " + quoted(folder) +
                                         " --calib " + quoted(dir / "calib.json"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(fs::exists(dir / "captures_sl_estimate.exr"));
    const json meta = json::parse(read_file(dir / "captures_sl_estimate.json"));
    // Over 90% of the image is lit and decodable at this exposure (no ground truth to score).
    EXPECT_GT(meta["statistics"]["valid_fraction"].get<double>(), 0.8);
}

void expect_bad_input(const CommandResult& r, const std::string& message, const ScratchDir& dir,
                      int files_before) {
    EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
    EXPECT_EQ(count_lines(r.err), 1) << r.err;
    EXPECT_THAT(r.err, StartsWith("error: "));
    EXPECT_THAT(r.err, HasSubstr(message));
    EXPECT_EQ(dir.file_count(), files_before) << "no output on failure";
}

// Each bad-input case runs the CLI (about a second each on a loaded machine), so they are
// split over three tests to keep each one short.
TEST(EstimateStructuredLightCli, MissingChannelIsOneLineAndExitTwo) {
    ScratchDir dir;
    const SlRig rig = small_rig();
    const fs::path exr = write_frame(dir, rig, render_plane(rig, {}), 3);
    const int before = dir.file_count();
    expect_bad_input(run_depthsim("estimate structured-light -i " + quoted(exr)),
                     "000000.exr: has no channel pattern.3", dir, before);
    expect_bad_input(
        run_depthsim("estimate structured-light -i " + quoted(exr) + " --out " + quoted(exr)),
        "would overwrite the input", dir, before);
}

TEST(EstimateStructuredLightCli, BadFolderIsOneLineAndExitTwo) {
    ScratchDir dir;
    const SlRig rig = small_rig();
    const fs::path folder = write_folder(dir, rig, render_plane(rig, {}));
    std::vector<std::uint8_t> small(10 * 10, 0);
    sim::write_png(folder / "pattern_002.png", 10, 10, 1, small);
    int before = dir.file_count();
    const std::string args = "estimate structured-light -i " + quoted(folder) + " --calib ";
    expect_bad_input(run_depthsim(args + quoted(dir / "calib.json")),
                     "pattern_002.png: is 10x10, the calibration's camera is 240x180", dir, before);
    fs::remove(folder / "pattern_002.png");
    before = dir.file_count();
    expect_bad_input(run_depthsim(args + quoted(dir / "calib.json")), "pattern_002.png: is missing",
                     dir, before);
    expect_bad_input(run_depthsim("estimate structured-light -i " + quoted(folder)),
                     "needs --calib CALIB.json", dir, before);
}

TEST(EstimateStructuredLightCli, MissingCalibrationKeyIsOneLineAndExitTwo) {
    ScratchDir dir;
    const SlRig rig = small_rig();
    const fs::path folder = write_folder(dir, rig, render_plane(rig, {}));
    json calib = json::parse(read_file(dir / "calib.json"));
    calib["projector"].erase("camera_from_projector");
    dir.write("bad_calib.json", calib.dump());
    const int before = dir.file_count();
    expect_bad_input(run_depthsim("estimate structured-light -i " + quoted(folder) + " --calib " +
                                  quoted(dir / "bad_calib.json")),
                     "bad_calib.json: /projector/camera_from_projector: is required", dir, before);
}

}  // namespace
}  // namespace depthsim::testing
