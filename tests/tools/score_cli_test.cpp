// `depthsim score` as a user runs it: Middlebury-style PFM disparity with a mask file, an EXR
// ground-truth frame with masks by channel name, a depth prediction scored against disparity
// ground truth through calib.txt, the JSON / CSV / stored-score outputs and `depthsim info`
// showing the stored score; and every bad input (mismatched sizes, an unreadable file, a
// missing channel, a mask of the wrong size, ...): exit status 2, one line, no files written.

#include "sim/exr_io.h"
#include "sim/frame.h"
#include "sim/pfm_io.h"
#include "sim/png_io.h"
#include "tests/support/test_scenes.h"
#include "tests/support/test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <limits>

namespace depthsim::testing {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::StartsWith;
using json = nlohmann::json;
constexpr float kInf = std::numeric_limits<float>::infinity();

// 4 x 2 disparity: GT row 0 = 10 10 10 inf, row 1 = 20 20 20 20; prediction off by
// 0.4, 1.5, 3 (row 0) and exact / no estimate in row 1.
struct Files {
    ScratchDir dir;
    fs::path gt = dir / "disp0GT.pfm";
    fs::path pred = dir / "pred.pfm";
    fs::path mask = dir / "mask0nocc.png";
    Files() {
        sim::write_pfm(gt, 4, 2, 1, std::vector<float>{10, 10, 10, kInf, 20, 20, 20, 20});
        sim::write_pfm(pred, 4, 2, 1, std::vector<float>{10.4f, 11.5f, 13, 5, 20, 20, kInf, 20});
        // 255 = evaluated; 128 (occluded) and 0 are not, as in evaldisp.
        sim::write_png(mask, 4, 2, 1,
                       std::vector<std::uint8_t>{255, 255, 128, 255, 255, 0, 255, 255});
    }
};

TEST(ScoreCli, MiddleburyPfmWithAMaskFile) {
    Files f;
    const fs::path out = f.dir / "out/score.json", csv = f.dir / "out/score.csv";
    const CommandResult r =
        run_depthsim("score --pred " + quoted(f.pred) + " --gt " + quoted(f.gt) + " --mask " +
                     quoted(f.mask) + " --json " + quoted(out) + " --csv " + quoted(csv));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json j = json::parse(read_file(out));
    EXPECT_EQ(j["kind"], "disparity");  // a .pfm ground truth is disparity by default
    // all: 7 evaluated (one unknown GT), one invalid; |e| = 0.4 1.5 3 0 0 0.
    const json& all = j["masks"]["all"];
    EXPECT_EQ(all["pixels"], 7);
    EXPECT_NEAR(all["invalid"].get<double>(), 100.0 / 7, 1e-6);
    EXPECT_NEAR(all["bad_2.0"].get<double>(), 100.0 / 7, 1e-6);
    EXPECT_NEAR(all["avgerr"].get<double>(), 4.9 / 6, 1e-6);  // 1e-6: float inputs
    // mask0nocc: pixels 0, 1, 3 (unknown GT: skipped), 4, 6 (invalid), 7 -> n = 5.
    const json& m = j["masks"]["mask0nocc"];
    EXPECT_EQ(m["pixels"], 5);
    EXPECT_NEAR(m["invalid"].get<double>(), 20.0, 1e-6);
    EXPECT_NEAR(m["bad_1.0"].get<double>(), 20.0, 1e-6);
    EXPECT_NEAR(m["avgerr"].get<double>(), 1.9 / 4, 1e-6);
    // CSV: a header and one row with as many fields.
    const std::string text = read_file(csv);
    const std::string header = text.substr(0, text.find('\n'));
    const std::string row = text.substr(text.find('\n') + 1);
    EXPECT_THAT(header, StartsWith("prediction,ground_truth,kind,all.pixels,"));
    EXPECT_EQ(std::count(header.begin(), header.end(), ','),
              std::count(row.begin(), row.end(), ','));
    // The table on stdout, and the stored score beside the prediction.
    EXPECT_THAT(r.out, HasSubstr("bad_2.0"));
    EXPECT_THAT(r.out, HasSubstr("mask0nocc"));
    EXPECT_EQ(json::parse(read_file(f.dir / "pred.score.json")), j);
    const CommandResult info = run_depthsim("info " + quoted(f.pred));
    ASSERT_EQ(info.exit_code, 0) << info.err;
    EXPECT_THAT(info.out, HasSubstr("4 x 2, 1 channels"));
    EXPECT_THAT(info.out, HasSubstr("scores stored in " + (f.dir / "pred.score.json").string()));
    EXPECT_THAT(info.out, HasSubstr("avgerr"));
}

TEST(ScoreCli, NoStoreWritesOnlyWhatIsAskedFor) {
    Files f;
    const CommandResult r =
        run_depthsim("score --no-store --pred " + quoted(f.pred) + " --gt " + quoted(f.gt));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(files_in(f.dir.path()).size(), 3u);
    EXPECT_THAT(r.out, HasSubstr("avgerr"));
}

TEST(ScoreCli, ExrGroundTruthMasksByChannelName) {
    ScratchDir dir;
    sim::Frame frame(3, 1);
    auto d = frame.add_float("disparity", "px", "");
    d[0] = 5;
    d[1] = 6;
    d[2] = 7;
    auto nonocc = frame.add_float("mask.nonocc", "", "");
    nonocc[0] = 1;
    nonocc[2] = 1;
    sim::write_exr(frame, dir / "left.exr");
    sim::write_pfm(dir / "d.pfm", 3, 1, 1, std::vector<float>{5, 9, 8});
    const fs::path out = dir / "s.json";
    const CommandResult r =
        run_depthsim("score --kind disparity --pred " + quoted(dir / "d.pfm") + " --gt " +
                     quoted(dir / "left.exr") + " --mask nonocc --json " + quoted(out));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json j = json::parse(read_file(out));
    EXPECT_NEAR(j["masks"]["all"]["avgerr"].get<double>(), 4.0 / 3, 1e-9);
    EXPECT_NEAR(j["masks"]["nonocc"]["avgerr"].get<double>(), 0.5, 1e-9);  // pixels 0 and 2
    expect_bad_input("score --kind disparity --pred " + quoted(dir / "d.pfm") + " --gt " +
                         quoted(dir / "left.exr") + " --mask disc --json " + quoted(dir / "x.json"),
                     "--mask disc: needs channel mask.disc in the ground truth", dir.path());
}

TEST(ScoreCli, DepthPredictionAgainstDisparityThroughCalibTxt) {
    Files f;
    // Z = baseline f / (d + doffs) = 0.1 m * 1000 px / (d + 10): d = 10 -> 5 m, 20 -> 3.333 m.
    f.dir.write("calib.txt",
                "cam0=[1000 0 1.5; 0 1000 0.5; 0 0 1]\ncam1=[1000 0 11.5; 0 1000 0.5; 0 0 1]\n"
                "doffs=10\nbaseline=100\nwidth=4\nheight=2\nndisp=32\n");
    sim::write_pfm(f.dir / "depth.pfm", 4, 2, 1,
                   std::vector<float>{5, 5, 5, 5, 100.0f / 30, 100.0f / 30, 100.0f / 30, kInf});
    const fs::path out = f.dir / "s.json";
    const CommandResult r = run_depthsim(
        "score --pred-kind depth --pred " + quoted(f.dir / "depth.pfm") + " --gt " + quoted(f.gt) +
        " --calib " + quoted(f.dir / "calib.txt") + " --json " + quoted(out) + " --no-store");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json j = json::parse(read_file(out));
    EXPECT_EQ(j["prediction_kind"], "depth");
    EXPECT_NEAR(j["masks"]["all"]["avgerr"].get<double>(), 0.0, 1e-5);  // float round trip
    EXPECT_NEAR(j["masks"]["all"]["invalid"].get<double>(), 100.0 / 7, 1e-9);
    EXPECT_EQ(j["options"]["clip_disparity_px"], 32);  // calib.txt's ndisp
    expect_bad_input("score --pred-kind depth --pred " + quoted(f.dir / "depth.pfm") + " --gt " +
                         quoted(f.gt) + " --json " + quoted(f.dir / "x.json"),
                     "converting depth to disparity needs a focal length and baseline",
                     f.dir.path());
}

// A rendered ToF frame, estimated by `depthsim estimate tof` and scored against its own
// ground truth: the scores must agree with the estimator's independent error statistics
// (tools/estimate_command.cpp, error_vs_ground_truth) over the same valid pixels.
TEST(ScoreCli, AgreesWithTheToFEstimatorsOwnStatistics) {
    ScratchDir dir;
    const fs::path scene = dir.write("scene.json", tof_wall_and_ball_scene(2));
    ASSERT_EQ(run_depthsim("render " + quoted(scene) + " --out " + quoted(dir / "out")).exit_code,
              0);
    const fs::path frame = dir / "out/tof/000000.exr", est = dir / "est/depth.exr";
    const CommandResult e =
        run_depthsim("estimate tof --input " + quoted(frame) + " --out " + quoted(est));
    ASSERT_EQ(e.exit_code, 0) << e.err;
    const CommandResult r =
        run_depthsim("score --kind range --mask mpi --pred " + quoted(est) + " --gt " +
                     quoted(frame) + " --json " + quoted(dir / "s.json"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json own = json::parse(read_file(dir / "est/depth.json"))["error_vs_ground_truth"];
    const json j = json::parse(read_file(dir / "s.json"));
    const json& all = j["masks"]["all"];
    EXPECT_EQ(all["valid_pixels"], own["scored_pixels"]);
    // Both are double sums of the same float errors in different orders: 1e-9 m.
    EXPECT_NEAR(all["mae_m"].get<double>(), own["mean_abs_error_m"].get<double>(), 1e-9);
    EXPECT_NEAR(all["rmse_m"].get<double>(), own["rmse_m"].get<double>(), 1e-9);
    EXPECT_NEAR(all["bias_m"].get<double>(), own["bias_m"].get<double>(), 1e-9);
    // The estimate's sidecar gives the ambiguity range c / (2 gcd f) = 18.737 m (16 MHz).
    EXPECT_NEAR(j["tof"]["ambiguity_range_m"].get<double>(), 299792458.0 / (2 * 8e6), 1e-6);
    EXPECT_EQ(j["prediction_kind"], "range");
    EXPECT_GT(j["masks"]["mpi"]["pixels"].get<int>(), 0);  // two bounces: some multipath
    EXPECT_TRUE(j["tof"]["multipath_bias_m"].is_number());
}

TEST(ScoreCli, BadFilesAreOneLineAndWriteNothing) {
    Files f;
    const std::string base = " --gt " + quoted(f.gt) + " --json " + quoted(f.dir / "x.json");
    sim::write_pfm(f.dir / "small.pfm", 3, 2, 1, std::vector<float>(6, 1.0f));
    expect_bad_input(
        "score --pred " + quoted(f.dir / "small.pfm") + base,
        (f.dir / "small.pfm").string() + ": prediction is 3 x 2, expected the ground truth's 4 x 2",
        f.dir.path());
    expect_bad_input("score --pred " + quoted(f.dir / "missing.pfm") + base,
                     (f.dir / "missing.pfm").string() + ": cannot read PFM: No such file",
                     f.dir.path());
    f.dir.write("junk.png", "not a png");
    expect_bad_input("score --pred " + quoted(f.dir / "junk.png") + base,
                     (f.dir / "junk.png").string() + ": cannot read image", f.dir.path());
    sim::Frame frame(4, 2);
    frame.add_float("Z", "m", "");
    sim::write_exr(frame, f.dir / "frame.exr");
    expect_bad_input("score --pred " + quoted(f.dir / "frame.exr") + ":range" + base,
                     (f.dir / "frame.exr").string() + ": no channel range; the file has: Z",
                     f.dir.path());
}

TEST(ScoreCli, BadMasksAndOptionsAreOneLineAndWriteNothing) {
    Files f;
    const std::string base = " --gt " + quoted(f.gt) + " --json " + quoted(f.dir / "x.json");
    sim::write_png(f.dir / "m3.png", 3, 2, 1, std::vector<std::uint8_t>(6, 255));
    expect_bad_input(
        "score --pred " + quoted(f.pred) + " --mask " + quoted(f.dir / "m3.png") + base,
        (f.dir / "m3.png").string() + ": mask is 3 x 2, expected the ground truth's 4 x 2",
        f.dir.path());
    expect_bad_input("score --pred " + quoted(f.pred) + " --mask nonocc" + base,
                     "--mask nonocc: needs channel mask.nonocc, but the ground truth",
                     f.dir.path());
    expect_bad_input("score --pred " + quoted(f.pred) + " --kind volume" + base, "--kind",
                     f.dir.path());
    expect_bad_input("score --pred " + quoted(f.pred) + " --bin-edges 3,2" + base,
                     "--bin-edges: must increase, got 2 after 3", f.dir.path());
}

// --report DIR writes one self-contained report.html with the other outputs: the prediction,
// ground truth and error pictures as PNG data URIs (plus the input image: the GT frame's own
// R, G, B, or --image), the metrics of the same run, and nothing fetched from elsewhere.
TEST(ScoreCli, ReportIsWrittenWithTheScores) {
    Files f;
    const fs::path report = f.dir / "report";
    const CommandResult r = run_depthsim("score --pred " + quoted(f.pred) + " --gt " +
                                         quoted(f.gt) + " --mask " + quoted(f.mask) + " --report " +
                                         quoted(report) + " --json " + quoted(f.dir / "s.json"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::string html = read_file(report / "report.html");
    const auto count = [&](const std::string& what) {
        std::size_t n = 0;
        for (std::size_t at = html.find(what); at != std::string::npos;
             at = html.find(what, at + 1))
            ++n;
        return n;
    };
    // Prediction, ground truth, signed error; no input image without one.
    EXPECT_EQ(count("src=\"data:image/png;base64,"), 3u);
    // No address but the SVG namespace (a name, never fetched).
    EXPECT_EQ(count("http://") + count("https://"), count("http://www.w3.org/2000/svg"));
    // avgerr over the 6 pixels with an estimate: (0.4 + 1.5 + 3) / 6, as in the JSON.
    const json j = json::parse(read_file(f.dir / "s.json"));
    EXPECT_NEAR(j["masks"]["all"]["avgerr"].get<double>(), 4.9 / 6, 1e-6);
    EXPECT_THAT(html, HasSubstr("0.81667"));

    // An input image: --image (same size as the ground truth), shown with its source.
    sim::write_png(f.dir / "im0.png", 4, 2, 3, std::vector<std::uint8_t>(24, 128));
    const fs::path report2 = f.dir / "report2";
    ASSERT_EQ(run_depthsim("score --no-store --pred " + quoted(f.pred) + " --gt " + quoted(f.gt) +
                           " --report " + quoted(report2) + " --image " + quoted(f.dir / "im0.png"))
                  .exit_code,
              0);
    const std::string html2 = read_file(report2 / "report.html");
    EXPECT_THAT(html2, HasSubstr("im0.png"));
    std::size_t images = 0;
    for (std::size_t at = html2.find("src=\"data:image/png"); at != std::string::npos;
         at = html2.find("src=\"data:image/png", at + 1)) {
        ++images;
    }
    EXPECT_EQ(images, 4u);

    // Bad input: --image without --report, or of another size: one line, nothing written.
    sim::write_png(f.dir / "small.png", 3, 2, 1, std::vector<std::uint8_t>(6, 9));
    expect_bad_input("score --no-store --pred " + quoted(f.pred) + " --gt " + quoted(f.gt) +
                         " --image " + quoted(f.dir / "im0.png"),
                     "--image: only used with --report DIR", f.dir.path());
    expect_bad_input(
        "score --no-store --pred " + quoted(f.pred) + " --gt " + quoted(f.gt) + " --report " +
            quoted(f.dir / "report3") + " --image " + quoted(f.dir / "small.png"),
        (f.dir / "small.png").string() + ": --image is 3 x 2, expected the ground truth's 4 x 2",
        f.dir.path());
}

// Real-world file forms (tests/data/real_world/, synthetic values): a ground truth in
// Middlebury 2006's layout (value = 3 x disparity) stored as 8-bit RGB with three equal
// channels, its mask as RGB, scored against the same disparity as a big-endian PFM; KITTI
// 16-bit PNGs at their /256 convention; a colour image refused.
std::string real_world(const std::string& name) {
    return quoted(fs::path(DEPTHSIM_TEST_DATA_DIR) / "real_world" / name);
}

TEST(ScoreCli, MiddleburyLayoutGroundTruthStoredAsRgb) {
    ScratchDir dir;
    const fs::path out = dir / "score.json";
    const CommandResult r = run_depthsim("score --no-store --kind disparity --pred " +
                                         real_world("mb_layout_disparity_be.pfm") + " --gt " +
                                         real_world("mb_layout_rgb.png") + " --gt-scale 3 --mask " +
                                         real_world("mask_rgb.png") + " --json " + quoted(out));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json j = json::parse(read_file(out));
    // 16 x 12 pixels, 12 unknown (x = 8, 9, y < 6); the prediction is the ground truth's value / 3 exactly.
    EXPECT_EQ(j["masks"]["all"]["pixels"], 180);
    EXPECT_EQ(j["masks"]["mask_rgb"]["pixels"], 180);
    EXPECT_EQ(j["masks"]["all"]["bad_0.5"], 0.0);
    EXPECT_EQ(j["masks"]["all"]["avgerr"], 0.0);
    EXPECT_EQ(j["scale"]["ground_truth"], 3.0);
    EXPECT_EQ(j["scale"]["prediction"], 1.0);
}

TEST(ScoreCli, KittiSixteenBitPngsAtTheirConvention) {
    ScratchDir dir;
    const fs::path out = dir / "score.json";
    const CommandResult r = run_depthsim(
        "score --no-store --kind disparity --pred " + real_world("kitti_disparity.png") + " --gt " +
        real_world("kitti_disparity.png") + " --json " + quoted(out));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json j = json::parse(read_file(out));
    EXPECT_EQ(j["masks"]["all"]["pixels"], 28);  // 8 x 4, 4 unknown (x == y)
    EXPECT_EQ(j["scale"]["ground_truth"], 256.0);
    EXPECT_EQ(j["scale"]["prediction"], 256.0);
    // The largest disparity is 10 + 7 + 3 / 4 = 17.75 px (the error-vs-distance bins' end).
    EXPECT_EQ(j["error_vs_distance"].back()["to_px"], 17.75);
}

TEST(ScoreCli, ColourGroundTruthIsRefusedWithThePixel) {
    ScratchDir dir;
    expect_bad_input("score --no-store --kind disparity --pred " +
                         real_world("mb_layout_disparity_le.pfm") + " --gt " +
                         real_world("refused_colour.png") + " --json " + quoted(dir / "x.json"),
                     "refused_colour.png: expected a grey image stored as RGB with R = G = B "
                     "at every pixel, found R 40, G 200, B 60 at pixel (0, 0)",
                     dir.path());
}

}  // namespace
}  // namespace depthsim::testing
