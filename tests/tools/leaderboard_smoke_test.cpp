// `depthsim leaderboard` end to end on the built-in smoke suite (one small scene per
// sensor family): every file is written, every built-in estimator has a row with finite,
// plausible scores, and external prediction folders are scored exactly: the ground truth
// itself scores perfectly, the ground truth plus a known offset scores that offset, and a
// copy of a built-in row's predictions scores what that row scored (which also shows that
// the same suite gives the same bytes run after run).

#include "sim/exr_io.h"
#include "sim/frame.h"
#include "sim/pfm_io.h"
#include "tests/support/test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <memory>

namespace depthsim::testing {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using json = nlohmann::json;

std::string quoted(const fs::path& p) { return "'" + p.string() + "'"; }

// The smoke suite's scenes: name, the frame that holds the ground truth, its channel.
struct TruthFile {
    const char* scene;
    const char* frame;
    const char* channel;
};
constexpr TruthFile kTruth[] = {
    {"stereo_textured", "stereo_textured/rig/left/000000.exr", "disparity"},
    {"sl_box_shadow", "sl_box_shadow/sl/000000.exr", "Z"},
    {"tof_cw_corner", "tof_cw_corner/tof/000000.exr", "range"},
    {"tof_gated_corner", "tof_gated_corner/tof/000000.exr", "range"},
};
const char* const kBuiltinRows[] = {"bm",     "asw",       "sgm", "plane_sweep", "structured_light",
                                    "tof_cw", "tof_pulsed"};

// Offsets added to the ground truth for the "offset" row: 2 px of disparity (every pixel
// then fails bad-1 and passes bad-4), 5 cm of depth or range.
constexpr double kDisparityOffsetPx = 2.0;
constexpr double kMetricOffsetM = 0.05;

// Two runs share one scratch folder: A runs every built-in estimator on 2 threads; B runs
// sgm and tof_cw on 1 thread and scores three external folders made after A: the ground
// truth, the ground truth plus the offsets above, and a copy of A's sgm predictions.
class LeaderboardSmoke : public ::testing::Test {
  protected:
    static void SetUpTestSuite() {
        dir = std::make_unique<ScratchDir>();
        run_a = run_depthsim("leaderboard --suite smoke --threads 2 --out " + quoted(*dir / "a"));
        if (run_a.exit_code != 0) return;
        for (const TruthFile& t : kTruth) {
            const sim::Frame frame = sim::read_exr(*dir / "a/frames" / t.frame);
            const auto gt = frame.floats(t.channel);
            std::vector<float> exact(gt.begin(), gt.end());
            std::vector<float> shifted = exact;
            const double offset =
                std::string(t.channel) == "disparity" ? kDisparityOffsetPx : kMetricOffsetM;
            for (float& v : shifted) v = static_cast<float>(v + offset);  // inf stays inf
            const fs::path name = fs::path(t.scene) / "000000.pfm";
            fs::create_directories(*dir / "gt" / t.scene);
            fs::create_directories(*dir / "offset" / t.scene);
            sim::write_pfm(*dir / "gt" / name, frame.width(), frame.height(), 1, exact);
            sim::write_pfm(*dir / "offset" / name, frame.width(), frame.height(), 1, shifted);
        }
        run_b =
            run_depthsim("leaderboard --suite smoke --threads 1 --estimators sgm,tof_cw --out " +
                         quoted(*dir / "b") + " --external gt=" + quoted(*dir / "gt") +
                         " --external offset=" + quoted(*dir / "offset") +
                         " --external sgm_copy=" + quoted(*dir / "a/predictions/sgm"));
    }
    static void TearDownTestSuite() { dir.reset(); }

    static json board(const char* run) {
        return json::parse(read_file(*dir / run / "leaderboard.json"));
    }
    static double main_metric(const json& b, const std::string& row, const std::string& scene,
                              const std::string& metric) {
        const json& v = b.at("scores").at(row).at(scene).at("main").at(metric);
        return v.is_number() ? v.get<double>() : std::nan("");
    }

