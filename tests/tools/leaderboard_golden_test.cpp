// The leaderboard smoke suite gives the bytes it gave before the estimators moved behind
// one interface (issue 14): every rendered frame, every prediction, the scores and the
// tables, run times aside (tests/support/leaderboard_digest.h). The recorded digest is
// tests/data/leaderboard_smoke/digest.json, made from a run of the program before the
// change (its README says which); a difference names each file that changed.

#include "tests/support/leaderboard_digest.h"
#include "tests/support/test_support.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace depthsim::testing {
namespace {

TEST(LeaderboardGolden, SmokeSuiteGivesTheRecordedBytes) {
    const ScratchDir dir;
    const CommandResult run =
        run_depthsim("leaderboard --suite smoke --threads 2 --out " + quoted(dir / "out"));
    ASSERT_EQ(run.exit_code, 0) << run.err;
    const nlohmann::json recorded =
        nlohmann::json::parse(read_file(data_path("leaderboard_smoke/digest.json")));
    const nlohmann::json now = leaderboard_digest(dir / "out");
    for (const auto& [file, hash] : recorded.items()) {
        EXPECT_TRUE(now.contains(file)) << file << " is no longer written";
        if (now.contains(file)) EXPECT_EQ(now[file], hash) << file << " changed";
    }
    for (const auto& [file, hash] : now.items()) {
        EXPECT_TRUE(recorded.contains(file)) << file << " is new";
    }
}

// The digest ignores the run times and nothing else: an "ms" cell may change, a score may
// not.
TEST(LeaderboardGolden, DigestIgnoresOnlyRunTimes) {
    const std::string md =
        "| estimator | s abs_rel | s ms |\n| --- | ---: | ---: |\n| a | 0.5 | 1.2 |\n";
    EXPECT_EQ(markdown_without_times(md),
              markdown_without_times("| estimator | s abs_rel | s ms |\n| --- | ---: | ---: "
                                     "|\n| a | 0.5 | 7.9 |\n"));
    EXPECT_NE(markdown_without_times(md),
              markdown_without_times("| estimator | s abs_rel | s ms |\n| --- | ---: | ---: "
                                     "|\n| a | 0.6 | 1.2 |\n"));
    EXPECT_EQ(html_without_times("<td>0.5</td><td class=\"time\">1.2</td>"),
              html_without_times("<td>0.5</td><td class=\"time\">8</td>"));
    EXPECT_NE(html_without_times("<td>0.5</td><td class=\"time\">1.2</td>"),
              html_without_times("<td>0.6</td><td class=\"time\">1.2</td>"));
    const ScratchDir dir;
    dir.write("leaderboard.json", R"({"scores": {"a": 1}, "timing": {"a": 0.1}})");
    const nlohmann::json first = leaderboard_digest(dir.path());
    dir.write("leaderboard.json", R"({"scores": {"a": 1}, "timing": {"a": 0.2}})");
    EXPECT_EQ(leaderboard_digest(dir.path()), first);
    dir.write("leaderboard.json", R"({"scores": {"a": 2}, "timing": {"a": 0.2}})");
    EXPECT_NE(leaderboard_digest(dir.path()), first);
}

}  // namespace
}  // namespace depthsim::testing
