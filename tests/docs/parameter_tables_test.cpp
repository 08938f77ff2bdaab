// The scene-file parameter tables of docs/ against scenes/scene.schema.json: every key
// the schema allows is in a table, every key in a table is in the schema, and no key is
// documented twice, so the two copies cannot drift apart. The table format is stated at
// the top of docs/scene-file.md:
//
//   <!-- schema: camera/lens tof_cw/lens -->
//   | key | type | default | meaning |
//   | --- | --- | --- | --- |
//   | `model` | string | `"pinhole"` | ... |
//   | `f_number`, `aperture_diameter_m` | number | 2.8 | ... |
//
// A marker names the schema blocks (below) whose keys the table right after it lists; the
// first cell of every row holds one or more keys in backticks, nothing else.
//
// Block names, computed by walking the schema (properties, items, $ref, allOf, oneOf,
// anyOf, if/then):
//   /                      the top level of a scene file; /frames its "frames" object
//   camera, pixel, ...     a $defs entry (what a $ref points to)
//   camera/lens            an object inside one: its key path below the entry
//   light[type=spot]       one choice of a block whose keys depend on the value of a key
//                          (if/then on a const, or oneOf branches with a const); its keys
//                          are the block's own plus the choice's, less those it forbids
//                          (`"key": false`, or `"not": {"required": ["key"]}`)
//   light[type=*]          in a marker: every choice of that block

#include "tests/support/test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace depthsim::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

/// One object of the schema whose keys a docs table lists.
struct SchemaBlock {
    std::string pointer;  // where it is in the schema: "#/$defs/camera"
    std::set<std::string> keys;
};

using SchemaBlocks = std::map<std::string, SchemaBlock>;

std::string child_name(const std::string& block, const std::string& key) {
    return block == "/" ? "/" + key : block + "/" + key;
}

/// The block name of the node at `pointer` (the target of a $ref): "#/$defs/camera/properties/lens"
/// is "camera/lens", "#/properties/frames" is "/frames".
std::string name_of_pointer(const std::string& pointer) {
    std::vector<std::string> segments;
    std::stringstream in(pointer);
    for (std::string s; std::getline(in, s, '/');) segments.push_back(s);
    std::size_t i = 1;  // segments[0] is the empty string before the first '/'
    std::string name = "/";
    if (segments.size() >= 3 && segments[1] == "$defs") {
        name = segments[2];
        i = 3;
    }
    while (i < segments.size()) {
        if (segments[i] == "properties" && i + 1 < segments.size()) {
            name = child_name(name, segments[i + 1]);
            i += 2;
        } else if (segments[i] == "items") {
            name += "[]";
            i += 1;
        } else {
            throw std::runtime_error("scene.schema.json: a $ref to " + pointer +
                                     ": only $defs entries, properties and items are supported");
        }
    }
    return name;
}

/// A choice of a block: the sub-schema that applies when `key` has the value `value`.
struct Choice {
    std::string key, value;
    const json* schema;
    std::string pointer;
};

/// The key and value a sub-schema fixes with "const" (`{"properties": {"type": {"const":
/// "spot"}}}`), or nothing.
std::optional<std::pair<std::string, std::string>> fixed_key(const json& schema) {
    if (!schema.is_object() || !schema.contains("properties")) return std::nullopt;
    for (const auto& [key, value] : schema["properties"].items()) {
        if (value.is_object() && value.contains("const")) {
            const json& c = value["const"];
            return std::pair(key, c.is_string() ? c.get<std::string>() : c.dump());
        }
    }
    return std::nullopt;
}

bool declares_keys(const json& schema) {
    return schema.is_object() && (schema.contains("properties") || schema.contains("$ref"));
}

/// Walks scenes/scene.schema.json and collects every block with its keys.
class SchemaWalker {
  public:
    explicit SchemaWalker(const json& root) : m_root(root) { value(root, "", "/"); }
    const SchemaBlocks& blocks() const { return m_blocks; }

