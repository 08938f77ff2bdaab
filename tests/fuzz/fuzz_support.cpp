#include "tests/fuzz/fuzz_support.h"

#include "sim/error.h"
#include "sim/memory_limit.h"

#include <fmt/format.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <system_error>

namespace depthsim::fuzz {

namespace fs = std::filesystem;

namespace {

// Removes the scratch folder when the fuzzer exits normally (after -max_total_time or
// -runs); a crashed run leaves it in the temporary folder, named by its process id.
struct Scratch {
    fs::path path;
    Scratch() {
        path = fs::temp_directory_path() / fmt::format("depthsim_fuzz_{}", ::getpid());
        fs::create_directories(path);
    }
    ~Scratch() {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
};

// depthsim's memory limit at 256 MiB (README.md): every size a reader takes from its input
// is checked against it before allocating, so the 2 GiB that libFuzzer allows an input
// (-rss_limit_mb, -malloc_limit_mb) is only reached by an allocation no check guards.
const bool g_memory_limit_set = [] {
    sim::set_memory_limit(std::uint64_t{256} << 20);
    return true;
}();

}  // namespace

const fs::path& scratch_dir() {
    static const Scratch scratch;
    return scratch.path;
}

fs::path write_input(std::string_view name, const std::uint8_t* data, std::size_t size) {
    const fs::path path = scratch_dir() / name;
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    out.close();
    if (!out) {
        std::fprintf(stderr, "fuzz: cannot write %s\n", path.c_str());
        std::abort();
    }
    return path;
}

void expect_clean(const std::function<void()>& read) {
    try {
        read();
    } catch (const sim::InternalError&) {
        throw;  // a failed invariant check is a bug, not a clean rejection
    } catch (const sim::Error&) {
        // ConfigError, IoError, UsageError, AssetError: the input was rejected cleanly.
    }
}

}  // namespace depthsim::fuzz
