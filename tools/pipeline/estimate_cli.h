#pragma once
// The command line of `depthsim estimate`, made from a registry: one subcommand per
// estimator and per family, whose flags are the estimator's inputs (--left, --views ...)
// and parameters (ParamSpec::flag), plus --out and --threads. Adding an estimator to the
// registry adds its command; nothing here names one.

#include "estimators/registry.h"

#include <CLI/CLI.hpp>

#include <cstdio>

namespace depthsim::pipeline {

/// Adds `estimate` subcommands for every estimator and family of `registry` (which must
/// outlive `estimate`) and the --list flag. A subcommand's callback runs the estimate
/// (run_estimate.h), prints its summary lines to `out` and sets `exit_code` to 0; errors
/// are thrown (sim::UsageError naming the flag, sim::ConfigError / IoError naming a file).
void add_estimator_commands(CLI::App& estimate, const estimators::EstimatorRegistry& registry,
                            int& exit_code, std::FILE* out = stdout);

}  // namespace depthsim::pipeline
