#include "sim/atomic_file.h"

#include "sim/error.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdint>
#include <system_error>

namespace depthsim::sim {

namespace fs = std::filesystem;

namespace {

std::string errno_message(int error) {
    return std::error_code(error, std::generic_category()).message();
}

[[noreturn]] void throw_write_error(const fs::path& path, const std::string& reason) {
    throw OutputError(path.string() + ": cannot write: " + reason);
}

fs::path temp_path_for(const fs::path& path) {
    // One counter per process so that two AtomicFiles for the same target, on any threads,
    // never share a temporary; the pid separates processes writing into one directory.
    static std::atomic<std::uint64_t> counter{0};
    const std::uint64_t n = counter.fetch_add(1, std::memory_order_relaxed);
    // Built by appending: GCC 12 gives a false -Wrestrict for `"." + std::string`.
    std::string name = ".";
    name += path.filename().string();
    name += ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(n);
    name += path.extension().string();
    return path.parent_path() / name;
}

// Writes all of `bytes` to `fd`, retrying short writes; returns 0 or an errno value.
int write_all(int fd, std::string_view bytes) {
    while (!bytes.empty()) {
        const ssize_t n = ::write(fd, bytes.data(), bytes.size());
        if (n < 0) {
            if (errno == EINTR) continue;
            return errno;
        }
        bytes.remove_prefix(static_cast<std::size_t>(n));
    }
    return 0;
}

}  // namespace

AtomicFile::AtomicFile(fs::path path) : m_path(std::move(path)) {
    if (!m_path.has_filename()) throw_write_error(m_path, "not a file name");
    const fs::path parent = m_path.parent_path();
    if (!parent.empty()) {
        std::error_code ec;
        fs::create_directories(parent, ec);
        if (ec) {
            throw_write_error(m_path,
                              "cannot create directory '" + parent.string() + "': " + ec.message());
        }
    }
    m_temp_path = temp_path_for(m_path);
}

AtomicFile::~AtomicFile() {
    if (!m_committed) {
        std::error_code ignored;
        fs::remove(m_temp_path, ignored);
    }
}

void AtomicFile::write(std::string_view bytes) {
    DS_CHECK(!m_committed, "{} is already committed", m_path.string());
    const int fd = ::open(m_temp_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    if (fd < 0) throw_write_error(m_path, errno_message(errno));
    const int write_error = write_all(fd, bytes);
    // close() can report a deferred write error (e.g. ENOSPC on a network file system).
    const int close_error = ::close(fd) == 0 ? 0 : errno;
    if (write_error != 0) throw_write_error(m_path, errno_message(write_error));
    if (close_error != 0) throw_write_error(m_path, errno_message(close_error));
}

void AtomicFile::commit() {
    DS_CHECK(!m_committed, "{} is already committed", m_path.string());
    std::error_code ec;
    fs::rename(m_temp_path, m_path, ec);
    if (ec) throw_write_error(m_path, ec.message());
    m_committed = true;
}

void write_file_atomic(const fs::path& path, std::string_view bytes) {
    AtomicFile file(path);
    file.write(bytes);
    file.commit();
}

std::string read_file_bytes(const fs::path& path, std::string_view what) {
    const auto fail = [&](const std::string& reason) -> IoError {
        return IoError(path.string() + ": cannot read " + std::string(what) + ": " + reason);
    };
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) throw fail(errno_message(errno));
    struct FdCloser {
        int fd;
        ~FdCloser() { ::close(fd); }
    } closer{fd};
    struct stat info {};
    if (::fstat(fd, &info) != 0) throw fail(errno_message(errno));
    if (S_ISDIR(info.st_mode)) throw fail(errno_message(EISDIR));
    std::string bytes;
    if (S_ISREG(info.st_mode)) bytes.reserve(static_cast<std::size_t>(info.st_size));
    char buffer[1 << 16];
    for (;;) {
        const ssize_t n = ::read(fd, buffer, sizeof buffer);
        if (n < 0) {
            if (errno == EINTR) continue;
            throw fail(errno_message(errno));
        }
        if (n == 0) break;
        bytes.append(buffer, static_cast<std::size_t>(n));
    }
    return bytes;
}

void commit_all(std::span<const std::unique_ptr<AtomicFile>> files) {
    try {
        for (const auto& f : files) f->commit();
    } catch (const IoError&) {
        for (const auto& f : files) {
            std::error_code ignored;
            if (f->committed()) std::filesystem::remove(f->path(), ignored);
        }
        throw;
    }
}

}  // namespace depthsim::sim
