#include "tools/pipeline/estimator_list.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <vector>

namespace depthsim::pipeline {

using estimators::EstimatorInfo;

namespace {

constexpr int kNameColumn = 18;

// "--left (-l), --right (-r)", optional inputs in brackets, several files noted.
std::string inputs_text(const EstimatorInfo& info) {
    std::vector<std::string> parts;
    for (const estimators::InputSpec& in : info.inputs) {
        std::string text = "--" + std::string(in.name);
        if (!in.short_flag.empty()) text += " (-" + std::string(in.short_flag) + ")";
        if (in.many) text += fmt::format(" ({} or more files)", in.min_files);
        parts.push_back(in.required ? text : "[" + text + "]");
    }
    return fmt::format("{}", fmt::join(parts, ", "));
}

std::string kinds_text(const EstimatorInfo& info) {
    std::vector<std::string> kinds;
    for (estimators::MapKind k : info.kinds) kinds.push_back(estimators::to_string(k));
    return fmt::format("{}", fmt::join(kinds, ", scored also as "));
}

}  // namespace

std::string cli_name(std::string_view registry_name) {
    std::string name(registry_name);
    for (char& c : name) {
        if (c == '_') c = '-';
    }
    return name;
}

std::string estimator_list(const estimators::EstimatorRegistry& registry) {
    std::string text = "Estimators (depthsim estimate <name> --help shows the options of one):\n";
    for (const EstimatorInfo* e : registry.estimators()) {
        text += fmt::format("  {:<{}}{}\n", cli_name(e->name), kNameColumn, e->description);
        text += fmt::format("  {:<{}}inputs: {}; gives {}\n", "", kNameColumn, inputs_text(*e),
                            kinds_text(*e));
    }
    if (registry.families().empty()) return text;
    text += "Families (one command for several estimators, the one that fits chosen):\n";
    for (const estimators::EstimatorFamily& f : registry.families()) {
        const std::string how =
            f.selector.empty() ? fmt::format("by the --{} frame's sensor_type", f.input)
                               : fmt::format("by --{} (default {})", f.selector, f.default_member);
        text += fmt::format("  {:<{}}{}: {}, {}\n", cli_name(f.name), kNameColumn, f.description,
                            fmt::join(f.members, ", "), how);
    }
    return text;
}

}  // namespace depthsim::pipeline
