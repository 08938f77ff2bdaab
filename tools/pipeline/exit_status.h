#pragma once
// The exit statuses of `depthsim` and which error ends with which: the one table that
// docs/errors.md shows (tests/docs check the page against it) and main() uses.

#include <exception>
#include <span>
#include <string>
#include <string_view>

namespace depthsim::pipeline {

inline constexpr int kExitSuccess = 0;
inline constexpr int kExitFailure = 1;        // output could not be written, or anything else
inline constexpr int kExitBadInput = 2;       // the input is wrong; fix it and rerun
inline constexpr int kExitInternal = 70;      // a bug (EX_SOFTWARE of sysexits.h)
inline constexpr int kExitInterrupted = 128;  // + the signal: 130 SIGINT, 143 SIGTERM

/// One row of the table in docs/errors.md.
struct ExitStatusRow {
    int status;
    std::string_view meaning;
};

/// Every status `depthsim` exits with, in increasing order.
std::span<const ExitStatusRow> exit_status_table();

/// How main() reports an error that ended a command: `prefix` begins the one line on
/// stderr ("error", "internal error", "depthsim"), `message` follows it.
struct ErrorReport {
    int status = kExitFailure;
    std::string prefix;
    std::string message;
};

/// The report for the exception `error` (any type; rethrown and caught here). CLI11's
/// parse errors are bad input; its help and version requests are not errors and are
/// handled by main() before this.
ErrorReport report_for(const std::exception_ptr& error);

}  // namespace depthsim::pipeline