  private:
    const json& at(const std::string& pointer) const {
        return m_root.at(json::json_pointer(pointer));
    }

    // The schema of one value named `name`: follows $ref, then array items and objects.
    void value(const json& node_in, std::string pointer, std::string name) {
        const json* node = &node_in;
        while (node->is_object() && node->contains("$ref")) {
            const std::string ref = (*node)["$ref"].get<std::string>();
            if (ref.empty() || ref[0] != '#') throw std::runtime_error("external $ref " + ref);
            pointer = ref.substr(1);
            name = name_of_pointer(pointer);
            node = &at(pointer);
        }
        if (!node->is_object() || !m_seen.insert(pointer).second) return;
        if (node->contains("items") && (*node)["items"].is_object()) {
            value((*node)["items"], pointer + "/items", name + "[]");
        }
        block(*node, pointer, name);
    }

    struct Gathered {
        std::map<std::string, std::pair<const json*, std::string>> keys;  // schema, pointer
        std::vector<Choice> choices;
    };

    // The keys a node declares itself, through allOf, and through oneOf/anyOf branches
    // that are not choices; and its choices.
    void gather(const json& node, const std::string& pointer, Gathered& out) const {
        if (node.contains("properties")) {
            for (const auto& [key, schema] : node["properties"].items()) {
                out.keys[key] = {&schema, pointer + "/properties/" + key};
            }
        }
        if (node.contains("allOf")) {
            for (std::size_t i = 0; i < node["allOf"].size(); ++i) {
                const json& part = node["allOf"][i];
                const std::string at_part = pointer + "/allOf/" + std::to_string(i);
                if (!part.contains("if")) {
                    gather(part, at_part, out);
                    continue;
                }
                if (part.contains("else") && declares_keys(part["else"])) {
                    throw std::runtime_error(at_part + "/else: keys in an else are not supported");
                }
                if (!part.contains("then") || !declares_keys(part["then"])) continue;
                const auto fixed = fixed_key(part["if"]);
                if (!fixed) throw std::runtime_error(at_part + "/if: not a const on one key");
                out.choices.push_back(
                    {fixed->first, fixed->second, &part["then"], at_part + "/then"});
            }
        }
        for (const char* word : {"oneOf", "anyOf"}) {
            if (!node.contains(word)) continue;
            const json& branches = node[word];
            std::vector<std::optional<std::pair<std::string, std::string>>> fixed;
            bool all_choices = !branches.empty();
            for (const json& b : branches) {
                fixed.push_back(fixed_key(b));
                all_choices = all_choices && fixed.back() && fixed.back()->first == fixed[0]->first;
            }
            for (std::size_t i = 0; i < branches.size(); ++i) {
                const std::string at_branch = pointer + "/" + word + "/" + std::to_string(i);
                if (all_choices) {
                    out.choices.push_back(
                        {fixed[i]->first, fixed[i]->second, &branches[i], at_branch});
                } else if (branches[i].is_object() && branches[i].contains("properties")) {
                    gather(branches[i], at_branch, out);  // e.g. a number or an {R, G, B} object
                }
            }
        }
    }

    void add(const std::string& name, const std::string& pointer,
             const std::set<std::string>& keys) {
        SchemaBlock& b = m_blocks[name];
        if (b.pointer.empty()) b.pointer = "#" + pointer;  // "#" alone: the top level
        b.keys.insert(keys.begin(), keys.end());
    }

    void block(const json& node, const std::string& pointer, const std::string& name) {
        Gathered g;
        gather(node, pointer, g);
        std::set<std::string> own;
        for (const auto& [key, schema] : g.keys) {
            if (*schema.first != false) own.insert(key);
        }
        if (g.choices.empty() && !own.empty()) add(name, pointer, own);
        for (const auto& [key, schema] : g.keys) {
            if (*schema.first != false) value(*schema.first, schema.second, child_name(name, key));
        }
        for (const Choice& c : g.choices) choice(c, own, name);
    }

