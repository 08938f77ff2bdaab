// The parts of the estimator interface that are not virtual (see estimator.h).

#include "estimators/estimator.h"

#include "sim/error.h"

namespace depthsim::estimators {

std::string flag_of(const ParamSpec& spec) {
    if (!spec.flag.empty()) return std::string(spec.flag);
    std::string flag = "--" + std::string(spec.key);
    for (char& c : flag) {
        if (c == '_') c = '-';
    }
    return flag;
}

bool EstimateInputs::has(std::string_view name) const {
    const auto it = files.find(std::string(name));
    return it != files.end() && !it->second.empty();
}

const std::filesystem::path& EstimateInputs::file(std::string_view name) const {
    const auto it = files.find(std::string(name));
    DS_CHECK(it != files.end() && it->second.size() == 1, "input {} must be one file", name);
    return it->second.front();
}

const std::vector<std::filesystem::path>& EstimateInputs::all(std::string_view name) const {
    static const std::vector<std::filesystem::path> kNone;
    const auto it = files.find(std::string(name));
    return it == files.end() ? kNone : it->second;
}

nlohmann::json Estimate::statistics() const {
    const nlohmann::json& meta = maps.metadata();
    if (meta.is_object() && meta.contains("statistics") && meta["statistics"].is_object()) {
        return meta["statistics"];
    }
    return nlohmann::json::object();
}

std::size_t Estimate::valid_pixels() const {
    return statistics().value("valid_pixels", std::size_t{0});
}

}  // namespace depthsim::estimators
