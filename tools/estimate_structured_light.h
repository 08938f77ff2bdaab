#pragma once
// `depthsim estimate structured-light`: registered by the estimate command.

#include <CLI/CLI.hpp>

namespace depthsim::tools {

/// Adds the structured-light subcommand to `estimate`; its callback sets `exit_code`.
void add_structured_light_subcommand(CLI::App& estimate, int& exit_code);

}  // namespace depthsim::tools
