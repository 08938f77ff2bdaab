#pragma once
// Writing files so that a reader never sees a partial one: every byte goes to a
// temporary file in the target's directory, which is renamed onto the target
// only when complete (rename(2) is atomic within one file system).

#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <string_view>

namespace depthsim::sim {

/// A file being written: bytes go to temp_path() and appear at path() only on commit().
/// The constructor creates the parent directories and throws IoError naming path() if it
/// cannot. The temporary is named ".<filename>.tmp-<pid>-<counter><extension>" in the same
/// directory, keeping the real extension last for libraries that pick a format by it; the
/// constructor does not create it. The destructor removes an uncommitted temporary.
class AtomicFile {
  public:
    explicit AtomicFile(std::filesystem::path path);
    ~AtomicFile();
    AtomicFile(const AtomicFile&) = delete;
    AtomicFile& operator=(const AtomicFile&) = delete;

    /// The final path the file appears at after commit().
    const std::filesystem::path& path() const { return m_path; }
    /// The temporary file to write to, in the same directory as path().
    const std::filesystem::path& temp_path() const { return m_temp_path; }
    /// Whether commit() has succeeded.
    bool committed() const { return m_committed; }

    /// Writes `bytes` to the temporary, replacing its contents; throws IoError naming path().
    void write(std::string_view bytes);
    /// Renames the temporary onto path(); throws IoError naming path() (the temporary is then
    /// removed by the destructor and path() is left as it was).
    void commit();

  private:
    std::filesystem::path m_path;
    std::filesystem::path m_temp_path;
    bool m_committed = false;
};

/// Writes `bytes` to `path` atomically (see AtomicFile); throws IoError
/// "PATH: cannot write: REASON".
void write_file_atomic(const std::filesystem::path& path, std::string_view bytes);

/// Commits every file of a set that must appear all or none: if a rename fails, the
/// files already renamed are removed again and the IoError is rethrown.
void commit_all(std::span<const std::unique_ptr<AtomicFile>> files);

/// Reads the whole file at `path`; throws IoError "PATH: cannot read WHAT: REASON", where
/// `what` names the expected format (e.g. "EXR") for the message.
std::string read_file_bytes(const std::filesystem::path& path, std::string_view what = "file");

}  // namespace depthsim::sim
