#pragma once
// glTF 2.0 animations and skins (spec sections 3.7.3 and 3.11) read into sim's animated
// node hierarchy (sim/node_animation.h) and skins (sim/skin.h). Internal to scenes/.

#include "scenes/asset_error.h"
#include "sim/node_animation.h"
#include "sim/scene_desc.h"
#include "sim/skin.h"

#include <tiny_gltf.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace depthsim::scenes::gltf {

/// Which of a file's animations an asset plays, and how (the asset's "gltf_animation").
struct AnimationChoice {
    std::optional<std::string> name;
    std::optional<int> index;
    sim::ClipTiming timing;
    bool chosen() const { return name || index; }
};

/// The chosen animation does not exist in the file.
class AnimationChoiceError : public AssetError {
  public:
    using AssetError::AssetError;
};

/// Node `index`'s rest transform: its matrix, or its translation, rotation and scale
/// (checked: sizes, unit quaternion, affine matrix).
sim::AnimatedNode rest_node(const tinygltf::Node& node, int index);

/// Every node of `model` with its parent and rest transform, driven by the chosen
/// animation's translation, rotation and scale channels (none if nothing is chosen).
/// Morph-target weight channels are skipped with a warning in `warnings`. Throws
/// AssetError for a malformed hierarchy or animation, AnimationChoiceError for a choice
/// the file does not have.
std::shared_ptr<const sim::NodeAnimation> read_animation(const tinygltf::Model& model,
                                                         const AnimationChoice& choice,
                                                         std::vector<std::string>& warnings);

/// Skin `index`: its joints and inverse bind matrices over `animation` (meshes empty).
sim::Skin read_skin(const tinygltf::Model& model, int index,
                    std::shared_ptr<const sim::NodeAnimation> animation);

/// The bind pose of `mesh` (as loaded from `primitive`) and the primitive's JOINTS_n and
/// WEIGHTS_n, checked against `joint_count`. `where` names the primitive in messages.
sim::SkinnedMesh read_skinned_mesh(const tinygltf::Model& model,
                                   const tinygltf::Primitive& primitive,
                                   const sim::TriangleMesh& mesh, std::size_t joint_count,
                                   const std::string& where);

}  // namespace depthsim::scenes::gltf