    void choice(const Choice& c, std::set<std::string> keys, const std::string& name) {
        const json& s = *c.schema;
        if (s.contains("$ref")) {  // the choice is a $defs entry of its own: "camera"
            const std::string target = s["$ref"].get<std::string>().substr(1);
            const std::string target_name = name_of_pointer(target);
            if (m_seen.insert(target).second) block(at(target), target, target_name);
            add(target_name, target, keys);
            return;
        }
        const std::string choice_name = name + "[" + c.key + "=" + c.value + "]";
        if (s.contains("properties")) {
            for (const auto& [key, schema] : s["properties"].items()) {
                if (schema == false) {
                    keys.erase(key);
                } else {
                    keys.insert(key);
                    value(schema, c.pointer + "/properties/" + key, child_name(choice_name, key));
                }
            }
        }
        if (s.contains("not") && s["not"].is_object() && s["not"].size() == 1 &&
            s["not"].contains("required") && s["not"]["required"].size() == 1) {
            keys.erase(s["not"]["required"][0].get<std::string>());
        }
        add(choice_name, c.pointer, keys);
    }

    const json& m_root;
    SchemaBlocks m_blocks;
    std::set<std::string> m_seen;
};

/// One key of one docs table.
struct DocKey {
    std::string block;
    std::string key;
    std::string where;  // "docs/sensors/camera.md:42"
};

struct DocTables {
    std::vector<DocKey> keys;
    std::vector<std::string> problems;  // format errors, each naming file:line
};

std::vector<std::string> split_lines(const std::string& text) {
    std::vector<std::string> lines;
    std::stringstream in(text);
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    return lines;
}

/// The cells of a Markdown table row (`| a | b |`), split at unescaped `|`.
std::vector<std::string> cells(const std::string& row) {
    std::vector<std::string> out;
    std::string cell;
    for (std::size_t i = 0; i < row.size(); ++i) {
        if (row[i] == '\\' && i + 1 < row.size()) {
            cell += row.substr(i, 2);
            ++i;
        } else if (row[i] == '|') {
            out.push_back(cell);
            cell.clear();
        } else {
            cell += row[i];
        }
    }
    out.push_back(cell);
    // Drop what lies before the first and after the last '|'.
    if (!out.empty()) out.erase(out.begin());
    if (!out.empty()) out.pop_back();
    for (std::string& c : out) {
        const auto first = c.find_first_not_of(" \t");
        const auto last = c.find_last_not_of(" \t");
        c = first == std::string::npos ? "" : c.substr(first, last - first + 1);
    }
    return out;
}

bool is_table_line(const std::string& line) {
    const auto first = line.find_first_not_of(" \t");
    return first != std::string::npos && line[first] == '|';
}

/// The block names a marker token stands for ("light[type=*]": every choice of light).
std::vector<std::string> expand(const std::string& token, const SchemaBlocks& blocks) {
    const auto star = token.find("=*]");
    if (star == std::string::npos) return {token};
    const std::string prefix = token.substr(0, star + 1);  // "light[type="
    const std::string suffix = token.substr(star + 2);     // "]" or "]/pattern"
    std::vector<std::string> out;
    for (const auto& [name, block] : blocks) {
        if (name.size() > prefix.size() + suffix.size() && name.starts_with(prefix) &&
            name.ends_with(suffix)) {
            const std::string value =
                name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
            if (value.find_first_of("[]/=") == std::string::npos) out.push_back(name);
        }
    }
    return out;
}

const std::regex kMarker(R"(^\s*<!--\s*schema:\s*(.*?)\s*-->\s*$)");
const std::regex kKeySpan("`([^`]*)`");
const std::regex kKey("^[A-Za-z0-9_$]+$");

