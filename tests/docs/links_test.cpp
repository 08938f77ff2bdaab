// Every relative link of README.md and docs/ resolves: Markdown links `[text](path#anchor)`
// and `<img src="...">` / `<a href="...">` point to files of the repository, and an anchor
// to a heading of the page it names (GitHub's heading ids).

#include "tests/support/test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace depthsim::testing {
namespace {

namespace fs = std::filesystem;

/// Decodes one UTF-8 code point at `i`, advancing `i`; bad bytes are returned as is.
char32_t next_code_point(const std::string& s, std::size_t& i) {
    const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
    const unsigned char b = byte(i);
    int extra = b >= 0xF0 ? 3 : b >= 0xE0 ? 2 : b >= 0xC0 ? 1 : 0;
    if (i + extra >= s.size()) extra = 0;
    char32_t cp = extra == 0 ? b : b & (0x3F >> extra);
    for (int k = 1; k <= extra; ++k) cp = (cp << 6) | (byte(i + k) & 0x3F);
    i += 1 + extra;
    return cp;
}

/// Whether GitHub keeps a non-ASCII code point in a heading id: letters and digits stay,
/// punctuation and symbols (dashes, quotes, arrows, maths, ×, ·) go.
bool kept_in_id(char32_t cp) {
    if (cp == 0xD7 || cp == 0xF7 || cp == 0xB7) return false;  // × ÷ ·
    if (cp >= 0xC0 && cp <= 0x24F) return true;                // Latin letters
    if (cp >= 0x370 && cp <= 0x3FF) return true;               // Greek
    if (cp >= 0x400 && cp <= 0x4FF) return true;               // Cyrillic
    if (cp >= 0x2070 && cp <= 0x209F) return true;             // super/subscripts
    return false;
}

void append_utf8(std::string& out, char32_t cp) {
    if (cp < 0x80) {
        out += static_cast<char>(cp);
    } else if (cp < 0x800) {
        out += static_cast<char>(0xC0 | (cp >> 6));
        out += static_cast<char>(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
        out += static_cast<char>(0xE0 | (cp >> 12));
        out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
        out += static_cast<char>(0x80 | (cp & 0x3F));
    } else {
        out += static_cast<char>(0xF0 | (cp >> 18));
        out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
        out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
        out += static_cast<char>(0x80 | (cp & 0x3F));
    }
}

/// GitHub's id of a heading: lower case, punctuation removed, spaces become '-'.
std::string heading_id(const std::string& heading) {
    std::string out;
    for (std::size_t i = 0; i < heading.size();) {
        const char32_t cp = next_code_point(heading, i);
        if (cp < 0x80) {
            const char c = static_cast<char>(cp);
            if (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-') {
                out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
            } else if (c == ' ') {
                out += '-';
            }
        } else if (kept_in_id(cp)) {
            append_utf8(out, cp);  // (GitHub also lower-cases these; no heading here needs it)
        }
    }
    return out;
}

std::vector<std::string> split_lines(const std::string& text) {
    std::vector<std::string> lines;
    std::stringstream in(text);
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    return lines;
}

/// The ids of every heading of a Markdown page (repeated headings get -1, -2, ...).
std::set<std::string> heading_ids(const std::string& text) {
    std::set<std::string> ids;
    std::map<std::string, int> seen;
    bool in_code = false;
    for (const std::string& line : split_lines(text)) {
        if (line.starts_with("```")) in_code = !in_code;
        if (in_code || !line.starts_with("#")) continue;
        const auto start = line.find_first_not_of('#');
        if (start == std::string::npos || line[start] != ' ') continue;
        std::string id = heading_id(line.substr(start + 1));
        const int n = seen[id]++;
        if (n > 0) id.append("-").append(std::to_string(n));
        ids.insert(id);
    }
    return ids;
}

struct Link {
    std::string target;
    int line;
};

/// The links of a page, outside code blocks and inline code.
std::vector<Link> links_of(const std::string& text) {
    static const std::regex markdown(R"re(\]\(([^)\s]+)(\s+"[^"]*")?\))re");
    static const std::regex html(R"re((?:src|href)\s*=\s*"([^"]+)")re");
    static const std::regex inline_code("`[^`]*`");
    std::vector<Link> out;
    bool in_code = false;
    int number = 0;
    for (const std::string& raw : split_lines(text)) {
        ++number;
        if (raw.starts_with("```")) in_code = !in_code;
        if (in_code) continue;
        const std::string line = std::regex_replace(raw, inline_code, "");
        for (const std::regex* re : {&markdown, &html}) {
            for (auto it = std::sregex_iterator(line.begin(), line.end(), *re);
                 it != std::sregex_iterator(); ++it) {
                out.push_back({(*it)[1].str(), number});
            }
        }
    }
    return out;
}

bool is_external(const std::string& target) {
    return target.starts_with("http://") || target.starts_with("https://") ||
           target.starts_with("mailto:");
}

/// README.md and every Markdown page below docs/, relative to the repository root.
std::vector<std::string> pages() {
    std::vector<std::string> out = {"README.md"};
    for (const auto& entry : fs::recursive_directory_iterator(source_path("docs"))) {
        if (entry.is_regular_file() && entry.path().extension() == ".md") {
            out.push_back(fs::relative(entry.path(), source_path("")).generic_string());
        }
    }
    std::sort(out.begin(), out.end());
    return out;
}

/// One message per link of `page` that does not resolve.
std::vector<std::string> broken_links(const std::string& page) {
    std::vector<std::string> out;
    const fs::path dir = fs::path(page).parent_path();
    for (const Link& link : links_of(read_file(source_path(page)))) {
        if (is_external(link.target)) continue;
        const std::string where = page + ":" + std::to_string(link.line) + ": " + link.target;
        const auto hash = link.target.find('#');
        const std::string file = link.target.substr(0, hash);
        const std::string anchor = hash == std::string::npos ? "" : link.target.substr(hash + 1);
        const fs::path target = file.empty() ? fs::path(page) : (dir / file).lexically_normal();
        if (target.string().starts_with("..")) {
            out.push_back(where + ": points outside the repository");
            continue;
        }
        if (!fs::exists(source_path(target.string()))) {
            out.push_back(where + ": no such file " + target.generic_string());
            continue;
        }
        if (!anchor.empty()) {
            if (target.extension() != ".md") {
                out.push_back(where + ": an anchor into a file that is not Markdown");
            } else if (!heading_ids(read_file(source_path(target.string()))).contains(anchor)) {
                out.push_back(where + ": " + target.generic_string() + " has no heading #" +
                              anchor);
            }
        }
    }
    return out;
}

TEST(DocsLinks, HeadingIdsAreGitHubs) {
    EXPECT_EQ(heading_id("Output files"), "output-files");
    EXPECT_EQ(heading_id("`depthsim estimate sgm` (stereo)"), "depthsim-estimate-sgm-stereo");
    EXPECT_EQ(heading_id("Lens — thin lens & pinhole"), "lens--thin-lens--pinhole");
    EXPECT_EQ(heading_id("tof_cw frames"), "tof_cw-frames");
    EXPECT_THAT(heading_ids("# A\n## A\n```\n# B\n```\n"),
                ::testing::UnorderedElementsAre("a", "a-1"));
}

TEST(DocsLinks, FindsLinksOutsideCode) {
    const std::vector<Link> links = links_of(
        "see [x](a.md#b) and `[y](not.md)`\n<img src=\"i.png\" alt=\"\">\n```\n[z](c.md)\n```\n");
    ASSERT_EQ(links.size(), 2u);
    EXPECT_EQ(links[0].target, "a.md#b");
    EXPECT_EQ(links[1].target, "i.png");
    EXPECT_EQ(links[1].line, 2);
}

TEST(DocsLinks, EveryRelativeLinkResolves) {
    const std::vector<std::string> all = pages();
    EXPECT_GT(all.size(), 10u) << "docs/ pages not found";
    for (const std::string& page : all) {
        for (const std::string& problem : broken_links(page)) ADD_FAILURE() << problem;
    }
}

}  // namespace
}  // namespace depthsim::testing
