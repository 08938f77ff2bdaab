#pragma once
// The message of an expected exception, for tests that check what a rejected input or
// a failed read says.

#include <string>
#include <utility>

namespace depthsim::testing {

/// The what() of the `E` that `f()` throws, or "(no error)"; other exceptions propagate.
template <typename E, typename F>
std::string message_of(F&& f) {
    try {
        std::forward<F>(f)();
    } catch (const E& e) {
        return e.what();
    }
    return "(no error)";
}

}  // namespace depthsim::testing
