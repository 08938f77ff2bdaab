#include "scenes/gltf_import.h"

#include "scenes/asset_error.h"
#include "scenes/gltf_accessor.h"
#include "scenes/gltf_animation.h"
#include "scenes/gltf_limits.h"
#include "sim/atomic_file.h"
#include "sim/error.h"
#include "sim/memory_limit.h"
#include "sim/params.h"

#include <fmt/format.h>
#include <tiny_gltf.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <numeric>
#include <optional>
#include <set>
#include <string_view>
#include <utility>

namespace depthsim::scenes {
namespace {

namespace fs = std::filesystem;
using gltf::AccessorValues;

constexpr std::string_view kDraco = "KHR_draco_mesh_compression";
constexpr std::string_view kMeshopt = "EXT_meshopt_compression";
constexpr std::string_view kQuantization = "KHR_mesh_quantization";
constexpr std::string_view kEmissiveStrength = "KHR_materials_emissive_strength";

enum class ColorSpace { kLinear, kSrgb };

// Joins tinygltf's multi-line error text into one line.
std::string one_line(const std::string& text) {
    std::string out;
    std::string line;
    auto flush = [&] {
        const auto begin = line.find_first_not_of(" \t");
        if (begin != std::string::npos) {
            const auto end = line.find_last_not_of(" \t");
            if (!out.empty()) out += "; ";
            out += line.substr(begin, end - begin + 1);
        }
        line.clear();
    };
    for (char c : text) {
        if (c == '\n' || c == '\r') {
            flush();
        } else {
            line += c;
        }
    }
    flush();
    return out;
}

std::string count_of(std::size_t n, const char* singular, const char* plural) {
    return fmt::format("{} {}", n, n == 1 ? singular : plural);
}

std::string describe(const char* kind, int index, const std::string& name) {
    return name.empty() ? fmt::format("{} {}", kind, index)
                        : fmt::format("{} {} (\"{}\")", kind, index, name);
}

std::string join(const std::vector<std::string>& items) {
    std::string out;
    for (const std::string& item : items) out += (out.empty() ? "" : ", ") + item;
    return out;
}

bool is_binary_path(const fs::path& path) {
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (ext == ".glb") return true;
    if (ext == ".gltf") return false;
    if (ext.empty()) throw AssetError("the file name has no extension; expected .gltf or .glb");
    throw AssetError(fmt::format("unknown file extension \"{}\"; expected .gltf or .glb",
                                 path.extension().string()));
}

struct Loaded {
    tinygltf::Model model;
    std::string warnings;  // tinygltf's, multi-line
};

// tinygltf's base folder for external buffers and images, as its *FromFile functions set it.
std::string base_dir(const std::string& path) {
    const std::size_t slash = path.find_last_of("/\\");
    return slash == std::string::npos ? std::string() : path.substr(0, slash);
}

// Reads the file once (a file replaced meanwhile is never half read), checks its size, the
// .glb container and the JSON's nesting depth, then hands the bytes to tinygltf with
// gltf::image_loader checking each image's size before it is decoded.
Loaded load_model(const fs::path& path) {
    std::error_code ec;
    if (!fs::exists(path, ec)) throw AssetError("file not found");
    if (!fs::is_regular_file(path, ec)) throw AssetError("not a regular file");
    const bool binary = is_binary_path(path);
    const std::uintmax_t size = fs::file_size(path, ec);
    if (!ec && size > std::min<std::uintmax_t>(sim::memory_limit(), 0x7fffffff)) {
        throw AssetError(fmt::format(
            "the file has {}, more than depthsim reads ({})", sim::format_bytes(size),
            sim::format_bytes(std::min<std::uintmax_t>(sim::memory_limit(), 0x7fffffff))));
    }
    std::string bytes;
    try {
        bytes = sim::read_file_bytes(path, binary ? "GLB" : "glTF");
    } catch (const sim::IoError& e) {
        throw AssetError(e.what());
    }
    if (bytes.empty()) throw AssetError("the file is empty");
    if (binary) {
        gltf::check_glb(bytes);
    } else if (const int line = sim::line_too_deep(bytes); line != 0) {
        throw AssetError(
            fmt::format("JSON nests deeper than {} levels at line {}", sim::kMaxJsonDepth, line));
    }
    tinygltf::TinyGLTF loader;
    gltf::ImageLoadContext images;
    loader.SetImageLoader(gltf::image_loader, &images);
    loader.SetFsCallbacks(gltf::file_callbacks());
    Loaded loaded;
    std::string err;
    const std::string dir = base_dir(path.string());
    const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
    const auto length = static_cast<unsigned int>(bytes.size());
    const bool ok = binary ? loader.LoadBinaryFromMemory(&loaded.model, &err, &loaded.warnings,
                                                         data, length, dir)
                           : loader.LoadASCIIFromString(&loaded.model, &err, &loaded.warnings,
                                                        bytes.data(), length, dir);
    // tinygltf reports some problems in `err` and still returns true; both are errors here.
    if (!ok || !err.empty()) {
        throw AssetError("invalid glTF: " +
                         (err.empty() ? std::string("unknown error") : one_line(err)));
    }
    const tinygltf::Asset& asset = loaded.model.asset;
    if (asset.version.rfind("2.", 0) != 0) {
        throw AssetError(
            fmt::format("glTF version \"{}\" is not supported (expected 2.x)", asset.version));
    }
    if (!asset.minVersion.empty() && asset.minVersion != "2.0") {
        throw AssetError(
            fmt::format("the file requires glTF {} (supported: 2.0)", asset.minVersion));
    }
    return loaded;
}

std::string unsupported_extension(std::string_view name) {
    if (name == kDraco) {
        return fmt::format("Draco-compressed meshes are not supported (extension {})", name);
    }
    if (name == kMeshopt) {
        return fmt::format("meshopt-compressed buffers are not supported (extension {})", name);
    }
    return fmt::format("required extension {} is not supported", name);
}

// Rejects required extensions this importer does not implement and compressed geometry
// (which cannot be ignored even when only "used"); returns a warning listing the other
// used-but-unsupported extensions, or an empty string.
std::string check_extensions(const tinygltf::Model& model) {
    for (const std::string& name : model.extensionsRequired) {
        if (name != kQuantization && name != kEmissiveStrength) {
            throw AssetError(unsupported_extension(name));
        }
    }
    for (std::size_t m = 0; m < model.meshes.size(); ++m) {
        const tinygltf::Mesh& mesh = model.meshes[m];
        for (std::size_t p = 0; p < mesh.primitives.size(); ++p) {
            if (mesh.primitives[p].extensions.count(std::string(kDraco)) != 0) {
                throw AssetError(fmt::format("{} primitive {}: {}",
                                             describe("mesh", static_cast<int>(m), mesh.name), p,
                                             unsupported_extension(kDraco)));
            }
        }
    }
    for (std::size_t v = 0; v < model.bufferViews.size(); ++v) {
        if (model.bufferViews[v].extensions.count(std::string(kMeshopt)) != 0) {
            throw AssetError(fmt::format("bufferView {}: {}", v, unsupported_extension(kMeshopt)));
        }
    }
    std::vector<std::string> ignored;
    for (const std::string& name : model.extensionsUsed) {
        if (name != kQuantization && name != kEmissiveStrength && name != kDraco &&
            name != kMeshopt) {
            ignored.push_back(name);
        }
    }
    if (ignored.empty()) return {};
    return fmt::format("{} {} {} not supported and ignored",
                       ignored.size() == 1 ? "extension" : "extensions", join(ignored),
                       ignored.size() == 1 ? "is" : "are");
}

void check_mode(int mode, const std::string& where) {
    static constexpr std::array<const char*, 4> kNonTriangle = {"POINTS", "LINES", "LINE_LOOP",
                                                                "LINE_STRIP"};
    if (mode >= 0 && mode < 4) {
        throw AssetError(fmt::format(
            "{}: mode {} is not supported; only TRIANGLES, TRIANGLE_STRIP and TRIANGLE_FAN are",
            where, kNonTriangle[static_cast<std::size_t>(mode)]));
    }
    if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
        mode != TINYGLTF_MODE_TRIANGLE_FAN) {
        throw AssetError(fmt::format("{}: unknown mode {}", where, mode));
    }
}

// Triangles from the primitive's vertex sequence, glTF 2.0 "Meshes": strip triangle i is
// (v_i, v_{i+1+i%2}, v_{i+2-i%2}), fan triangle i is (v_{i+1}, v_{i+2}, v_0).
std::vector<std::array<std::uint32_t, 3>> assemble(const std::vector<std::uint32_t>& v, int mode,
                                                   bool indexed, const std::string& where) {
    std::vector<std::array<std::uint32_t, 3>> triangles;
    if (mode == TINYGLTF_MODE_TRIANGLES) {
        if (v.size() % 3 != 0) {
            throw AssetError(
                fmt::format("{}: {} {} do not form whole triangles (not a multiple of 3)", where,
                            v.size(), indexed ? "indices" : "vertices"));
        }
        for (std::size_t i = 0; i < v.size(); i += 3)
            triangles.push_back({v[i], v[i + 1], v[i + 2]});
    } else if (v.size() >= 3) {
        for (std::size_t i = 0; i + 2 < v.size(); ++i) {
            if (mode == TINYGLTF_MODE_TRIANGLE_FAN) {
                triangles.push_back({v[i + 1], v[i + 2], v[0]});
            } else {
                triangles.push_back({v[i], v[i + 1 + i % 2], v[i + 2 - i % 2]});
            }
        }
    }
    return triangles;
}

// The exact sRGB EOTF (IEC 61966-2-1) for an encoded value in [0, 1].
double srgb_to_linear(double c) {
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

sim::Wrap to_wrap(int mode, const std::string& where) {
    switch (mode) {
        case TINYGLTF_TEXTURE_WRAP_REPEAT:
            return sim::Wrap::kRepeat;
        case TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE:
            return sim::Wrap::kClampToEdge;
        case TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT:
            return sim::Wrap::kMirroredRepeat;
        default:
            throw AssetError(fmt::format("{}: unknown wrap mode {}", where, mode));
    }
}

void check_unit_interval(double value, const std::string& where, const char* field) {
    if (!(value >= 0.0 && value <= 1.0)) {
        throw AssetError(fmt::format("{}: {} must be in [0, 1], got {}", where, field, value));
    }
}

std::uint32_t to_u32(std::size_t n) {
    DS_CHECK(n <= std::numeric_limits<std::uint32_t>::max(), "index {}", n);
    return static_cast<std::uint32_t>(n);
}

// Builds the new part of the scene from one model; nothing touches the caller's scene
// until commit(), so a failed import leaves it unchanged.
class Importer {
  public:
    Importer(const tinygltf::Model& model, std::string prefix, const GltfOptions& options,
             const sim::SceneDesc& scene)
        : m_model(model),
          m_options(options),
          m_prefix(std::move(prefix)),
          m_material_base(scene.materials.size()),
          m_texture_base(scene.textures.size()),
          m_prototype_base(scene.prototypes.size()),
          m_instance_base(scene.instances.size()) {}

    void run() {
        m_animation = gltf::read_animation(m_model, m_options.animation, m_notes);
        for (std::size_t i = 0; i < m_model.materials.size(); ++i) {
            m_added.materials.push_back(convert_material(static_cast<int>(i)));
        }
        add_nodes();
    }

    std::vector<std::string> warnings() const {
        std::vector<std::string> out = m_notes;
        if (m_morphed_primitives > 0) {
            out.push_back(fmt::format(
                "morph targets are not supported; using the base geometry ({} with targets)",
                count_of(m_morphed_primitives, "primitive", "primitives")));
        }
        if (!m_model.cameras.empty()) {
            out.push_back(count_of(m_model.cameras.size(), "camera", "cameras") + " ignored");
        }
        if (!m_ignored_attributes.empty()) {
            out.push_back(fmt::format("vertex attributes {} ignored",
                                      join(std::vector<std::string>(m_ignored_attributes.begin(),
                                                                    m_ignored_attributes.end()))));
        }
        if (m_added.instances.empty()) out.push_back("the scene contains no meshes");
        return out;
    }

    void commit(sim::SceneDesc& scene, GltfImport& result) {
        auto append = [](auto& to, auto& from) {
            to.insert(to.end(), std::make_move_iterator(from.begin()),
                      std::make_move_iterator(from.end()));
        };
        append(scene.materials, m_added.materials);
        append(scene.textures, m_added.textures);
        append(scene.prototypes, m_added.prototypes);
        for (std::size_t i = 0; i < m_added.instances.size(); ++i) {
            result.instances.push_back(to_u32(m_instance_base + i));
        }
        append(scene.instances, m_added.instances);
    }

  private:
    std::vector<int> scene_roots() const {
        const auto& scenes = m_model.scenes;
        if (m_model.defaultScene >= 0) {
            if (static_cast<std::size_t>(m_model.defaultScene) >= scenes.size()) {
                throw AssetError(fmt::format("scene {} does not exist ({} scenes)",
                                             m_model.defaultScene, scenes.size()));
            }
            return scenes[static_cast<std::size_t>(m_model.defaultScene)].nodes;
        }
        if (!scenes.empty()) return scenes.front().nodes;
        // No scene at all: every node that is nobody's child is a root.
        std::vector<bool> is_child(m_model.nodes.size(), false);
        for (std::size_t n = 0; n < m_model.nodes.size(); ++n) {
            for (int child : m_model.nodes[n].children) {
                check_node_index(child);
                is_child[static_cast<std::size_t>(child)] = true;
            }
        }
        std::vector<int> roots;
        for (std::size_t n = 0; n < is_child.size(); ++n) {
            if (!is_child[n]) roots.push_back(static_cast<int>(n));
        }
        return roots;
    }

    void check_node_index(int node) const {
        if (node < 0 || static_cast<std::size_t>(node) >= m_model.nodes.size()) {
            throw AssetError(
                fmt::format("node {} does not exist ({} nodes)", node, m_model.nodes.size()));
        }
    }

    // Depth-first, children in file order, with an explicit stack (no recursion depth
    // limit on deep hierarchies); every node may be reached once (glTF: disjoint trees).
    void add_nodes() {
        const std::vector<int> roots = scene_roots();
        std::vector<int> stack(roots.rbegin(), roots.rend());
        std::vector<bool> visited(m_model.nodes.size(), false);
        while (!stack.empty()) {
            const int node_index = stack.back();
            stack.pop_back();
            check_node_index(node_index);
            const auto index = static_cast<std::size_t>(node_index);
            if (visited[index]) {
                throw AssetError(fmt::format(
                    "node {} is reached twice; glTF nodes must form disjoint trees", index));
            }
            visited[index] = true;
            const tinygltf::Node& node = m_model.nodes[index];
            if (node.mesh >= 0) add_instance(node_index);
            for (auto it = node.children.rbegin(); it != node.children.rend(); ++it) {
                stack.push_back(*it);
            }
        }
    }

    // The node's instance. A skinned mesh is placed in the asset frame (its node's own
    // transform is ignored, as the spec says) and deforms; an animated node follows its
    // animation; either way on top of the asset's own placement or trajectory.
    void add_instance(int node_index) {
        const tinygltf::Node& node = m_model.nodes[static_cast<std::size_t>(node_index)];
        sim::Instance instance;
        instance.name =
            m_prefix + "/" + (node.name.empty() ? fmt::format("node{}", node_index) : node.name);
        const auto& asset_trajectory = m_options.trajectory;
        if (node.skin >= 0 || !m_animation->animates(node_index)) {
            const sim::Affine3d asset_from_node =
                node.skin >= 0 ? sim::Affine3d::Identity()
                               : m_animation->root_from_node(node_index, 0.0);
            instance.prototype = node.skin >= 0
                                     ? prototype_for_skinned_mesh(node.mesh, node.skin, node_index)
                                     : prototype_for_mesh(node.mesh, node_index);
            if (asset_trajectory) {
                instance.trajectory = asset_trajectory;
                instance.parent_from_object = asset_from_node;
                instance.world_from_object = instance.world_from_object_at(0.0);
            } else {
                instance.world_from_object = m_options.world_from_asset * asset_from_node;
            }
        } else {
            instance.prototype = prototype_for_mesh(node.mesh, node_index);
            instance.trajectory = std::make_shared<const sim::Trajectory>(
                m_animation, node_index, asset_trajectory, m_options.world_from_asset);
            instance.world_from_object = instance.world_from_object_at(0.0);
        }
        m_added.instances.push_back(std::move(instance));
    }

    // The prototype of `mesh_index` deformed by skin `skin_index`, posed at scene time 0.
    std::uint32_t prototype_for_skinned_mesh(int mesh_index, int skin_index, int node_index) {
        if (const auto it = m_skinned.find({mesh_index, skin_index}); it != m_skinned.end()) {
            return it->second;
        }
        sim::Prototype prototype = build_prototype(mesh_index, node_index);
        auto skin = std::make_shared<sim::Skin>(gltf::read_skin(m_model, skin_index, m_animation));
        const tinygltf::Mesh& mesh = m_model.meshes[static_cast<std::size_t>(mesh_index)];
        for (std::size_t p = 0; p < mesh.primitives.size(); ++p) {
            skin->meshes.push_back(gltf::read_skinned_mesh(
                m_model, mesh.primitives[p], std::get<sim::TriangleMesh>(prototype.geometries[p]),
                skin->joints.size(),
                fmt::format("{} primitive {}", describe("mesh", mesh_index, mesh.name), p)));
        }
        prototype.name += fmt::format("/skin{}", skin_index);
        prototype.skin = skin;
        prototype = skin->posed(prototype, 0.0);
        const std::uint32_t index = to_u32(m_prototype_base + m_added.prototypes.size());
        m_added.prototypes.push_back(std::move(prototype));
        m_skinned.emplace(std::make_pair(mesh_index, skin_index), index);
        return index;
    }

    std::uint32_t prototype_for_mesh(int mesh_index, int node_index) {
        if (static_cast<std::size_t>(mesh_index) >= m_model.meshes.size()) {
            throw AssetError(fmt::format("node {}: mesh {} does not exist ({} meshes)", node_index,
                                         mesh_index, m_model.meshes.size()));
        }
        if (const auto it = m_prototypes.find(mesh_index); it != m_prototypes.end()) {
            return it->second;
        }
        sim::Prototype prototype = build_prototype(mesh_index, node_index);
        const std::uint32_t index = to_u32(m_prototype_base + m_added.prototypes.size());
        m_added.prototypes.push_back(std::move(prototype));
        m_prototypes.emplace(mesh_index, index);
        return index;
    }

    sim::Prototype build_prototype(int mesh_index, int node_index) {
        if (static_cast<std::size_t>(mesh_index) >= m_model.meshes.size()) {
            throw AssetError(fmt::format("node {}: mesh {} does not exist ({} meshes)", node_index,
                                         mesh_index, m_model.meshes.size()));
        }
        const tinygltf::Mesh& mesh = m_model.meshes[static_cast<std::size_t>(mesh_index)];
        if (mesh.primitives.empty()) {
            throw AssetError(
                fmt::format("{}: has no primitives", describe("mesh", mesh_index, mesh.name)));
        }
        sim::Prototype prototype;
        prototype.name =
            m_prefix + "/" + (mesh.name.empty() ? fmt::format("mesh{}", mesh_index) : mesh.name);
        for (std::size_t p = 0; p < mesh.primitives.size(); ++p) {
            prototype.geometries.emplace_back(convert_primitive(mesh_index, p));
        }
        return prototype;
    }

    sim::TriangleMesh convert_primitive(int mesh_index, std::size_t primitive_index) {
        const tinygltf::Mesh& mesh = m_model.meshes[static_cast<std::size_t>(mesh_index)];
        const tinygltf::Primitive& primitive = mesh.primitives[primitive_index];
        const std::string where = fmt::format(
            "{} primitive {}", describe("mesh", mesh_index, mesh.name), primitive_index);
        check_mode(primitive.mode, where);
        const auto position = primitive.attributes.find("POSITION");
        if (position == primitive.attributes.end()) {
            throw AssetError(fmt::format("{}: has no POSITION attribute", where));
        }
        sim::TriangleMesh out;
        const AccessorValues positions = gltf::read_accessor(
            m_model, position->second, {TINYGLTF_TYPE_VEC3}, "POSITION of " + where);
        out.positions = to_vectors<sim::Vec3f>(positions);
        for (const auto& [name, accessor] : primitive.attributes) {
            read_attribute(name, accessor, positions.count, where, out);
        }
        if (!primitive.targets.empty()) ++m_morphed_primitives;
        std::vector<std::uint32_t> sequence;
        if (primitive.indices >= 0) {
            sequence = gltf::read_indices(m_model, primitive.indices, "indices of " + where);
            for (std::size_t i = 0; i < sequence.size(); ++i) {
                if (sequence[i] >= positions.count) {
                    throw AssetError(fmt::format(
                        "{}: index {} (entry {}) is out of range; the primitive has {} vertices",
                        where, sequence[i], i, positions.count));
                }
            }
        } else {
            sequence.resize(positions.count);
            std::iota(sequence.begin(), sequence.end(), 0u);
        }
        out.triangles = assemble(sequence, primitive.mode, primitive.indices >= 0, where);
        out.material = material_for(primitive.material, where);
        return out;
    }

    void read_attribute(const std::string& name, int accessor, std::size_t vertex_count,
                        const std::string& where, sim::TriangleMesh& out) {
        auto read = [&](std::vector<int> types) {
            AccessorValues values =
                gltf::read_accessor(m_model, accessor, types, name + " of " + where);
            if (values.count != vertex_count) {
                throw AssetError(fmt::format("{}: {} has {} elements but POSITION has {}", where,
                                             name, values.count, vertex_count));
            }
            return values;
        };
        if (name == "POSITION") return;
        if (name == "NORMAL") {
            out.normals = to_vectors<sim::Vec3f>(read({TINYGLTF_TYPE_VEC3}));
            for (sim::Vec3f& n : out.normals) {
                if (n.norm() > 0.0f) n.normalize();
            }
        } else if (name == "TANGENT") {
            out.tangents = to_vectors<sim::Vec4f>(read({TINYGLTF_TYPE_VEC4}));
            for (sim::Vec4f& t : out.tangents) {
                if (t.head<3>().norm() > 0.0f) t.head<3>().normalize();
            }
        } else if (name == "TEXCOORD_0" || name == "TEXCOORD_1") {
            out.texcoords[name == "TEXCOORD_0" ? 0 : 1] =
                to_vectors<sim::Vec2f>(read({TINYGLTF_TYPE_VEC2}));
        } else if (name == "COLOR_0") {
            // glTF vertex colours are linear; RGB colours are opaque.
            const AccessorValues colors = read({TINYGLTF_TYPE_VEC3, TINYGLTF_TYPE_VEC4});
            out.colors.resize(colors.count);
            for (std::size_t i = 0; i < colors.count; ++i) {
                out.colors[i] = sim::Vec4f(
                    static_cast<float>(colors.at(i, 0)), static_cast<float>(colors.at(i, 1)),
                    static_cast<float>(colors.at(i, 2)),
                    colors.components == 4 ? static_cast<float>(colors.at(i, 3)) : 1.0f);
            }
        } else if (name.rfind("JOINTS_", 0) != 0 && name.rfind("WEIGHTS_", 0) != 0) {
            m_ignored_attributes.insert(name);  // skinning data is covered by its own warning
        }
    }

    template <typename Vector>
    static std::vector<Vector> to_vectors(const AccessorValues& values) {
        std::vector<Vector> out(values.count);
        for (std::size_t i = 0; i < values.count; ++i) {
            for (int c = 0; c < Vector::RowsAtCompileTime; ++c) {
                out[i][c] = static_cast<float>(values.at(i, c));
            }
        }
        return out;
    }

    std::uint32_t material_for(int material, const std::string& where) {
        if (material < 0) return default_material();
        if (static_cast<std::size_t>(material) >= m_model.materials.size()) {
            throw AssetError(fmt::format("{}: material {} does not exist ({} materials)", where,
                                         material, m_model.materials.size()));
        }
        return to_u32(m_material_base + static_cast<std::size_t>(material));
    }

    // glTF 2.0 "Default Material": white, metallic 1, roughness 1.
    std::uint32_t default_material() {
        if (!m_default_material) {
            sim::Material material;
            material.name = m_prefix + "/default";
            material.base_color = sim::Vec4d(1.0, 1.0, 1.0, 1.0);
            material.metallic = 1.0;
            material.roughness = 1.0;
            m_default_material = to_u32(m_material_base + m_added.materials.size());
            m_added.materials.push_back(std::move(material));
        }
        return *m_default_material;
    }

    sim::Material convert_material(int index) {
        const tinygltf::Material& material = m_model.materials[static_cast<std::size_t>(index)];
        const tinygltf::PbrMetallicRoughness& pbr = material.pbrMetallicRoughness;
        const std::string where = describe("material", index, material.name);
        sim::Material out;
        out.name = m_prefix + "/" +
                   (material.name.empty() ? fmt::format("material{}", index) : material.name);
        // tinygltf rejects other lengths while parsing.
        DS_CHECK(pbr.baseColorFactor.size() == 4 && material.emissiveFactor.size() == 3);
        for (int c = 0; c < 4; ++c) {
            check_unit_interval(pbr.baseColorFactor[c], where, "baseColorFactor");
            out.base_color[c] = pbr.baseColorFactor[c];
        }
        for (int c = 0; c < 3; ++c) {
            check_unit_interval(material.emissiveFactor[c], where, "emissiveFactor");
            out.emissive[c] = material.emissiveFactor[c];
        }
        check_unit_interval(pbr.metallicFactor, where, "metallicFactor");
        check_unit_interval(pbr.roughnessFactor, where, "roughnessFactor");
        out.metallic = pbr.metallicFactor;
        out.roughness = pbr.roughnessFactor;
        out.normal_scale = material.normalTexture.scale;
        // Colour textures are sRGB-encoded, data textures linear (glTF 2.0 "Materials").
        out.base_color_texture =
            texture_ref(pbr.baseColorTexture.index, pbr.baseColorTexture.texCoord,
                        ColorSpace::kSrgb, where + " baseColorTexture");
        out.metallic_roughness_texture =
            texture_ref(pbr.metallicRoughnessTexture.index, pbr.metallicRoughnessTexture.texCoord,
                        ColorSpace::kLinear, where + " metallicRoughnessTexture");
        out.normal_texture =
            texture_ref(material.normalTexture.index, material.normalTexture.texCoord,
                        ColorSpace::kLinear, where + " normalTexture");
        out.emissive_texture =
            texture_ref(material.emissiveTexture.index, material.emissiveTexture.texCoord,
                        ColorSpace::kSrgb, where + " emissiveTexture");
        // Emitted radiance = emissiveFactor x texture x emissiveStrength, read as
        // W/(m^2 sr) per band (glTF has no absolute scale; assets may rescale it with
        // "emission_scale" in the scene file).
        if (const auto it = material.extensions.find(std::string(kEmissiveStrength));
            it != material.extensions.end() && it->second.Has("emissiveStrength")) {
            const tinygltf::Value& strength = it->second.Get("emissiveStrength");
            if (!strength.IsNumber() || !(strength.GetNumberAsDouble() >= 0.0)) {
                throw AssetError(where + ": " + std::string(kEmissiveStrength) +
                                 " emissiveStrength must be a number >= 0");
            }
            out.emissive_strength = strength.GetNumberAsDouble();
        }
        return out;
    }

    sim::TextureRef texture_ref(int texture, int texcoord, ColorSpace space,
                                const std::string& where) {
        sim::TextureRef ref;
        if (texture < 0) return ref;  // tinygltf's "no texture"
        if (static_cast<std::size_t>(texture) >= m_model.textures.size()) {
            throw AssetError(fmt::format("{}: texture {} does not exist ({} textures)", where,
                                         texture, m_model.textures.size()));
        }
        if (texcoord != 0 && texcoord != 1) {
            throw AssetError(
                fmt::format("{}: texCoord {} is not supported (only TEXCOORD_0 and TEXCOORD_1)",
                            where, texcoord));
        }
        const tinygltf::Texture& gltf_texture = m_model.textures[static_cast<std::size_t>(texture)];
        if (gltf_texture.source < 0 ||
            static_cast<std::size_t>(gltf_texture.source) >= m_model.images.size()) {
            throw AssetError(
                fmt::format("{}: texture {} has no usable source image (source {}, {} images)",
                            where, texture, gltf_texture.source, m_model.images.size()));
        }
        ref.texcoord = texcoord;
        if (gltf_texture.sampler >= 0) {
            if (static_cast<std::size_t>(gltf_texture.sampler) >= m_model.samplers.size()) {
                throw AssetError(fmt::format("{}: sampler {} does not exist ({} samplers)", where,
                                             gltf_texture.sampler, m_model.samplers.size()));
            }
            const tinygltf::Sampler& sampler =
                m_model.samplers[static_cast<std::size_t>(gltf_texture.sampler)];
            const std::string sampler_where = fmt::format("sampler {}", gltf_texture.sampler);
            ref.wrap_s = to_wrap(sampler.wrapS, sampler_where + " wrapS");
            ref.wrap_t = to_wrap(sampler.wrapT, sampler_where + " wrapT");
        }
        ref.texture = texture_for_image(gltf_texture.source, space);
        return ref;
    }

    int texture_for_image(int image, ColorSpace space) {
        const auto key = std::make_pair(image, space);
        if (const auto it = m_textures.find(key); it != m_textures.end()) return it->second;
        const int index = static_cast<int>(m_texture_base + m_added.textures.size());
        m_added.textures.push_back(decode_image(image, space));
        m_textures.emplace(key, index);
        return index;
    }

    // tinygltf (stb_image) has decoded PNG/JPEG into 8- or 16-bit channels, rows top
    // first; texel (0, 0) is glTF's uv (0, 0), as sim::Texture expects.
    sim::Texture decode_image(int index, ColorSpace space) const {
        const tinygltf::Image& image = m_model.images[static_cast<std::size_t>(index)];
        const std::string label = !image.uri.empty()    ? image.uri
                                  : !image.name.empty() ? image.name
                                                        : fmt::format("image{}", index);
        const std::string where = fmt::format("image {} \"{}\"", index, label);
        if (image.image.empty() || image.width <= 0 || image.height <= 0) {
            throw AssetError(fmt::format(
                "{} could not be loaded (missing file or not a decodable PNG/JPEG)", where));
        }
        // stb_image, through tinygltf, only produces 1 to 4 channels of 8 or 16 bits.
        DS_CHECK(
            (image.bits == 8 || image.bits == 16) && image.component >= 1 && image.component <= 4,
            "{}: {} channels of {} bits", where, image.component, image.bits);
        const auto texel_count =
            static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height);
        const auto channels = static_cast<std::size_t>(image.component);
        const auto bytes = static_cast<std::size_t>(image.bits / 8);
        DS_CHECK(image.image.size() == texel_count * channels * bytes, "{}: {} bytes for {}x{}x{}",
                 where, image.image.size(), image.width, image.height, image.component);
        // One table lookup per channel: code -> linear value, exact EOTF for colour.
        const std::size_t codes = image.bits == 8 ? 256 : 65536;
        std::vector<float> linear(codes), color(codes);
        for (std::size_t code = 0; code < codes; ++code) {
            const double v = static_cast<double>(code) / static_cast<double>(codes - 1);
            linear[code] = static_cast<float>(v);
            color[code] = static_cast<float>(space == ColorSpace::kSrgb ? srgb_to_linear(v) : v);
        }
        sim::Texture texture;
        texture.name =
            m_prefix + "/" + label + (space == ColorSpace::kSrgb ? " (sRGB)" : " (linear)");
        texture.width = image.width;
        texture.height = image.height;
        texture.texels.resize(texel_count);
        const unsigned char* data = image.image.data();
        auto code_at = [&](std::size_t t, std::size_t c) -> std::size_t {
            const unsigned char* p = data + (t * channels + c) * bytes;
            if (bytes == 1) return *p;
            std::uint16_t v;
            std::memcpy(&v, p, sizeof v);  // stb_image returns native-endian 16-bit values
            return v;
        };
        for (std::size_t t = 0; t < texel_count; ++t) {
            // Grey is replicated to RGB; a missing alpha channel is opaque.
            const bool grey = channels <= 2;
            const float r = color[code_at(t, 0)];
            const float g = grey ? r : color[code_at(t, 1)];
            const float b = grey ? r : color[code_at(t, 2)];
            const bool has_alpha = channels == 2 || channels == 4;
            const float a = has_alpha ? linear[code_at(t, channels - 1)] : 1.0f;
            texture.texels[t] = sim::Vec4f(r, g, b, a);
        }
        return texture;
    }

    const tinygltf::Model& m_model;
    const GltfOptions& m_options;
    std::string m_prefix;
    std::size_t m_material_base;
    std::size_t m_texture_base;
    std::size_t m_prototype_base;
    std::size_t m_instance_base;
    sim::SceneDesc m_added;
    std::shared_ptr<const sim::NodeAnimation> m_animation;   // every node, with the clip
    std::vector<std::string> m_notes;                        // warnings of the animation
    std::map<int, std::uint32_t> m_prototypes;               // glTF mesh -> prototype
    std::map<std::pair<int, int>, std::uint32_t> m_skinned;  // (mesh, skin) -> prototype
    std::map<std::pair<int, ColorSpace>, int> m_textures;    // (glTF image, space) -> texture
    std::optional<std::uint32_t> m_default_material;
    std::size_t m_morphed_primitives = 0;
    std::set<std::string> m_ignored_attributes;
};

}  // namespace

GltfImport import_gltf(const std::filesystem::path& path, const GltfOptions& options,
                       const std::string& name_prefix, sim::SceneDesc& scene) {
    const Loaded loaded = load_model(path);
    const std::string file = path.filename().string();
    GltfImport result;
    if (const std::string tinygltf_warnings = one_line(loaded.warnings);
        !tinygltf_warnings.empty()) {
        result.warnings.push_back(file + ": " + tinygltf_warnings);
    }
    if (const std::string ignored = check_extensions(loaded.model); !ignored.empty()) {
        result.warnings.push_back(file + ": " + ignored);
    }
    Importer importer(loaded.model, name_prefix, options, scene);
    importer.run();
    for (const std::string& warning : importer.warnings())
        result.warnings.push_back(file + ": " + warning);
    importer.commit(scene, result);
    return result;
}

}  // namespace depthsim::scenes
