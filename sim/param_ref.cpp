#include "sim/param_ref.h"

#include "sim/error.h"

namespace depthsim::sim {

void ParamRef::fail(const std::string& expectation) const {
    throw ConfigError(file, path,
                      value_text.empty() ? expectation : expectation + ", got " + value_text);
}

ParamRef param_ref(const Params& block, std::string_view key) {
    ParamRef ref{block.file(), block.path_of(key), {}};
    const nlohmann::json& object = block.json();
    if (object.is_object() && object.contains(std::string(key))) {
        // As Params' own messages show a value: its JSON, cut at 60 characters.
        constexpr std::size_t kMax = 60;
        ref.value_text = object.at(std::string(key)).dump();
        if (ref.value_text.size() > kMax) ref.value_text = ref.value_text.substr(0, kMax) + "...";
    }
    return ref;
}

}  // namespace depthsim::sim
