#pragma once
// A skinned glTF file written by a test: a 6 m square quad (z = 0 in its frame) whose four
// vertices hang on one joint, the node "bone", which LINEAR keys move from `start_m` at
// t = 0 to `start_m + 10 s * velocity_m_s` at t = 10 s. Every vertex has weight 1 on the
// joint and the inverse bind matrix is the identity, so the skinned quad is exactly the
// quad translated by the bone: a deforming mesh with a closed-form position at every time.

#include "sim/math.h"
#include "tests/support/gltf_tiny_file.h"

#include <cstdint>
#include <filesystem>
#include <vector>

namespace depthsim::testing {

inline std::filesystem::path write_skinned_quad(const ScratchDir& dir, const sim::Vec3d& start_m,
                                                const sim::Vec3d& velocity_m_s) {
    using nlohmann::json;
    constexpr int kUnsignedByte = 5121, kUnsignedShort = 5123, kFloat = 5126;
    TinyFile file;
    const int positions =
        file.add_accessor(file.add_view(bytes_of<float>({-3, -3, 0, 3, -3, 0, 3, 3, 0, -3, 3, 0})),
                          kFloat, 4, "VEC3", {{"min", {-3, -3, 0}}, {"max", {3, 3, 0}}});
    const int indices = file.add_accessor(
        file.add_view(bytes_of<std::uint16_t>({0, 1, 2, 0, 2, 3})), kUnsignedShort, 6, "SCALAR");
    const int joints =
        file.add_accessor(file.add_view(bytes_of<std::uint8_t>(std::vector<std::uint8_t>(16, 0))),
                          kUnsignedByte, 4, "VEC4");
    const int weights = file.add_accessor(
        file.add_view(bytes_of<float>({1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0})), kFloat, 4,
        "VEC4");
    file.doc["meshes"].push_back(
        {{"primitives",
          json::array({{{"attributes",
                         {{"POSITION", positions}, {"JOINTS_0", joints}, {"WEIGHTS_0", weights}}},
                        {"indices", indices}}})}});
    file.doc["nodes"] =
        json::array({{{"name", "bone"}}, {{"name", "quad"}, {"mesh", 0}, {"skin", 0}}});
    // The identity inverse bind matrix (optional in glTF, but tinygltf requires it).
    const int inverse_bind = file.add_accessor(
        file.add_view(bytes_of<float>({1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1})), kFloat, 1,
        "MAT4");
    file.doc["skins"] = json::array({{{"joints", {0}}, {"inverseBindMatrices", inverse_bind}}});
    file.doc["scenes"].push_back({{"nodes", {0, 1}}});
    const sim::Vec3d end = start_m + 10.0 * velocity_m_s;
    const int times = file.add_accessor(file.add_view(bytes_of<float>({0, 10})), kFloat, 2,
                                        "SCALAR", {{"min", {0}}, {"max", {10}}});
    const int values = file.add_accessor(
        file.add_view(
            bytes_of<float>({static_cast<float>(start_m.x()), static_cast<float>(start_m.y()),
                             static_cast<float>(start_m.z()), static_cast<float>(end.x()),
                             static_cast<float>(end.y()), static_cast<float>(end.z())})),
        kFloat, 2, "VEC3");
    file.doc["animations"].push_back(
        {{"name", "slide"},
         {"samplers", json::array({{{"input", times}, {"output", values}}})},
         {"channels",
          json::array({{{"sampler", 0}, {"target", {{"node", 0}, {"path", "translation"}}}}})}});
    return file.write(dir, "skinned_quad.gltf");
}

}  // namespace depthsim::testing
