// depthsim leaderboard [--suite NAME|FILE] --out DIR [--external NAME=DIR]...
//     [--estimators LIST] [--threads N]
//
// Renders a versioned suite, runs and scores every built-in estimator it lists and the
// external prediction folders, and writes DIR/leaderboard.json, .md and .html: the work is
// tools/pipeline/leaderboard/leaderboard.h. docs/cli/leaderboard.md is the reference.

#include "estimators/registry.h"
#include "sim/interrupt.h"
#include "tools/commands.h"
#include "tools/pipeline/cli_glue.h"
#include "tools/pipeline/leaderboard/leaderboard.h"
#include "tools/progress.h"

#include <cstdio>
#include <memory>

namespace depthsim::tools {

namespace {

struct LeaderboardArgs {
    pipeline::leaderboard::LeaderboardRequest request;
    std::string out;
    int threads = 0;
};

void run(const LeaderboardArgs& args) {
    pipeline::leaderboard::LeaderboardRequest request = args.request;
    request.out = args.out;
    const pipeline::ThreadLimit limit(args.threads);
    const sim::InterruptHandlers interrupts;  // SIGINT/SIGTERM stop between steps and tiles
    Progress progress("leaderboard", 0);
    const auto result = pipeline::leaderboard::run_leaderboard(
        request, estimators::builtin_estimators(),
        [&](std::int64_t done, std::int64_t total, const std::string& detail) {
            progress.set_total(total);
            progress.update(done, detail);
        });
    progress.finish();
    std::printf(
        "depthsim: leaderboard of suite %s (version %d, %zu scenes, %zu rows) into "
        "%s: leaderboard.md, leaderboard.html, leaderboard.json\n",
        result.suite.name.c_str(), result.suite.version, result.suite.scenes.size(),
        result.board.rows.size(), args.out.c_str());
}

}  // namespace

void add_leaderboard_command(CLI::App& app, int& exit_code) {
    auto args = std::make_shared<LeaderboardArgs>();
    CLI::App* cmd = app.add_subcommand(
        "leaderboard",
        "Render a versioned suite, run and score every built-in estimator (and external "
        "prediction folders), write Markdown/HTML/JSON tables");
    cmd->add_option("--suite", args->request.suite,
                    "Built-in suite name (scenes/builtin/suites/NAME) or a suite.json")
        ->capture_default_str();
    cmd->add_option("--out,-o", args->out, "Output folder")->required();
    cmd->add_option("--external", args->request.externals,
                    "NAME=DIR: score DIR/<scene>/<frame:06d>.pfm|.exr|.npy as row NAME "
                    "(repeatable)");
    cmd->add_option("--estimators", args->request.estimators,
                    "Comma-separated built-in rows to run (default: all; none: externals only)");
    pipeline::add_threads_option(*cmd, args->threads);
    pipeline::add_memory_limit_option(*cmd);
    cmd->callback([args, &exit_code] {
        run(*args);
        exit_code = 0;
    });
}

}  // namespace depthsim::tools
