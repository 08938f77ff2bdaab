#pragma once
// What every command shares, in one place: the --threads option and its cap on TBB, and
// the guard that no output overwrites an input. (The one-line summary of an estimate is
// summary_lines() in run_estimate.h.)

#include <CLI/CLI.hpp>
#include <tbb/global_control.h>

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace depthsim::pipeline {

/// Adds "--threads N" (1 to 4096; default all cores) to `command`, stored in `threads`.
CLI::Option* add_threads_option(CLI::App& command, int& threads);

/// Adds "--memory-limit SIZE" (e.g. 32G; default 16G, sim/memory_limit.h) to `command`; the
/// value sets the process's limit as it is parsed, and a bad one is a UsageError.
CLI::Option* add_memory_limit_option(CLI::App& command);

/// At most N worker threads while the object lives (0: all cores). Outputs never depend
/// on it.
class ThreadLimit {
  public:
    explicit ThreadLimit(int threads) {
        if (threads > 0) {
            m_control.emplace(tbb::global_control::max_allowed_parallelism,
                              static_cast<std::size_t>(threads));
        }
    }

  private:
    std::optional<tbb::global_control> m_control;
};

/// True when `a` and `b` name the same file (after resolving ".", ".." and links), whether
/// or not it exists.
bool same_file(const std::filesystem::path& a, const std::filesystem::path& b);

/// Throws sim::UsageError "<option> <out>: would overwrite the input <file> (choose another
/// name)" when one of `outputs` is one of `inputs` or an input's <stem>.json.
void refuse_overwriting_inputs(const std::vector<std::filesystem::path>& outputs,
                               const std::vector<std::filesystem::path>& inputs,
                               const std::string& option, const std::filesystem::path& out);

}  // namespace depthsim::pipeline
