#pragma once
// The built `depthsim` binary as a child process the test can signal, limit and measure
// (run_depthsim() in test_support.h runs it to completion through the shell).

#include <sys/types.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace depthsim::testing {

struct ChildOptions {
    std::filesystem::path cwd;         // empty: the test's
    std::uint64_t max_file_bytes = 0;  // RLIMIT_FSIZE; 0: none
};

struct ChildResult {
    int exit_code = -1;              // -1 if killed by a signal
    int term_signal = 0;             // the signal that killed it, or 0
    std::int64_t max_rss_bytes = 0;  // peak resident size (getrusage of the child)
    std::string out, err;
};

class ChildProcess {
  public:
    /// Starts DEPTHSIM_BINARY with `args`, stdout and stderr captured.
    explicit ChildProcess(const std::vector<std::string>& args, const ChildOptions& options = {});
    ~ChildProcess();
    ChildProcess(const ChildProcess&) = delete;
    ChildProcess& operator=(const ChildProcess&) = delete;

    /// Sends `signal` to the child.
    void signal(int signal) const;
    /// Waits for the child to end.
    ChildResult wait();
    bool running() const { return m_pid > 0; }

  private:
    pid_t m_pid = -1;
    std::filesystem::path m_out, m_err;
};

/// Runs `args` to completion (ChildProcess).
ChildResult run_child(const std::vector<std::string>& args, const ChildOptions& options = {});

}  // namespace depthsim::testing