    static inline std::unique_ptr<ScratchDir> dir;
    static inline CommandResult run_a, run_b;
};

TEST_F(LeaderboardSmoke, WritesTheTablesFramesAndPredictions) {
    ASSERT_EQ(run_a.exit_code, 0) << run_a.err;
    EXPECT_THAT(run_a.out, HasSubstr("leaderboard of suite smoke (version 1, 4 scenes, 7 rows)"));
    for (const char* file : {"leaderboard.json", "leaderboard.md", "leaderboard.html"}) {
        EXPECT_TRUE(fs::is_regular_file(*dir / "a" / file)) << file;
    }
    const std::string md = read_file(*dir / "a/leaderboard.md");
    const std::string html = read_file(*dir / "a/leaderboard.html");
    for (const char* row : kBuiltinRows) {
        EXPECT_THAT(md, HasSubstr(std::string("| ") + row + " |")) << row;
        EXPECT_THAT(html, HasSubstr(std::string("<th class=\"row\">") + row + "</th>")) << row;
    }
    EXPECT_THAT(html, ::testing::Not(HasSubstr("http")));  // self-contained: nothing fetched
    for (const TruthFile& t : kTruth) {
        EXPECT_TRUE(fs::is_regular_file(*dir / "a/frames" / t.frame)) << t.frame;
    }
    EXPECT_TRUE(fs::is_regular_file(*dir / "a/predictions/sgm/stereo_textured/000000.pfm"));
    EXPECT_TRUE(fs::is_regular_file(*dir / "a/predictions/tof_pulsed/tof_gated_corner/000000.pfm"));
}

TEST_F(LeaderboardSmoke, EveryEstimatorHasFinitePlausibleScores) {
    ASSERT_EQ(run_a.exit_code, 0) << run_a.err;
    const json b = board("a");
    ASSERT_EQ(b.at("rows").size(), std::size(kBuiltinRows));
    for (const char* row : kBuiltinRows) {
        int scored = 0;
        for (const auto& [scene, cell] : b.at("scores").at(row).items()) {
            if (cell.at("status") != "ok") continue;
            ++scored;
            for (const auto& [metric, value] : cell.at("main").items()) {
                EXPECT_TRUE(value.is_number() && std::isfinite(value.get<double>()))
                    << row << " " << scene << " " << metric;
            }
            EXPECT_GT(b.at("timing").at(row).at(scene).at("seconds_per_frame").get<double>(), 0.0);
        }
        EXPECT_GE(scored, 1) << row;
    }
    // SGM on a richly textured, well-lit pair (disparities 4..10 px at 64 x 48) matches
    // most non-occluded pixels to within 1 px. Judged by total bad-1 (wrong or without an
    // estimate), since the left-right check trades one for the other: 36.9 % measured
    // (26.1 % wrong, 10.8 % refused), nearly all at the border strip and the sphere's
    // outline, which a 9 x 7 census window and a 13 x 13 refinement window blur at this
    // size (the older 5 x 5 SAD refinement with the diagonal check: 51 %). Random
    // disparities in 0..15 would be ~90 % bad; 45 % fails any real regression.
    EXPECT_LT(b["scores"]["sgm"]["stereo_textured"]["frames"][0]["score"]["masks"]["nonocc"]
               ["total_bad_1.0"]
                   .get<double>(),
              45.0);
    // Structured light decodes every lit pixel: the box's projector shadow and the walls
    // outside the projector's field cover about a third of the view (66 % complete
    // measured). The median depth error (4.6 cm measured at 1.5-2 m) is about one
    // projector column of this 64-column projector; a wrong Gray bit costs decimetres.
    EXPECT_GT(main_metric(b, "structured_light", "sl_box_shadow", "completeness"), 50.0);
    EXPECT_LT(b["scores"]["structured_light"]["sl_box_shadow"]["frames"][0]["score"]["masks"]["all"]
               ["A50_m"]
                   .get<double>(),
              0.1);
    // ToF at 2-4 m: multipath in the corner biases the range by centimetres (CW 7 cm, gated
    // 17 cm mean error measured); 0.3 m (CW) and 0.5 m (gated) would mean broken decoding.
    EXPECT_LT(main_metric(b, "tof_cw", "tof_cw_corner", "mae_m"), 0.3);
    EXPECT_LT(main_metric(b, "tof_pulsed", "tof_gated_corner", "mae_m"), 0.5);
}

TEST_F(LeaderboardSmoke, GroundTruthAsAnExternalRowScoresPerfectly) {
    ASSERT_EQ(run_b.exit_code, 0) << run_b.err;
    const json b = board("b");
    for (const TruthFile& t : kTruth) {
        ASSERT_EQ(b.at("scores").at("gt").at(t.scene).at("status"), "ok") << t.scene;
        if (std::string(t.channel) == "disparity") {
            EXPECT_EQ(main_metric(b, "gt", t.scene, "bad_1.0"), 0.0);
            EXPECT_EQ(main_metric(b, "gt", t.scene, "avgerr"), 0.0);
            EXPECT_EQ(main_metric(b, "gt", t.scene, "invalid"), 0.0);
        } else {
            EXPECT_EQ(main_metric(b, "gt", t.scene, "abs_rel"), 0.0) << t.scene;
            EXPECT_EQ(main_metric(b, "gt", t.scene, "mae_m"), 0.0) << t.scene;
        }
    }
}

TEST_F(LeaderboardSmoke, GroundTruthPlusAnOffsetScoresTheOffset) {
    ASSERT_EQ(run_b.exit_code, 0) << run_b.err;
    const json b = board("b");
    for (const TruthFile& t : kTruth) {
        if (std::string(t.channel) == "disparity") {
            // Every pixel is 2 px off: all fail bad-1, the mean error is the offset (float
            // rounding of values ~10 px: ~1e-6 px).
            EXPECT_NEAR(main_metric(b, "offset", t.scene, "avgerr"), kDisparityOffsetPx, 1e-4);
            EXPECT_EQ(main_metric(b, "offset", t.scene, "bad_1.0"), 100.0);  // per cent
            continue;
        }
        // MAE is the offset to float rounding (~1e-6 m at 4 m); AbsRel is the mean of
        // offset / gt over the scored pixels, computed here from the ground truth.
        EXPECT_NEAR(main_metric(b, "offset", t.scene, "mae_m"), kMetricOffsetM, 1e-5) << t.scene;
        const sim::Frame frame = sim::read_exr(*dir / "a/frames" / t.frame);
        double sum = 0.0;
        int n = 0;
        for (float g : frame.floats(t.channel)) {
            if (!std::isfinite(g)) continue;
            sum += kMetricOffsetM / g;
            ++n;
        }
        ASSERT_GT(n, 0);
        EXPECT_NEAR(main_metric(b, "offset", t.scene, "abs_rel"), sum / n, 1e-5) << t.scene;
    }
}

TEST_F(LeaderboardSmoke, ACopiedPredictionFolderScoresLikeItsRowAndRendersTheSameFrames) {
    ASSERT_EQ(run_a.exit_code, 0) << run_a.err;
    ASSERT_EQ(run_b.exit_code, 0) << run_b.err;
    const json a = board("a");
    const json b = board("b");
    EXPECT_EQ(b.at("scores").at("sgm_copy").at("stereo_textured").at("main"),
              a.at("scores").at("sgm").at("stereo_textured").at("main"));
    // Scenes without sgm predictions are "missing" in the copy, not errors.
    EXPECT_EQ(b.at("scores").at("sgm_copy").at("tof_cw_corner").at("status"), "missing");
    for (const TruthFile& t : kTruth) {
        EXPECT_EQ(read_file(*dir / "a/frames" / t.frame), read_file(*dir / "b/frames" / t.frame))
            << t.frame << ": the same suite must render the same bytes";
    }
    EXPECT_EQ(a.at("suite"), b.at("suite"));
}

TEST_F(LeaderboardSmoke, ScoresAndPredictionsDoNotDependOnTheThreadCount) {
    ASSERT_EQ(run_a.exit_code, 0) << run_a.err;
    ASSERT_EQ(run_b.exit_code, 0) << run_b.err;
    const json a = board("a");
    const json b = board("b");
    ASSERT_EQ(b.at("rows").size(), 5u);  // sgm, tof_cw and the three external folders
    for (const auto& [row, scene] :
         {std::pair{"sgm", "stereo_textured"}, std::pair{"tof_cw", "tof_cw_corner"}}) {
        EXPECT_EQ(b.at("scores").at(row), a.at("scores").at(row)) << row;
        const fs::path pfm = fs::path("predictions") / row / scene / "000000.pfm";
        EXPECT_EQ(read_file(*dir / "a" / pfm), read_file(*dir / "b" / pfm)) << pfm;
    }
}

}  // namespace
}  // namespace depthsim::testing
