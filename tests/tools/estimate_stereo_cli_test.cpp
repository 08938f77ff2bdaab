// `depthsim estimate stereo` as a user runs it: on an 8-bit grey PNG pair (Middlebury-style
// im0/im1) and a 16-bit RGB pair, into PFM (read back with our reader) and EXR; on depthsim
// frame EXRs (channel raw, adc_max_dn, ground-truth disparity and mask.nonocc) with the
// error statistics printed and stored; identical bytes with 1 and 2 threads; and every
// bad-input case (exit status 2, one line, no output files).

#include "sim/exr_io.h"
#include "sim/frame.h"
#include "sim/pfm_io.h"
#include "sim/png_io.h"
#include "sim/simd.h"
#include "tests/support/stereo_pairs.h"
#include "tests/support/test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <stdlib.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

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

// Built by appending: GCC 12 gives a false -Wrestrict for `"literal" + std::string`.
std::string cat(std::string a, const std::string& b) {
    a += b;
    return a;
}

std::vector<fs::path> files_in(const fs::path& dir) {
    std::vector<fs::path> out;
    for (const auto& e : fs::recursive_directory_iterator(dir)) {
        if (e.is_regular_file()) out.push_back(fs::relative(e.path(), dir));
    }
    std::sort(out.begin(), out.end());
    return out;
}

PairSpec spec() {
    PairSpec s;
    s.width = 120;
    s.height = 90;
    s.background = 5.0;
    s.foreground = 13.0;
    s.box = {50, 25, 90, 70};
    return s;
}

void write_grey8(const fs::path& path, const estimators::stereo::GreyImage& image) {
    std::vector<std::uint8_t> px(image.pixels.size());
    for (std::size_t i = 0; i < px.size(); ++i)
        px[i] = static_cast<std::uint8_t>(std::lround(image.pixels[i]));
    sim::write_png(path, image.width, image.height, 1, px);
}

void write_rgb16(const fs::path& path, const estimators::stereo::GreyImage& image) {
    // Grey in all three channels: the luma is the grey value again.
    std::vector<std::uint16_t> px(3 * image.pixels.size());
    for (std::size_t i = 0; i < image.pixels.size(); ++i) {
        const auto v = static_cast<std::uint16_t>(std::lround(image.pixels[i] * 257.0));
        px[3 * i] = px[3 * i + 1] = px[3 * i + 2] = v;
    }
    sim::write_png(path, image.width, image.height, 3, px);
}

// A depthsim stereo view frame: raw DN (12-bit ADC), plus ground truth on the left view.
void write_frame(const fs::path& path, const estimators::stereo::GreyImage& image,
                 const StereoPair* truth, bool with_adc_max = true) {
    sim::Frame frame(image.width, image.height);
    auto raw = frame.add_uint("raw", "DN", "digital numbers");
    for (std::size_t i = 0; i < raw.size(); ++i)
        raw[i] = static_cast<std::uint32_t>(std::lround(image.pixels[i] * 16.0));
    if (truth != nullptr) {
        auto d = frame.add_float("disparity", "px", "ground truth");
        std::copy(truth->truth.begin(), truth->truth.end(), d.begin());
        auto m = frame.add_float("mask.nonocc", "", "visible in both");
        std::copy(truth->nonocc.begin(), truth->nonocc.end(), m.begin());
    }
    json meta = {{"sensor_type", "stereo"},
                 {"width", image.width},
                 {"height", image.height},
                 {"rig", {{"view", truth ? "left" : "right"}, {"rectified", true}}}};
    if (with_adc_max) meta["adc_max_dn"] = 4095;
    frame.metadata() = meta;
    sim::write_exr(frame, path);
    fs::path sidecar = path;
    sidecar.replace_extension(".json");
    std::ofstream(sidecar) << meta.dump(2);
}

class EstimateStereoCli : public ::testing::Test {
  protected:
    void SetUp() override {
        pair = make_pair(spec());
        pair.left = quantise8(pair.left);
        pair.right = quantise8(pair.right);
        write_grey8(in / "im0.png", pair.left);
        write_grey8(in / "im1.png", pair.right);
    }
    ScratchDir in, out;
    StereoPair pair;
};

