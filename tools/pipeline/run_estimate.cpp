// Running one estimator on files (see run_estimate.h).

#include "tools/pipeline/run_estimate.h"

#include "estimators/estimate_files.h"
#include "sim/error.h"
#include "sim/exr_io.h"
#include "sim/params.h"
#include "tools/pipeline/cli_glue.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>

namespace depthsim::pipeline {

namespace fs = std::filesystem;
using estimators::EstimatorFamily;
using estimators::EstimatorInfo;
using estimators::ParamSpec;

namespace {

const ParamSpec* find_param(const EstimatorInfo& info, std::string_view key) {
    for (const ParamSpec& p : info.params) {
        if (p.key == key) return &p;
    }
    return nullptr;
}

// The flag of the parameter at `json_path` ("/max_disp" or "/normals/1": its first token).
std::string flag_at(const std::vector<const EstimatorInfo*>& infos, const std::string& json_path) {
    const std::size_t end = json_path.find('/', 1);
    const std::string key = json_path.substr(1, end == std::string::npos ? end : end - 1);
    for (const EstimatorInfo* info : infos) {
        if (const ParamSpec* p = find_param(*info, key)) return estimators::flag_of(*p);
    }
    return "--" + key;
}

// A ConfigError at a key of a command-line block, reported at the key's flag:
// "command line: /max_disp: must be ..." becomes "--max-disp: must be ...".
[[noreturn]] void rethrow_at_flag(const sim::ConfigError& e,
                                  const std::vector<const EstimatorInfo*>& infos) {
    const std::string prefix =
        e.file() + ": " + (e.json_path().empty() ? "" : e.json_path() + ": ");
    const std::string what = e.what();
    const std::string rest = what.substr(std::min(prefix.size(), what.size()));
    if (e.json_path().empty()) throw sim::UsageError(rest);
    throw sim::UsageError(flag_at(infos, e.json_path()) + ": " + rest);
}

template <class F>
decltype(auto) at_flags(const std::vector<const EstimatorInfo*>& infos, F&& f) {
    try {
        return f();
    } catch (const sim::ConfigError& e) {
        if (e.file() != kCommandLine) throw;
        rethrow_at_flag(e, infos);
    }
}

std::vector<const EstimatorInfo*> members_of(const estimators::EstimatorRegistry& registry,
                                             const EstimatorFamily& family) {
    std::vector<const EstimatorInfo*> out;
    for (std::string_view m : family.members) out.push_back(registry.find(m));
    return out;
}

const EstimatorInfo& member_by_sensor(const estimators::EstimatorRegistry& registry,
                                      const EstimatorFamily& family, const EstimateRequest& r) {
    const std::vector<fs::path>& files = r.inputs.all(family.input);
    DS_CHECK(!files.empty(), "family {} without its input {}", family.name, family.input);
    std::string metadata_name;
    const std::string type = frame_sensor_type(files.front(), &metadata_name);
    if (const EstimatorInfo* info = registry.member_for_sensor(family, type)) return *info;
    std::vector<std::string> types;
    for (const EstimatorInfo* m : members_of(registry, family)) {
        types.push_back("\"" + std::string(m->sensor_types.front()) + "\"");
    }
    throw sim::ConfigError(metadata_name, "/sensor_type",
                           fmt::format("must be a frame type that estimate {} takes ({}), got "
                                       "\"{}\"",
                                       family.name, fmt::join(types, ", "), type));
}

// A family's command takes the union of its members' flags; those the chosen member does
// not take are refused, naming what chose it: the method, or the frame's type.
void refuse_foreign_params(const estimators::EstimatorRegistry& registry,
                           const EstimatorFamily& family, const EstimatorInfo& chosen,
                           const nlohmann::json& params) {
    for (const auto& [key, value] : params.items()) {
        if (find_param(chosen, key) != nullptr) continue;
        const std::string flag = flag_at(members_of(registry, family), "/" + key);
        throw sim::UsageError(
            family.selector.empty()
                ? fmt::format("{}: does not apply to {} frames", flag, chosen.sensor_types.front())
                : fmt::format("{}: does not apply to {} {}", flag, family.selector, chosen.name));
    }
}

void check_inputs(const EstimatorInfo& info, const estimators::EstimateInputs& inputs) {
    for (const estimators::InputSpec& in : info.inputs) {
        const std::size_t n = inputs.all(in.name).size();
        if (in.required && n == 0) {
            throw sim::UsageError(fmt::format("--{}: is required", in.name));
        }
        if (!in.many && n > 1) {
            throw sim::UsageError(fmt::format("--{}: takes one file, got {}", in.name, n));
        }
        if (in.many && n > 0 && n < in.min_files) {
            throw sim::UsageError(
                fmt::format("--{}: needs at least {} frames, got {}", in.name, in.min_files, n));
        }
    }
    for (const auto& entry : inputs.files) {  // not [name, files]: clang 14 cannot capture those
        const std::string& name = entry.first;
        const bool known = std::any_of(info.inputs.begin(), info.inputs.end(),
                                       [&](const auto& in) { return in.name == name; });
        DS_CHECK(known || entry.second.empty(), "estimator {} has no input {}", info.name, name);
    }
}

std::vector<fs::path> every_input(const estimators::EstimateInputs& inputs) {
    std::vector<fs::path> out;
    for (const auto& [name, files] : inputs.files)
        out.insert(out.end(), files.begin(), files.end());
    return out;
}

}  // namespace

const EstimatorInfo& chosen_estimator(const estimators::EstimatorRegistry& registry,
                                      const EstimateRequest& request) {
    if (const EstimatorInfo* info = registry.find(request.estimator)) return *info;
    const EstimatorFamily* family = registry.find_family(request.estimator);
    if (family == nullptr) {
        throw sim::UsageError(fmt::format("unknown estimator \"{}\", expected one of: {}",
                                          request.estimator,
                                          estimators::estimator_names(registry)));
    }
    if (family->selector.empty()) return member_by_sensor(registry, *family, request);
    const sim::Params block = sim::Params::root(request.params, kCommandLine);
    return at_flags(members_of(registry, *family), [&]() -> const EstimatorInfo& {
        return registry.member_by_selector(*family, block);
    });
}

EstimateRun run_estimate(const estimators::EstimatorRegistry& registry,
                         const EstimateRequest& request) {
    EstimateRun run;
    run.info = &chosen_estimator(registry, request);
    const EstimatorInfo& info = *run.info;
    nlohmann::json params = request.params;
    if (const EstimatorFamily* family = registry.find_family(request.estimator)) {
        if (!family->selector.empty()) params.erase(std::string(family->selector));
        refuse_foreign_params(registry, *family, info, params);
    }
    check_inputs(info, request.inputs);
    for (const estimators::InputSpec& in : info.inputs) {
        if (!in.required) continue;
        const std::vector<fs::path>& files = request.inputs.all(in.name);
        run.inputs.insert(run.inputs.end(), files.begin(), files.end());
    }
    const std::vector<const EstimatorInfo*> infos = {&info};
    const sim::Params block = sim::Params::root(params, kCommandLine);
    const std::unique_ptr<estimators::Estimator> estimator = at_flags(infos, [&] {
        auto made = info.make(block);
        block.finish();
        return made;
    });
    const fs::path reference =
        at_flags(infos, [&] { return estimator->reference(request.inputs); });
    const fs::path out = request.out.empty()
                             ? estimators::default_estimate_path(reference, info.output_suffix)
                             : request.out;
    if (!estimators::is_estimate_file_name(out)) {
        throw sim::UsageError(fmt::format("--out {}: must be a file name ending in .exr or .pfm",
                                          request.out.string()));
    }
    refuse_overwriting_inputs(estimators::estimate_file_paths(out), every_input(request.inputs),
                              "--out", out);
    run.estimate = at_flags(infos, [&] { return estimator->estimate(request.inputs); });
    if (info.check_truth != nullptr) run.check = info.check_truth(request.inputs, run.estimate);
    if (run.check) run.estimate.maps.metadata()["error_vs_ground_truth"] = run.check->sidecar;
    estimators::write_estimate_files(run.estimate, out);
    run.files = estimators::estimate_file_paths(out);
    return run;
}

std::string summary_lines(const EstimateRun& run) {
    const estimators::Estimate& e = run.estimate;
    std::vector<std::string> inputs;
    for (const fs::path& f : run.inputs) inputs.push_back(f.string());
    std::vector<std::string> files;
    for (const fs::path& f : run.files) files.push_back(f.string());
    std::string text =
        fmt::format("depthsim: {} {} of {} ({} x {}, {} valid pixels) into {}\n", run.info->name,
                    estimators::to_string(e.kind), fmt::join(inputs, " / "), e.maps.width(),
                    e.maps.height(), e.valid_pixels(), fmt::join(files, ", "));
    if (run.check) text += "  vs " + run.check->summary + "\n";
    return text;
}

std::string frame_sensor_type(const fs::path& frame, std::string* metadata_name) {
    fs::path sidecar = frame;
    sidecar.replace_extension(".json");
    std::error_code ec;
    nlohmann::json metadata;
    std::string name;
    if (fs::is_regular_file(sidecar, ec)) {
        metadata = sim::read_json_file(sidecar.string());
        name = sidecar.string();
    } else {
        metadata = sim::read_exr(frame).metadata();
        name = frame.string() + " (header depthsim/metadata)";
        if (metadata.empty()) {
            throw sim::ConfigError(
                frame.string(), "",
                fmt::format("has no metadata: expected the sidecar {} beside it or the EXR "
                            "header attribute depthsim/metadata",
                            sidecar.filename().string()));
        }
    }
    if (metadata_name != nullptr) *metadata_name = name;
    if (!metadata.is_object() || !metadata.contains("sensor_type")) {
        throw sim::ConfigError(name, "/sensor_type",
                               "is required (the type of the sensor that wrote the frame)");
    }
    if (!metadata["sensor_type"].is_string()) {
        throw sim::ConfigError(name, "/sensor_type",
                               "must be a string, got " + metadata["sensor_type"].dump());
    }
    return metadata["sensor_type"].get<std::string>();
}

}  // namespace depthsim::pipeline
