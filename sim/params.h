#pragma once
// Reading parameter blocks from JSON with exact locations for error messages.
//
// A Params is a view of one JSON object inside a document read from `file`, at a
// JSON Pointer `path` ("/sensors/0/intrinsics"). Every getter validates type and
// range and throws ConfigError("file: path/key: expectation, got value"). Getters
// also record the value they return (defaults included) into a "resolved" copy of
// the document, so outputs can store the fully resolved configuration. finish()
// rejects keys nobody asked for. Params is used while building objects, on one
// thread; it is not thread-safe.

#include "sim/math.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <initializer_list>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace depthsim::sim {

/// A numeric interval with its wording for error messages ("must be > 0").
struct Range {
    double lo = -std::numeric_limits<double>::infinity();
    double hi = std::numeric_limits<double>::infinity();
    bool lo_open = false;
    bool hi_open = false;

    static Range any() { return {}; }
    static Range positive() { return {0.0, kInf, true, false}; }
    static Range non_negative() { return {0.0, kInf, false, false}; }
    static Range at_least(double lo) { return {lo, kInf, false, false}; }
    static Range greater_than(double lo) { return {lo, kInf, true, false}; }
    static Range closed(double lo, double hi) { return {lo, hi, false, false}; }
    static Range half_open(double lo, double hi) { return {lo, hi, false, true}; }
    static Range open(double lo, double hi) { return {lo, hi, true, true}; }

    bool contains(double x) const;
    /// "must be > 0", "must be in [0, 1]", "must be a finite number".
    std::string describe() const;
};

class Params {
  public:
    /// Takes a parsed document (must be an object) read from `file`.
    static Params root(nlohmann::json document, std::string file);

    const std::string& file() const;
    /// JSON Pointer of this object ("" for the document root).
    const std::string& path() const { return m_path; }
    /// JSON Pointer of `key` inside this object.
    std::string path_of(std::string_view key) const;

    bool has(std::string_view key) const;
    /// The raw JSON value of a key that must exist (marks it used, records it).
    const nlohmann::json& raw(std::string_view key) const;
    /// This object's raw JSON.
    const nlohmann::json& json() const;

    /// A required finite number in `range`.
    double number(std::string_view key, Range range = Range::any()) const;
    /// An optional finite number in `range`, `fallback` when absent.
    double number(std::string_view key, double fallback, Range range) const;
    std::optional<double> optional_number(std::string_view key, Range range) const;

    /// A required integer in [lo, hi].
    std::int64_t integer(std::string_view key, std::int64_t lo, std::int64_t hi) const;
    std::int64_t integer(std::string_view key, std::int64_t fallback, std::int64_t lo,
                         std::int64_t hi) const;

    bool boolean(std::string_view key, bool fallback) const;

    std::string string(std::string_view key) const;
    std::string string(std::string_view key, std::string_view fallback) const;
    /// A string that must be one of `options`; `fallback` when absent (if given).
    std::string choice(std::string_view key, std::initializer_list<std::string_view> options,
                       std::optional<std::string_view> fallback = std::nullopt) const;

    /// A required array of exactly `count` finite numbers, each in `range`.
    std::vector<double> numbers(std::string_view key, std::size_t count,
                                Range range = Range::any()) const;
    Vec2d vec2(std::string_view key, Range range = Range::any()) const;
    Vec3d vec3(std::string_view key, Range range = Range::any()) const;
    Vec3d vec3(std::string_view key, const Vec3d& fallback, Range range = Range::any()) const;

    /// A required 4x4 matrix given as 4 rows of 4 finite numbers (row-major).
    Mat4d matrix4(std::string_view key) const;

    /// A required nested object.
    Params object(std::string_view key) const;
    std::optional<Params> optional_object(std::string_view key) const;
    /// An optional array of objects (empty when absent).
    std::vector<Params> objects(std::string_view key) const;

    /// Throws ConfigError now for the first key of this object not in `keys` (for
    /// blocks whose keys should be checked before their contents are read).
    void allow_only(std::initializer_list<std::string_view> keys) const;

    /// Throws ConfigError for the first key in this object (recursively into the
    /// nested objects that were read) that no getter asked for.
    void finish() const;

    /// Throws ConfigError at `key` (or at this object when `key` is empty).
    [[noreturn]] void fail(std::string_view key, const std::string& expectation) const;
    /// Throws ConfigError at `key`, appending ", got <value>" from the document.
    [[noreturn]] void fail_value(std::string_view key, const std::string& expectation) const;

    /// Stores `value` at `key` in the resolved document (e.g. a derived default).
    void record(std::string_view key, nlohmann::json value) const;
    /// The resolved copy of this object: every value read, defaults filled in.
    nlohmann::json resolved() const;

    struct State;

  private:
    Params(std::shared_ptr<State> state, std::string path, const nlohmann::json* node);
    const nlohmann::json* find(std::string_view key) const;
    void touch(std::string_view key) const;

    std::shared_ptr<State> m_state;
    std::string m_path;
    const nlohmann::json* m_node;
};

/// Arrays and objects may nest this deep in any JSON depthsim reads (scene files, glTF,
/// sidecars); real files nest fewer than 20 levels. Deeper input is refused before it is
/// parsed, so that no recursive walk over it (dumping, tinygltf's conversion) can exhaust
/// the stack.
inline constexpr int kMaxJsonDepth = 128;

/// The line at which `text` nests arrays and objects deeper than kMaxJsonDepth, or 0.
/// Scans the bytes only (strings and escapes skipped); a malformed document is left to the
/// parser.
int line_too_deep(std::string_view text);

/// Throws ConfigError naming `source` and the line if line_too_deep(text).
void check_json_depth(std::string_view text, const std::string& source);

/// check_json_depth(), then parses `text`; throws ConfigError naming `source`, the line
/// and column if malformed, or the JSON path of a number too large for a double.
nlohmann::json parse_json(const std::string& text, const std::string& source);

/// Reads and parses a JSON file (parse_json); throws IoError if unreadable.
nlohmann::json read_json_file(const std::string& path);

}  // namespace depthsim::sim
