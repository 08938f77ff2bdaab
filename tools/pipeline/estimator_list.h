#pragma once
// What `depthsim estimate --list` prints: every estimator of a registry with a one-line
// description, its inputs and the kind of map it gives, then the families.

#include "estimators/registry.h"

#include <string>
#include <string_view>

namespace depthsim::pipeline {

/// The command-line name of a registry name: '-' for '_' ("plane_sweep" -> "plane-sweep").
std::string cli_name(std::string_view registry_name);

/// The --list text (ends with a newline).
std::string estimator_list(const estimators::EstimatorRegistry& registry);

}  // namespace depthsim::pipeline
