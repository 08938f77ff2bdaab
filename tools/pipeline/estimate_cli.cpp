// `depthsim estimate` made from a registry (see estimate_cli.h). Flags are parsed by CLI11
// as strings and turned into the parameter block's JSON types here, so every value check
// is the estimator's own (sim::Params), reported at the flag.

#include "tools/pipeline/estimate_cli.h"

#include "sim/error.h"
#include "tools/pipeline/cli_glue.h"
#include "tools/pipeline/estimator_list.h"
#include "tools/pipeline/run_estimate.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <charconv>
#include <cmath>
#include <map>
#include <memory>
#include <sstream>

namespace depthsim::pipeline {

using estimators::EstimatorInfo;
using estimators::ParamSpec;
using estimators::ParamType;

namespace {

// The options of one subcommand, read after parsing.
struct CommandOptions {
    std::string estimator;
    std::vector<std::pair<std::string, CLI::Option*>> inputs;    // input name -> option
    std::map<std::string, std::vector<std::string>> many_files;  // storage of --views ...
    std::vector<std::pair<const ParamSpec*, CLI::Option*>> params;
    CLI::Option* selector = nullptr;  // a family's --method
    std::string selector_key;
    std::string out;
    int threads = 0;
};

double parse_number(const std::string& flag, const std::string& text) {
    double value = 0.0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(value)) {
        throw sim::UsageError(fmt::format("{}: must be a number, got \"{}\"", flag, text));
    }
    return value;
}

std::int64_t parse_integer(const std::string& flag, const std::string& text) {
    std::int64_t value = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (ec != std::errc() || end != text.data() + text.size()) {
        throw sim::UsageError(fmt::format("{}: must be an integer, got \"{}\"", flag, text));
    }
    return value;
}

// "9x7" -> [9, 7].
nlohmann::json parse_size(const std::string& flag, const std::string& text) {
    const std::size_t x = text.find('x');
    const std::string expected = fmt::format("{}: must be WxH (e.g. 9x7), got \"{}\"", flag, text);
    if (x == std::string::npos) throw sim::UsageError(expected);
    try {
        return {parse_integer(flag, text.substr(0, x)), parse_integer(flag, text.substr(x + 1))};
    } catch (const sim::UsageError&) {
        throw sim::UsageError(expected);
    }
}

// "X,Y,Z" -> [x, y, z].
nlohmann::json parse_vec3(const std::string& flag, const std::string& text) {
    std::istringstream in(text);
    double x = 0, y = 0, z = 0;
    char c1 = 0, c2 = 0;
    if (!(in >> x >> c1 >> y >> c2 >> z) || c1 != ',' || c2 != ',' || !in.eof()) {
        throw sim::UsageError(fmt::format("{} {}: must be three numbers X,Y,Z", flag, text));
    }
    return {x, y, z};
}

nlohmann::json param_value(const ParamSpec& spec, const CLI::Option& option) {
    const std::string flag = estimators::flag_of(spec);
    const std::vector<std::string>& values = option.results();
    switch (spec.type) {
        case ParamType::kBoolean:
            return !spec.negated;
        case ParamType::kNumber: {
            // A whole number stays an integer, so that messages show it as typed ("got 2").
            const double x = parse_number(flag, values.back());
            if (x == std::trunc(x) && std::fabs(x) < 9e15) return static_cast<std::int64_t>(x);
            return x;
        }
        case ParamType::kInteger:
            return parse_integer(flag, values.back());
        case ParamType::kString:
            return values.back();
        case ParamType::kSize:
            return parse_size(flag, values.back());
        case ParamType::kVec3List: {
            nlohmann::json list = nlohmann::json::array();
            for (const std::string& v : values) list.push_back(parse_vec3(flag, v));
            return list;
        }
    }
    return nullptr;
}

void add_param(CLI::App& cmd, CommandOptions& o, const ParamSpec& spec) {
    const std::string flag = estimators::flag_of(spec);
    for (const auto& [known, option] : o.params) {
        if (estimators::flag_of(*known) == flag) return;  // a family's members share it
    }
    CLI::Option* option = nullptr;
    if (spec.type == ParamType::kBoolean) {
        option = cmd.add_flag(flag)->description(std::string(spec.help));
    } else {
        option = cmd.add_option(flag)->description(std::string(spec.help));
        if (spec.type == ParamType::kVec3List) option->take_all();
        if (!spec.default_text.empty()) option->default_str(std::string(spec.default_text));
        if (spec.required) option->required();
    }
    o.params.emplace_back(&spec, option);
}

void add_input(CLI::App& cmd, CommandOptions& o, const estimators::InputSpec& in) {
    for (const auto& [name, option] : o.inputs) {
        if (name == in.name) return;
    }
    std::string names = "--" + std::string(in.name);
    if (!in.short_flag.empty()) names += ",-" + std::string(in.short_flag);
    // Several files: bound to a vector, which CLI11 fills from one or more values.
    CLI::Option* option =
        in.many ? cmd.add_option(names, o.many_files[std::string(in.name)]) : cmd.add_option(names);
    option->description(std::string(in.help));
    if (in.required) option->required();
    o.inputs.emplace_back(in.name, option);
}

EstimateRequest request_of(const CommandOptions& o) {
    EstimateRequest r;
    r.estimator = o.estimator;
    for (const auto& [name, option] : o.inputs) {
        for (const std::string& file : option->results()) r.inputs.files[name].push_back(file);
    }
    for (const auto& [spec, option] : o.params) {
        if (option->count() > 0) r.params[std::string(spec->key)] = param_value(*spec, *option);
    }
    if (o.selector != nullptr && o.selector->count() > 0) {
        r.params[o.selector_key] = o.selector->results().back();
    }
    r.out = o.out;
    return r;
}

CLI::App* add_command(CLI::App& estimate, std::string_view name, std::string_view description,
                      const std::vector<const EstimatorInfo*>& members,
                      std::shared_ptr<CommandOptions> o, int& exit_code, std::FILE* out,
                      const estimators::EstimatorRegistry& registry) {
    CLI::App* cmd = estimate.add_subcommand(cli_name(name), std::string(description));
    if (cli_name(name) != name) cmd->alias(std::string(name));
    for (const EstimatorInfo* m : members) {
        for (const estimators::InputSpec& in : m->inputs) add_input(*cmd, *o, in);
    }
    cmd->add_option("--out,-o", o->out,
                    "OUT.exr (every channel) or OUT.pfm (the map); also writes OUT.json and "
                    "OUT_preview.png (default: beside the reference input)");
    for (const EstimatorInfo* m : members) {
        for (const ParamSpec& p : m->params) add_param(*cmd, *o, p);
    }
    add_threads_option(*cmd, o->threads);
    add_memory_limit_option(*cmd);
    cmd->callback([o, &exit_code, out, &registry] {
        const ThreadLimit limit(o->threads);
        const EstimateRun run = run_estimate(registry, request_of(*o));
        std::fputs(summary_lines(run).c_str(), out);
        exit_code = 0;
    });
    return cmd;
}

}  // namespace

