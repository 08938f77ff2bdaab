#pragma once
// glTF 2.0 import: one .gltf or .glb file appended to a sim::SceneDesc.

#include "scenes/gltf_animation.h"
#include "sim/math.h"
#include "sim/scene_desc.h"
#include "sim/trajectory.h"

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

/// Where an asset goes and what it plays.
struct GltfOptions {
    sim::Affine3d world_from_asset = sim::Affine3d::Identity();
    /// The asset's own motion (its at(t) places the asset; replaces world_from_asset), or null.
    std::shared_ptr<const sim::Trajectory> trajectory;
    /// The animation that plays, if any (gltf::AnimationChoice::chosen()).
    gltf::AnimationChoice animation;
};

/// Loads a .gltf (external or data-URI buffers) or .glb file and appends its content to
/// `scene`: each glTF mesh becomes one sim::Prototype (one TriangleMesh per primitive),
/// shared by every node that references it; each node with a mesh becomes one
/// sim::Instance with world_from_object = world_from_asset * node's global transform.
/// Nodes the chosen animation moves get a trajectory (sim/node_animation.h); a skinned mesh
/// becomes its own prototype per skin, deformed by its joints (sim/skin.h) and placed in the
/// asset frame. Instance names are `name_prefix + "/" + node name (or "node<i>")`. Throws
/// AssetError (gltf::AnimationChoiceError for an animation the file does not have).
GltfImport import_gltf(const std::filesystem::path& path, const GltfOptions& options,
                       const std::string& name_prefix, sim::SceneDesc& scene);
/// The same, still at `world_from_asset`, playing no animation.
inline GltfImport import_gltf(const std::filesystem::path& path,
                              const sim::Affine3d& world_from_asset, const std::string& name_prefix,
                              sim::SceneDesc& scene) {
    GltfOptions options;
    options.world_from_asset = world_from_asset;
    return import_gltf(path, options, name_prefix, scene);
}

}  // namespace depthsim::scenes