/// Reads the parameter tables of one Markdown file. `file` names it in messages;
/// `require_markers`: a table whose first header cell is "key" must have a marker.
DocTables read_doc_tables(const std::string& text, const std::string& file,
                          const SchemaBlocks& blocks, bool require_markers) {
    DocTables out;
    const std::vector<std::string> lines = split_lines(text);
    bool in_code = false;
    for (std::size_t i = 0; i < lines.size(); ++i) {
        const std::string& line = lines[i];
        const std::string where = file + ":" + std::to_string(i + 1);
        if (line.find("```") != std::string::npos) in_code = !in_code;
        if (in_code) continue;
        std::smatch m;
        if (!std::regex_match(line, m, kMarker)) {
            // A table that starts here without a marker above it.
            const bool starts_table =
                is_table_line(line) && (i == 0 || !is_table_line(lines[i - 1]));
            if (require_markers && starts_table) {
                const std::vector<std::string> header = cells(line);
                if (!header.empty() && header[0] == "key") {
                    bool marked = false;
                    for (std::size_t j = i; j-- > 0;) {
                        if (lines[j].find_first_not_of(" \t") == std::string::npos) continue;
                        marked = std::regex_match(lines[j], kMarker);
                        break;
                    }
                    if (!marked) {
                        out.problems.push_back(where +
                                               ": a table of keys without a <!-- schema: ... --> "
                                               "marker above it (see docs/scene-file.md)");
                    }
                }
            }
            continue;
        }
        std::vector<std::string> names;
        std::stringstream tokens(m[1].str());
        for (std::string token; tokens >> token;) {
            const std::vector<std::string> expanded = expand(token, blocks);
            if (expanded.empty()) {
                out.problems.push_back(where + ": " + token + " matches no block of the schema");
            }
            for (const std::string& name : expanded) {
                if (!blocks.contains(name)) {
                    out.problems.push_back(where + ": " + name +
                                           " is not a block of scenes/scene.schema.json");
                }
                names.push_back(name);
            }
        }
        std::size_t t = i + 1;
        while (t < lines.size() && lines[t].find_first_not_of(" \t") == std::string::npos) ++t;
        if (t >= lines.size() || !is_table_line(lines[t])) {
            out.problems.push_back(where + ": the marker is not followed by a table");
            continue;
        }
        const std::vector<std::string> header = cells(lines[t]);
        if (header.empty() || header[0] != "key") {
            out.problems.push_back(file + ":" + std::to_string(t + 1) +
                                   ": the first column of a parameter table must be \"key\"");
        }
        for (std::size_t r = t + 2; r < lines.size() && is_table_line(lines[r]); ++r) {
            const std::string row_where = file + ":" + std::to_string(r + 1);
            const std::vector<std::string> row = cells(lines[r]);
            const std::string first = row.empty() ? "" : row[0];
            std::vector<std::string> keys;
            for (auto it = std::sregex_iterator(first.begin(), first.end(), kKeySpan);
                 it != std::sregex_iterator(); ++it) {
                keys.push_back((*it)[1].str());
            }
            const std::string rest = std::regex_replace(first, kKeySpan, "");
            if (keys.empty() || rest.find_first_not_of(" ,") != std::string::npos) {
                out.problems.push_back(row_where +
                                       ": the first cell must hold only keys in backticks, "
                                       "separated by commas; got \"" +
                                       first + "\"");
                continue;
            }
            for (const std::string& key : keys) {
                if (!std::regex_match(key, kKey)) {
                    out.problems.push_back(row_where + ": `" + key + "` is not a key name");
                    continue;
                }
                for (const std::string& name : names) out.keys.push_back({name, key, row_where});
            }
        }
        i = t;
    }
    return out;
}