void add_estimator_commands(CLI::App& estimate, const estimators::EstimatorRegistry& registry,
                            int& exit_code, std::FILE* out) {
    for (const EstimatorInfo* e : registry.estimators()) {
        auto o = std::make_shared<CommandOptions>();
        o->estimator = std::string(e->name);
        add_command(estimate, e->name, e->description, {e}, o, exit_code, out, registry);
    }
    for (const estimators::EstimatorFamily& f : registry.families()) {
        auto o = std::make_shared<CommandOptions>();
        o->estimator = std::string(f.name);
        std::vector<const EstimatorInfo*> members;
        for (std::string_view m : f.members) members.push_back(registry.find(m));
        CLI::App* cmd =
            add_command(estimate, f.name, f.description, members, o, exit_code, out, registry);
        if (!f.selector.empty()) {
            o->selector_key = std::string(f.selector);
            std::vector<std::string> names(f.members.begin(), f.members.end());
            o->selector =
                cmd->add_option("--" + o->selector_key)
                    ->description(fmt::format("The estimator: {}", fmt::join(names, ", ")))
                    ->check(CLI::IsMember(names))
                    ->default_str(std::string(f.default_member));
        }
    }
    CLI::Option* list =
        estimate.add_flag("--list")->description("List every estimator, its inputs and output");
    estimate.require_subcommand(0, 1);
    estimate.callback([&estimate, list, &registry, &exit_code, out] {
        if (list->count() > 0) {
            std::fputs(estimator_list(registry).c_str(), out);
            exit_code = 0;
            return;
        }
        if (estimate.get_subcommands().empty()) {
            throw sim::UsageError(
                "estimate: name an estimator (depthsim estimate --list shows them)");
        }
    });
}

}  // namespace depthsim::pipeline
