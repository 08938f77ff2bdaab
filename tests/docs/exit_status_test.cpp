// docs/errors.md's exit-status table is the one main() uses (tools/pipeline/exit_status.h),
// and each error type ends with the status the page gives it.

#include "tools/pipeline/exit_status.h"

#include "sim/error.h"
#include "sim/interrupt.h"
#include "tests/support/test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <csignal>
#include <new>
#include <regex>
#include <set>
#include <sstream>

namespace depthsim::testing {
namespace {

// The rows "| status | meaning |" of the first table under "## Exit status".
std::vector<std::pair<int, std::string>> documented_rows() {
    std::istringstream page(read_file(source_path("docs/errors.md")));
    std::vector<std::pair<int, std::string>> rows;
    const std::regex row(R"(^\| ([0-9]+) \| (.*) \|$)");
    bool in_section = false;
    for (std::string line; std::getline(page, line);) {
        if (line.starts_with("## ")) in_section = line == "## Exit status";
        std::smatch m;
        if (in_section && std::regex_match(line, m, row)) {
            rows.emplace_back(std::stoi(m[1]), m[2]);
        }
    }
    return rows;
}

TEST(ExitStatusDoc, TheTableIsTheCodes) {
    std::vector<std::pair<int, std::string>> code;
    for (const pipeline::ExitStatusRow& r : pipeline::exit_status_table()) {
        code.emplace_back(r.status, std::string(r.meaning));
    }
    EXPECT_EQ(documented_rows(), code);
}

int status_of(const std::exception_ptr& e) { return pipeline::report_for(e).status; }

TEST(ExitStatusDoc, EachErrorEndsWithItsDocumentedStatus) {
    using std::make_exception_ptr;
    EXPECT_EQ(status_of(make_exception_ptr(sim::ConfigError("s.json", "/a", "x"))), 2);
    EXPECT_EQ(status_of(make_exception_ptr(sim::UsageError("x"))), 2);
    EXPECT_EQ(status_of(make_exception_ptr(sim::IoError("f: cannot read"))), 2);
    EXPECT_EQ(status_of(make_exception_ptr(sim::OutputError("f: cannot write"))), 1);
    EXPECT_EQ(status_of(make_exception_ptr(std::bad_alloc())), 1);
    EXPECT_EQ(status_of(make_exception_ptr(std::runtime_error("x"))), 1);
    EXPECT_EQ(status_of(make_exception_ptr(sim::InternalError("x"))), 70);
    EXPECT_EQ(status_of(make_exception_ptr(42)), 70);
    EXPECT_EQ(status_of(make_exception_ptr(sim::Interrupted(SIGINT, "x"))), 130);
    EXPECT_EQ(status_of(make_exception_ptr(sim::Interrupted(SIGTERM, "x"))), 143);
    // Every status produced is in the table.
    std::set<int> documented;
    for (const auto& [status, meaning] : documented_rows()) documented.insert(status);
    for (int s : {0, 1, 2, 70, 130, 143}) EXPECT_TRUE(documented.count(s)) << s;
    const pipeline::ErrorReport internal =
        pipeline::report_for(make_exception_ptr(sim::InternalError("a.cpp:3: check failed")));
    EXPECT_EQ(internal.prefix, "internal error");
    EXPECT_EQ(internal.message, "a.cpp:3: check failed");
}

}  // namespace
}  // namespace depthsim::testing
