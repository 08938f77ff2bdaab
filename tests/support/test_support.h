#pragma once
// Helpers shared by the test suites: paths to test data, scratch directories,
// and running the `depthsim` binary as a user would.

#include <filesystem>
#include <string>
#include <vector>

namespace depthsim::testing {

/// tests/data/<relative>.
std::filesystem::path data_path(const std::string& relative);
/// The repository root.
std::filesystem::path source_path(const std::string& relative);

/// A fresh, empty directory for one test, removed when the object dies.
class ScratchDir {
  public:
    ScratchDir();
    ~ScratchDir();
    ScratchDir(const ScratchDir&) = delete;
    ScratchDir& operator=(const ScratchDir&) = delete;
    const std::filesystem::path& path() const { return m_path; }
    std::filesystem::path operator/(const std::string& name) const { return m_path / name; }
    /// Writes `text` to a file in this directory and returns its path.
    std::filesystem::path write(const std::string& name, const std::string& text) const;
    /// Number of regular files below this directory (recursively).
    int file_count() const;

  private:
    std::filesystem::path m_path;
};

struct CommandResult {
    int exit_code = -1;
    std::string out;  // stdout
    std::string err;  // stderr
};

/// Runs the built `depthsim` binary with `args` (a shell-quoted argument string)
/// in working directory `cwd`.
CommandResult run_depthsim(const std::string& args, const std::filesystem::path& cwd = {});

/// Writes `scene_json` as `dir`/scene.json and renders it with the binary into `dir`/out;
/// returns the render's result (exit_code 0 when it worked).
CommandResult render_into(const ScratchDir& dir, const std::string& scene_json);

/// Reads a whole file as bytes.
std::string read_file(const std::filesystem::path& path);

/// How many times `what` occurs in `text`, overlaps included.
int count_of(const std::string& text, const std::string& what);

/// `path` in single quotes, for a run_depthsim argument string.
std::string quoted(const std::filesystem::path& path);

/// Every entry (file or folder) below `dir`, relative to it, sorted.
std::vector<std::filesystem::path> files_in(const std::filesystem::path& dir);

/// Runs `args`, which must fail on bad input: exit status 2, one line on stderr starting
/// "error: " and containing `message`, nothing on stdout, and nothing created below `dir`.
void expect_bad_input(const std::string& args, const std::string& message,
                      const std::filesystem::path& dir);

}  // namespace depthsim::testing
