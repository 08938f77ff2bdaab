#pragma once
// Where a key of a parameter block is, kept past the block's reading to report an error
// found later at that key: a value that does not fit an input's size, say. It names the
// key as Params does ("suite.json: /scenes/0/estimators/1/options/max_disp: ..."), and on
// the command line the caller turns the path into the flag.

#include "sim/params.h"

#include <string>
#include <string_view>

namespace depthsim::sim {

struct ParamRef {
    std::string file;
    std::string path;        ///< JSON Pointer of the key
    std::string value_text;  ///< the value as the document holds it ("100"), empty if absent

    /// Throws ConfigError "<file>: <path>: <expectation>, got <value>".
    [[noreturn]] void fail(const std::string& expectation) const;
};

/// The location and value of `key` in `block`.
ParamRef param_ref(const Params& block, std::string_view key);

}  // namespace depthsim::sim
