#include "tools/pipeline/exit_status.h"

#include "sim/error.h"
#include "sim/interrupt.h"

#include <CLI/CLI.hpp>

#include <array>
#include <csignal>

namespace depthsim::pipeline {

namespace {

constexpr std::array kTable = {
    ExitStatusRow{kExitSuccess, "success"},
    ExitStatusRow{kExitFailure,
                  "an output could not be written (the disk is full, a folder cannot be "
                  "created, no permission) or another failure"},
    ExitStatusRow{kExitBadInput,
                  "bad input: a malformed or invalid scene file, a missing or unreadable asset "
                  "or image, a parameter out of its range, a bad option or command, a scene "
                  "above the memory limit"},
    ExitStatusRow{kExitInternal,
                  "an internal error: a bug (please report it with the command line)"},
    ExitStatusRow{kExitInterrupted + SIGINT, "interrupted by SIGINT (Ctrl-C)"},
    ExitStatusRow{kExitInterrupted + SIGTERM, "terminated by SIGTERM"},
};

}  // namespace

std::span<const ExitStatusRow> exit_status_table() { return kTable; }

ErrorReport report_for(const std::exception_ptr& error) {
    try {
        std::rethrow_exception(error);
    } catch (const CLI::ParseError& e) {
        return {kExitBadInput, "error", std::string(e.what()) + " (see depthsim --help)"};
    } catch (const sim::Interrupted& e) {
        return {kExitInterrupted + e.signal(), "depthsim", e.what()};
    } catch (const sim::InternalError& e) {
        return {kExitInternal, "internal error", e.what()};
    } catch (const sim::OutputError& e) {
        return {kExitFailure, "error", e.what()};
    } catch (const sim::Error& e) {
        // ConfigError, UsageError and IoError (an input that cannot be read).
        return {kExitBadInput, "error", e.what()};
    } catch (const std::bad_alloc&) {
        return {kExitFailure, "error",
                "out of memory (see --memory-limit and docs/errors.md#memory)"};
    } catch (const std::exception& e) {
        return {kExitFailure, "error", e.what()};
    } catch (...) {
        return {kExitInternal, "internal error", "an exception of unknown type"};
    }
}

}  // namespace depthsim::pipeline
