#include "scenes/gltf_animation.h"

#include "scenes/gltf_accessor.h"

#include <fmt/format.h>

#include <cmath>
#include <set>
#include <utility>

namespace depthsim::scenes::gltf {

namespace {

std::string describe(const char* kind, int index, const std::string& name) {
    return name.empty() ? fmt::format("{} {}", kind, index)
                        : fmt::format("{} {} (\"{}\")", kind, index, name);
}

std::string names_of(const tinygltf::Model& model) {
    if (model.animations.empty()) return "the file has no animations";
    std::string out = "the file has ";
    for (std::size_t i = 0; i < model.animations.size(); ++i) {
        if (i > 0) out += ", ";
        const std::string& name = model.animations[i].name;
        out += name.empty() ? fmt::format("{} (unnamed)", i) : fmt::format("{} \"{}\"", i, name);
    }
    return out;
}

// Each node's parent, checked: child indices exist, no node has two parents, no cycles.
std::vector<int> parents_of(const tinygltf::Model& model) {
    const std::size_t n = model.nodes.size();
    std::vector<int> parent(n, -1);
    for (std::size_t p = 0; p < n; ++p) {
        for (int child : model.nodes[p].children) {
            if (child < 0 || static_cast<std::size_t>(child) >= n) {
                throw AssetError(
                    fmt::format("node {}: child {} does not exist ({} nodes)", p, child, n));
            }
            int& slot = parent[static_cast<std::size_t>(child)];
            if (slot >= 0 || static_cast<std::size_t>(child) == p) {
                throw AssetError(fmt::format(
                    "node {} is reached twice; glTF nodes must form disjoint trees", child));
            }
            slot = static_cast<int>(p);
        }
    }
    for (std::size_t i = 0; i < n; ++i) {
        std::size_t steps = 0;
        for (int p = parent[i]; p >= 0; p = parent[static_cast<std::size_t>(p)]) {
            if (++steps > n) {
                throw AssetError(
                    fmt::format("node {} is its own ancestor; glTF nodes must form "
                                "disjoint trees",
                                i));
            }
        }
    }
    return parent;
}

sim::AnimationCurve::Mode to_mode(const std::string& interpolation, const std::string& where) {
    if (interpolation.empty() || interpolation == "LINEAR")
        return sim::AnimationCurve::Mode::kLinear;
    if (interpolation == "STEP") return sim::AnimationCurve::Mode::kStep;
    if (interpolation == "CUBICSPLINE") return sim::AnimationCurve::Mode::kCubicSpline;
    throw AssetError(fmt::format("{}: interpolation \"{}\" is not one of LINEAR, STEP, CUBICSPLINE",
                                 where, interpolation));
}

sim::AnimationCurve read_curve(const tinygltf::Model& model, const tinygltf::Animation& animation,
                               int sampler_index, sim::AnimationCurve::Path path,
                               const std::string& where) {
    if (sampler_index < 0 || static_cast<std::size_t>(sampler_index) >= animation.samplers.size()) {
        throw AssetError(fmt::format("{}: sampler {} does not exist ({} samplers)", where,
                                     sampler_index, animation.samplers.size()));
    }
    const tinygltf::AnimationSampler& sampler =
        animation.samplers[static_cast<std::size_t>(sampler_index)];
    sim::AnimationCurve curve;
    curve.path = path;
    curve.mode = to_mode(sampler.interpolation, where);
    const AccessorValues input =
        read_accessor(model, sampler.input, {TINYGLTF_TYPE_SCALAR}, "input of " + where);
    const bool rotation = path == sim::AnimationCurve::Path::kRotation;
    const AccessorValues output =
        read_accessor(model, sampler.output, {rotation ? TINYGLTF_TYPE_VEC4 : TINYGLTF_TYPE_VEC3},
                      "output of " + where);
    if (input.count == 0) throw AssetError(fmt::format("{}: input has no keys", where));
    const std::size_t per_key = curve.mode == sim::AnimationCurve::Mode::kCubicSpline ? 3 : 1;
    if (output.count != per_key * input.count) {
        throw AssetError(fmt::format(
            "{}: output has {} values for {} keys; {} expects {}", where, output.count, input.count,
            sampler.interpolation.empty() ? "LINEAR" : sampler.interpolation,
            per_key * input.count));
    }
    for (std::size_t k = 0; k < input.count; ++k) {
        const double t = input.at(k, 0);
        if (!std::isfinite(t) || (k > 0 && !(t > curve.times.back()))) {
            throw AssetError(fmt::format(
                "{}: key time {} (key {}) is not finite and strictly increasing", where, t, k));
        }
        curve.times.push_back(t);
    }
    for (std::size_t v = 0; v < output.count; ++v) {
        sim::Vec4d value(output.at(v, 0), output.at(v, 1), output.at(v, 2),
                         rotation ? output.at(v, 3) : 0.0);
        if (!value.allFinite()) {
            throw AssetError(fmt::format("{}: output value {} is not finite", where, v));
        }
        curve.values.push_back(value);
    }
    return curve;
}

}  // namespace

sim::AnimatedNode rest_node(const tinygltf::Node& node, int index) {
    const std::string where = describe("node", index, node.name);
    sim::AnimatedNode out;
    if (!node.matrix.empty()) {
        if (node.matrix.size() != 16) {
            throw AssetError(
                fmt::format("{}: matrix has {} values; expected 16", where, node.matrix.size()));
        }
        sim::Mat4d m;
        for (int col = 0; col < 4; ++col) {
            for (int row = 0; row < 4; ++row) m(row, col) = node.matrix[4 * col + row];
        }
        if (m(3, 0) != 0.0 || m(3, 1) != 0.0 || m(3, 2) != 0.0 || m(3, 3) != 1.0) {
            throw AssetError(fmt::format("{}: matrix is not affine (last row {} {} {} {})", where,
                                         m(3, 0), m(3, 1), m(3, 2), m(3, 3)));
        }
        out.has_matrix = true;
        out.matrix.matrix() = m;
        return out;
    }
    auto check_size = [&](const std::vector<double>& v, std::size_t n, const char* field) {
        if (!v.empty() && v.size() != n) {
            throw AssetError(
                fmt::format("{}: {} has {} values; expected {}", where, field, v.size(), n));
        }
        return !v.empty();
    };
    if (check_size(node.translation, 3, "translation")) {
        out.translation = sim::Vec3d(node.translation[0], node.translation[1], node.translation[2]);
    }
    if (check_size(node.rotation, 4, "rotation")) {
        const auto& r = node.rotation;
        const Eigen::Quaterniond q(r[3], r[0], r[1], r[2]);
        // Exporters write unit quaternions rounded to float (relative error ~1e-7); a norm
        // further than 1e-3 from 1 is not a rotation, so it is rejected rather than repaired.
        if (!(std::abs(q.norm() - 1.0) <= 1e-3)) {
            throw AssetError(fmt::format("{}: rotation quaternion is not unit length (norm {})",
                                         where, q.norm()));
        }
        out.rotation = q.normalized();
    }
    if (check_size(node.scale, 3, "scale")) {
        out.scale = sim::Vec3d(node.scale[0], node.scale[1], node.scale[2]);
    }
    return out;
}

std::shared_ptr<const sim::NodeAnimation> read_animation(const tinygltf::Model& model,
                                                         const AnimationChoice& choice,
                                                         std::vector<std::string>& warnings) {
    const std::vector<int> parents = parents_of(model);
    std::vector<sim::AnimatedNode> nodes;
    for (std::size_t i = 0; i < model.nodes.size(); ++i) {
        nodes.push_back(rest_node(model.nodes[i], static_cast<int>(i)));
        nodes.back().parent = parents[i];
    }
    std::vector<sim::AnimationCurve> curves;
    int chosen = -1;
    if (choice.name) {
        for (std::size_t a = 0; a < model.animations.size() && chosen < 0; ++a) {
            if (model.animations[a].name == *choice.name) chosen = static_cast<int>(a);
        }
        if (chosen < 0) {
            throw AnimationChoiceError(
                fmt::format("animation \"{}\" does not exist; {}", *choice.name, names_of(model)));
        }
    } else if (choice.index) {
        if (*choice.index < 0 ||
            static_cast<std::size_t>(*choice.index) >= model.animations.size()) {
            throw AnimationChoiceError(
                fmt::format("animation {} does not exist; {}", *choice.index, names_of(model)));
        }
        chosen = *choice.index;
    } else if (!model.animations.empty()) {
        warnings.push_back(fmt::format(
            "{} not played (choose one with \"gltf_animation\"); rendering the rest pose",
            model.animations.size() == 1
                ? "1 animation is"
                : fmt::format("{} animations are", model.animations.size())));
    }
    if (chosen >= 0) {
        const tinygltf::Animation& animation = model.animations[static_cast<std::size_t>(chosen)];
        const std::string name = describe("animation", chosen, animation.name);
        std::set<std::pair<int, int>> targets;
        std::size_t weight_channels = 0;
        for (std::size_t c = 0; c < animation.channels.size(); ++c) {
            const tinygltf::AnimationChannel& channel = animation.channels[c];
            const std::string where = fmt::format("{} channel {}", name, c);
            if (channel.target_node < 0) continue;  // the spec: a channel without a node is ignored
            if (static_cast<std::size_t>(channel.target_node) >= nodes.size()) {
                throw AssetError(fmt::format("{}: node {} does not exist ({} nodes)", where,
                                             channel.target_node, nodes.size()));
            }
            int slot = 0;
            auto path = sim::AnimationCurve::Path::kTranslation;
            if (channel.target_path == "translation") {
                slot = 0;
            } else if (channel.target_path == "rotation") {
                slot = 1;
                path = sim::AnimationCurve::Path::kRotation;
            } else if (channel.target_path == "scale") {
                slot = 2;
                path = sim::AnimationCurve::Path::kScale;
            } else if (channel.target_path == "weights") {
                ++weight_channels;
                continue;
            } else {
                throw AssetError(fmt::format(
                    "{}: target path \"{}\" is not one of translation, rotation, scale, weights",
                    where, channel.target_path));
            }
            sim::AnimatedNode& node = nodes[static_cast<std::size_t>(channel.target_node)];
            if (node.has_matrix) {
                throw AssetError(fmt::format("{}: node {} has a matrix, which cannot be animated",
                                             where, channel.target_node));
            }
            if (!targets.insert({channel.target_node, slot}).second) {
                throw AssetError(fmt::format("{}: node {} {} is animated twice", where,
                                             channel.target_node, channel.target_path));
            }
            curves.push_back(read_curve(model, animation, channel.sampler, path, where));
            node.curve[slot] = static_cast<int>(curves.size()) - 1;
        }
        if (weight_channels > 0) {
            warnings.push_back(fmt::format("{}: {} morph-target weight {} ignored", name,
                                           weight_channels,
                                           weight_channels == 1 ? "channel" : "channels"));
        }
    }
    return std::make_shared<const sim::NodeAnimation>(std::move(nodes), std::move(curves),
                                                      choice.timing);
}

sim::Skin read_skin(const tinygltf::Model& model, int index,
                    std::shared_ptr<const sim::NodeAnimation> animation) {
    if (index < 0 || static_cast<std::size_t>(index) >= model.skins.size()) {
        throw AssetError(
            fmt::format("skin {} does not exist ({} skins)", index, model.skins.size()));
    }
    const tinygltf::Skin& skin = model.skins[static_cast<std::size_t>(index)];
    const std::string where = describe("skin", index, skin.name);
    sim::Skin out;
    out.animation = std::move(animation);
    if (skin.joints.empty()) throw AssetError(fmt::format("{}: has no joints", where));
    for (int joint : skin.joints) {
        if (joint < 0 || static_cast<std::size_t>(joint) >= model.nodes.size()) {
            throw AssetError(fmt::format("{}: joint node {} does not exist ({} nodes)", where,
                                         joint, model.nodes.size()));
        }
        out.joints.push_back(joint);
    }
    out.inverse_bind.assign(out.joints.size(), sim::Affine3d::Identity());
    if (skin.inverseBindMatrices >= 0) {
        const AccessorValues m =
            read_accessor(model, skin.inverseBindMatrices, {TINYGLTF_TYPE_MAT4},
                          "inverseBindMatrices of " + where);
        if (m.count < out.joints.size()) {
            throw AssetError(fmt::format("{}: {} inverse bind matrices for {} joints", where,
                                         m.count, out.joints.size()));
        }
        for (std::size_t j = 0; j < out.joints.size(); ++j) {
            sim::Mat4d matrix;
            for (int col = 0; col < 4; ++col) {
                for (int row = 0; row < 4; ++row) matrix(row, col) = m.at(j, 4 * col + row);
            }
            // Float files round the last row's 1 and 0s by ~1e-7 at most; 1e-5 rejects
            // projective matrices, which a rigid skeleton never has.
            const double off = std::max({std::fabs(matrix(3, 0)), std::fabs(matrix(3, 1)),
                                         std::fabs(matrix(3, 2)), std::fabs(matrix(3, 3) - 1.0)});
            if (!matrix.allFinite() || !(off <= 1e-5)) {
                throw AssetError(fmt::format("{}: inverse bind matrix {} is not affine", where, j));
            }
            out.inverse_bind[j].matrix().topRows<3>() = matrix.topRows<3>();
        }
    }
    return out;
}

sim::SkinnedMesh read_skinned_mesh(const tinygltf::Model& model,
                                   const tinygltf::Primitive& primitive,
                                   const sim::TriangleMesh& mesh, std::size_t joint_count,
                                   const std::string& where) {
    sim::SkinnedMesh out;
    out.positions = mesh.positions;
    out.normals = mesh.normals;
    out.tangents = mesh.tangents;
    const std::size_t n = mesh.positions.size();
    for (int set = 0;; ++set) {
        const auto joints = primitive.attributes.find(fmt::format("JOINTS_{}", set));
        const auto weights = primitive.attributes.find(fmt::format("WEIGHTS_{}", set));
        if (joints == primitive.attributes.end() && weights == primitive.attributes.end()) break;
        if (joints == primitive.attributes.end() || weights == primitive.attributes.end()) {
            throw AssetError(
                fmt::format("{}: JOINTS_{} and WEIGHTS_{} must come together", where, set, set));
        }
        const std::string name = fmt::format("JOINTS_{} of {}", set, where);
        const AccessorValues j = read_accessor(model, joints->second, {TINYGLTF_TYPE_VEC4}, name);
        const AccessorValues w = read_accessor(model, weights->second, {TINYGLTF_TYPE_VEC4},
                                               fmt::format("WEIGHTS_{} of {}", set, where));
        if (j.count != n || w.count != n) {
            throw AssetError(
                fmt::format("{}: JOINTS_{} has {} and WEIGHTS_{} {} elements for {} "
                            "vertices",
                            where, set, j.count, set, w.count, n));
        }
        sim::SkinInfluences influences;
        influences.joints.resize(n);
        influences.weights.resize(n);
        for (std::size_t v = 0; v < n; ++v) {
            for (int k = 0; k < 4; ++k) {
                const double weight = w.at(v, k);
                const double joint = j.at(v, k);
                if (!(weight >= 0.0) || !std::isfinite(weight)) {
                    throw AssetError(
                        fmt::format("{}: WEIGHTS_{} of vertex {} is negative", where, set, v));
                }
                // Joints with weight 0 are never used; exporters leave any index there.
                if (weight > 0.0 && !(joint >= 0.0 && joint < static_cast<double>(joint_count))) {
                    throw AssetError(fmt::format(
                        "{}: JOINTS_{} of vertex {} names joint {}; the skin has {} joints", where,
                        set, v, joint, joint_count));
                }
                influences.joints[v][k] = weight > 0.0 ? static_cast<std::uint32_t>(joint) : 0u;
                influences.weights[v][k] = static_cast<float>(weight);
            }
        }
        out.influences.push_back(std::move(influences));
    }
    if (out.influences.empty()) {
        throw AssetError(fmt::format("{}: is skinned but has no JOINTS_0 and WEIGHTS_0", where));
    }
    // The weights of a vertex sum to 1 in a valid file up to quantisation; they are
    // normalised so that a vertex is never scaled toward the origin.
    for (std::size_t v = 0; v < n; ++v) {
        double sum = 0.0;
        for (const sim::SkinInfluences& s : out.influences)
            sum += s.weights[v].cast<double>().sum();
        if (!(sum > 0.0)) {
            throw AssetError(fmt::format("{}: vertex {} has no joint weight", where, v));
        }
        for (sim::SkinInfluences& s : out.influences) {
            s.weights[v] = (s.weights[v].cast<double>() / sum).cast<float>();
        }
    }
    return out;
}

}  // namespace depthsim::scenes::gltf
