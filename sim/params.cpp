#include "sim/params.h"

#include "sim/error.h"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace depthsim::sim {

struct Params::State {
    nlohmann::json document;
    std::string file;
    nlohmann::json resolved;
    std::set<std::string> used;                               // leaves read whole
    std::set<std::string> entered;                            // objects read key by key
    std::map<std::string, std::set<std::string>> known_keys;  // per object path
};

namespace {

std::string escape_pointer_token(std::string_view key) {
    std::string out;
    for (char c : key) {
        if (c == '~') {
            out += "~0";
        } else if (c == '/') {
            out += "~1";
        } else {
            out += c;
        }
    }
    return out;
}

std::string format_number(double x) { return fmt::format("{:g}", x); }

std::string short_dump(const nlohmann::json& value) {
    std::string text = value.dump();
    constexpr std::size_t kMax = 60;
    if (text.size() > kMax) text = text.substr(0, kMax) + "...";
    return text;
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
    std::vector<std::size_t> row(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        std::size_t diagonal = row[0];
        row[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t above = row[j];
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1])});
            diagonal = above;
        }
    }
    return row[b.size()];
}

// A key of `object` that looks like a misspelling of `wanted` ("radius" for
// "radius_m", "positon_m" for "position_m") and is not one of the `known` keys, or
// empty. Short keys (cx, cy) are never matched: they differ by design.
std::string similar_key(const nlohmann::json& object, std::string_view wanted,
                        const std::set<std::string>& known) {
    for (const auto& item : object.items()) {
        const std::string& key = item.key();
        if (known.count(key) != 0 || std::min(key.size(), wanted.size()) < 3) continue;
        const bool prefix =
            key.rfind(wanted, 0) == 0 || std::string_view(wanted).rfind(key, 0) == 0;
        const bool close =
            std::min(key.size(), wanted.size()) >= 5 && edit_distance(key, wanted) <= 2;
        if (prefix || close) return key;
    }
    return {};
}

}  // namespace

bool Range::contains(double x) const {
    if (!std::isfinite(x)) return false;
    const bool lo_ok = lo_open ? x > lo : x >= lo;
    const bool hi_ok = hi_open ? x < hi : x <= hi;
    return lo_ok && hi_ok;
}

std::string Range::describe() const {
    const bool has_lo = std::isfinite(lo);
    const bool has_hi = std::isfinite(hi);
    if (!has_lo && !has_hi) return "must be a finite number";
    if (has_lo && !has_hi)
        return fmt::format("must be {} {}", lo_open ? ">" : ">=", format_number(lo));
    if (!has_lo) return fmt::format("must be {} {}", hi_open ? "<" : "<=", format_number(hi));
    return fmt::format("must be in {}{}, {}{}", lo_open ? "(" : "[", format_number(lo),
                       format_number(hi), hi_open ? ")" : "]");
}

Params::Params(std::shared_ptr<State> state, std::string path, const nlohmann::json* node)
    : m_state(std::move(state)), m_path(std::move(path)), m_node(node) {}

Params Params::root(nlohmann::json document, std::string file) {
    auto state = std::make_shared<State>();
    state->document = std::move(document);
    state->file = std::move(file);
    state->resolved = state->document;
    state->entered.insert("");
    Params params(state, "", &state->document);
    if (!state->document.is_object()) {
        params.fail("", "the document must be a JSON object, got " + short_dump(state->document));
    }
    return params;
}

const std::string& Params::file() const { return m_state->file; }

std::string Params::path_of(std::string_view key) const {
    if (key.empty()) return m_path;
    return m_path + "/" + escape_pointer_token(key);
}

const nlohmann::json& Params::json() const { return *m_node; }

const nlohmann::json* Params::find(std::string_view key) const {
    m_state->known_keys[m_path].insert(std::string(key));
    const auto it = m_node->find(std::string(key));
    return it == m_node->end() ? nullptr : &*it;
}

void Params::touch(std::string_view key) const { m_state->used.insert(path_of(key)); }

bool Params::has(std::string_view key) const { return find(key) != nullptr; }

