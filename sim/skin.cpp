#include "sim/skin.h"

#include "sim/error.h"
#include "sim/scene_desc.h"

#include <cmath>

namespace depthsim::sim {

bool Skin::moving() const {
    for (int joint : joints) {
        if (animation->animates(joint)) return true;
    }
    return false;
}

std::vector<Affine3d> Skin::joint_matrices(double time_s) const {
    DS_CHECK(joints.size() == inverse_bind.size(), "{} joints, {} inverse bind matrices",
             joints.size(), inverse_bind.size());
    const std::vector<Affine3d> root_from_node = animation->root_from_nodes(time_s);
    std::vector<Affine3d> out;
    out.reserve(joints.size());
    for (std::size_t i = 0; i < joints.size(); ++i) {
        out.push_back(root_from_node[static_cast<std::size_t>(joints[i])] * inverse_bind[i]);
    }
    return out;
}

Prototype Skin::posed(const Prototype& prototype, double time_s) const {
    DS_CHECK(meshes.size() == prototype.geometries.size(), "{} skinned meshes for {} geometries",
             meshes.size(), prototype.geometries.size());
    const std::vector<Affine3d> matrices = joint_matrices(time_s);
    Prototype out = prototype;
    for (std::size_t g = 0; g < meshes.size(); ++g) {
        const SkinnedMesh& bind = meshes[g];
        auto* mesh = std::get_if<TriangleMesh>(&out.geometries[g]);
        if (mesh == nullptr || bind.influences.empty()) continue;
        const std::size_t n = bind.positions.size();
        DS_CHECK(mesh->positions.size() == n, "geometry {}: {} vertices, {} in the bind pose", g,
                 mesh->positions.size(), n);
        for (std::size_t v = 0; v < n; ++v) {
            Eigen::Matrix<double, 3, 4> blend = Eigen::Matrix<double, 3, 4>::Zero();
            for (const SkinInfluences& set : bind.influences) {
                for (int k = 0; k < 4; ++k) {
                    const double w = set.weights[v][k];
                    if (w == 0.0) continue;
                    blend += w * matrices[set.joints[v][k]].matrix().topRows<3>();
                }
            }
            const Mat3d linear = blend.leftCols<3>();
            mesh->positions[v] =
                (linear * bind.positions[v].cast<double>() + blend.col(3)).cast<float>();
            if (!bind.normals.empty()) {
                const Vec3d normal = linear.inverse().transpose() * bind.normals[v].cast<double>();
                const double length = normal.norm();
                if (length > 0.0 && std::isfinite(length)) {
                    mesh->normals[v] = (normal / length).cast<float>();
                }
            }
            if (!bind.tangents.empty()) {
                const Vec3d tangent = linear * bind.tangents[v].head<3>().cast<double>();
                const double length = tangent.norm();
                if (length > 0.0 && std::isfinite(length)) {
                    mesh->tangents[v].head<3>() = (tangent / length).cast<float>();
                }
            }
        }
    }
    return out;
}

}  // namespace depthsim::sim
