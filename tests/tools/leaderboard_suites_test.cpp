// The built-in leaderboard suites' scene files are scene files like any other: each
// validates against scenes/scene.schema.json (with the same validator as
// tests/scenes/schema_test.cpp, which only looks at the top of scenes/builtin), and each
// suite folder has its manifest.

#include "tests/support/test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <vector>

namespace depthsim::testing {
namespace {

namespace fs = std::filesystem;

TEST(LeaderboardSuites, EverySuiteSceneValidatesAgainstTheSchema) {
    std::vector<fs::path> scenes;
    for (const char* suite : {"v1", "smoke"}) {
        const fs::path dir = source_path("scenes/builtin/suites") / suite;
        ASSERT_TRUE(fs::is_regular_file(dir / "suite.json")) << dir;
        for (const auto& e : fs::directory_iterator(dir)) {
            if (e.path().extension() == ".json" && e.path().filename() != "suite.json") {
                scenes.push_back(e.path());
            }
        }
    }
    std::sort(scenes.begin(), scenes.end());
    ASSERT_EQ(scenes.size(), 12u);  // v1: 8 scenes, smoke: 4
    std::string command = "/usr/bin/python3 '" +
                          source_path("tests/scenes/validate_schema.py").string() + "' '" +
                          source_path("scenes/scene.schema.json").string() + "'";
    for (const fs::path& f : scenes) command += " '" + f.string() + "'";
    command += " 2>&1";
    std::string output;
    FILE* pipe = ::popen(command.c_str(), "r");
    ASSERT_NE(pipe, nullptr);
    char buffer[4096];
    while (std::fgets(buffer, sizeof buffer, pipe)) output += buffer;
    EXPECT_EQ(::pclose(pipe), 0) << output;
}

}  // namespace
}  // namespace depthsim::testing
