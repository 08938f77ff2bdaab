#pragma once
// Running one estimator on files, as `depthsim estimate <name>` does: build it from its
// parameter block, name the output, refuse to overwrite an input, estimate, compare with any
// ground truth the inputs carry, and write the estimate's files all or none (every check
// runs before anything is written).

#include "estimators/estimator.h"
#include "estimators/registry.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace depthsim::pipeline {

/// The source name of command-line parameter blocks. Errors at their keys are reported at
/// the key's flag instead ("--max-disp: must be ...").
inline constexpr const char* kCommandLine = "command line";

/// One estimate to make.
struct EstimateRequest {
    /// A registry name ("sgm") or a family ("stereo": by the block's selector; "tof": by the
    /// input's sensor type).
    std::string estimator;
    estimators::EstimateInputs inputs;
    nlohmann::json params = nlohmann::json::object();  ///< the parameter block, by key
    std::filesystem::path out;                         ///< empty: the estimator's default
};

/// What was made.
struct EstimateRun {
    const estimators::EstimatorInfo* info = nullptr;
    std::vector<std::filesystem::path> inputs;  ///< the required inputs' files, in order
    estimators::Estimate estimate;
    std::optional<estimators::TruthCheck> check;
    std::vector<std::filesystem::path> files;  ///< written, map first
};

/// The estimator `request` names: a registry entry, or the member of a family it chooses.
/// Throws sim::UsageError for an unknown name, sim::ConfigError for an input whose sensor
/// type no member takes.
const estimators::EstimatorInfo& chosen_estimator(const estimators::EstimatorRegistry& registry,
                                                  const EstimateRequest& request);

/// Runs `request` (see above). Errors at a parameter throw sim::UsageError naming its CLI
/// flag; errors in an input file name the file (sim::ConfigError, sim::IoError).
EstimateRun run_estimate(const estimators::EstimatorRegistry& registry,
                         const EstimateRequest& request);

/// The lines a command prints: "depthsim: sgm disparity of L / R (W x H, N valid pixels)
/// into F, F.json, F_preview.png", then "  vs <truth check>" when there is one.
std::string summary_lines(const EstimateRun& run);

/// The sensor_type of a frame: its sidecar <stem>.json beside it, else the EXR header's
/// metadata. Throws sim::ConfigError naming the file when it has none.
std::string frame_sensor_type(const std::filesystem::path& frame,
                              std::string* metadata_name = nullptr);

}  // namespace depthsim::pipeline
