#include "tests/support/test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace depthsim::testing {

namespace fs = std::filesystem;

fs::path data_path(const std::string& relative) {
    return fs::path(DEPTHSIM_TEST_DATA_DIR) / relative;
}

fs::path source_path(const std::string& relative) {
    return fs::path(DEPTHSIM_SOURCE_DIR) / relative;
}

ScratchDir::ScratchDir() {
    static std::atomic<int> counter{0};
    const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : "test";
    for (char& c : name) {
        if (c == '/') c = '_';
    }
    m_path = fs::temp_directory_path() / ("depthsim-" + name + "-" + std::to_string(::getpid()) +
                                          "-" + std::to_string(counter++));
    fs::remove_all(m_path);
    fs::create_directories(m_path);
}

ScratchDir::~ScratchDir() {
    std::error_code ignored;
    fs::remove_all(m_path, ignored);
}

fs::path ScratchDir::write(const std::string& name, const std::string& text) const {
    const fs::path path = m_path / name;
    fs::create_directories(path.parent_path());
    std::ofstream(path, std::ios::binary) << text;
    return path;
}

int ScratchDir::file_count() const {
    int count = 0;
    for (const auto& entry : fs::recursive_directory_iterator(m_path)) {
        if (entry.is_regular_file()) ++count;
    }
    return count;
}

CommandResult render_into(const ScratchDir& dir, const std::string& scene_json) {
    const fs::path scene = dir.write("scene.json", scene_json);
    return run_depthsim("render " + quoted(scene) + " --out " + quoted(dir / "out"));
}

std::string read_file(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

CommandResult run_depthsim(const std::string& args, const fs::path& cwd) {
    static std::atomic<int> counter{0};
    const fs::path base =
        fs::temp_directory_path() /
        ("depthsim-run-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    const fs::path out = base.string() + ".out";
    const fs::path err = base.string() + ".err";
    std::string command;
    if (!cwd.empty()) command += "cd '" + cwd.string() + "' && ";
    command += std::string("'") + DEPTHSIM_BINARY + "' " + args + " >'" + out.string() + "' 2>'" +
               err.string() + "' </dev/null";
    const int status = std::system(command.c_str());
    CommandResult result;
    result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    result.out = read_file(out);
    result.err = read_file(err);
    fs::remove(out);
    fs::remove(err);
    return result;
}

int count_of(const std::string& text, const std::string& what) {
    int n = 0;
    for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1))
        ++n;
    return n;
}

// Built by appending: GCC 12 gives a false -Wrestrict for `"'" + std::string`.
std::string quoted(const fs::path& path) {
    std::string out = "'";
    out += path.string();
    out += "'";
    return out;
}

std::vector<fs::path> files_in(const fs::path& dir) {
    std::vector<fs::path> out;
    for (const auto& e : fs::recursive_directory_iterator(dir)) {
        out.push_back(fs::relative(e.path(), dir));
    }
    std::sort(out.begin(), out.end());
    return out;
}

void expect_bad_input(const std::string& args, const std::string& message, const fs::path& dir) {
    using ::testing::HasSubstr;
    using ::testing::StartsWith;
    const std::vector<fs::path> before = files_in(dir);
    const CommandResult r = run_depthsim(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_THAT(r.err, StartsWith("error: ")) << args;
    EXPECT_THAT(r.err, HasSubstr(message)) << args;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_EQ(files_in(dir), before) << "no output may be created on bad input: " << args;
}

}  // namespace depthsim::testing
