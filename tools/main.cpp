// depthsim: the command-line program. Each subcommand lives in its own file;
// this one only dispatches and turns errors into one line and an exit status
// (tools/pipeline/exit_status.h holds the table; docs/errors.md shows it).

#include "sim/error.h"
#include "tools/commands.h"
#include "tools/pipeline/exit_status.h"

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

namespace {

std::vector<std::string> names_of(const CLI::App& app) {
    std::vector<std::string> names;
    for (const CLI::App* sub : app.get_subcommands({})) names.push_back(sub->get_name());
    return names;
}

// True when a subcommand of `app` answers to `name` (its aliases, "plane_sweep" for
// "plane-sweep", included).
bool has_subcommand(const CLI::App& app, const std::string& name) {
    for (const CLI::App* sub : app.get_subcommands({})) {
        if (sub->check_name(name)) return true;
    }
    return false;
}

// CLI11 would report a mistyped command ("rendr", "estimate stero") as a missing one; name
// it instead.
void check_command_names(CLI::App& app, int argc, char** argv) {
    if (argc < 2 || argv[1][0] == '-') return;
    if (!has_subcommand(app, argv[1])) {
        throw depthsim::sim::UsageError(fmt::format("unknown command \"{}\", expected one of: {}",
                                                    argv[1], fmt::join(names_of(app), ", ")));
    }
    const CLI::App& command = *app.get_subcommand(argv[1]);
    const std::vector<std::string> kinds = names_of(command);
    if (argc < 3 || argv[2][0] == '-' || kinds.empty()) return;
    if (!has_subcommand(command, argv[2])) {
        throw depthsim::sim::UsageError(
            fmt::format("unknown command \"{} {}\", expected one of: {}", argv[1], argv[2],
                        fmt::join(kinds, ", ")));
    }
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"depthsim: physically based depth-sensor simulator and ground-truth generator",
                 "depthsim"};
    app.set_version_flag("--version", std::string("depthsim ") + DEPTHSIM_VERSION);
    app.require_subcommand(1);
    int exit_code = 0;
    depthsim::tools::add_render_command(app, exit_code);
    depthsim::tools::add_info_command(app, exit_code);
    depthsim::tools::add_estimate_command(app, exit_code);
    depthsim::tools::add_score_command(app, exit_code);
    depthsim::tools::add_leaderboard_command(app, exit_code);
    try {
        check_command_names(app, argc, argv);
        app.parse(argc, argv);
        return exit_code;
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (...) {
        const depthsim::pipeline::ErrorReport report =
            depthsim::pipeline::report_for(std::current_exception());
        std::fprintf(stderr, "%s: %s\n", report.prefix.c_str(), report.message.c_str());
        return report.status;
    }
}
