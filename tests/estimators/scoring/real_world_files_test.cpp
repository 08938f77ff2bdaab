// The catalogue of real-world file forms in tests/data/real_world/ (its README says how each
// was made): every accepted form gives the values the sample holds (all synthetic and known
// analytically), every refused form gives its exact one-line reason.

#include "estimators/scoring/npy_reader.h"
#include "estimators/scoring/score_map.h"
#include "estimators/scoring/score_masks.h"
#include "sim/error.h"
#include "sim/png_io.h"
#include "tests/support/error_message.h"
#include "tests/support/test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

namespace depthsim::estimators::scoring {
namespace {

namespace fs = std::filesystem;
constexpr float kInf = std::numeric_limits<float>::infinity();

std::string sample(const std::string& name) {
    return (fs::path(DEPTHSIM_TEST_DATA_DIR) / "real_world" / name).string();
}

template <class F>
std::string message_of(F&& f) {
    return testing::message_of<sim::Error>(std::forward<F>(f));
}

// The synthetic samples in Middlebury 2006's layout (16 x 12, 8-bit grey, value = 3 x
// disparity, 0 = unknown; make_samples.py): the stored value at (x, y) is
// 90 + 3 x + y, plus 30 where x >= 10 (a step), and 0 in the strip x = 8, 9, y < 6.
constexpr int kMbWidth = 16;
constexpr int kMbHeight = 12;

int mb_layout_stored(int x, int y) {
    if ((x == 8 || x == 9) && y < 6) return 0;
    return 90 + 3 * x + y + (x >= 10 ? 30 : 0);
}

// The disparity those samples hold: stored / 3 as float32, +inf where unknown.
std::vector<float> mb_layout_disparity() {
    std::vector<float> d;
    for (int y = 0; y < kMbHeight; ++y) {
        for (int x = 0; x < kMbWidth; ++x) {
            const int v = mb_layout_stored(x, y);
            d.push_back(v == 0 ? kInf : static_cast<float>(v / 3.0));
        }
    }
    return d;
}

// The analytic 4 x 3 depth of the .npy, PFM and EXR samples: Z(x, y) = 1 + x / 4 + y / 2 m
// (every value exact in float16 and float32).
std::vector<float> analytic_depth() {
    std::vector<float> z;
    for (int y = 0; y < 3; ++y) {
        for (int x = 0; x < 4; ++x) z.push_back(1.0f + x / 4.0f + y / 2.0f);
    }
    return z;
}

TEST(RealWorldMiddleburyLayout, GreyFileHoldsTheSyntheticValues) {
    const ScoreMap m = read_score_map(sample("mb_layout_grey.png"), MapKind::kDisparity, 3.0);
    ASSERT_EQ(m.width, kMbWidth);
    ASSERT_EQ(m.height, kMbHeight);
    const std::vector<float>& d = m.values;
    EXPECT_EQ(d, mb_layout_disparity());
    EXPECT_EQ(d[0], 30.0f);                                     // (0, 0) stores 90
    EXPECT_EQ(d[11 * 16 + 15], static_cast<float>(176 / 3.0));  // (15, 11) stores 176
    EXPECT_EQ(std::count(d.begin(), d.end(), kInf), 12);        // 0 = unknown, 12 pixels
    EXPECT_EQ(d[8], kInf);                                      // (8, 0) stores 0
}

TEST(RealWorldMiddleburyLayout, RgbWithEqualChannelsReadsAsTheGreyFile) {
    const ScoreMap m = read_score_map(sample("mb_layout_rgb.png"), MapKind::kDisparity, 3.0);
    EXPECT_EQ(m.width, 16);
    EXPECT_EQ(m.height, 12);
    EXPECT_EQ(m.values, mb_layout_disparity());
}

TEST(RealWorldMiddleburyLayout, RgbaWithEqualChannelsAndOpaqueAlphaReadsAsGrey) {
    EXPECT_EQ(read_score_map(sample("mb_layout_rgba.png"), MapKind::kDisparity, 3.0).values,
              mb_layout_disparity());
}

TEST(RealWorldMiddleburyLayout, PfmOfEitherByteOrderAndPfWithEqualChannels) {
    for (const char* name : {"mb_layout_disparity_le.pfm", "mb_layout_disparity_be.pfm",
                             "mb_layout_disparity_rgb.pfm"}) {
        const ScoreMap m = read_score_map(sample(name), MapKind::kDisparity);
        EXPECT_EQ(m.values, mb_layout_disparity()) << name;  // value / 3 as float32, +inf
    }
}

TEST(RealWorldMiddleburyLayout, MasksStoredAsRgbOrGreyAlpha) {
    std::vector<std::uint8_t> known;
    for (int y = 0; y < kMbHeight; ++y) {
        for (int x = 0; x < kMbWidth; ++x) known.push_back(mb_layout_stored(x, y) == 0 ? 0 : 1);
    }
    for (const char* name : {"mask_rgb.png", "mask_grey_alpha.png"}) {
        const ScoreMask m = read_mask_file(sample(name), 16, 12);
        EXPECT_EQ(m.include, known) << name;  // 255 = in, 0 = out (the SDK's rule)
    }
}

TEST(RealWorldMiddleburyLayout, RefusesAColourImageNamingThePixel) {
    // R = 40 + 10 x, G = 200 - 12 y, B = 60 + 5 (x + y): pixel (0, 0) is (40, 200, 60).
    const std::string file = sample("refused_colour.png");
    EXPECT_EQ(message_of([&] { read_score_map(file, MapKind::kDisparity, 3.0); }),
              file +
                  ": expected a grey image stored as RGB with R = G = B at every pixel, found R "
                  "40, G 200, B 60 at pixel (0, 0) (x, y from the top left)");
    EXPECT_EQ(message_of([&] { read_mask_file(file, 16, 12); }),
              file +
                  ": expected a grey image stored as RGB with R = G = B at every pixel, found R "
                  "40, G 200, B 60 at pixel (0, 0) (x, y from the top left)");
}

TEST(RealWorldMiddleburyLayout, RefusesAlphaThatIsNotOpaque) {
    const std::string file = sample("refused_transparent_mask.png");
    EXPECT_EQ(message_of([&] { read_mask_file(file, 16, 12); }),
              file +
                  ": alpha (channel 2) must be opaque (255) at every pixel to read the image as "
                  "grey, found 0 at pixel (5, 3) (x, y from the top left); transparency has no "
                  "agreed meaning in a map (remove the alpha channel)");
}

TEST(RealWorldKitti, Disparity16BitDefaultsToValueOver256) {
    const ScoreMap m = read_score_map(sample("kitti_disparity.png"), MapKind::kDisparity);
    ASSERT_EQ(m.width, 8);
    ASSERT_EQ(m.height, 4);
    EXPECT_EQ(m.scale, 256.0);
    for (int y = 0; y < 4; ++y) {
        for (int x = 0; x < 8; ++x) {
            // 10 + x + y / 4 px, stored exactly as x 256; 0 (unknown) where x == y.
            const float expected = x == y ? kInf : 10.0f + x + y / 4.0f;
            EXPECT_EQ(m.values[y * 8 + x], expected) << x << ", " << y;
        }
    }
    // An explicit scale replaces the convention: 1 gives the stored values.
    EXPECT_EQ(read_score_map(sample("kitti_disparity.png"), MapKind::kDisparity, 1.0).values[1],
              11.0f * 256.0f);
}

TEST(RealWorldKitti, Depth16BitIsMetresTimes256) {
    const ScoreMap m = read_score_map(sample("kitti_depth.png"), MapKind::kDepth);
    for (int y = 0; y < 4; ++y) {
        for (int x = 0; x < 8; ++x) {
            const float expected = x == y ? kInf : 2.0f + x / 2.0f + y / 8.0f;  // m
            EXPECT_EQ(m.values[y * 8 + x], expected) << x << ", " << y;
        }
    }
}

TEST(RealWorldKitti, EightBitPngKeepsScaleOne) {
    // The 8-bit Middlebury-layout file is not KITTI: without a scale its values are as stored.
    const ScoreMap m = read_score_map(sample("mb_layout_grey.png"), MapKind::kDisparity);
    EXPECT_EQ(m.scale, 1.0);
    EXPECT_EQ(m.values[0], 90.0f);
    EXPECT_EQ(m.values[11 * 16 + 15], 176.0f);
}

TEST(RealWorldPng, RefusesAHeaderLargerThanTheFile) {
    const std::string file = sample("refused_huge_header.png");
    EXPECT_EQ(message_of([&] { read_score_map(file, MapKind::kDepth); }),
              file +
                  ": cannot read image: the PNG header claims 16000 x 16000 pixels (at least "
                  "32016000 bytes uncompressed), more than a 69-byte file can hold");
}

TEST(RealWorldNpy, FortranOrderBigEndianHalfAndInt64) {
    for (const char* name : {"depth_fortran.npy", "depth_big_endian_f4.npy",
                             "depth_big_endian_f8.npy", "depth_f2.npy"}) {
        const NpyArray a = read_npy(sample(name));
        EXPECT_EQ(a.width, 4) << name;
        EXPECT_EQ(a.height, 3) << name;
        EXPECT_EQ(a.values, analytic_depth()) << name;
        EXPECT_FALSE(a.integer) << name;
    }
    // int64 millimetres (NumPy's default integer type), scored in metres with scale 1000.
    EXPECT_EQ(read_score_map(sample("depth_mm_i8.npy"), MapKind::kDepth, 1000.0).values,
              analytic_depth());
}

TEST(RealWorldNpy, BoolMask) {
    const ScoreMask m = read_mask_file(sample("mask_bool.npy"), 4, 3);
    std::vector<std::uint8_t> expected;
    for (int y = 0; y < 3; ++y) {
        for (int x = 0; x < 4; ++x) expected.push_back((x + y) % 2 == 0 ? 1 : 0);
    }
    EXPECT_EQ(m.include, expected);
}

TEST(RealWorldNpy, RefusesObjectStructuredAndHugeArrays) {
    const std::string expected =
        ": 'descr': expected a numeric dtype: '<f2', '<f4', '<f8', '|u1', '<u2', '<u4', '<u8', "
        "'|i1', '<i2', '<i4', '<i8' or '|b1', little- ('<') or big-endian ('>'), got ";
    std::string file = sample("refused_object.npy");
    EXPECT_EQ(
        message_of([&] { read_npy(file); }),
        file + expected + "'|O' (Python objects; save a numeric array, e.g. a.astype(np.float32))");
    file = sample("refused_structured.npy");
    EXPECT_EQ(message_of([&] { read_npy(file); }),
              file + expected +
                  "[('depth', '<f4'), ('confidence', '<f4')] (a structured dtype with named "
                  "fields; save one field, e.g. a['depth'])");
    file = sample("refused_huge_shape.npy");
    EXPECT_EQ(message_of([&] { read_npy(file); }),
              file +
                  ": cannot read NPY: a (100000, 100000) array of 4-byte samples needs "
                  "40000000000 bytes of data, found 16");
}

TEST(RealWorldPfm, RefusesAHugeHeaderAndUnequalColour) {
    std::string file = sample("refused_huge_header.pfm");
    EXPECT_EQ(message_of([&] { read_score_map(file, MapKind::kDisparity); }),
              file +
                  ": cannot read PFM: a 100000x100000 Pf needs 40000000000 bytes of pixel data, "
                  "found 16");
    file = sample("refused_colour.pfm");
    EXPECT_EQ(message_of([&] { read_score_map(file, MapKind::kDisparity); }),
              file +
                  ": expected a grey image stored as RGB with R = G = B at every pixel, found R "
                  "1, G 1, B 2 at pixel (0, 0) (x, y from the top left)");
}

TEST(RealWorldExr, DepthChannelByNameLayerCaseOrTheOnlyGreyChannel) {
    const std::vector<std::pair<const char*, const char*>> cases = {
        {"exr_channel_Z.exr", "Z"},
        {"exr_channel_Depth.exr", "Depth"},
        {"exr_channel_depth_Z.exr", "depth.Z"},
        {"exr_blender_layers.exr", "ViewLayer.Depth.Z"},
        {"exr_channel_Y.exr", "Y"},
        {"exr_channel_Y_half.exr", "Y"},
        {"exr_channel_R.exr", "R"},
        {"exr_grey_rgb.exr", "R"}};
    for (const auto& [name, channel] : cases) {
        const ScoreMap m = read_score_map(sample(name), MapKind::kDepth);
        EXPECT_EQ(m.channel, channel) << name;
        EXPECT_EQ(m.values, analytic_depth()) << name;
    }
}

// Every layout OpenEXR writes reads back the analytic depth exactly: the values are exact
// in half, the lossless methods keep them, and the lossy ones (b44, dwa) compress only
// colour channels lossily or are exact on this smooth 4 x 3 ramp. Only the first part of a
// multi-part file is read (its second part holds Z + 1), and only level 0 of a MIP map.
TEST(RealWorldExr, EveryCompressionTilesMipLevelsAndPartsReadTheSameDepth) {
    for (const char* layout : {"none", "rle", "zips", "zip", "piz", "pxr24", "b44", "b44a", "dwaa",
                               "dwab", "tiled", "tiled_mipmap", "two_parts"}) {
        const std::string name = std::string("exr_layout_") + layout + ".exr";
        const ScoreMap m = read_score_map(sample(name), MapKind::kDepth);
        EXPECT_EQ(m.channel, "Z") << name;
        EXPECT_EQ(m.values, analytic_depth()) << name;
    }
}

TEST(RealWorldExr, AmbiguousChannelsAreRefusedUnlessNamed) {
    const std::string file = sample("exr_ambiguous.exr");
    EXPECT_EQ(
        message_of([&] { read_score_map(file, MapKind::kDepth); }),
        file +
            ": several channels could hold the depth: left.Depth.Z, right.Depth.Z; name one as "
            "FILE.exr:CHANNEL");
    EXPECT_EQ(read_score_map(file + ":left.Depth.Z", MapKind::kDepth).values, analytic_depth());
    std::vector<float> right = analytic_depth();
    for (float& z : right) z += 1.0f;  // right.Depth.Z = Z + 1
    EXPECT_EQ(read_score_map(file + ":right.Depth.Z", MapKind::kDepth).values, right);
}

TEST(RealWorldExr, RefusesUnequalRgb) {
    const std::string file = sample("refused_exr_colour.exr");
    EXPECT_EQ(message_of([&] { read_score_map(file, MapKind::kDepth); }),
              file +
                  ": expected a grey image stored as RGB with R = G = B at every pixel, found R "
                  "1, G 1, B 2 at pixel (0, 0) (x, y from the top left)");
}

TEST(RealWorldExr, RefusesAHugeDataWindowBeforeAllocating) {
    const std::string file = sample("refused_huge_window.exr");
    EXPECT_EQ(message_of([&] { read_score_map(file, MapKind::kDepth); }),
              file +
                  ": cannot read EXR: a 16384x16384 data window with 5 channels is more than "
                  "2^30 samples");
}

TEST(RealWorldPaths, ColonsInFolderNames) {
    testing::ScratchDir dir;
    // A folder that looks like "F.exr:CHANNEL": the whole path exists, so it is the file.
    fs::create_directories(dir / "old.exr:backup");
    fs::copy_file(sample("mb_layout_disparity_le.pfm"), dir / "old.exr:backup/gt.pfm");
    EXPECT_EQ(read_score_map((dir / "old.exr:backup/gt.pfm").string(), MapKind::kDisparity).values,
              mb_layout_disparity());
    // A colon in a folder and a :CHANNEL after the file.
    fs::create_directories(dir / "cam:left");
    fs::copy_file(sample("exr_ambiguous.exr"), dir / "cam:left/d.exr");
    EXPECT_EQ(
        read_score_map((dir / "cam:left/d.exr:left.Depth.Z").string(), MapKind::kDepth).values,
        analytic_depth());
}

}  // namespace
}  // namespace depthsim::estimators::scoring
