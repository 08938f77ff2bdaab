// The one table of built-in estimators (see registry.h): one line per estimator, one per
// family. Each line points at the EstimatorInfo in the estimator's own files.

#include "estimators/registry.h"

#include "estimators/multiview/plane_sweep_estimator.h"
#include "estimators/stereo/stereo_estimators.h"
#include "estimators/structured_light/structured_light_estimator.h"
#include "estimators/tof/tof_estimators.h"
#include "sim/error.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <set>

namespace depthsim::estimators {

const EstimatorRegistry& builtin_estimators() {
    static const EstimatorRegistry registry(
        {
            &stereo::bm_estimator(),
            &stereo::sgm_estimator(),
            &stereo::asw_estimator(),
            &plane_sweep_estimator(),
            &structured_light::structured_light_estimator(),
            &tof::tof_cw_estimator(),
            &tof::tof_pulsed_estimator(),
        },
        {
            stereo::stereo_family(),
            tof::tof_family(),
        });
    return registry;
}

EstimatorRegistry::EstimatorRegistry(std::vector<const EstimatorInfo*> estimators,
                                     std::vector<EstimatorFamily> families)
    : m_estimators(std::move(estimators)), m_families(std::move(families)) {
    std::set<std::string_view> names;
    for (const EstimatorInfo* e : m_estimators) {
        DS_CHECK(e != nullptr && e->make != nullptr, "estimator without a factory");
        DS_CHECK(names.insert(e->name).second, "estimator name {} used twice", e->name);
        DS_CHECK(!e->kinds.empty() && !e->sensor_types.empty(), "estimator {}", e->name);
    }
    for (const EstimatorFamily& f : m_families) {
        DS_CHECK(names.insert(f.name).second, "family name {} used twice", f.name);
        for (std::string_view m : f.members) {
            DS_CHECK(find(m) != nullptr, "family {} names unknown estimator {}", f.name, m);
        }
        DS_CHECK(f.selector.empty() ? !f.input.empty() : find(f.default_member) != nullptr,
                 "family {}", f.name);
    }
}

const EstimatorInfo* EstimatorRegistry::find(std::string_view name) const {
    for (const EstimatorInfo* e : m_estimators) {
        if (e->name == name) return e;
    }
    return nullptr;
}

const EstimatorFamily* EstimatorRegistry::find_family(std::string_view name) const {
    for (const EstimatorFamily& f : m_families) {
        if (f.name == name) return &f;
    }
    return nullptr;
}

const EstimatorInfo& EstimatorRegistry::member_by_selector(const EstimatorFamily& family,
                                                           const sim::Params& block) const {
    DS_CHECK(!family.selector.empty(), "family {} has no selector", family.name);
    const std::string key(family.selector);
    if (!block.has(key)) return *find(family.default_member);
    const std::string name = block.string(key);
    const auto it = std::find(family.members.begin(), family.members.end(), name);
    if (it == family.members.end()) {
        block.fail_value(key, fmt::format("must be one of {}", fmt::join(family.members, ", ")));
    }
    return *find(*it);
}

const EstimatorInfo* EstimatorRegistry::member_for_sensor(const EstimatorFamily& family,
                                                          std::string_view sensor_type) const {
    for (std::string_view m : family.members) {
        const EstimatorInfo* e = find(m);
        if (std::find(e->sensor_types.begin(), e->sensor_types.end(), sensor_type) !=
            e->sensor_types.end()) {
            return e;
        }
    }
    return nullptr;
}

EstimatorRegistry EstimatorRegistry::with(const EstimatorInfo& info) const {
    std::vector<const EstimatorInfo*> estimators = m_estimators;
    estimators.push_back(&info);
    return EstimatorRegistry(std::move(estimators), m_families);
}

std::string estimator_names(const EstimatorRegistry& registry) {
    std::vector<std::string_view> names;
    for (const EstimatorInfo* e : registry.estimators()) names.push_back(e->name);
    return fmt::format("{}", fmt::join(names, ", "));
}

}  // namespace depthsim::estimators
