// docs/cli/estimate.md against the estimator registry: each estimator's option tables (the
// tables marked <!-- estimator-options: NAME ... -->, columns flag | key | type | default
// | meaning) list exactly the flags and keys of its parameter table, every estimator has
// its tables, and the page's --list sample is what `depthsim estimate --list` prints.

#include "estimators/registry.h"
#include "tests/support/test_support.h"
#include "tools/pipeline/estimator_list.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <map>
#include <regex>
#include <set>
#include <sstream>

namespace depthsim::testing {
namespace {

using Option = std::pair<std::string, std::string>;  // flag, key

struct DocTables {
    std::map<std::string, std::set<Option>> options;  // estimator (CLI name) -> its rows
    std::vector<std::string> problems;                // malformed rows, with their line
};

// "`--max-disp N`" -> "--max-disp"; "`max_disp`" -> "max_disp".
std::string first_word_in_backticks(const std::string& cell) {
    static const std::regex word("`([^` ]+)[^`]*`");
    std::smatch m;
    return std::regex_search(cell, m, word) ? m[1].str() : "";
}

std::vector<std::string> cells_of(const std::string& row) {
    std::vector<std::string> cells;
    std::string cell;
    for (std::size_t i = 1; i < row.size(); ++i) {
        if (row[i] == '|' && row[i - 1] != '\\') {
            cells.push_back(cell);
            cell.clear();
        } else {
            cell += row[i];
        }
    }
    return cells;
}

DocTables read_tables(const std::string& page, const std::string& name) {
    static const std::regex marker("<!-- estimator-options: ([a-z0-9 _-]+) -->");
    DocTables t;
    std::istringstream in(page);
    std::vector<std::string> owners;  // of the table being read
    int line_no = 0;
    for (std::string line; std::getline(in, line);) {
        ++line_no;
        std::smatch m;
        if (std::regex_search(line, m, marker)) {
            std::istringstream names(m[1].str());
            owners.clear();
            for (std::string n; names >> n;) owners.push_back(n);
            continue;
        }
        if (line.empty()) owners.clear();
        if (owners.empty() || line.rfind("| flag |", 0) == 0 || line.rfind("| ---", 0) == 0) {
            continue;
        }
        const std::vector<std::string> cells = cells_of(line);
        const Option option{first_word_in_backticks(cells.empty() ? "" : cells[0]),
                            first_word_in_backticks(cells.size() < 2 ? "" : cells[1])};
        if (cells.size() != 5 || option.first.rfind("--", 0) != 0 || option.second.empty()) {
            t.problems.push_back(name + ":" + std::to_string(line_no) + ": not a row " + line);
            continue;
        }
        for (const std::string& o : owners) t.options[o].insert(option);
    }
    return t;
}

std::set<Option> registry_options(const estimators::EstimatorInfo& info) {
    std::set<Option> out;
    for (const estimators::ParamSpec& p : info.params) {
        out.insert({estimators::flag_of(p), std::string(p.key)});
    }
    return out;
}

// Every difference between the page's tables and `registry`, one line each.
std::vector<std::string> differences(const DocTables& docs,
                                     const estimators::EstimatorRegistry& registry) {
    std::vector<std::string> out = docs.problems;
    std::set<std::string> known;
    for (const estimators::EstimatorInfo* e : registry.estimators()) {
        const std::string name = pipeline::cli_name(e->name);
        known.insert(name);
        const auto found = docs.options.find(name);
        const std::set<Option> documented =
            found == docs.options.end() ? std::set<Option>{} : found->second;
        const std::set<Option> actual = registry_options(*e);
        for (const Option& o : actual) {
            if (documented.count(o) == 0)
                out.push_back(name + ": " + o.first + " (" + o.second + ") is not in the docs");
        }
        for (const Option& o : documented) {
            if (actual.count(o) == 0)
                out.push_back(name + ": " + o.first + " (" + o.second +
                              ") is in the docs, not in the registry");
        }
    }
    for (const auto& [name, options] : docs.options) {
        if (known.count(name) == 0) out.push_back(name + ": documented, not in the registry");
    }
    return out;
}

const char* const kPage = "docs/cli/estimate.md";

TEST(EstimatorTables, DocsListExactlyTheRegistrysOptions) {
    const DocTables docs = read_tables(read_file(source_path(kPage)), kPage);
    EXPECT_THAT(differences(docs, estimators::builtin_estimators()), ::testing::IsEmpty());
}

TEST(EstimatorTables, ReportsAMissingAndAStrayRow) {
    const std::string page =
        "<!-- estimator-options: sgm bm asw -->\n| flag | key | type | default | meaning |\n"
        "| --- | --- | --- | --- | --- |\n| `--max-disp N` | `max_disp` | integer | | d |\n"
        "| `--bogus X` | `bogus` | number | | x |\n\n<!-- estimator-options: sonar -->\n"
        "| `--ping` | `ping` | boolean | false | p |\n";
    const std::vector<std::string> found =
        differences(read_tables(page, "page.md"), estimators::builtin_estimators());
    EXPECT_THAT(found, ::testing::Contains("sgm: --paths (paths) is not in the docs"));
    EXPECT_THAT(found,
                ::testing::Contains("bm: --bogus (bogus) is in the docs, not in the registry"));
    EXPECT_THAT(found, ::testing::Contains("sonar: documented, not in the registry"));
    EXPECT_THAT(
        found, ::testing::Contains("tof-cw: --min-amplitude (min_amplitude_e) is not in the docs"));
    EXPECT_THAT(found, ::testing::Not(
                           ::testing::Contains("sgm: --max-disp (max_disp) is not in the docs")));
}

TEST(EstimatorTables, ListSampleIsTheCommandsOutput) {
    const std::string page = read_file(source_path(kPage));
    const std::string sample = "```\n$ depthsim estimate --list\n" +
                               pipeline::estimator_list(estimators::builtin_estimators()) + "```\n";
    EXPECT_NE(page.find(sample), std::string::npos)
        << "the --list sample of " << kPage << " should read:\n"
        << sample;
}

}  // namespace
}  // namespace depthsim::testing
