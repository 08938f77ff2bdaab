#pragma once
// The frames of a render, as --frames gives them: "A:B" is the half-open range [A, B) (so
// shards "0:100" and "100:200" compose), "A:" runs to the end, ":B" starts at 0, "N" is
// the single frame N, "" is every frame.

#include <cstdint>
#include <string>

namespace depthsim::pipeline {

struct FrameRange {
    std::int64_t begin = 0;
    std::int64_t end = 1;
};

/// Parses `text` for a scene of `count` frames; throws sim::UsageError naming --frames and
/// the forms it takes when it is malformed or outside [0, count).
FrameRange parse_frame_range(const std::string& text, std::int64_t count);

}  // namespace depthsim::pipeline