TEST_F(EstimateStereoCli, PngPairToPfm) {
    const fs::path d = out / "d.pfm";
    const CommandResult r =
        run_depthsim("estimate stereo --left " + quoted(in / "im0.png") + " --right " +
                     quoted(in / "im1.png") + " --max-disp 24 --out " + quoted(d));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_THAT(r.out, StartsWith("depthsim: sgm disparity of "));
    EXPECT_EQ(files_in(out.path()),
              (std::vector<fs::path>{"d.json", "d.pfm", "d_preview.png"}));  // no temporaries
    const sim::ImageF pfm = sim::read_pfm(d);
    ASSERT_EQ(pfm.width, 120);
    ASSERT_EQ(pfm.height, 90);
    // Our PFM reader returns the top row first: compare with the truth directly. 1 px on 97%
    // of the non-occluded interior (the box's edges are the errors).
    EXPECT_GT(fraction_within(pfm.pixels, pair, 1.0, 5), 0.97);
    // The occluded strip left of the box is unknown (+inf) without --fill.
    EXPECT_TRUE(std::isinf(pfm.pixels[45 * 120 + 45]));
    const json meta = json::parse(read_file(out / "d.json"));
    EXPECT_EQ(meta["estimate_type"], "stereo_disparity");
    EXPECT_EQ(meta["parameters"]["cost"], "census");
    EXPECT_EQ(meta["parameters"]["max_disp"], 24);
    EXPECT_EQ(meta["parameters"]["paths"], 8);
    EXPECT_FALSE(meta.contains("error_vs_ground_truth"));  // a PNG pair has no ground truth
}

// The sidecar records the SIMD level the matcher ran with; DEPTHSIM_SIMD forces one, and
// every level gives the same bytes. A level this CPU cannot run, or no level at all, is
// refused in one line.
TEST_F(EstimateStereoCli, SidecarRecordsTheSimdLevelThatEveryLevelGivesTheSameBytes) {
    const std::string pair_args = "estimate sgm --left " + quoted(in / "im0.png") + " --right " +
                                  quoted(in / "im1.png") + " --max-disp 24 --out ";
    const CommandResult best = run_depthsim(pair_args + quoted(out / "best.pfm"));
    ASSERT_EQ(best.exit_code, 0) << best.err;
    const json meta = json::parse(read_file(out / "best.json"));
    EXPECT_EQ(meta.at("simd"), sim::to_string(sim::detected_simd_level()));
    for (const sim::SimdLevel level : sim::supported_simd_levels()) {
        const std::string name = sim::to_string(level);
        ::setenv("DEPTHSIM_SIMD", name.c_str(), 1);
        const CommandResult r = run_depthsim(pair_args + quoted(out / (name + ".pfm")));
        ::unsetenv("DEPTHSIM_SIMD");
        ASSERT_EQ(r.exit_code, 0) << name << ": " << r.err;
        EXPECT_EQ(json::parse(read_file(out / (name + ".json"))).at("simd"), name);
        EXPECT_EQ(read_file(out / (name + ".pfm")), read_file(out / "best.pfm")) << name;
    }
    ::setenv("DEPTHSIM_SIMD", "avx3", 1);
    expect_bad_input(pair_args + quoted(out / "bad.pfm"),
                     "DEPTHSIM_SIMD=avx3: not a SIMD level (scalar, avx2, avx512)", out.path());
    ::unsetenv("DEPTHSIM_SIMD");
}

// 5 paths in one pass with the fit on the aggregated costs (--refine-window 0).
TEST_F(EstimateStereoCli, FivePathSinglePass) {
    const fs::path d = out / "d.pfm";
    const CommandResult r = run_depthsim(
        "estimate stereo --left " + quoted(in / "im0.png") + " --right " + quoted(in / "im1.png") +
        " --max-disp 24 --paths 5 --refine-window 0 --out " + quoted(d));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const sim::ImageF pfm = sim::read_pfm(d);
    // As PngPairToPfm, a little looser: no support from below the pixel, and the fit on the
    // census costs locks towards whole pixels (within 0.5 px, so bad-1 is unaffected).
    EXPECT_GT(fraction_within(pfm.pixels, pair, 1.0, 5), 0.95);
    const json meta = json::parse(read_file(out / "d.json"));
    EXPECT_EQ(meta["parameters"]["paths"], 5);
    EXPECT_EQ(meta["parameters"]["refine_window_px"], 0);
}

