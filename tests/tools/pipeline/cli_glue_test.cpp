// The CLI glue every command shares: --threads and the guard against overwriting inputs.

#include "tools/pipeline/cli_glue.h"

#include "sim/error.h"
#include "tests/support/test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <tbb/global_control.h>

namespace depthsim::testing {
namespace {

namespace fs = std::filesystem;

TEST(CliGlue, SameFileSeesThroughDotsAndMissingFiles) {
    const ScratchDir dir;
    EXPECT_TRUE(pipeline::same_file(dir / "a/../b.exr", dir / "b.exr"));
    EXPECT_TRUE(pipeline::same_file(dir / "./x/y.json", dir / "x/y.json"));
    EXPECT_FALSE(pipeline::same_file(dir / "b.exr", dir / "c.exr"));
}

TEST(CliGlue, RefusesAnOutputThatIsAnInputOrItsSidecar) {
    const ScratchDir dir;
    const fs::path input = dir / "f.exr";
    EXPECT_NO_THROW(pipeline::refuse_overwriting_inputs({dir / "e.exr", dir / "e.json"}, {input},
                                                        "--out", dir / "e.exr"));
    try {
        pipeline::refuse_overwriting_inputs({dir / "f.pfm", dir / "f.json"}, {input}, "--out",
                                            dir / "f.pfm");
        ADD_FAILURE() << "the input's sidecar would be overwritten";
    } catch (const sim::UsageError& e) {
        EXPECT_EQ(std::string(e.what()), "--out " + (dir / "f.pfm").string() +
                                             ": would overwrite the input " +
                                             (dir / "f.json").string() + " (choose another name)");
    }
    EXPECT_THROW(pipeline::refuse_overwriting_inputs({input}, {input}, "--out", input),
                 sim::UsageError);
}

TEST(CliGlue, ThreadsCapsTbbWhileTheLimitLives) {
    CLI::App app;
    int threads = 0;
    pipeline::add_threads_option(app, threads);
    app.parse(std::vector<std::string>{"1", "--threads"});
    EXPECT_EQ(threads, 1);
    const std::size_t before =
        tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism);
    {
        const pipeline::ThreadLimit limit(threads);
        EXPECT_EQ(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism),
                  1u);
    }
    EXPECT_EQ(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism),
              before);
    EXPECT_THROW(app.parse(std::vector<std::string>{"0", "--threads"}), CLI::ValidationError);
}

}  // namespace
}  // namespace depthsim::testing
