#pragma once
// The project's error types. The library throws; only main() catches and prints.

#include <fmt/format.h>

#include <stdexcept>
#include <string>

namespace depthsim::sim {

/// Base of every error depthsim throws on purpose.
class Error : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

/// Bad user input in a configuration: names the file, the JSON path and what was
/// expected, e.g. `scene.json: /sensors/0/intrinsics/fx: must be > 0, got -5`.
class ConfigError : public Error {
  public:
    ConfigError(std::string file, std::string json_path, const std::string& expectation)
        : Error(json_path.empty() ? file + ": " + expectation
                                  : file + ": " + json_path + ": " + expectation),
          m_file(std::move(file)),
          m_json_path(std::move(json_path)) {}
    const std::string& file() const { return m_file; }
    const std::string& json_path() const { return m_json_path; }

  private:
    std::string m_file;
    std::string m_json_path;
};

/// A file that cannot be read or written, or a library (Embree, OpenEXR) that
/// failed; the message names the path or the operation.
class IoError : public Error {
  public:
    using Error::Error;
};

/// A file that cannot be written, or a folder that cannot be created (the disk is full,
/// no permission, ...): not bad input, so `main()` exits with status 1, not 2.
class OutputError : public IoError {
  public:
    using IoError::IoError;
};

/// A bad command-line argument: the message names the option and what was expected.
class UsageError : public Error {
  public:
    using Error::Error;
};

/// A broken internal invariant (a bug), raised by DS_CHECK with file:line.
class InternalError : public Error {
  public:
    using Error::Error;
};

}  // namespace depthsim::sim

/// Always-on invariant check: throws InternalError naming file:line, the condition
/// and an optional fmt-formatted explanation with the values involved.
#define DS_CHECK(cond, ...)                                                                     \
    do {                                                                                        \
        if (!(cond)) {                                                                          \
            throw ::depthsim::sim::InternalError(::fmt::format("{}:{}: check failed: {} {}",    \
                                                               __FILE__, __LINE__, #cond,       \
                                                               ::fmt::format("" __VA_ARGS__))); \
        }                                                                                       \
    } while (false)
