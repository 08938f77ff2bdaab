#pragma once
// A small glTF document built in a test, with one buffer stored as a data URI: for tests
// that need a file with exactly the content they check.

#include "tests/support/test_support.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace depthsim::testing {

inline std::string base64(const std::string& bytes) {
    static constexpr char kAlphabet[] =
        "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    const auto byte = [&](std::size_t i) {
        return static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[i]));
    };
    std::size_t i = 0;
    for (; i + 2 < bytes.size(); i += 3) {
        const std::uint32_t v = byte(i) << 16 | byte(i + 1) << 8 | byte(i + 2);
        for (int shift : {18, 12, 6, 0}) out += kAlphabet[(v >> shift) & 63];
    }
    if (bytes.size() - i == 1) {
        const std::uint32_t v = byte(i) << 16;
        out += std::string{kAlphabet[(v >> 18) & 63], kAlphabet[(v >> 12) & 63]} + "==";
    } else if (bytes.size() - i == 2) {
        const std::uint32_t v = byte(i) << 16 | byte(i + 1) << 8;
        out += std::string{kAlphabet[(v >> 18) & 63], kAlphabet[(v >> 12) & 63],
                           kAlphabet[(v >> 6) & 63]} +
               "=";
    }
    return out;
}

template <typename T>
inline std::string bytes_of(const std::vector<T>& values) {
    return std::string(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T));
}

class TinyFile {
  public:
    nlohmann::json doc = {{"asset", {{"version", "2.0"}}}};

    int add_view(const std::string& bytes, int stride = 0) {
        while (m_bin.size() % 4 != 0) m_bin.push_back('\0');
        nlohmann::json view = {
            {"buffer", 0}, {"byteOffset", m_bin.size()}, {"byteLength", bytes.size()}};
        if (stride != 0) view["byteStride"] = stride;
        m_bin += bytes;
        doc["bufferViews"].push_back(view);
        return static_cast<int>(doc["bufferViews"].size()) - 1;
    }

    int add_accessor(int view, int component_type, std::size_t count, const std::string& type,
                     const nlohmann::json& extra = nlohmann::json::object()) {
        nlohmann::json accessor = {
            {"componentType", component_type}, {"count", count}, {"type", type}};
        if (view >= 0) accessor["bufferView"] = view;
        accessor.update(extra);
        doc["accessors"].push_back(accessor);
        return static_cast<int>(doc["accessors"].size()) - 1;
    }

    std::string text() const {
        nlohmann::json full = doc;
        full["buffers"] = nlohmann::json::array(
            {{{"byteLength", m_bin.size()},
              {"uri", "data:application/octet-stream;base64," + base64(m_bin)}}});
        return full.dump(2);
    }

    std::filesystem::path write(const ScratchDir& dir,
                                const std::string& name = "tiny.gltf") const {
        return dir.write(name, text());
    }

    nlohmann::json& primitive(int mesh = 0, int index = 0) {
        return doc["meshes"][mesh]["primitives"][index];
    }

  private:
    std::string m_bin;
};

}  // namespace depthsim::testing