/// Every difference between the schema's keys and the documented ones, one message each.
std::vector<std::string> compare(const SchemaBlocks& blocks, const std::vector<DocKey>& docs) {
    std::vector<std::string> out;
    std::map<std::pair<std::string, std::string>, std::string> documented;
    for (const DocKey& d : docs) {
        const auto [it, inserted] = documented.emplace(std::pair(d.block, d.key), d.where);
        if (!inserted) {
            out.push_back(d.where + ": `" + d.key + "` of " + d.block + " is documented twice (" +
                          it->second + " and here)");
        }
        const auto block = blocks.find(d.block);
        if (block != blocks.end() && !block->second.keys.contains(d.key)) {
            out.push_back(d.where + ": `" + d.key + "` is in the docs' table of " + d.block +
                          " but not in scenes/scene.schema.json at " + block->second.pointer);
        }
    }
    for (const auto& [name, block] : blocks) {
        for (const std::string& key : block.keys) {
            if (!documented.contains({name, key})) {
                out.push_back("scenes/scene.schema.json: `" + key + "` of " + name + " (" +
                              block.pointer + "/properties/" + key +
                              ") is in no docs table marked <!-- schema: " + name + " -->");
            }
        }
    }
    return out;
}

json read_schema() { return json::parse(read_file(source_path("scenes/scene.schema.json"))); }

/// Every Markdown file below docs/, relative to the repository root.
std::vector<std::string> docs_pages() {
    std::vector<std::string> out;
    for (const auto& entry : fs::recursive_directory_iterator(source_path("docs"))) {
        if (entry.is_regular_file() && entry.path().extension() == ".md") {
            out.push_back(fs::relative(entry.path(), source_path("")).generic_string());
        }
    }
    std::sort(out.begin(), out.end());
    return out;
}

/// The scene-file reference pages, where every table of keys must carry a marker.
bool is_scene_file_page(const std::string& page) {
    return page == "docs/scene-file.md" || page.starts_with("docs/sensors/");
}

DocTables read_all_doc_tables(const SchemaBlocks& blocks) {
    DocTables all;
    for (const std::string& page : docs_pages()) {
        DocTables t =
            read_doc_tables(read_file(source_path(page)), page, blocks, is_scene_file_page(page));
        all.keys.insert(all.keys.end(), t.keys.begin(), t.keys.end());
        all.problems.insert(all.problems.end(), t.problems.begin(), t.problems.end());
    }
    return all;
}

std::set<std::string> keys_of(const SchemaBlocks& blocks, const std::string& name) {
    const auto it = blocks.find(name);
    return it == blocks.end() ? std::set<std::string>{} : it->second.keys;
}

// The walk itself, on the real schema: if it missed nested objects, $refs or the choices
// by type, the comparison below would pass while checking too little.
TEST(ParameterTables, SchemaWalkFindsEveryKindOfBlock) {
    const SchemaWalker walker(read_schema());
    const SchemaBlocks& b = walker.blocks();
    using ::testing::Contains;
    using ::testing::Not;
    EXPECT_THAT(keys_of(b, "/"), Contains("sensors"));
    EXPECT_THAT(keys_of(b, "/frames"), Contains("rate_hz"));               // nested
    EXPECT_THAT(keys_of(b, "asset"), Contains("gltf"));                    // items $ref
    EXPECT_THAT(keys_of(b, "camera"), Contains("fpn_maps"));               // if/then $ref
    EXPECT_THAT(keys_of(b, "camera"), Contains("name"));                   // base keys
    EXPECT_THAT(keys_of(b, "camera/lens/aperture"), Contains("blades"));   // two deep
    EXPECT_THAT(keys_of(b, "pixel/quantum_efficiency"), Contains("NIR"));  // oneOf
    EXPECT_THAT(keys_of(b, "pattern_sequence[type=phase_shift]"), Contains("steps"));  // oneOf
    EXPECT_THAT(keys_of(b, "light[type=spot]"), Contains("outer_angle_deg"));          // if/then
    EXPECT_THAT(keys_of(b, "light[type=spot]"), Not(Contains("profile")));             // false
    EXPECT_THAT(keys_of(b, "object[shape=sphere]"), Not(Contains("size_m")));          // not
    EXPECT_THAT(keys_of(b, "sensor_projector/psf"), Contains("sigma_px"));
    EXPECT_THAT(keys_of(b, "stereo"), Contains("lens"));
    EXPECT_FALSE(b.contains("stereo/lens"));  // a $ref to camera's lens: documented there
    EXPECT_GT(b.size(), 40u);
}

