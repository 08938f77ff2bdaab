#include "sim/params.h"

#include "sim/error.h"
#include "tests/support/error_message.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <functional>

namespace depthsim::sim {
namespace {

using ::testing::HasSubstr;

Params parse(const std::string& text) {
    return Params::root(nlohmann::json::parse(text), "s.json");
}

// The message of the ConfigError `f` throws.
std::string error_of(const std::function<void()>& f) { return testing::message_of<ConfigError>(f); }

TEST(Params, ErrorNamesFilePathExpectationAndValue) {
    const Params p = parse(R"({"sensors": [{"intrinsics": {"fx": -5}}]})");
    const std::string message = error_of(
        [&] { p.objects("sensors")[0].object("intrinsics").number("fx", Range::positive()); });
    EXPECT_EQ(message, "s.json: /sensors/0/intrinsics/fx: must be > 0, got -5");
}

TEST(Params, RangesDescribeThemselves) {
    EXPECT_EQ(Range::closed(0, 1).describe(), "must be in [0, 1]");
    EXPECT_EQ(Range::open(0, 180).describe(), "must be in (0, 180)");
    EXPECT_EQ(Range::non_negative().describe(), "must be >= 0");
    EXPECT_EQ(Range::any().describe(), "must be a finite number");
    EXPECT_FALSE(Range::any().contains(std::numeric_limits<double>::infinity()));
    EXPECT_FALSE(Range::open(0, 1).contains(0.0));
    EXPECT_TRUE(Range::closed(0, 1).contains(1.0));
}

TEST(Params, RejectsWrongTypes) {
    const Params p = parse(R"({"a": "x", "b": 1.5, "c": [1, 2], "d": 3})");
    EXPECT_EQ(error_of([&] { p.number("a"); }), "s.json: /a: must be a number, got \"x\"");
    EXPECT_EQ(error_of([&] { p.integer("b", 0, 10); }),
              "s.json: /b: must be an integer in [0, 10], got 1.5");
    EXPECT_EQ(error_of([&] { p.vec3("c"); }),
              "s.json: /c: must be an array of 3 numbers, got [1,2]");
    EXPECT_EQ(error_of([&] { p.boolean("d", true); }), "s.json: /d: must be true or false, got 3");
}

TEST(Params, OverflowingNumberIsNamedByItsPath) {
    // JSON has no infinity; the nearest a file can come is a literal that overflows.
    const std::string path = ::testing::TempDir() + "/overflow.json";
    { std::ofstream(path) << R"({"sensors": [{"w": 1}, {"intrinsics": {"fx": 1e999}}]})"; }
    EXPECT_EQ(error_of([&] { read_json_file(path); }),
              path + ": /sensors/1/intrinsics/fx: must be a finite number, got '1e999'");
}

TEST(Params, ArrayElementErrorsNameTheElement) {
    const Params p = parse(R"({"v": [1, -2, 3]})");
    EXPECT_EQ(error_of([&] { p.vec3("v", Range::non_negative()); }),
              "s.json: /v/1: must be >= 0, got -2");
}

TEST(Params, MissingRequiredKey) {
    const Params p = parse(R"({})");
    EXPECT_EQ(error_of([&] { p.number("fx"); }), "s.json: /fx: is required");
}

TEST(Params, FinishRejectsUnknownKeysListingKnownOnes) {
    const Params p = parse(R"({"o": {"fx": 1, "fxx": 2}})");
    const Params o = p.object("o");
    o.number("fx");
    o.number("fy", 1.0, Range::any());
    EXPECT_EQ(error_of([&] { p.finish(); }),
              "s.json: /o/fxx: unknown key, expected one of: fx, fy");
}

TEST(Params, FinishRecursesIntoArraysOfObjects) {
    const Params p = parse(R"({"list": [{"a": 1}, {"a": 2, "typo": 3}]})");
    for (const Params& e : p.objects("list")) e.number("a");
    EXPECT_EQ(error_of([&] { p.finish(); }),
              "s.json: /list/1/typo: unknown key, expected one of: a");
}

TEST(Params, ChoiceListsOptions) {
    const Params p = parse(R"({"shape": "cone"})");
    EXPECT_EQ(error_of([&] {
                  p.choice("shape", {"plane", "box"});
              }),
              "s.json: /shape: must be one of \"plane\", \"box\", got \"cone\"");
}

TEST(Params, ResolvedHoldsValuesAndDefaults) {
    const Params p = parse(R"({"o": {"a": 2}})");
    const Params o = p.object("o");
    o.number("a");
    o.number("b", 0.5, Range::any());
    o.string("c", "x");
    EXPECT_EQ(o.resolved(), nlohmann::json::parse(R"({"a": 2, "b": 0.5, "c": "x"})"));
}

TEST(Params, Matrix4IsRowMajor) {
    const Params p = parse(R"({"m": [[1,2,3,4],[5,6,7,8],[9,10,11,12],[0,0,0,1]]})");
    const Mat4d m = p.matrix4("m");
    EXPECT_EQ(m(0, 3), 4.0);
    EXPECT_EQ(m(2, 0), 9.0);
    const Params bad = parse(R"({"m": [[1,2,3],[5,6,7,8],[9,10,11,12],[0,0,0,1]]})");
    EXPECT_THAT(error_of([&] { bad.matrix4("m"); }), HasSubstr("/m: must be 4 rows of 4"));
}

TEST(Params, MalformedJsonNamesLineAndColumn) {
    const std::string path = ::testing::TempDir() + "/malformed.json";
    { std::ofstream(path) << "{\n  \"seed\": 7,\n  \"objects\": [\n}\n"; }
    const std::string message = error_of([&] { read_json_file(path); });
    EXPECT_THAT(message, HasSubstr(path + ": malformed JSON at line 4, column 1"));
}

TEST(Params, UnreadableFileIsAnIoError) {
    EXPECT_THROW(read_json_file("/nonexistent/scene.json"), IoError);
}

TEST(JsonDepth, DeeperThanTheLimitIsRefusedWithTheLine) {
    // 100000 nested arrays once crashed `render` (a recursive dump overflowed the stack).
    const std::string deep = std::string(100000, '[') + std::string(100000, ']');
    EXPECT_EQ(error_of([&] { parse_json(deep, "s.json"); }),
              "s.json: arrays and objects nest deeper than 128 levels at line 1");
    const std::string objects = "{\n\"a\":" + std::string(200, '{') + std::string(200, '}') + "}";
    EXPECT_EQ(error_of([&] { parse_json(objects, "s.json"); }),
              "s.json: arrays and objects nest deeper than 128 levels at line 2");
    // Exactly the limit is read.
    const std::string limit = std::string(kMaxJsonDepth, '[') + std::string(kMaxJsonDepth, ']');
    EXPECT_EQ(parse_json(limit, "s.json").size(), 1u);
}

TEST(JsonDepth, BracketsInStringsDoNotCount) {
    const std::string text = R"({"a": ")" + std::string(500, '[') + R"(\"[[[", "b": 1})";
    EXPECT_EQ(line_too_deep(text), 0);
    EXPECT_EQ(parse_json(text, "s.json").at("b"), 1);
    // An escaped backslash ends before the quote, which then closes the string.
    EXPECT_EQ(line_too_deep(R"({"a": "\\", "b": )" + std::string(129, '[')), 1);
}

TEST(JsonDepth, MalformedJsonIsStillReportedByTheParser) {
    EXPECT_THAT(error_of([] { parse_json("{\"a\": [1, 2}", "s.json"); }),
                HasSubstr("s.json: malformed JSON at line 1, column 12"));
}

}  // namespace
}  // namespace depthsim::sim