const nlohmann::json& Params::raw(std::string_view key) const {
    const nlohmann::json* value = find(key);
    if (value == nullptr) {
        const std::string similar = similar_key(*m_node, key, m_state->known_keys[m_path]);
        fail(key, similar.empty() ? std::string("is required")
                                  : "is required (found unknown key \"" + similar + "\")");
    }
    touch(key);
    return *value;
}

void Params::fail(std::string_view key, const std::string& expectation) const {
    throw ConfigError(m_state->file, path_of(key), expectation);
}

void Params::fail_value(std::string_view key, const std::string& expectation) const {
    const nlohmann::json* value = key.empty() ? m_node
                                  : m_node->contains(std::string(key))
                                      ? &m_node->at(std::string(key))
                                      : nullptr;
    if (value == nullptr) fail(key, expectation);
    fail(key, expectation + ", got " + short_dump(*value));
}

void Params::record(std::string_view key, nlohmann::json value) const {
    m_state->resolved[nlohmann::json::json_pointer(path_of(key))] = std::move(value);
}

nlohmann::json Params::resolved() const {
    return m_state->resolved.at(nlohmann::json::json_pointer(m_path));
}

double Params::number(std::string_view key, Range range) const {
    const nlohmann::json& value = raw(key);
    if (!value.is_number()) fail_value(key, "must be a number");
    const double x = value.get<double>();
    if (!range.contains(x)) fail_value(key, range.describe());
    return x;
}

double Params::number(std::string_view key, double fallback, Range range) const {
    if (!has(key)) {
        record(key, fallback);
        return fallback;
    }
    return number(key, range);
}

std::optional<double> Params::optional_number(std::string_view key, Range range) const {
    if (!has(key)) return std::nullopt;
    return number(key, range);
}

std::int64_t Params::integer(std::string_view key, std::int64_t lo, std::int64_t hi) const {
    const nlohmann::json& value = raw(key);
    const std::string expectation = fmt::format("must be an integer in [{}, {}]", lo, hi);
    if (value.is_number_integer()) {
        const bool is_unsigned = value.is_number_unsigned();
        if (is_unsigned &&
            value.get<std::uint64_t>() >
                static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
            fail_value(key, expectation);
        }
        const std::int64_t x = value.get<std::int64_t>();
        if (x < lo || x > hi) fail_value(key, expectation);
        return x;
    }
    if (value.is_number_float()) {
        // 640.0 is accepted as 640; 640.5 is not.
        const double x = value.get<double>();
        if (std::isfinite(x) && x == std::floor(x) && x >= static_cast<double>(lo) &&
            x <= static_cast<double>(hi)) {
            return static_cast<std::int64_t>(x);
        }
    }
    fail_value(key, expectation);
}

std::int64_t Params::integer(std::string_view key, std::int64_t fallback, std::int64_t lo,
                             std::int64_t hi) const {
    if (!has(key)) {
        record(key, fallback);
        return fallback;
    }
    return integer(key, lo, hi);
}

bool Params::boolean(std::string_view key, bool fallback) const {
    if (!has(key)) {
        record(key, fallback);
        return fallback;
    }
    const nlohmann::json& value = raw(key);
    if (!value.is_boolean()) fail_value(key, "must be true or false");
    return value.get<bool>();
}

std::string Params::string(std::string_view key) const {
    const nlohmann::json& value = raw(key);
    if (!value.is_string()) fail_value(key, "must be a string");
    return value.get<std::string>();
}

std::string Params::string(std::string_view key, std::string_view fallback) const {
    if (!has(key)) {
        record(key, std::string(fallback));
        return std::string(fallback);
    }
    return string(key);
}

std::string Params::choice(std::string_view key, std::initializer_list<std::string_view> options,
                           std::optional<std::string_view> fallback) const {
    std::string listed;
    for (std::string_view option : options) {
        listed += (listed.empty() ? "\"" : ", \"") + std::string(option) + "\"";
    }
    if (!has(key) && fallback) {
        record(key, std::string(*fallback));
        return std::string(*fallback);
    }
    const nlohmann::json& value = raw(key);
    if (value.is_string()) {
        const std::string text = value.get<std::string>();
        for (std::string_view option : options) {
            if (text == option) return text;
        }
    }
    fail_value(key, "must be one of " + listed);
}

