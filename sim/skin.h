#pragma once
// Skinned meshes (glTF 2.0 section 3.7.3): a prototype whose triangle meshes are deformed by
// the joints of an animated hierarchy (sim/node_animation.h). With
//   J_i(t) = root_from_joint_i(t) * inverse_bind_i
// a vertex with joints j_k and weights w_k is at sum_k w_k J_{j_k}(t) v_bind in the root
// frame (the frame of the asset: the mesh node's own transform is ignored, as the spec
// says); its normal is mapped by the inverse transpose of the blended matrix and its
// tangent by the blended matrix's linear part, both renormalised.

#include "sim/math.h"
#include "sim/node_animation.h"

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

namespace depthsim::sim {

struct Prototype;

/// One JOINTS_n / WEIGHTS_n pair of a mesh: four influences per vertex.
struct SkinInfluences {
    std::vector<std::array<std::uint32_t, 4>> joints;  // indices into Skin::joints
    std::vector<Vec4f> weights;
};

/// A triangle mesh's bind pose and influences; empty for a geometry that is not skinned.
struct SkinnedMesh {
    std::vector<Vec3f> positions;
    std::vector<Vec3f> normals;   // empty if the mesh has none
    std::vector<Vec4f> tangents;  // empty if the mesh has none
    std::vector<SkinInfluences> influences;
};

struct Skin {
    std::shared_ptr<const NodeAnimation> animation;
    std::vector<int> joints;             // nodes of `animation`
    std::vector<Affine3d> inverse_bind;  // one per joint
    std::vector<SkinnedMesh> meshes;     // one per prototype geometry

    /// True if any joint moves.
    bool moving() const;
    /// The joint matrices J_i at scene time `time_s`.
    std::vector<Affine3d> joint_matrices(double time_s) const;
    /// `prototype`'s triangle meshes with positions, normals and tangents deformed to scene
    /// time `time_s` (everything else copied).
    Prototype posed(const Prototype& prototype, double time_s) const;
};

}  // namespace depthsim::sim
