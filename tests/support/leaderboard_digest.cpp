#include "tests/support/leaderboard_digest.h"

#include "tests/support/test_support.h"

#include <fmt/format.h>

#include <regex>
#include <sstream>
#include <vector>

namespace depthsim::testing {

namespace fs = std::filesystem;

std::string fnv1a64_hex(const std::string& bytes) {
    std::uint64_t hash = 0xcbf29ce484222325ull;
    for (unsigned char c : bytes) {
        hash ^= c;
        hash *= 0x100000001b3ull;
    }
    return fmt::format("{:016x}", hash);
}

namespace {

std::vector<std::string> cells_of(const std::string& row) {
    std::vector<std::string> cells;
    std::stringstream in(row);
    for (std::string cell; std::getline(in, cell, '|');) cells.push_back(cell);
    return cells;
}

std::string row_of(const std::vector<std::string>& cells) {
    std::string row;
    for (std::size_t i = 0; i < cells.size(); ++i) row += (i == 0 ? "" : "|") + cells[i];
    return row + "|";
}

}  // namespace

std::string markdown_without_times(const std::string& markdown) {
    std::stringstream in(markdown);
    std::string out;
    std::vector<std::size_t> time_columns;  // of the table being read
    for (std::string line; std::getline(in, line);) {
        if (line.rfind("| estimator |", 0) == 0) {
            time_columns.clear();
            const std::vector<std::string> cells = cells_of(line);
            for (std::size_t i = 0; i < cells.size(); ++i) {
                if (cells[i].size() > 3 && cells[i].compare(cells[i].size() - 4, 4, " ms ") == 0) {
                    time_columns.push_back(i);
                }
            }
        } else if (line.rfind("| ", 0) == 0 && line.rfind("| --- |", 0) != 0) {
            std::vector<std::string> cells = cells_of(line);
            for (std::size_t i : time_columns) {
                if (i < cells.size()) cells[i] = " ";
            }
            line = row_of(cells);
        } else if (line.empty()) {
            time_columns.clear();
        }
        out += line + "\n";
    }
    return out;
}

std::string html_without_times(const std::string& html) {
    return std::regex_replace(html, std::regex("<td class=\"time\">[^<]*</td>"),
                              "<td class=\"time\"></td>");
}

nlohmann::json leaderboard_digest(const fs::path& dir) {
    nlohmann::json digest = nlohmann::json::object();
    for (const fs::path& relative : files_in(dir)) {
        const fs::path file = dir / relative;
        if (!fs::is_regular_file(file)) continue;
        std::string bytes = read_file(file);
        const std::string name = relative.generic_string();
        if (name == "leaderboard.json") {
            nlohmann::json board = nlohmann::json::parse(bytes);
            board.erase("timing");
            bytes = board.dump(2);
        } else if (name == "leaderboard.md") {
            bytes = markdown_without_times(bytes);
        } else if (name == "leaderboard.html") {
            bytes = html_without_times(bytes);
        }
        digest[name] = fnv1a64_hex(bytes);
    }
    return digest;
}

}  // namespace depthsim::testing
