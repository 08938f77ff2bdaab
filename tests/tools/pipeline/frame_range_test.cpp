// --frames: half-open ranges that compose over shards, and one clear refusal.

#include "tools/pipeline/frame_range.h"

#include "sim/error.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace depthsim::pipeline {
namespace {

TEST(FrameRange, FormsOfTheOption) {
    const auto range = [](const std::string& text) {
        const FrameRange r = parse_frame_range(text, 10);
        return std::make_pair(r.begin, r.end);
    };
    EXPECT_EQ(range(""), std::make_pair(std::int64_t{0}, std::int64_t{10}));
    EXPECT_EQ(range("2:5"), std::make_pair(std::int64_t{2}, std::int64_t{5}));
    EXPECT_EQ(range("7:"), std::make_pair(std::int64_t{7}, std::int64_t{10}));
    EXPECT_EQ(range(":3"), std::make_pair(std::int64_t{0}, std::int64_t{3}));
    EXPECT_EQ(range("4"), std::make_pair(std::int64_t{4}, std::int64_t{5}));
}

TEST(FrameRange, RefusesEmptyReversedOrOutsideRanges) {
    for (const char* text : {"5:5", "6:2", "-1:3", "0:11", "10", "a:b", "1:2:3", "x"}) {
        try {
            parse_frame_range(text, 10);
            ADD_FAILURE() << text;
        } catch (const sim::UsageError& e) {
            EXPECT_THAT(e.what(), ::testing::StartsWith(std::string("--frames ") + text +
                                                        ": expected A:B (frames A to B-1)"));
            EXPECT_THAT(e.what(), ::testing::HasSubstr("0 <= A < B <= 10"));
        }
    }
}

}  // namespace
}  // namespace depthsim::pipeline