std::vector<double> Params::numbers(std::string_view key, std::size_t count, Range range) const {
    const nlohmann::json& value = raw(key);
    const std::string expectation = fmt::format("must be an array of {} numbers{}", count,
                                                range.describe() == "must be a finite number"
                                                    ? std::string()
                                                    : ", each " + range.describe().substr(8));
    if (!value.is_array() || value.size() != count) fail_value(key, expectation);
    std::vector<double> out;
    out.reserve(count);
    for (std::size_t i = 0; i < count; ++i) {
        if (!value[i].is_number()) fail_value(key, expectation);
        const double x = value[i].get<double>();
        if (!range.contains(x)) {
            throw ConfigError(m_state->file, fmt::format("{}/{}", path_of(key), i),
                              range.describe() + ", got " + short_dump(value[i]));
        }
        out.push_back(x);
    }
    return out;
}

Vec2d Params::vec2(std::string_view key, Range range) const {
    const std::vector<double> v = numbers(key, 2, range);
    return {v[0], v[1]};
}

Vec3d Params::vec3(std::string_view key, Range range) const {
    const std::vector<double> v = numbers(key, 3, range);
    return {v[0], v[1], v[2]};
}

Vec3d Params::vec3(std::string_view key, const Vec3d& fallback, Range range) const {
    if (!has(key)) {
        record(key, {fallback.x(), fallback.y(), fallback.z()});
        return fallback;
    }
    return vec3(key, range);
}

Mat4d Params::matrix4(std::string_view key) const {
    const nlohmann::json& value = raw(key);
    const std::string expectation = "must be 4 rows of 4 finite numbers (row-major)";
    if (!value.is_array() || value.size() != 4) fail_value(key, expectation);
    Mat4d m;
    for (int r = 0; r < 4; ++r) {
        const nlohmann::json& row = value[r];
        if (!row.is_array() || row.size() != 4) fail_value(key, expectation);
        for (int c = 0; c < 4; ++c) {
            if (!row[c].is_number() || !std::isfinite(row[c].get<double>())) {
                fail_value(key, expectation);
            }
            m(r, c) = row[c].get<double>();
        }
    }
    return m;
}

Params Params::object(std::string_view key) const {
    const nlohmann::json* value = find(key);
    if (value == nullptr) fail(key, "is required (an object)");
    if (!value->is_object()) fail_value(key, "must be an object");
    m_state->entered.insert(path_of(key));
    return Params(m_state, path_of(key), value);
}

std::optional<Params> Params::optional_object(std::string_view key) const {
    if (!has(key)) return std::nullopt;
    return object(key);
}

std::vector<Params> Params::objects(std::string_view key) const {
    std::vector<Params> out;
    const nlohmann::json* value = find(key);
    if (value == nullptr) return out;
    if (!value->is_array()) fail_value(key, "must be an array of objects");
    m_state->entered.insert(path_of(key));
    for (std::size_t i = 0; i < value->size(); ++i) {
        const std::string element_path = fmt::format("{}/{}", path_of(key), i);
        if (!(*value)[i].is_object()) {
            throw ConfigError(m_state->file, element_path,
                              "must be an object, got " + short_dump((*value)[i]));
        }
        m_state->entered.insert(element_path);
        out.push_back(Params(m_state, element_path, &(*value)[i]));
    }
    return out;
}

void Params::allow_only(std::initializer_list<std::string_view> keys) const {
    std::set<std::string>& known = m_state->known_keys[m_path];
    for (std::string_view k : keys) known.insert(std::string(k));
    for (const auto& item : m_node->items()) {
        if (known.count(item.key()) != 0) continue;
        std::string expected;
        for (const std::string& k : known) expected += (expected.empty() ? "" : ", ") + k;
        fail(item.key(), "unknown key, expected one of: " + expected);
    }
}

void Params::finish() const {
    const std::set<std::string>& known = m_state->known_keys[m_path];
    for (const auto& [key, value] : m_node->items()) {
        const std::string path = path_of(key);
        if (m_state->used.count(path) != 0) continue;
        if (m_state->entered.count(path) != 0) {
            if (value.is_object()) {
                Params(m_state, path, &value).finish();
            } else if (value.is_array()) {
                for (std::size_t i = 0; i < value.size(); ++i) {
                    const std::string element = fmt::format("{}/{}", path, i);
                    if (m_state->entered.count(element) != 0) {
                        Params(m_state, element, &value[i]).finish();
                    }
                }
            }
            continue;
        }
        std::string expected;
        for (const std::string& k : known) expected += (expected.empty() ? "" : ", ") + k;
        fail(key, expected.empty() ? std::string("unknown key")
                                   : "unknown key, expected one of: " + expected);
    }
}

