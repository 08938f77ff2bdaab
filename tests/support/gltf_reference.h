#pragma once
// Reading glTF files the way the spec writes them, independently of the importer
// (scenes/gltf_import.h), for the tests that check it: the JSON and BIN chunks, a
// node's local transform, and the world box the accessor bounds give.

#include "sim/math.h"
#include "tests/support/test_support.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>

namespace depthsim::testing {

/// An axis-aligned box, empty until a point is added.
struct Aabb {
    sim::Vec3d lo = sim::Vec3d::Constant(sim::kInf);
    sim::Vec3d hi = sim::Vec3d::Constant(-sim::kInf);
    void add(const sim::Vec3d& p) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
    }
    /// The longest side.
    double size() const { return (hi - lo).maxCoeff(); }
    sim::Vec3d centre() const { return 0.5 * (lo + hi); }
    double diagonal() const { return (hi - lo).norm(); }
    /// How far `p` lies outside the box (0 inside), per the worst axis.
    double excess(const sim::Vec3d& p) const {
        return std::max((lo - p).maxCoeff(), (p - hi).maxCoeff());
    }
};

/// The glTF JSON of a .gltf, or the JSON chunk of a .glb (12-byte header, then chunk 0).
inline nlohmann::json read_gltf_json(const std::filesystem::path& path) {
    const std::string bytes = read_file(path);
    if (path.extension() != ".glb") return nlohmann::json::parse(bytes);
    std::uint32_t length = 0, type = 0;
    std::memcpy(&length, bytes.data() + 12, 4);
    std::memcpy(&type, bytes.data() + 16, 4);
    EXPECT_EQ(type, 0x4E4F534Au) << "chunk 0 must be JSON";
    return nlohmann::json::parse(bytes.substr(20, length));
}

/// The BIN chunk of a .glb, which follows the JSON chunk.
inline std::string read_glb_bin(const std::filesystem::path& path) {
    const std::string bytes = read_file(path);
    std::uint32_t json_length = 0, bin_length = 0;
    std::memcpy(&json_length, bytes.data() + 12, 4);
    std::memcpy(&bin_length, bytes.data() + 20 + json_length, 4);
    return bytes.substr(28 + json_length, bin_length);
}

/// A node's local transform (matrix, or translation * rotation * scale) from the spec.
inline sim::Mat4d local_matrix(const nlohmann::json& node) {
    sim::Mat4d m = sim::Mat4d::Identity();
    if (node.contains("matrix")) {
        for (int i = 0; i < 16; ++i) m(i % 4, i / 4) = node["matrix"][i].get<double>();
        return m;
    }
    sim::Mat4d t = sim::Mat4d::Identity(), r = sim::Mat4d::Identity(), s = sim::Mat4d::Identity();
    if (node.contains("translation")) {
        for (int i = 0; i < 3; ++i) t(i, 3) = node["translation"][i].get<double>();
    }
    if (node.contains("rotation")) {
        const auto& q = node["rotation"];
        double x = q[0], y = q[1], z = q[2], w = q[3];
        const double n = std::sqrt(x * x + y * y + z * z + w * w);
        x /= n, y /= n, z /= n, w /= n;
        r.topLeftCorner<3, 3>() << 1 - 2 * (y * y + z * z), 2 * (x * y - z * w),
            2 * (x * z + y * w), 2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
            2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y);
    }
    if (node.contains("scale")) {
        for (int i = 0; i < 3; ++i) s(i, i) = node["scale"][i].get<double>();
    }
    return t * r * s;
}

/// Adds every POSITION accessor's min/max corners below `node_index`, in the world, to `box`.
// The box of the transformed corners contains the transformed mesh for any affine map (the
// mesh lies in the convex hull of the corners), so it bounds every surface point.
inline void add_accessor_corners(const nlohmann::json& doc, int node_index,
                                 const sim::Mat4d& world_from_parent, Aabb& box) {
    const nlohmann::json& node = doc["nodes"][node_index];
    const sim::Mat4d world_from_node = world_from_parent * local_matrix(node);
    if (node.contains("mesh")) {
        for (const nlohmann::json& primitive :
             doc["meshes"][node["mesh"].get<int>()]["primitives"]) {
            const nlohmann::json& accessor =
                doc["accessors"][primitive["attributes"]["POSITION"].get<int>()];
            for (int corner = 0; corner < 8; ++corner) {
                Eigen::Vector4d p(0, 0, 0, 1);
                for (int i = 0; i < 3; ++i) {
                    p[i] = (corner >> i & 1) ? accessor["max"][i].get<double>()
                                             : accessor["min"][i].get<double>();
                }
                box.add((world_from_node * p).head<3>());
            }
        }
    }
    for (const nlohmann::json& child : node.value("children", nlohmann::json::array())) {
        add_accessor_corners(doc, child.get<int>(), world_from_node, box);
    }
}

/// The accessor-bound box of the default scene of `path` placed at `world_from_asset`.
inline Aabb expected_world_box(const std::filesystem::path& path,
                               const sim::Affine3d& world_from_asset) {
    const nlohmann::json doc = read_gltf_json(path);
    Aabb box;
    for (const nlohmann::json& root : doc["scenes"][doc.value("scene", 0)]["nodes"]) {
        add_accessor_corners(doc, root.get<int>(), world_from_asset.matrix(), box);
    }
    return box;
}

}  // namespace depthsim::testing
