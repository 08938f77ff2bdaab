#pragma once
// glTF 2.0 import: one .gltf or .glb file appended to a sim::SceneDesc.

#include "sim/math.h"
#include "sim/scene_desc.h"

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace depthsim::scenes {

/// What one import_gltf() call added, and what it had to leave out.
struct GltfImport {
    std::vector<std::uint32_t> instances;  // indices into scene.instances that were added
    std::vector<std::string> warnings;     // e.g. "Fox.gltf: skinning and animation are ..."
};

/// Loads a .gltf (external or data-URI buffers) or .glb file and appends its content to
/// `scene`: each glTF mesh becomes one sim::Prototype (one TriangleMesh per primitive),
/// shared by every node that references it; each node with a mesh becomes one
/// sim::Instance with world_from_object = world_from_asset * node's global transform.
/// Instance names are `name_prefix + "/" + node name (or "node<i>")`. Throws AssetError.
GltfImport import_gltf(const std::filesystem::path& path, const sim::Affine3d& world_from_asset,
                       const std::string& name_prefix, sim::SceneDesc& scene);

}  // namespace depthsim::scenes
