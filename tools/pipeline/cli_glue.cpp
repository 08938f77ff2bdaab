#include "tools/pipeline/cli_glue.h"

#include "sim/error.h"
#include "sim/memory_limit.h"

#include <fmt/format.h>

namespace depthsim::pipeline {

namespace fs = std::filesystem;

CLI::Option* add_memory_limit_option(CLI::App& command) {
    return command.add_option_function<std::string>(
        "--memory-limit",
        [](const std::string& value) {
            sim::set_memory_limit(sim::parse_memory_size(value, "--memory-limit"));
        },
        "Refuse work estimated to need more memory than SIZE (K, M, G, T; default 16G)");
}

CLI::Option* add_threads_option(CLI::App& command, int& threads) {
    return command.add_option("--threads", threads, "Worker threads (default: all cores)")
        ->check(CLI::Range(1, 4096));
}

bool same_file(const fs::path& a, const fs::path& b) {
    std::error_code ec;
    return fs::weakly_canonical(a, ec) == fs::weakly_canonical(b, ec);
}

void refuse_overwriting_inputs(const std::vector<fs::path>& outputs,
                               const std::vector<fs::path>& inputs, const std::string& option,
                               const fs::path& out) {
    for (const fs::path& input : inputs) {
        fs::path sidecar = input;
        sidecar.replace_extension(".json");
        for (const fs::path& p : outputs) {
            if (same_file(p, input) || same_file(p, sidecar)) {
                throw sim::UsageError(
                    fmt::format("{} {}: would overwrite the input {} (choose another name)", option,
                                out.string(), p.string()));
            }
        }
    }
}

}  // namespace depthsim::pipeline
