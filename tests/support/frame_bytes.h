#pragma once
// Bitwise comparison of frames, for the tests that check a result does not depend on the
// thread count: floats are compared as bytes, so NaN equals NaN and -0 differs from 0.

#include "sim/frame.h"

#include <gtest/gtest.h>

#include <cstring>
#include <type_traits>
#include <variant>

namespace depthsim::testing {

/// Whether `a` and `b` hold values of the same type with the same bytes.
inline bool same_bytes(const sim::Channel& a, const sim::Channel& b) {
    return std::visit(
        [&](const auto& x) {
            using V = std::decay_t<decltype(x)>;
            const auto* y = std::get_if<V>(&b.data);
            return y != nullptr && x.size() == y->size() &&
                   std::memcmp(x.data(), y->data(), x.size() * sizeof(x[0])) == 0;
        },
        a.data);
}

/// Expects `one` and `two` to have the same channels in order, each with the same bytes.
inline void expect_same_bytes(const sim::Frame& one, const sim::Frame& two) {
    ASSERT_EQ(one.channels().size(), two.channels().size());
    for (std::size_t c = 0; c < one.channels().size(); ++c) {
        EXPECT_TRUE(same_bytes(one.channels()[c], two.channels()[c])) << one.channels()[c].name;
    }
}

}  // namespace depthsim::testing
