// Reading score maps and masks (PFM, EXR with :channel, 8/16-bit PNG with a scale, .npy) and
// converting between depth, disparity and range with a calibration (ours and Middlebury's
// calib.txt), including every refusal with its one-line message.

#include "estimators/scoring/npy_reader.h"
#include "estimators/scoring/score_calibration.h"
#include "estimators/scoring/score_map.h"
#include "estimators/scoring/score_masks.h"
#include "estimators/scoring/score_output.h"
#include "sim/error.h"
#include "sim/exr_io.h"
#include "sim/pfm_io.h"
#include "sim/png_io.h"
#include "tests/support/error_message.h"
#include "tests/support/test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

namespace depthsim::estimators::scoring {
namespace {

using depthsim::testing::ScratchDir;
using ::testing::HasSubstr;
constexpr float kInf = std::numeric_limits<float>::infinity();

// The message of the sim::Error `f` throws.
template <class F>
std::string message_of(F&& f) {
    return testing::message_of<sim::Error>(std::forward<F>(f));
}

// A .npy file: header dict padded so that the data starts at a multiple of 64 (NEP 1).
std::string npy_bytes(const std::string& dict, const std::string& data) {
    std::string header = dict;
    while ((10 + header.size() + 1) % 64 != 0) header += ' ';
    header += '\n';
    std::string out = "\x93NUMPY";
    out += '\x01';
    out += '\x00';
    out += static_cast<char>(header.size() & 0xff);
    out += static_cast<char>(header.size() >> 8);
    return out + header + data;
}

template <class T>
std::string raw(const std::vector<T>& v) {
    return std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}

TEST(ScoreMapRead, PfmIsTopRowFirstWithInfUnknown) {
    ScratchDir dir;
    const std::vector<float> v = {1, 2, 3, kInf, 5, 6};  // top row 1 2 3
    sim::write_pfm(dir / "d.pfm", 3, 2, 1, v);
    const ScoreMap m = read_score_map((dir / "d.pfm").string(), MapKind::kDisparity, 2.0);
    EXPECT_EQ(m.width, 3);
    EXPECT_EQ(m.height, 2);
    EXPECT_EQ(m.values, (std::vector<float>{0.5f, 1, 1.5f, kInf, 2.5f, 3}));
    EXPECT_TRUE(m.sidecar.is_null());
    dir.write("d.json", R"({"rig": {"focal_length_px": 100, "baseline_m": 0.1}})");
    EXPECT_EQ(read_score_map((dir / "d.pfm").string(), MapKind::kDisparity, 1.0)
                  .sidecar["rig"]["baseline_m"],
              0.1);
}

TEST(ScoreMapRead, Png16KeepsEveryLevelAndZeroIsUnknown) {
    ScratchDir dir;
    // KITTI: disparity * 256 in 16 bits; 65535 and 12345 must survive exactly.
    const std::vector<std::uint16_t> v = {0, 256, 12345, 65535};
    sim::write_png(dir / "k.png", 2, 2, 1, v);
    const ScoreMap m = read_score_map((dir / "k.png").string(), MapKind::kDisparity, 256.0);
    EXPECT_EQ(m.values[0], kInf);
    EXPECT_EQ(m.values[1], 1.0f);
    EXPECT_EQ(m.values[2], static_cast<float>(12345 / 256.0));
    EXPECT_EQ(m.values[3], static_cast<float>(65535 / 256.0));
}

TEST(ScoreMapRead, Png8WithMiddleburyV2Scale) {
    ScratchDir dir;
    const std::vector<std::uint8_t> v = {0, 4, 255};
    sim::write_png(dir / "m.png", 3, 1, 1, v);
    const ScoreMap m = read_score_map((dir / "m.png").string(), MapKind::kDisparity, 4.0);
    EXPECT_EQ(m.values, (std::vector<float>{kInf, 1.0f, 63.75f}));
    // Grey stored as RGB with three equal channels is read as grey; unequal ones are refused.
    const std::vector<std::uint8_t> rgb = {0, 0, 0, 4, 4, 4, 255, 255, 255};
    sim::write_png(dir / "rgb.png", 3, 1, 3, rgb);
    EXPECT_EQ(read_score_map((dir / "rgb.png").string(), MapKind::kDisparity, 4.0).values,
              (std::vector<float>{kInf, 1.0f, 63.75f}));
    const std::vector<std::uint8_t> colour = {0, 0, 0, 4, 5, 4, 255, 255, 255};
    sim::write_png(dir / "colour.png", 3, 1, 3, colour);
    EXPECT_EQ(
        message_of([&] { read_score_map((dir / "colour.png").string(), MapKind::kDepth, 1.0); }),
        (dir / "colour.png").string() +
            ": expected a grey image stored as RGB with R = G = B at every pixel, found R 4, G "
            "5, B 4 at pixel (1, 0) (x, y from the top left)");
}

TEST(ScoreMapRead, ExrDefaultAndNamedChannels) {
    ScratchDir dir;
    sim::Frame f(2, 1);
    auto z = f.add_float("Z", "m", "depth");
    z[0] = 1.5f;
    z[1] = 2.5f;
    auto r = f.add_float("range", "m", "range");
    r[0] = 7.0f;
    f.metadata()["width"] = 2;
    sim::write_exr(f, dir / "f.exr");
    const std::string file = (dir / "f.exr").string();
    ScoreMap m = read_score_map(file, MapKind::kDepth, 1.0);  // "depth" absent: "Z"
    EXPECT_EQ(m.channel, "Z");
    EXPECT_EQ(m.values, (std::vector<float>{1.5f, 2.5f}));
    EXPECT_EQ(m.sidecar["width"], 2);  // from the EXR header (no f.json)
    ASSERT_NE(m.frame, nullptr);
    m = read_score_map(file + ":range", MapKind::kDepth, 1.0);
    EXPECT_EQ(m.values[0], 7.0f);
    EXPECT_EQ(message_of([&] { read_score_map(file, MapKind::kDisparity, 1.0); }),
              file +
                  ": no channel disparity (the default for disparity; name one as "
                  "FILE.exr:CHANNEL); the file has: Z, range");
    EXPECT_EQ(message_of([&] { read_score_map(file + ":nope", MapKind::kDepth, 1.0); }),
              file + ": no channel nope; the file has: Z, range");
}

TEST(ScoreMapRead, ExrLayerNamesThatAreNotDepth) {
    ScratchDir dir;
    sim::Frame f(1, 1);
    f.add_float("P.Z", "m", "")[0] = 5.0f;  // a position and a normal end in Z but are not depth
    f.add_float("ViewLayer.Normal.Z", "", "")[0] = 0.5f;
    sim::write_exr(f, dir / "points.exr");
    const std::string points = (dir / "points.exr").string();
    EXPECT_EQ(message_of([&] { read_score_map(points, MapKind::kDepth); }),
              points +
                  ": no channel depth or Z (the default for depth; name one as "
                  "FILE.exr:CHANNEL); the file has: P.Z, ViewLayer.Normal.Z");
    f.add_float("ViewLayer.Depth.Z", "m", "")[0] = 2.0f;
    f.add_float("left.DISP", "px", "")[0] = 7.0f;
    f.add_float("tof.Range", "m", "")[0] = 3.0f;
    sim::write_exr(f, dir / "layers.exr");
    const std::string layers = (dir / "layers.exr").string();
    EXPECT_EQ(read_score_map(layers, MapKind::kDepth).channel, "ViewLayer.Depth.Z");
    EXPECT_EQ(read_score_map(layers, MapKind::kDisparity).values[0], 7.0f);
    EXPECT_EQ(read_score_map(layers, MapKind::kRange).channel, "tof.Range");
}

TEST(ScoreMapRead, UnreadableAndUnknownFiles) {
    ScratchDir dir;
    EXPECT_THAT(
        message_of([&] { read_score_map((dir / "none.pfm").string(), MapKind::kDepth, 1.0); }),
        HasSubstr("none.pfm: cannot read PFM: No such file or directory"));
    dir.write("bad.pfm", "P5\n1 1\n-1\nxxxx");
    EXPECT_THAT(
        message_of([&] { read_score_map((dir / "bad.pfm").string(), MapKind::kDepth, 1.0); }),
        HasSubstr("bad.pfm: cannot read PFM: header must start with 'Pf' or 'PF'"));
    EXPECT_EQ(message_of([&] { read_score_map("x.tiff", MapKind::kDepth, 1.0); }),
              "x.tiff: expected a .pfm, .exr[:channel], .png or .npy file");
}

TEST(NpyRead, FloatAndIntegerArrays) {
    ScratchDir dir;
    dir.write("f4.npy", npy_bytes("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }",
                                  raw(std::vector<float>{1, 2, 3, 4, 5, 6})));
    NpyArray a = read_npy(dir / "f4.npy");
    EXPECT_EQ(a.width, 3);
    EXPECT_EQ(a.height, 2);
    EXPECT_EQ(a.values, (std::vector<float>{1, 2, 3, 4, 5, 6}));
    EXPECT_FALSE(a.integer);
    dir.write("f8.npy", npy_bytes("{'descr': '<f8', 'fortran_order': False, 'shape': (1, 2, 1), }",
                                  raw(std::vector<double>{0.25, -1e300})));
    a = read_npy(dir / "f8.npy");
    EXPECT_EQ(a.width, 2);
    EXPECT_EQ(a.values[0], 0.25f);
    EXPECT_EQ(a.values[1], -kInf);  // rounded to float32
    dir.write("u2.npy", npy_bytes("{'descr': '<u2', 'fortran_order': False, 'shape': (1, 2), }",
                                  raw(std::vector<std::uint16_t>{0, 65535})));
    const ScoreMap m = read_score_map((dir / "u2.npy").string(), MapKind::kDisparity, 256.0);
    EXPECT_EQ(m.values, (std::vector<float>{kInf, static_cast<float>(65535 / 256.0)}));
    dir.write("u1.npy", npy_bytes("{'descr': '|u1', 'fortran_order': False, 'shape': (1, 1), }",
                                  std::string(1, '\x07')));
    EXPECT_EQ(read_npy(dir / "u1.npy").values[0], 7.0f);
}

TEST(NpyRead, RefusesWhatItDoesNotSupport) {
    ScratchDir dir;
    const std::string data = raw(std::vector<float>{1, 2});
    dir.write("c8.npy",
              npy_bytes("{'descr': '<c8', 'fortran_order': False, 'shape': (1, 1), }", data));
    EXPECT_EQ(message_of([&] { read_npy(dir / "c8.npy"); }),
              (dir / "c8.npy").string() +
                  ": 'descr': expected a numeric dtype: '<f2', '<f4', '<f8', '|u1', '<u2', "
                  "'<u4', '<u8', '|i1', '<i2', '<i4', '<i8' or '|b1', little- ('<') or "
                  "big-endian ('>'), got '<c8' (complex numbers)");
    dir.write("fo.npy", npy_bytes("{'descr': '<f4', 'fortran_order': 1, 'shape': (1, 2), }", data));
    EXPECT_EQ(message_of([&] { read_npy(dir / "fo.npy"); }),
              (dir / "fo.npy").string() + ": 'fortran_order': expected True or False, got 1");
    dir.write("3d.npy",
              npy_bytes("{'descr': '<f4', 'fortran_order': False, 'shape': (1, 1, 2), }", data));
    EXPECT_EQ(message_of([&] { read_npy(dir / "3d.npy"); }),
              (dir / "3d.npy").string() +
                  ": 'shape': expected (H, W) or (H, W, 1) with H, W >= 1, got (1, 1, 2)");
    dir.write("short.npy",
              npy_bytes("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 2), }", data));
    EXPECT_THAT(message_of([&] { read_npy(dir / "short.npy"); }),
                HasSubstr("short.npy: cannot read NPY: a (2, 2) array of 4-byte samples needs 16 "
                          "bytes of data, found 8"));
    dir.write("not.npy", "hello world");
    EXPECT_THAT(message_of([&] { read_npy(dir / "not.npy"); }),
                HasSubstr("not.npy: cannot read NPY: not a .npy file"));
}

TEST(ScoreMaskRead, MiddleburyRuleAndBinaryMasks) {
    ScratchDir dir;
    // mask0nocc.png: 255 in, 128 occluded (out), 0 unknown (out), as evaldisp evaluates.
    sim::write_png(dir / "mask0nocc.png", 3, 1, 1, std::vector<std::uint8_t>{255, 128, 0});
    ScoreMask m = read_mask_file((dir / "mask0nocc.png").string(), 3, 1);
    EXPECT_EQ(m.name, "mask0nocc");
    EXPECT_EQ(m.include, (std::vector<std::uint8_t>{1, 0, 0}));
    sim::write_png(dir / "b.png", 3, 1, 1, std::vector<std::uint8_t>{1, 0, 1});
    EXPECT_EQ(read_mask_file((dir / "b.png").string(), 3, 1).include,
              (std::vector<std::uint8_t>{1, 0, 1}));
    EXPECT_EQ(message_of([&] { read_mask_file((dir / "b.png").string(), 4, 1); }),
              (dir / "b.png").string() + ": mask is 3 x 1, expected the ground truth's 4 x 1");
}

TEST(ScoreMaskMake, FromGroundTruthChannels) {
    auto frame = std::make_shared<sim::Frame>(3, 1);
    auto nonocc = frame->add_float("mask.nonocc", "", "");
    nonocc[1] = 1.0f;
    auto fraction = frame->add_float("tof.direct_fraction", "", "");
    fraction[0] = 0.5f;
    fraction[1] = 0.95f;
    fraction[2] = std::nanf("");
    ScoreMap gt;
    gt.width = 3;
    gt.height = 1;
    gt.values = {1, 1, 1};
    gt.source = "gt.exr";
    gt.frame = frame;
    ScoreMap pred = gt;
    auto pf = std::make_shared<sim::Frame>(3, 1);
    auto reason = pf->add_uint("invalid_reason", "", "");
    reason[0] = 2;
    reason[2] = 3;
    pred.frame = pf;
    EXPECT_EQ(make_mask("nonocc", gt, pred, {}).include, (std::vector<std::uint8_t>{0, 1, 0}));
    EXPECT_EQ(make_mask("mpi", gt, pred, {}).include, (std::vector<std::uint8_t>{1, 0, 0}));
    EXPECT_EQ(make_mask("mpi", gt, pred, {0.99}).include, (std::vector<std::uint8_t>{1, 1, 0}));
    EXPECT_EQ(make_mask("saturated", gt, pred, {}).include, (std::vector<std::uint8_t>{1, 0, 1}));
    EXPECT_EQ(make_mask("low_signal", gt, pred, {}).include, (std::vector<std::uint8_t>{0, 0, 1}));
    EXPECT_EQ(message_of([&] { make_mask("disc", gt, pred, {}); }),
              "--mask disc: needs channel mask.disc in the ground truth gt.exr; it has: "
              "mask.nonocc, tof.direct_fraction");
}

TEST(ScoreCalibrationRead, MiddleburyCalibTxt) {
    ScratchDir dir;
    dir.write("calib.txt",
              "cam0=[1000 0 10; 0 1000 8; 0 0 1]\ncam1=[1000 0 30; 0 1000 8; 0 0 1]\ndoffs=20\n"
              "baseline=100\nwidth=4\nheight=2\nndisp=64\nisint=0\n");
    const ScoreCalibration c = read_middlebury_calib(dir / "calib.txt");
    EXPECT_EQ(c.focal_px, 1000);
    EXPECT_EQ(c.baseline_m, 0.1);  // 100 mm
    EXPECT_EQ(c.doffs_px, 20);
    EXPECT_EQ(c.ndisp, 64);
    EXPECT_EQ(c.intrinsics.cy, 8);
    dir.write("broken.txt", "cam0=[1000 0 10; 0 1000 8]\ndoffs=0\nbaseline=1\nwidth=4\nheight=2\n");
    EXPECT_EQ(
        message_of([&] { read_middlebury_calib(dir / "broken.txt"); }),
        (dir / "broken.txt").string() +
            ": cam0: expected [f 0 cx; 0 f cy; 0 0 1] with f > 0, got '[1000 0 10; 0 1000 8]'");
    dir.write("nob.txt", "cam0=[1000 0 10; 0 1000 8; 0 0 1]\ndoffs=0\nwidth=4\nheight=2\n");
    EXPECT_EQ(message_of([&] { read_middlebury_calib(dir / "nob.txt"); }),
              (dir / "nob.txt").string() + ": baseline: missing (expected KEY=VALUE)");
}

TEST(ScoreConversion, DisparityDepthRoundTripWithCalibTxt) {
    // Middlebury: Z = baseline f / (d + doffs): d = 80, doffs 20, f 1000, b 0.1 m -> Z = 1 m.
    ScoreCalibration c;
    c.has_stereo = true;
    c.focal_px = 1000;
    c.baseline_m = 0.1;
    c.doffs_px = 20;
    ScoreMap m;
    m.width = 4;
    m.height = 1;
    m.values = {80, 180, kInf, -30};
    convert_map(m, MapKind::kDisparity, MapKind::kDepth, c, "m");
    EXPECT_NEAR(m.values[0], 1.0, 1e-7);
    EXPECT_NEAR(m.values[1], 0.5, 1e-7);
    EXPECT_EQ(m.values[2], kInf);  // unknown stays unknown
    EXPECT_EQ(m.values[3], kInf);  // d + doffs <= 0: at infinity
    convert_map(m, MapKind::kDepth, MapKind::kDisparity, c, "m");
    EXPECT_NEAR(m.values[0], 80.0, 1e-4);  // float rounding of 100 / Z at 80 px: ~1e-5 px
    EXPECT_NEAR(m.values[1], 180.0, 1e-4);
    EXPECT_EQ(m.values[2], kInf);
}

TEST(ScoreConversion, OurSidecarRoundTripAndRange) {
    // A stereo frame's sidecar: disparity = f b / Z exactly (no doffs).
    const nlohmann::json sidecar = {
        {"width", 3},
        {"height", 3},
        {"intrinsics", {{"fx", 100}, {"fy", 100}, {"cx", 1}, {"cy", 1}}},
        {"rig", {{"focal_length_px", 100}, {"baseline_m", 0.2}, {"doffs_px", 5}}}};
    const auto c = calibration_from_sidecar(sidecar, "f.json", 3, 3);
    ASSERT_TRUE(c.has_value());
    EXPECT_TRUE(c->has_stereo && c->has_camera);
    EXPECT_EQ(c->doffs_px, 0.0);
    ScoreMap m;
    m.width = 3;
    m.height = 3;
    m.values.assign(9, 2.0f);  // depth 2 m everywhere
    ScoreMap d = m;
    convert_map(d, MapKind::kDepth, MapKind::kDisparity, *c, "m");
    EXPECT_NEAR(d.values[4], 10.0, 1e-6);  // 100 * 0.2 / 2
    convert_map(d, MapKind::kDisparity, MapKind::kDepth, *c, "m");
    EXPECT_NEAR(d.values[0], 2.0, 1e-6);
    ScoreMap r = m;
    convert_map(r, MapKind::kDepth, MapKind::kRange, *c, "m");
    // Pixel (0, 0): ray (-1, -1, 100) / |.|, range = 2 |(-0.01, -0.01, 1)| = 2 sqrt(1.0002).
    EXPECT_NEAR(r.values[0], 2.0 * std::sqrt(1.0002), 1e-6);
    EXPECT_NEAR(r.values[4], 2.0, 1e-6);  // the principal point
    convert_map(r, MapKind::kRange, MapKind::kDepth, *c, "m");
    EXPECT_NEAR(r.values[0], 2.0, 1e-6);
    // An estimate's sidecar keeps the frame's calibration under input.left.
    const nlohmann::json estimate = {{"input", {{"left", sidecar}}}};
    EXPECT_TRUE(calibration_from_sidecar(estimate, "d.json", 3, 3).has_value());
    EXPECT_FALSE(calibration_from_sidecar(nlohmann::json::object(), "x.json", 3, 3).has_value());
}

TEST(ScoreConversion, RefusesWithoutTheNeededCalibration) {
    ScoreMap m;
    m.width = 1;
    m.height = 1;
    m.values = {1.0f};
    ScoreCalibration none;
    EXPECT_EQ(message_of([&] {
                  convert_map(m, MapKind::kDisparity, MapKind::kDepth, none, "--pred p.pfm");
              }),
              "--pred p.pfm: converting disparity to depth needs a focal length and "
              "baseline (give --calib calib.txt or a sidecar with rig.focal_length_px and "
              "rig.baseline_m)");
}

TEST(ScoreStore, StoredScorePathAndDescription) {
    ScratchDir dir;
    EXPECT_EQ(stored_score_path("a/b/d.pfm"), std::filesystem::path("a/b/d.score.json"));
    EXPECT_EQ(describe_stored_scores(dir / "d.pfm"), "");
    dir.write("d.json", R"({"error_vs_ground_truth": {"bad_1": 3.5}})");
    EXPECT_THAT(describe_stored_scores(dir / "d.pfm"), HasSubstr("error_vs_ground_truth in"));
    EXPECT_THAT(describe_stored_scores(dir / "d.pfm"), HasSubstr("\"bad_1\": 3.5"));
}

}  // namespace
}  // namespace depthsim::estimators::scoring