namespace {

// Finds the JSON Pointer of a number literal that overflows a double (1e999):
// nlohmann reports it as a parse error with the position only, so re-read the
// text with a SAX handler that tracks where it is.
class PathTracker final : public nlohmann::json_sax<nlohmann::json> {
  public:
    std::string error_path;
    bool failed = false;

    bool null() override { return value(); }
    bool boolean(bool) override { return value(); }
    bool number_integer(number_integer_t) override { return value(); }
    bool number_unsigned(number_unsigned_t) override { return value(); }
    bool number_float(number_float_t, const string_t&) override { return value(); }
    bool string(string_t&) override { return value(); }
    bool binary(binary_t&) override { return value(); }
    bool start_object(std::size_t) override {
        m_stack.push_back({false, 0, ""});
        return true;
    }
    bool key(string_t& k) override {
        m_stack.back().key = escape_pointer_token(k);
        return true;
    }
    bool end_object() override { return end(); }
    bool start_array(std::size_t) override {
        m_stack.push_back({true, 0, ""});
        return true;
    }
    bool end_array() override { return end(); }
    bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) override {
        failed = true;
        error_path = current_path();
        return false;
    }

  private:
    struct Level {
        bool is_array;
        std::size_t index;
        std::string key;
    };
    std::string current_path() const {
        std::string path;
        for (const Level& level : m_stack) {
            path += "/" + (level.is_array ? std::to_string(level.index) : level.key);
        }
        return path;
    }
    bool value() {
        if (!m_stack.empty() && m_stack.back().is_array) ++m_stack.back().index;
        return true;
    }
    bool end() {
        m_stack.pop_back();
        return value();
    }
    std::vector<Level> m_stack;
};

}  // namespace

int line_too_deep(std::string_view text) {
    int depth = 0;
    int line = 1;
    bool in_string = false;
    for (std::size_t i = 0; i < text.size(); ++i) {
        const char c = text[i];
        if (c == '\n') ++line;
        if (in_string) {
            if (c == '\\') {
                ++i;  // the escaped character cannot end the string
            } else if (c == '"') {
                in_string = false;
            }
        } else if (c == '"') {
            in_string = true;
        } else if (c == '[' || c == '{') {
            if (++depth > kMaxJsonDepth) return line;
        } else if (c == ']' || c == '}') {
            --depth;
        }
    }
    return 0;
}

void check_json_depth(std::string_view text, const std::string& source) {
    if (const int line = line_too_deep(text); line != 0) {
        throw ConfigError(source, "",
                          fmt::format("arrays and objects nest deeper than {} levels at line {}",
                                      kMaxJsonDepth, line));
    }
}

nlohmann::json parse_json(const std::string& text, const std::string& source) {
    check_json_depth(text, source);
    try {
        return nlohmann::json::parse(text);
    } catch (const nlohmann::json::parse_error& e) {
        std::string reason = e.what();
        const std::string marker = "parse error at ";
        const std::size_t at = reason.find(marker);
        if (at != std::string::npos) reason = reason.substr(at + marker.size());
        throw ConfigError(source, "", "malformed JSON at " + reason);
    } catch (const nlohmann::json::out_of_range& e) {
        // The only out_of_range the parser raises: a number too large for a double.
        PathTracker tracker;
        nlohmann::json::sax_parse(text, &tracker);
        std::string literal = e.what();
        const std::size_t quote = literal.find('\'');
        literal = quote == std::string::npos ? literal : literal.substr(quote);
        throw ConfigError(source, tracker.error_path, "must be a finite number, got " + literal);
    }
}

nlohmann::json read_json_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw IoError(fmt::format("{}: cannot read: {}", path, std::strerror(errno)));
    std::stringstream buffer;
    buffer << in.rdbuf();
    return parse_json(buffer.str(), path);
}

}  // namespace depthsim::sim
