// depthsim estimate <name> [inputs] [options] [--out OUT] [--threads N]
// depthsim estimate --list
//
// One subcommand per estimator and family of the registry (estimators/registry.cpp), made
// by tools/pipeline/estimate_cli.h from each one's inputs and parameter table; the work is
// tools/pipeline/run_estimate.h. docs/cli/estimate.md is the reference.

#include "estimators/registry.h"
#include "tools/commands.h"
#include "tools/pipeline/estimate_cli.h"

namespace depthsim::tools {

void add_estimate_command(CLI::App& app, int& exit_code) {
    CLI::App* estimate = app.add_subcommand(
        "estimate",
        "Depth, disparity or range from the files a sensor wrote (--list: every estimator)");
    pipeline::add_estimator_commands(*estimate, estimators::builtin_estimators(), exit_code);
}

}  // namespace depthsim::tools
