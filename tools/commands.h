#pragma once
// The subcommands of the `depthsim` program, one file each. Each add_* function
// registers its subcommand; its callback sets `exit_code` and throws sim::Error
// subclasses on failure (main() prints them).

#include <CLI/CLI.hpp>

namespace depthsim::tools {

void add_render_command(CLI::App& app, int& exit_code);
void add_info_command(CLI::App& app, int& exit_code);
void add_estimate_command(CLI::App& app, int& exit_code);
void add_score_command(CLI::App& app, int& exit_code);
void add_leaderboard_command(CLI::App& app, int& exit_code);

}  // namespace depthsim::tools
