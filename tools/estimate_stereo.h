#pragma once
// `depthsim estimate stereo`: registered by estimate_command.cpp next to `estimate tof`.

#include <CLI/CLI.hpp>

namespace depthsim::tools {

/// Adds the `stereo` subcommand to `estimate`; its callback sets `exit_code` to 0 and throws
/// sim::Error subclasses on failure.
void add_stereo_subcommand(CLI::App& estimate, int& exit_code);

}  // namespace depthsim::tools