TEST(ParameterTables, EveryTableHasTheDocumentedFormat) {
    const SchemaWalker walker(read_schema());
    for (const std::string& problem : read_all_doc_tables(walker.blocks()).problems) {
        ADD_FAILURE() << problem;
    }
}

TEST(ParameterTables, DocsListExactlyTheSchemasKeys) {
    const SchemaWalker walker(read_schema());
    const DocTables docs = read_all_doc_tables(walker.blocks());
    EXPECT_GT(docs.keys.size(), 300u) << "the docs' parameter tables were not found";
    for (const std::string& difference : compare(walker.blocks(), docs.keys)) {
        ADD_FAILURE() << difference;
    }
}

// The checker on a small schema and page of its own: a missing row, an extra row, a key
// documented twice, a bad first cell and an unknown block are each reported by name.
TEST(ParameterTables, ReportsEachDifferenceByKeyAndPlace) {
    const json schema = json::parse(R"({
        "properties": {"seed": {"type": "integer"}, "lights": {"items": {"$ref": "#/$defs/light"}}},
        "$defs": {"light": {
            "properties": {"type": {"enum": ["point", "spot"]}, "power_w": {}, "angle_deg": {}},
            "allOf": [
                {"if": {"properties": {"type": {"const": "point"}}},
                 "then": {"properties": {"angle_deg": false}}},
                {"if": {"properties": {"type": {"const": "spot"}}},
                 "then": {"properties": {"power_w": {}}}}]}}})");
    const SchemaWalker walker(schema);
    ASSERT_EQ(walker.blocks().size(), 3u);
    EXPECT_EQ(keys_of(walker.blocks(), "light[type=point]"),
              (std::set<std::string>{"type", "power_w"}));
    const std::string page = R"(# Page
<!-- schema: / -->
| key | meaning |
| --- | --- |
| `seed` | the seed |
| `colour` | not in the schema |

<!-- schema: light[type=*] -->

| key | meaning |
|---|---|
| `type`, `power_w` | both |

<!-- schema: light[type=spot] -->
| key | meaning |
|---|---|
| `power_w` | again |
| seed | no backticks |

<!-- schema: lamp -->
| key | meaning |
|---|---|
| `x` | unknown block |

| key | meaning |
|---|---|
| `y` | a table without a marker |
)";
    const DocTables docs = read_doc_tables(page, "page.md", walker.blocks(), true);
    EXPECT_THAT(docs.problems,
                ::testing::UnorderedElementsAre(
                    ::testing::HasSubstr("page.md:18: the first cell must hold only keys"),
                    ::testing::HasSubstr("page.md:20: lamp is not a block"),
                    ::testing::HasSubstr("page.md:25: a table of keys without a")));
    const std::vector<std::string> differences = compare(walker.blocks(), docs.keys);
    EXPECT_THAT(differences,
                ::testing::UnorderedElementsAre(
                    ::testing::HasSubstr("`lights` of / (#/properties/lights) is in no docs table"),
                    ::testing::HasSubstr("page.md:6: `colour` is in the docs' table of /"),
                    ::testing::HasSubstr("`angle_deg` of light[type=spot]"),
                    ::testing::HasSubstr("page.md:17: `power_w` of light[type=spot] is "
                                         "documented twice (page.md:12 and here)")));
}

}  // namespace
}  // namespace depthsim::testing
