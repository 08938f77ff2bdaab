// Adding an estimator takes its own code and one registry line, nothing else: the
// "constant_depth" estimator of tests/support/constant_depth.h (a camera frame in, a
// fronto-parallel plane at depth_m out) joins a copy of the built-in registry and, with no other edit, has its
// `depthsim estimate` command with its flags, its --list line, and its leaderboard row,
// scored against the exact ground truth of a rendered plane at that depth.

#include "estimators/registry.h"
#include "sim/error.h"
#include "sim/exr_io.h"
#include "tests/support/constant_depth.h"
#include "tests/support/test_support.h"
#include "tools/pipeline/estimate_cli.h"
#include "tools/pipeline/estimator_list.h"
#include "tools/pipeline/leaderboard/leaderboard.h"

#include <CLI/CLI.hpp>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>

namespace depthsim::testing {
namespace {

using ::testing::HasSubstr;

// A camera 2 m in front of a wall facing it: every pixel's ground-truth Z is 2 m.
constexpr double kWallM = 2.0;
const char* const kScene = R"({
  "objects": [{"shape": "plane", "size_m": [20, 20], "transform": {"translation_m": [0, 0, 2]}}],
  "lights": [{"type": "point", "position_m": [0, 0, 0], "power_w": 10}],
  "sensors": [{"name": "cam", "type": "camera", "width": 16, "height": 12,
               "intrinsics": {"hfov_deg": 40},
               "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1]}}]
})";

class NewEstimator : public ::testing::Test {
  protected:
    NewEstimator() : registry(estimators::builtin_estimators().with(kConstantDepth)) {}

    const estimators::EstimatorRegistry registry;
    const ScratchDir dir;
};

TEST_F(NewEstimator, IsListed) {
    const std::string list = pipeline::estimator_list(registry);
    EXPECT_THAT(list, HasSubstr("constant-depth"));
    EXPECT_THAT(list, HasSubstr("A fronto-parallel plane at depth_m"));
    EXPECT_THAT(list, HasSubstr("inputs: --image (-i); gives depth"));
    EXPECT_THAT(pipeline::estimator_list(estimators::builtin_estimators()),
                ::testing::Not(HasSubstr("constant-depth")));
}

TEST_F(NewEstimator, HasItsCommandWithItsFlags) {
    const std::filesystem::path scene = dir.write("wall.json", kScene);
    const CommandResult render =
        run_depthsim("render " + quoted(scene) + " --out " + quoted(dir / "frames"));
    ASSERT_EQ(render.exit_code, 0) << render.err;
    const std::filesystem::path frame = dir / "frames/cam/000000.exr";
    CLI::App app("test");
    CLI::App* estimate = app.add_subcommand("estimate");
    int exit_code = -1;
    std::FILE* out = std::tmpfile();
    pipeline::add_estimator_commands(*estimate, registry, exit_code, out);
    const std::string out_file = (dir / "plane.exr").string();
    std::vector<std::string> args = {
        "estimate", "constant-depth", "-i", frame.string(), "--depth-m", "2.5", "--out", out_file};
    std::reverse(args.begin(), args.end());  // CLI11 takes the arguments last first
    app.parse(args);
    EXPECT_EQ(exit_code, 0);
    const sim::Frame written = sim::read_exr(out_file);
    for (float z : written.floats("Z")) ASSERT_EQ(z, 2.5f);
    EXPECT_TRUE(std::filesystem::is_regular_file(dir / "plane.json"));
    EXPECT_TRUE(std::filesystem::is_regular_file(dir / "plane_preview.png"));
    std::rewind(out);
    char line[512] = {};
    ASSERT_NE(std::fgets(line, sizeof line, out), nullptr);
    EXPECT_THAT(line, HasSubstr("depthsim: constant_depth depth of " + frame.string() +
                                " (16 x 12, 192 valid pixels) into " + out_file));
    std::fclose(out);

    std::vector<std::string> bad = {
        "estimate", "constant-depth", "-i", frame.string(), "--depth-m", "-1", "--out", out_file};
    std::reverse(bad.begin(), bad.end());
    try {
        app.parse(bad);
        ADD_FAILURE() << "a negative depth was taken";
    } catch (const sim::UsageError& e) {
        EXPECT_STREQ(e.what(), "--depth-m: must be > 0, got -1");
    }
}

TEST_F(NewEstimator, HasItsLeaderboardRow) {
    dir.write("wall.json", kScene);
    const std::filesystem::path suite =
        dir.write("suite.json", R"({"name": "walls", "version": 1, "scenes": [
        {"name": "wall", "file": "wall.json", "sensor": "cam", "kind": "depth",
         "main_mask": "all", "masks": [],
         "estimators": [{"id": "flat", "type": "constant_depth", "options": {"depth_m": 2}}]}]})");
    pipeline::leaderboard::LeaderboardRequest request;
    request.suite = suite.string();
    request.out = dir / "board";
    const auto run = pipeline::leaderboard::run_leaderboard(request, registry);
    const pipeline::leaderboard::Cell& cell = run.board.rows.at(0).cells.at("wall");
    ASSERT_EQ(cell.status, "ok");
    // The ground truth is the rendered wall's Z, exact to float rounding of the hit (a few
    // ulps of 2 m), so the constant plane at the wall's depth scores perfectly.
    EXPECT_NEAR(cell.main.at("abs_rel"), 0.0, 1e-6);
    EXPECT_NEAR(cell.main.at("mae_m"), 0.0, 1e-6 * kWallM);
    EXPECT_DOUBLE_EQ(cell.main.at("completeness"), 100.0);
    EXPECT_TRUE(std::filesystem::is_regular_file(dir / "board/predictions/flat/wall/000000.pfm"));

    // Without its registry line, the suite names an unknown type.
    try {
        pipeline::leaderboard::run_leaderboard(request, estimators::builtin_estimators());
        ADD_FAILURE() << "an unknown estimator type was taken";
    } catch (const sim::ConfigError& e) {
        EXPECT_THAT(e.what(), HasSubstr("/scenes/0/estimators/0/type: must be an estimator or "
                                        "family"));
    }
}

}  // namespace
}  // namespace depthsim::testing
