#pragma once
// The estimators depthsim knows, by name, and the families that name several together.
// builtin_estimators() is the one table (estimators/registry.cpp); a registry is a plain
// value, so a test can add its own estimator to a copy and run every pipeline with it.

#include "estimators/estimator.h"
#include "sim/params.h"

#include <string>
#include <string_view>
#include <vector>

namespace depthsim::estimators {

/// Estimators named together, the member chosen by a parameter (`depthsim estimate stereo
/// --method sgm`, a suite's "type": "stereo" with "method": "sgm") or by the sensor type
/// of the input (`depthsim estimate tof`: the frame sidecar's sensor_type; in a suite, the
/// scene's sensor).
struct EstimatorFamily {
    std::string_view name;  ///< "stereo"
    std::string_view description;
    std::vector<std::string_view> members;  ///< registry names
    /// The parameter naming the member ("method"), or empty to choose by sensor type.
    std::string_view selector;
    std::string_view default_member;  ///< with a selector: the member when it is absent
    /// Without a selector: the input whose sidecar's sensor_type chooses ("input").
    std::string_view input;
};

class EstimatorRegistry {
  public:
    /// Checks (sim::InternalError) that names are unique and every member exists.
    EstimatorRegistry(std::vector<const EstimatorInfo*> estimators,
                      std::vector<EstimatorFamily> families);

    const std::vector<const EstimatorInfo*>& estimators() const { return m_estimators; }
    const std::vector<EstimatorFamily>& families() const { return m_families; }
    /// The estimator called `name`, or nullptr.
    const EstimatorInfo* find(std::string_view name) const;
    /// The family called `name`, or nullptr.
    const EstimatorFamily* find_family(std::string_view name) const;
    /// The estimator of `family` that `block`'s selector names (its default when absent);
    /// throws sim::ConfigError at the selector for another value.
    const EstimatorInfo& member_by_selector(const EstimatorFamily& family,
                                            const sim::Params& block) const;
    /// The estimator of `family` that runs on `sensor_type`, or nullptr.
    const EstimatorInfo* member_for_sensor(const EstimatorFamily& family,
                                           std::string_view sensor_type) const;
    /// The registry with `info` added (a test's own estimator, say).
    EstimatorRegistry with(const EstimatorInfo& info) const;

  private:
    std::vector<const EstimatorInfo*> m_estimators;
    std::vector<EstimatorFamily> m_families;
};

/// The built-in estimators: bm, sgm, asw, plane_sweep, structured_light, tof_cw, tof_pulsed,
/// and the families stereo (by method) and tof (by sensor type).
const EstimatorRegistry& builtin_estimators();

/// "a, b, c" of the registry's estimator names.
std::string estimator_names(const EstimatorRegistry& registry);

}  // namespace depthsim::estimators