TEST_F(EstimateStereoCli, SixteenBitRgbPairToExrWithFill) {
    write_rgb16(in / "l16.png", pair.left);
    write_rgb16(in / "r16.png", pair.right);
    const fs::path d = out / "d.exr";
    const CommandResult r = run_depthsim(
        "estimate stereo --method bm --cost census --fill --left " + quoted(in / "l16.png") +
        " --right " + quoted(in / "r16.png") + " --max-disp 24 --out " + quoted(d));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const sim::Frame f = sim::read_exr(d);
    ASSERT_NE(f.find("confidence"), nullptr);
    ASSERT_NE(f.find("valid"), nullptr);
    const auto disp = f.floats("disparity");
    EXPECT_TRUE(std::all_of(disp.begin(), disp.end(), [](float v) { return std::isfinite(v); }));
    EXPECT_GT(fraction_within(std::vector<float>(disp.begin(), disp.end()), pair, 1.0, 8), 0.95);
    EXPECT_EQ(f.uints("valid")[45 * 120 + 45], 0u);  // filled, not measured
    EXPECT_TRUE(fs::is_regular_file(out / "d_preview.png"));
}

TEST_F(EstimateStereoCli, FrameExrsAreScoredOnNonOccludedPixels) {
    write_frame(in / "left.exr", pair.left, &pair);
    write_frame(in / "right.exr", pair.right, nullptr);
    const fs::path d = out / "d.pfm";
    const CommandResult r =
        run_depthsim("estimate stereo --left " + quoted(in / "left.exr") + " --right " +
                     quoted(in / "right.exr") + " --max-disp 24 --out " + quoted(d));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_THAT(r.out, HasSubstr("vs ground-truth disparity on mask.nonocc: bad-0.5 "));
    const json meta = json::parse(read_file(out / "d.json"));
    const json& e = meta["error_vs_ground_truth"];
    std::size_t nonocc = 0;
    for (float m : pair.nonocc) nonocc += m > 0.5f;
    EXPECT_EQ(e["scored_pixels"], nonocc);
    // Recompute bad-1 from the PFM independently of the program.
    const sim::ImageF pfm = sim::read_pfm(d);
    std::size_t bad = 0;
    for (std::size_t i = 0; i < pfm.pixels.size(); ++i) {
        if (pair.nonocc[i] > 0.5f && !(std::abs(pfm.pixels[i] - pair.truth[i]) <= 1.0f)) ++bad;
    }
    EXPECT_NEAR(e["bad_1"].get<double>(), static_cast<double>(bad) / nonocc, 1e-12);
    EXPECT_LT(e["bad_1"].get<double>(), 0.05);
    EXPECT_EQ(meta["input"]["left"]["channel"], "raw");
    EXPECT_EQ(meta["input"]["left"]["adc_max_dn"], 4095);
}

TEST_F(EstimateStereoCli, SameBytesOnOneAndTwoThreads) {
    std::string bytes[2];
    for (int t = 1; t <= 2; ++t) {
        const fs::path d = out / cat(cat("t", std::to_string(t)), ".pfm");
        const CommandResult r =
            run_depthsim("estimate stereo --left " + quoted(in / "im0.png") + " --right " +
                         quoted(in / "im1.png") + " --max-disp 24 --fill --threads " +
                         std::to_string(t) + " --out " + quoted(d));
        ASSERT_EQ(r.exit_code, 0) << r.err;
        bytes[t - 1] = read_file(d);
    }
    EXPECT_EQ(bytes[0], bytes[1]);
}

struct BadCase {
    const char* name;
    std::string args;  // with {in} and {out} for the scratch folders
    std::string message;
};

// Every bad input: exit status 2, one line "error: ...", nothing on stdout, no file written.
class EstimateStereoBadInput : public EstimateStereoCli,
                               public ::testing::WithParamInterface<BadCase> {};

std::string expand(std::string text, const fs::path& in, const fs::path& out) {
    for (const auto& [key, value] :
         {std::pair{std::string("{in}"), in}, std::pair{std::string("{out}"), out}}) {
        for (std::size_t at = text.find(key); at != std::string::npos; at = text.find(key)) {
            text.replace(at, key.size(), value.string());
        }
    }
    return text;
}

