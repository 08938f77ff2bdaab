#include "tests/support/child_process.h"

#include "tests/support/test_support.h"

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdlib>
#include <stdexcept>

namespace depthsim::testing {

namespace fs = std::filesystem;

ChildProcess::ChildProcess(const std::vector<std::string>& args, const ChildOptions& options) {
    static std::atomic<int> counter{0};
    const fs::path base =
        fs::temp_directory_path() /
        ("depthsim-child-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    m_out = base.string() + ".out";
    m_err = base.string() + ".err";
    std::vector<std::string> argv_strings{DEPTHSIM_BINARY};
    argv_strings.insert(argv_strings.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& a : argv_strings) argv.push_back(a.data());
    argv.push_back(nullptr);
    m_pid = ::fork();
    if (m_pid < 0) throw std::runtime_error("fork failed");
    if (m_pid == 0) {
        // The child: only async-signal-safe calls until exec.
        const int out = ::open(m_out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        const int err = ::open(m_err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        const int in = ::open("/dev/null", O_RDONLY);
        if (out < 0 || err < 0 || in < 0) ::_exit(127);
        ::dup2(out, 1);
        ::dup2(err, 2);
        ::dup2(in, 0);
        if (!options.cwd.empty() && ::chdir(options.cwd.c_str()) != 0) ::_exit(127);
        if (options.max_file_bytes > 0) {
            const rlimit limit{options.max_file_bytes, options.max_file_bytes};
            ::setrlimit(RLIMIT_FSIZE, &limit);
            ::signal(SIGXFSZ, SIG_IGN);  // a write past the limit fails with EFBIG instead
        }
        ::execv(argv[0], argv.data());
        ::_exit(127);
    }
}

ChildProcess::~ChildProcess() {
    if (m_pid > 0) {
        ::kill(m_pid, SIGKILL);
        wait();
    }
}

void ChildProcess::signal(int signal) const {
    if (m_pid > 0) ::kill(m_pid, signal);
}

ChildResult ChildProcess::wait() {
    ChildResult result;
    int status = 0;
    rusage usage{};
    while (::wait4(m_pid, &status, 0, &usage) < 0) {
    }
    m_pid = -1;
    if (WIFEXITED(status)) result.exit_code = WEXITSTATUS(status);
    if (WIFSIGNALED(status)) result.term_signal = WTERMSIG(status);
    result.max_rss_bytes = std::int64_t{usage.ru_maxrss} * 1024;
    result.out = read_file(m_out);
    result.err = read_file(m_err);
    std::error_code ignored;
    fs::remove(m_out, ignored);
    fs::remove(m_err, ignored);
    return result;
}

ChildResult run_child(const std::vector<std::string>& args, const ChildOptions& options) {
    ChildProcess child(args, options);
    return child.wait();
}

}  // namespace depthsim::testing