TEST_P(EstimateStereoBadInput, OneLineExitTwoNoOutput) {
    write_frame(in / "left.exr", pair.left, &pair);
    write_frame(in / "noadc.exr", pair.right, nullptr, false);
    const estimators::stereo::GreyImage small{60, 90, std::vector<float>(60 * 90, 100.0f)};
    write_grey8(in / "small.png", small);
    const std::vector<fs::path> before_in = files_in(in.path());
    const std::string args = expand(GetParam().args, in.path(), out.path());
    const CommandResult r = run_depthsim("estimate stereo " + args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_THAT(r.err, StartsWith("error: ")) << args;
    EXPECT_THAT(r.err, HasSubstr(GetParam().message)) << args;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_TRUE(files_in(out.path()).empty()) << args;
    EXPECT_EQ(files_in(in.path()), before_in) << args;
}

const std::string kPng = "--left '{in}/im0.png' --right '{in}/im1.png' ";
const std::string kOut = " --out '{out}/d.pfm'";

INSTANTIATE_TEST_SUITE_P(
    All, EstimateStereoBadInput,
    ::testing::Values(
        BadCase{"MissingFile",
                cat("--left '{in}/im0.png' --right '{in}/missing.png' --max-disp 24", kOut),
                "missing.png: cannot read image: no such file"},
        BadCase{"SizeMismatch",
                cat("--left '{in}/im0.png' --right '{in}/small.png' --max-disp 24", kOut),
                "is 60 x 90, the left view"},
        BadCase{"MaxDispZero", kPng + cat("--max-disp 0", kOut),
                "--max-disp: must be in [1, 120] (the image width), got 0"},
        BadCase{"MaxDispTooLarge", kPng + cat("--max-disp 500", kOut),
                "--max-disp: must be in [1, 120] (the image width), got 500"},
        BadCase{"UnknownMethod", kPng + cat("--max-disp 24 --method census", kOut), "--method"},
        BadCase{"EvenWindow", kPng + cat("--max-disp 24 --method bm --window 4", kOut),
                "--window: must be odd in [1, 101], got 4"},
        BadCase{"WindowForSgm", kPng + cat("--max-disp 24 --window 5", kOut),
                "--window: does not apply to method sgm"},
        BadCase{"CostOfOtherMethod", kPng + cat("--max-disp 24 --method asw --cost census", kOut),
                "--cost census: not a cost of method asw"},
        BadCase{"CensusTooLarge", kPng + cat("--max-disp 24 --census-window 9x9", kOut),
                "--census-window: must be WxH"},
        BadCase{"CensusMalformed", kPng + cat("--max-disp 24 --census-window 9", kOut),
                "--census-window: must be WxH (e.g. 9x7), got \"9\""},
        BadCase{"PenaltiesOutOfOrder", kPng + cat("--max-disp 24 --p1 20 --p2 10", kOut),
                "--p1/--p2: must satisfy 0 <= P1 <= P2"},
        BadCase{"PathsNotFiveOrEight", kPng + cat("--max-disp 24 --paths 4", kOut),
                "--paths: must be 8 or 5, got 4"},
        BadCase{"PathsForBm", kPng + cat("--max-disp 24 --method bm --paths 5", kOut),
                "--paths: does not apply to method bm"},
        BadCase{"RefineWindowEven", kPng + cat("--max-disp 24 --refine-window 4", kOut),
                "--refine-window: must be 0 or odd in [1, 101], got 4"},
        BadCase{"UnknownRefineCost", kPng + cat("--max-disp 24 --refine-cost census", kOut),
                "--refine-cost"},
        BadCase{"UnknownLrMode", kPng + cat("--max-disp 24 --lr-mode both", kOut), "--lr-mode"},
        BadCase{"ChannelOnPng", kPng + cat("--max-disp 24 --channel raw", kOut),
                "--channel raw: applies to EXR frames only"},
        BadCase{"OutputExtension", kPng + "--max-disp 24 --out '{out}/d.png'",
                "must be a file name ending in .exr or .pfm"},
        BadCase{
            "MissingChannel",
            cat("--left '{in}/left.exr' --right '{in}/left.exr' --max-disp 24 --channel NIR", kOut),
            "has no channel \"NIR\""},
        BadCase{"NoAdcMax",
                cat("--left '{in}/left.exr' --right '{in}/noadc.exr' --max-disp 24", kOut),
                "noadc.json: /adc_max_dn: must be a number > 0"},
        BadCase{
            "OverwritesInput",
            "--left '{in}/left.exr' --right '{in}/noadc.exr' --max-disp 24 --out '{in}/left.exr'",
            "would overwrite the input"}),
    [](const auto& test_info) { return std::string(test_info.param.name); });

}  // namespace
}  // namespace depthsim::testing
