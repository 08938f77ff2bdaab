#include "scenes/gltf_import.h"

#include "scenes/asset_error.h"
#include "scenes/gltf_limits.h"
#include "sim/scene_desc.h"
#include "tests/support/gltf_reference.h"
#include "tests/support/gltf_tiny_file.h"
#include "tests/support/test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <tiny_gltf.h>  // only to decode the sample PNGs, independently of the importer

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <functional>
#include <string>
#include <variant>
#include <vector>

namespace depthsim::scenes {
namespace {

namespace fs = std::filesystem;
using depthsim::testing::Aabb;
using depthsim::testing::base64;
using depthsim::testing::bytes_of;
using depthsim::testing::data_path;
using depthsim::testing::ScratchDir;
using depthsim::testing::TinyFile;
using json = nlohmann::json;
using sim::Vec3d;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

constexpr int kByte = 5120;
constexpr int kUnsignedByte = 5121;
constexpr int kShort = 5122;
constexpr int kUnsignedShort = 5123;
constexpr int kUnsignedInt = 5125;
constexpr int kFloat = 5126;

const char* const kModels[] = {
    "gltf/Box/glTF/Box.gltf",         "gltf/Box/glTF-Embedded/Box.gltf",
    "gltf/Box/glTF-Binary/Box.glb",   "gltf/BoxVertexColors/glTF-Binary/BoxVertexColors.glb",
    "gltf/Avocado/glTF/Avocado.gltf", "gltf/Fox/glTF/Fox.gltf",
};

// One triangle (0,0,0), (1,0,0), (0,1,0) with UNSIGNED_SHORT indices, in mesh "tri" on node "tri".
TinyFile triangle_file() {
    TinyFile file;
    const int positions =
        file.add_accessor(file.add_view(bytes_of<float>({0, 0, 0, 1, 0, 0, 0, 1, 0})), kFloat, 3,
                          "VEC3", {{"min", {0, 0, 0}}, {"max", {1, 1, 0}}});
    const int indices = file.add_accessor(file.add_view(bytes_of<std::uint16_t>({0, 1, 2})),
                                          kUnsignedShort, 3, "SCALAR");
    json primitive;
    primitive["attributes"]["POSITION"] = positions;
    primitive["indices"] = indices;
    json mesh = {{"name", "tri"}};
    mesh["primitives"].push_back(primitive);
    file.doc["meshes"].push_back(mesh);
    file.doc["nodes"].push_back({{"mesh", 0}, {"name", "tri"}});
    file.doc["scenes"].push_back({{"nodes", json::array({0})}});
    file.doc["scene"] = 0;
    return file;
}

// A minimal PNG writer (stored, uncompressed deflate blocks) so tests know every raw sample.
// `samples` holds width * height * channels values; 16-bit samples are written big-endian.
std::string png(int width, int height, int color_type, int bit_depth,
                const std::vector<std::uint16_t>& samples) {
    const auto crc32 = [](const std::string& data) {
        std::uint32_t crc = 0xffffffffu;
        for (unsigned char c : data) {
            crc ^= c;
            for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
        }
        return crc ^ 0xffffffffu;
    };
    const auto be32 = [](std::uint32_t v) {
        return std::string{static_cast<char>(v >> 24), static_cast<char>(v >> 16),
                           static_cast<char>(v >> 8), static_cast<char>(v)};
    };
    const auto chunk = [&](const std::string& type, const std::string& data) {
        return be32(static_cast<std::uint32_t>(data.size())) + type + data +
               be32(crc32(type + data));
    };
    const int channels = color_type == 0 ? 1 : color_type == 4 ? 2 : color_type == 2 ? 3 : 4;
    std::string raw;
    for (int y = 0; y < height; ++y) {
        raw += '\0';  // filter type None
        for (int i = 0; i < width * channels; ++i) {
            const std::uint16_t s = samples[static_cast<std::size_t>(y * width * channels + i)];
            if (bit_depth == 16) raw += static_cast<char>(s >> 8);
            raw += static_cast<char>(s & 0xff);
        }
    }
    std::uint32_t a = 1, b = 0;  // Adler-32 of the uncompressed data (RFC 1950)
    for (unsigned char c : raw) {
        a = (a + c) % 65521;
        b = (b + a) % 65521;
    }
    EXPECT_LT(raw.size(), 65536u) << "one stored deflate block only";
    const auto len = static_cast<std::uint16_t>(raw.size());
    std::string zlib = {'\x78',
                        '\x01',
                        '\x01',
                        static_cast<char>(len & 0xff),
                        static_cast<char>(len >> 8),
                        static_cast<char>(~len & 0xff),
                        static_cast<char>((~len >> 8) & 0xff)};
    zlib += raw + be32(b << 16 | a);
    const std::string ihdr =
        be32(static_cast<std::uint32_t>(width)) + be32(static_cast<std::uint32_t>(height)) +
        std::string{static_cast<char>(bit_depth), static_cast<char>(color_type), '\0', '\0', '\0'};
    return std::string("\x89PNG\r\n\x1a\n", 8) + chunk("IHDR", ihdr) + chunk("IDAT", zlib) +
           chunk("IEND", "");
}

double srgb_to_linear(double c) {
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

const sim::TriangleMesh& mesh_of(const sim::SceneDesc& scene, std::uint32_t instance,
                                 std::size_t geometry = 0) {
    const sim::Prototype& prototype = scene.prototypes.at(scene.instances.at(instance).prototype);
    return std::get<sim::TriangleMesh>(prototype.geometries.at(geometry));
}

Aabb loaded_aabb(const sim::SceneDesc& scene, const GltfImport& result) {
    Aabb box;
    for (std::uint32_t i : result.instances) {
        const sim::Instance& instance = scene.instances[i];
        for (const sim::Geometry& geometry : scene.prototypes[instance.prototype].geometries) {
            for (const sim::Vec3f& p : std::get<sim::TriangleMesh>(geometry).positions) {
                box.add(instance.world_from_object * p.cast<double>());
            }
        }
    }
    return box;
}

// The message of the AssetError that importing `path` throws, or what went wrong instead.
std::string import_error(const fs::path& path) {
    sim::SceneDesc scene;
    try {
        import_gltf(path, sim::Affine3d::Identity(), "asset", scene);
    } catch (const AssetError& e) {
        return e.what();
    } catch (const std::exception& e) {
        return std::string("wrong exception type: ") + e.what();
    }
    return "no exception";
}

GltfImport import_file(const fs::path& path, sim::SceneDesc& scene,
                       const std::string& prefix = "asset") {
    return import_gltf(path, sim::Affine3d::Identity(), prefix, scene);
}

class GltfImportModel : public ::testing::TestWithParam<const char*> {};

TEST_P(GltfImportModel, LoadsWithTheAccessorBoundsInWorldSpace) {
    const fs::path path = data_path(GetParam());
    // An asset placement with an axis-aligned rotation (90 deg about y), scale and offset.
    sim::Affine3d world_from_asset = sim::Affine3d::Identity();
    world_from_asset.translate(Vec3d(0.5, -2.0, 3.0));
    world_from_asset.rotate(Eigen::AngleAxisd(sim::kPi / 2, Vec3d::UnitY()));
    world_from_asset.scale(2.0);
    sim::SceneDesc scene;
    const GltfImport result = import_gltf(path, world_from_asset, "model", scene);
    ASSERT_FALSE(result.instances.empty());
    for (std::uint32_t i : result.instances) {
        const sim::TriangleMesh& mesh = mesh_of(scene, i);
        EXPECT_FALSE(mesh.triangles.empty());
        for (const auto& triangle : mesh.triangles) {
            for (std::uint32_t v : triangle) ASSERT_LT(v, mesh.positions.size());
        }
        EXPECT_LT(mesh.material, scene.materials.size());
    }

    const Aabb expected = testing::expected_world_box(path, world_from_asset);
    const Aabb loaded = loaded_aabb(scene, result);
    // The accessor min/max are the float vertex extremes written in decimal (checked against
    // the binary data, see tests/data/README.md), rounded to >= 5 significant digits, i.e. at
    // most ~1e-7 of the box size here; the transforms are applied in double on both sides
    // (rounding ~1e-16). So 1e-6 of the box size (metres, or the model's units) has margin
    // yet catches a misplaced vertex or a wrong transform.
    const double tolerance = 1e-6 * expected.size();
    // The 8-corner box always contains the true AABB ...
    EXPECT_TRUE((loaded.lo.array() >= expected.lo.array() - tolerance).all())
        << loaded.lo.transpose() << " vs " << expected.lo.transpose();
    EXPECT_TRUE((loaded.hi.array() <= expected.hi.array() + tolerance).all())
        << loaded.hi.transpose() << " vs " << expected.hi.transpose();
    // ... and equals it here because every node rotation in these models (and the asset
    // placement above) is axis-aligned, so the extreme corners are vertices.
    EXPECT_LT((loaded.lo - expected.lo).cwiseAbs().maxCoeff(), tolerance);
    EXPECT_LT((loaded.hi - expected.hi).cwiseAbs().maxCoeff(), tolerance);
}

INSTANTIATE_TEST_SUITE_P(SampleModels, GltfImportModel, ::testing::ValuesIn(kModels));

TEST(GltfImport, BoxFormsLoadIdentically) {
    std::vector<sim::SceneDesc> scenes(3);
    for (int i = 0; i < 3; ++i) {
        const GltfImport result = import_file(data_path(kModels[i]), scenes[i], "box");
        EXPECT_THAT(result.instances, ElementsAre(0u)) << kModels[i];
        EXPECT_TRUE(result.warnings.empty()) << kModels[i] << ": " << result.warnings.front();
    }
    const sim::TriangleMesh& reference = mesh_of(scenes[0], 0);
    EXPECT_EQ(reference.positions.size(), 24u);
    EXPECT_EQ(reference.triangles.size(), 12u);
    for (int i = 1; i < 3; ++i) {
        const sim::TriangleMesh& mesh = mesh_of(scenes[i], 0);
        // Same bytes in all three forms, so everything is compared exactly.
        EXPECT_EQ(mesh.positions, reference.positions) << kModels[i];
        EXPECT_EQ(mesh.normals, reference.normals) << kModels[i];
        EXPECT_EQ(mesh.triangles, reference.triangles) << kModels[i];
        EXPECT_EQ(scenes[i].instances[0].world_from_object.matrix(),
                  scenes[0].instances[0].world_from_object.matrix());
        ASSERT_EQ(scenes[i].materials.size(), 1u);
        const sim::Material& a = scenes[i].materials[0];
        const sim::Material& b = scenes[0].materials[0];
        EXPECT_EQ(a.name, "box/Red");
        EXPECT_EQ(a.base_color, b.base_color);
        EXPECT_EQ(a.metallic, b.metallic);
        EXPECT_EQ(a.roughness, b.roughness);
    }
    const sim::Material& red = scenes[0].materials[0];
    EXPECT_EQ(red.base_color, sim::Vec4d(0.800000011920929, 0.0, 0.0, 1.0));
    EXPECT_EQ(red.metallic, 0.0);
    EXPECT_EQ(red.roughness, 1.0);  // glTF default
}

TEST(GltfImport, BoxVertexColorsAreTheStoredLinearValues) {
    const fs::path path = data_path("gltf/BoxVertexColors/glTF-Binary/BoxVertexColors.glb");
    sim::SceneDesc scene;
    const GltfImport result = import_file(path, scene);
    ASSERT_EQ(result.instances.size(), 1u);
    const sim::TriangleMesh& mesh = mesh_of(scene, result.instances[0]);
    ASSERT_EQ(mesh.colors.size(), mesh.positions.size());

    // COLOR_0 read straight from the BIN chunk: FLOAT VEC4, tightly packed.
    const json doc = testing::read_gltf_json(path);
    const json& accessor =
        doc["accessors"][doc["meshes"][0]["primitives"][0]["attributes"]["COLOR_0"].get<int>()];
    ASSERT_EQ(accessor["type"], "VEC4");
    ASSERT_EQ(accessor["componentType"], kFloat);
    const json& view = doc["bufferViews"][accessor["bufferView"].get<int>()];
    const std::string bin = testing::read_glb_bin(path);
    const std::size_t offset =
        view.value("byteOffset", std::size_t{0}) + accessor.value("byteOffset", std::size_t{0});
    bool any_not_white = false;
    for (std::size_t i = 0; i < mesh.colors.size(); ++i) {
        sim::Vec4f stored;
        std::memcpy(stored.data(), bin.data() + offset + 16 * i, 16);
        EXPECT_EQ(mesh.colors[i], stored) << "vertex " << i;  // copied, never converted
        any_not_white |= stored != sim::Vec4f(1, 1, 1, 1);
    }
    EXPECT_TRUE(any_not_white) << "the model should have coloured vertices";
}

TEST(GltfImport, AvocadoTexturesAreDecodedInTheirColourSpaces) {
    const fs::path path = data_path("gltf/Avocado/glTF/Avocado.gltf");
    sim::SceneDesc scene;
    const GltfImport result = import_file(path, scene, "avocado");
    EXPECT_TRUE(result.warnings.empty());
    ASSERT_EQ(result.instances.size(), 1u);
    const sim::TriangleMesh& mesh = mesh_of(scene, 0);
    EXPECT_EQ(mesh.texcoords[0].size(), mesh.positions.size());
    EXPECT_TRUE(mesh.texcoords[1].empty());
    EXPECT_EQ(mesh.tangents.size(), mesh.positions.size());
    ASSERT_EQ(mesh.normals.size(), mesh.positions.size());
    for (const sim::Vec3f& n : mesh.normals) {
        EXPECT_NEAR(n.norm(), 1.0f, 1e-6f);  // normalized in float: a few ulp of 1
    }
    const sim::Material& material = scene.materials.at(mesh.material);
    EXPECT_EQ(material.name, "avocado/2256_Avocado_d");
    ASSERT_TRUE(material.base_color_texture.valid());
    ASSERT_TRUE(material.metallic_roughness_texture.valid());
    ASSERT_TRUE(material.normal_texture.valid());
    EXPECT_FALSE(material.emissive_texture.valid());
    EXPECT_EQ(scene.textures.size(), 3u);

    // The raw 8-bit samples, decoded by stb_image through tinygltf (RGBA expansion).
    tinygltf::TinyGLTF loader;
    tinygltf::Model raw;
    std::string err, warn;
    ASSERT_TRUE(loader.LoadASCIIFromFile(&raw, &err, &warn, path.string())) << err;
    const auto check = [&](const sim::TextureRef& ref, int image, bool srgb) {
        const sim::Texture& texture = scene.textures.at(static_cast<std::size_t>(ref.texture));
        const tinygltf::Image& source = raw.images.at(static_cast<std::size_t>(image));
        ASSERT_EQ(source.component, 4);
        ASSERT_EQ(source.bits, 8);
        ASSERT_EQ(texture.width, source.width);
        ASSERT_EQ(texture.height, source.height);
        double max_error = 0.0, max_encoding_effect = 0.0;
        for (std::size_t t = 0; t < texture.texels.size(); ++t) {
            for (int c = 0; c < 4; ++c) {
                const double encoded = source.image[4 * t + static_cast<std::size_t>(c)] / 255.0;
                const double expected = srgb && c < 3 ? srgb_to_linear(encoded) : encoded;
                max_error = std::max(max_error, std::abs(texture.texels[t][c] - expected));
                max_encoding_effect = std::max(max_encoding_effect, std::abs(expected - encoded));
            }
        }
        // Float storage of values in [0, 1]: 6e-8 rounding, so 1e-6 (unitless) is generous.
        EXPECT_LT(max_error, 1e-6) << texture.name;
        // The colour texture must be one where decoding matters (mid-tones differ by > 0.1).
        if (srgb) {
            EXPECT_GT(max_encoding_effect, 0.1) << texture.name;
        }
    };
    check(material.base_color_texture, 0, true);
    check(material.metallic_roughness_texture, 1, false);
    check(material.normal_texture, 2, false);
}

TEST(GltfImport, SharedMeshBecomesOnePrototypeAndTwoInstances) {
    TinyFile file = triangle_file();
    file.doc["nodes"] = json::array({{{"mesh", 0}, {"name", "left"}, {"translation", {1, 0, 0}}},
                                     {{"mesh", 0}, {"translation", {0, 2, 0}}}});
    file.doc["scenes"][0]["nodes"] = {0, 1};
    ScratchDir dir;
    // A scene that already holds something, so the added indices must be offset.
    sim::SceneDesc scene;
    scene.materials.emplace_back();
    scene.prototypes.emplace_back();
    scene.instances.emplace_back();
    const GltfImport result = import_file(file.write(dir), scene, "p");
    EXPECT_THAT(result.instances, ElementsAre(1u, 2u));
    ASSERT_EQ(scene.prototypes.size(), 2u);
    ASSERT_EQ(scene.instances.size(), 3u);
    EXPECT_EQ(scene.prototypes[1].name, "p/tri");
    EXPECT_EQ(scene.prototypes[1].geometries.size(), 1u);
    EXPECT_EQ(scene.instances[1].prototype, 1u);
    EXPECT_EQ(scene.instances[2].prototype, 1u);
    EXPECT_EQ(scene.instances[1].name, "p/left");
    EXPECT_EQ(scene.instances[2].name, "p/node1");
    EXPECT_EQ(scene.instances[1].world_from_object.translation(), Vec3d(1, 0, 0));
    EXPECT_EQ(scene.instances[2].world_from_object.translation(), Vec3d(0, 2, 0));
    // No material in the file: the glTF default material, appended once.
    ASSERT_EQ(scene.materials.size(), 2u);
    EXPECT_EQ(mesh_of(scene, 1).material, 1u);
    EXPECT_EQ(scene.materials[1].name, "p/default");
    EXPECT_EQ(scene.materials[1].base_color, sim::Vec4d(1, 1, 1, 1));
    EXPECT_EQ(scene.materials[1].metallic, 1.0);
    EXPECT_EQ(scene.materials[1].roughness, 1.0);
}

TEST(GltfImport, NodeTransformsComposeParentFirst) {
    TinyFile file = triangle_file();
    // Parent: column-major matrix translating by (1, 2, 3). Child: T * R * S with a 90 deg
    // rotation about z.
    const double h = std::sqrt(0.5);
    file.doc["nodes"] = json::array({{{"children", json::array({1})},
                                      {"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 1, 2, 3, 1}}},
                                     {{"mesh", 0},
                                      {"translation", {0, 0, 1}},
                                      {"rotation", {0, 0, h, h}},
                                      {"scale", {2, 2, 2}}}});
    ScratchDir dir;
    sim::SceneDesc scene;
    const sim::Affine3d world_from_asset(Eigen::Translation3d(10, 0, 0));
    import_gltf(file.write(dir), world_from_asset, "t", scene);
    ASSERT_EQ(scene.instances.size(), 1u);
    // (1,0,0) -scale-> (2,0,0) -rotate-> (0,2,0) -translate-> (0,2,1) -parent-> (1,4,4)
    // -asset-> (11,4,4). Error: rounding of sqrt(0.5) and the products, ~1e-15 m.
    const Vec3d p = scene.instances[0].world_from_object * Vec3d(1, 0, 0);
    EXPECT_LT((p - Vec3d(11, 4, 4)).norm(), 1e-12) << p.transpose();
}

TEST(GltfImport, SceneIndexSelectsTheNodes) {
    TinyFile file = triangle_file();
    file.doc["nodes"] = json::array({{{"mesh", 0}, {"name", "a"}}, {{"mesh", 0}, {"name", "b"}}});
    file.doc["scenes"] =
        json::array({{{"nodes", json::array({0})}}, {{"nodes", json::array({1})}}});
    ScratchDir dir;
    const auto names = [&](const TinyFile& f) {
        sim::SceneDesc scene;
        import_file(f.write(dir), scene, "s");
        std::vector<std::string> out;
        for (const sim::Instance& instance : scene.instances) out.push_back(instance.name);
        return out;
    };
    file.doc["scene"] = 1;
    EXPECT_THAT(names(file), ElementsAre("s/b"));
    file.doc.erase("scene");  // no scene index: scenes[0]
    EXPECT_THAT(names(file), ElementsAre("s/a"));
    file.doc.erase("scenes");  // no scenes: every root node
    EXPECT_THAT(names(file), ElementsAre("s/a", "s/b"));
}

TEST(GltfImport, SparseAccessorSubstitutesValues) {
    TinyFile file;
    // Base: 4 vertices; sparse: vertices 1 and 3 replaced.
    const int base = file.add_view(bytes_of<float>({0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0}));
    const int sparse_indices = file.add_view(bytes_of<std::uint8_t>({1, 3}));
    const int sparse_values = file.add_view(bytes_of<float>({5, 0, 0, 7, 7, 7}));
    json sparse = {{"count", 2},
                   {"indices", {{"bufferView", sparse_indices}, {"componentType", kUnsignedByte}}},
                   {"values", {{"bufferView", sparse_values}}}};
    const int positions = file.add_accessor(base, kFloat, 4, "VEC3", {{"sparse", sparse}});
    // No bufferView: all zeros, then vertex 2 replaced.
    const int uv_index = file.add_view(bytes_of<std::uint16_t>({2}));
    const int uv_value = file.add_view(bytes_of<float>({0.5f, 0.25f}));
    json uv_sparse = {{"count", 1},
                      {"indices", {{"bufferView", uv_index}, {"componentType", kUnsignedShort}}},
                      {"values", {{"bufferView", uv_value}}}};
    const int uvs = file.add_accessor(-1, kFloat, 4, "VEC2", {{"sparse", uv_sparse}});
    const int indices = file.add_accessor(file.add_view(bytes_of<std::uint8_t>({0, 1, 2, 1, 3, 2})),
                                          kUnsignedByte, 6, "SCALAR");
    json primitive = {{"attributes", {{"POSITION", positions}, {"TEXCOORD_0", uvs}}},
                      {"indices", indices}};
    file.doc["meshes"] = json::array({{{"primitives", json::array({primitive})}}});
    file.doc["nodes"] = json::array({{{"mesh", 0}}});
    ScratchDir dir;
    sim::SceneDesc scene;
    import_file(file.write(dir), scene);
    const sim::TriangleMesh& mesh = mesh_of(scene, 0);
    EXPECT_THAT(mesh.positions, ElementsAre(sim::Vec3f(0, 0, 0), sim::Vec3f(5, 0, 0),
                                            sim::Vec3f(0, 1, 0), sim::Vec3f(7, 7, 7)));
    EXPECT_THAT(mesh.texcoords[0], ElementsAre(sim::Vec2f(0, 0), sim::Vec2f(0, 0),
                                               sim::Vec2f(0.5f, 0.25f), sim::Vec2f(0, 0)));
    using Tri = std::array<std::uint32_t, 3>;
    EXPECT_THAT(mesh.triangles, ElementsAre(Tri{0, 1, 2}, Tri{1, 3, 2}));
}

TEST(GltfImport, TriangleStripAndFanAreConverted) {
    using Tri = std::array<std::uint32_t, 3>;
    TinyFile file = triangle_file();
    const int strip_positions = file.add_accessor(
        file.add_view(bytes_of<float>(std::vector<float>(15, 0.0f))), kFloat, 5, "VEC3");
    const int fan_indices = file.add_accessor(file.add_view(bytes_of<std::uint32_t>({4, 3, 2, 1})),
                                              kUnsignedInt, 4, "SCALAR");
    // Non-indexed strip of 5 vertices; indexed fan over vertices 4, 3, 2, 1.
    json& primitives = file.doc["meshes"][0]["primitives"];
    primitives[0] = {{"attributes", {{"POSITION", strip_positions}}}, {"mode", 5}};
    primitives.push_back(
        {{"attributes", {{"POSITION", strip_positions}}}, {"indices", fan_indices}, {"mode", 6}});
    ScratchDir dir;
    sim::SceneDesc scene;
    import_file(file.write(dir), scene);
    // glTF 2.0: strip triangle i = (v_i, v_{i+1+i%2}, v_{i+2-i%2}); fan i = (v_{i+1}, v_{i+2},
    // v_0).
    EXPECT_THAT(mesh_of(scene, 0, 0).triangles,
                ElementsAre(Tri{0, 1, 2}, Tri{1, 3, 2}, Tri{2, 3, 4}));
    EXPECT_THAT(mesh_of(scene, 0, 1).triangles, ElementsAre(Tri{3, 2, 4}, Tri{2, 1, 4}));
}

TEST(GltfImport, QuantizedAttributesAreNormalized) {
    TinyFile file;
    file.doc["extensionsUsed"] = json::array({"KHR_mesh_quantization"});
    file.doc["extensionsRequired"] = json::array({"KHR_mesh_quantization"});
    // SHORT normalized positions with an 8-byte stride (6 bytes of data, 2 of padding).
    std::string positions;
    for (std::int16_t v : {-32768, 0, 32767, 16384, -16384, 0, 0, 0, 1}) {
        positions += bytes_of<std::int16_t>({v});
        if (positions.size() % 8 == 6) positions += std::string(2, '\x55');
    }
    const int position =
        file.add_accessor(file.add_view(positions, 8), kShort, 3, "VEC3", {{"normalized", true}});
    const int color =
        file.add_accessor(file.add_view(bytes_of<std::uint8_t>({255, 0, 51, 0, 255, 102, 1, 2, 3})),
                          kUnsignedByte, 3, "VEC3", {{"normalized", true}});
    const int uv = file.add_accessor(file.add_view(bytes_of<std::int8_t>({-128, 127, 5, -5, 0, 1})),
                                     kByte, 3, "VEC2");  // not normalized: integer values
    json primitive = {
        {"attributes", {{"POSITION", position}, {"COLOR_0", color}, {"TEXCOORD_1", uv}}}};
    file.doc["meshes"] = json::array({{{"primitives", json::array({primitive})}}});
    file.doc["nodes"] = json::array({{{"mesh", 0}}});
    ScratchDir dir;
    sim::SceneDesc scene;
    const GltfImport result = import_file(file.write(dir), scene);
    EXPECT_TRUE(result.warnings.empty());
    const sim::TriangleMesh& mesh = mesh_of(scene, 0);
    // glTF: SHORT -> max(c / 32767, -1); UNSIGNED_BYTE -> c / 255 (computed in double, stored
    // as float on both sides).
    EXPECT_THAT(mesh.positions, ElementsAre(sim::Vec3f(-1, 0, 1),
                                            sim::Vec3f(static_cast<float>(16384 / 32767.0),
                                                       static_cast<float>(-16384 / 32767.0), 0),
                                            sim::Vec3f(0, 0, static_cast<float>(1 / 32767.0))));
    EXPECT_THAT(mesh.colors,
                ElementsAre(sim::Vec4f(1, 0, 0.2f, 1), sim::Vec4f(0, 1, 0.4f, 1),
                            sim::Vec4f(static_cast<float>(1 / 255.0), static_cast<float>(2 / 255.0),
                                       static_cast<float>(3 / 255.0), 1)));
    EXPECT_THAT(mesh.texcoords[1],
                ElementsAre(sim::Vec2f(-128, 127), sim::Vec2f(5, -5), sim::Vec2f(0, 1)));
}

// Material "m" on the triangle, with the given textures; images are PNGs in `dir`.
TinyFile textured_file(const json& material, const json& images, const json& samplers) {
    TinyFile file = triangle_file();
    file.primitive()["material"] = 0;
    file.doc["materials"] = json::array({material});
    file.doc["images"] = images;
    json textures = json::array();
    for (std::size_t i = 0; i < images.size(); ++i) {
        json texture = {{"source", i}};
        if (!samplers.empty()) texture["sampler"] = 0;
        textures.push_back(texture);
    }
    file.doc["textures"] = textures;
    if (!samplers.empty()) file.doc["samplers"] = samplers;
    return file;
}

TEST(GltfImport, MaterialFactorsTexturesAndSamplersAreRead) {
    ScratchDir dir;
    dir.write("rgb.png", png(2, 1, 2, 8, {0, 128, 255, 10, 20, 30}));
    const json material = {{"name", "m"},
                           {"pbrMetallicRoughness",
                            {{"baseColorFactor", {0.5, 0.25, 1.0, 0.75}},
                             {"metallicFactor", 0.25},
                             {"roughnessFactor", 0.5},
                             {"baseColorTexture", {{"index", 0}, {"texCoord", 1}}},
                             {"metallicRoughnessTexture", {{"index", 0}}}}},
                           {"normalTexture", {{"index", 0}, {"scale", 0.5}}},
                           {"emissiveFactor", {0.1, 0.2, 0.3}},
                           {"emissiveTexture", {{"index", 0}}}};
    TinyFile file = textured_file(material, json::array({{{"uri", "rgb.png"}}}),
                                  json::array({{{"wrapS", 33071}, {"wrapT", 33648}}}));
    sim::SceneDesc scene;
    import_file(file.write(dir), scene, "p");
    ASSERT_EQ(scene.materials.size(), 1u);
    const sim::Material& m = scene.materials[0];
    EXPECT_EQ(m.name, "p/m");
    EXPECT_EQ(m.base_color, sim::Vec4d(0.5, 0.25, 1.0, 0.75));
    EXPECT_EQ(m.metallic, 0.25);
    EXPECT_EQ(m.roughness, 0.5);
    EXPECT_EQ(m.normal_scale, 0.5);
    EXPECT_EQ(m.emissive, Vec3d(0.1, 0.2, 0.3));
    EXPECT_EQ(m.base_color_texture.texcoord, 1);
    EXPECT_EQ(m.base_color_texture.wrap_s, sim::Wrap::kClampToEdge);
    EXPECT_EQ(m.base_color_texture.wrap_t, sim::Wrap::kMirroredRepeat);
    EXPECT_EQ(m.metallic_roughness_texture.texcoord, 0);
    // One image in two colour spaces: decoded twice, and each decoding shared.
    ASSERT_EQ(scene.textures.size(), 2u);
    EXPECT_EQ(m.emissive_texture.texture, m.base_color_texture.texture);
    EXPECT_EQ(m.normal_texture.texture, m.metallic_roughness_texture.texture);
    EXPECT_NE(m.base_color_texture.texture, m.normal_texture.texture);
    const sim::Texture& srgb =
        scene.textures.at(static_cast<std::size_t>(m.base_color_texture.texture));
    const sim::Texture& linear =
        scene.textures.at(static_cast<std::size_t>(m.normal_texture.texture));
    ASSERT_EQ(srgb.texels.size(), 2u);
    // Float rounding of values in [0, 1]: 1e-6 (unitless) is generous.
    const std::vector<int> raw = {0, 128, 255, 10, 20, 30};
    for (std::size_t i = 0; i < raw.size(); ++i) {
        const std::size_t t = i / 3;
        const int c = static_cast<int>(i % 3);
        EXPECT_NEAR(srgb.texels[t][c], srgb_to_linear(raw[i] / 255.0), 1e-6) << i;
        EXPECT_NEAR(linear.texels[t][c], raw[i] / 255.0, 1e-6) << i;
    }
    EXPECT_EQ(srgb.texels[0][3], 1.0f);  // RGB: opaque
}

TEST(GltfImport, EmissiveStrengthScalesTheEmission) {
    ScratchDir dir;
    const json material = {
        {"name", "lamp"},
        {"emissiveFactor", {1.0, 0.5, 0.25}},
        {"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", 40.0}}}}}};
    TinyFile file = textured_file(material, json::array(), json::array());
    file.doc.erase("images");
    file.doc.erase("textures");
    file.doc["extensionsUsed"] = {"KHR_materials_emissive_strength"};
    file.doc["extensionsRequired"] = {"KHR_materials_emissive_strength"};
    sim::SceneDesc scene;
    const GltfImport imported = import_file(file.write(dir), scene, "p");
    ASSERT_EQ(scene.materials.size(), 1u);
    EXPECT_EQ(scene.materials[0].emissive, Vec3d(1.0, 0.5, 0.25));
    EXPECT_EQ(scene.materials[0].emissive_strength, 40.0);
    EXPECT_TRUE(imported.warnings.empty()) << "a supported extension is not warned about";
    // A negative strength is refused.
    file.doc["materials"][0]["extensions"]["KHR_materials_emissive_strength"]["emissiveStrength"] =
        -1.0;
    EXPECT_THAT(import_error(file.write(dir)), HasSubstr("emissiveStrength must be a number >= 0"));
}

TEST(GltfImport, GreyAndSixteenBitImagesExpandToRgba) {
    ScratchDir dir;
    dir.write("grey_alpha.png", png(2, 1, 4, 8, {64, 128, 255, 255}));
    dir.write("grey16.png", png(1, 2, 0, 16, {0x8000, 65535}));
    const json material = {
        {"pbrMetallicRoughness",
         {{"baseColorTexture", {{"index", 0}}}, {"metallicRoughnessTexture", {{"index", 1}}}}}};
    TinyFile file = textured_file(
        material, json::array({{{"uri", "grey_alpha.png"}}, {{"uri", "grey16.png"}}}), json());
    sim::SceneDesc scene;
    import_file(file.write(dir), scene);
    const sim::Material& m = scene.materials.at(0);
    const sim::Texture& grey =
        scene.textures.at(static_cast<std::size_t>(m.base_color_texture.texture));
    const sim::Texture& deep =
        scene.textures.at(static_cast<std::size_t>(m.metallic_roughness_texture.texture));
    // Float rounding of values in [0, 1]: 1e-6 (unitless) is generous.
    ASSERT_EQ(grey.texels.size(), 2u);
    // Grey is sRGB-decoded and replicated to RGB; alpha stays linear.
    const auto g = static_cast<float>(srgb_to_linear(64 / 255.0));
    EXPECT_TRUE(grey.texels[0].isApprox(sim::Vec4f(g, g, g, 128 / 255.0f), 1e-6f))
        << grey.texels[0].transpose();
    EXPECT_TRUE(grey.texels[1].isApprox(sim::Vec4f(1, 1, 1, 1), 1e-6f));
    ASSERT_EQ(deep.width, 1);
    ASSERT_EQ(deep.height, 2);
    const auto half = static_cast<float>(0x8000 / 65535.0);
    EXPECT_TRUE(deep.texels[0].isApprox(sim::Vec4f(half, half, half, 1), 1e-6f))
        << deep.texels[0].transpose();
    EXPECT_TRUE(deep.texels[1].isApprox(sim::Vec4f(1, 1, 1, 1), 1e-6f));
}

TEST(GltfImport, ExtensionIsCaseInsensitive) {
    ScratchDir dir;
    sim::SceneDesc scene;
    EXPECT_EQ(import_file(triangle_file().write(dir, "TRI.GLTF"), scene).instances.size(), 1u);
}

TEST(GltfImport, UnsupportedUsedExtensionsAreWarnedAbout) {
    TinyFile file = triangle_file();
    file.doc["extensionsUsed"] = {"KHR_materials_clearcoat", "KHR_texture_transform"};
    ScratchDir dir;
    sim::SceneDesc scene;
    const GltfImport result = import_file(file.write(dir), scene);
    EXPECT_THAT(result.warnings,
                ElementsAre("tiny.gltf: extensions KHR_materials_clearcoat, "
                            "KHR_texture_transform are not supported and ignored"));
}

TEST(GltfImport, CamerasAndMorphTargetsAreWarnedAbout) {
    TinyFile file = triangle_file();
    file.doc["cameras"] =
        json::array({{{"type", "perspective"}, {"perspective", {{"yfov", 1.0}, {"znear", 0.1}}}}});
    file.primitive()["targets"] = json::array({{{"POSITION", 0}}});
    ScratchDir dir;
    sim::SceneDesc scene;
    const GltfImport result = import_file(file.write(dir), scene);
    EXPECT_THAT(result.warnings,
                ElementsAre("tiny.gltf: morph targets are not supported; using the base geometry "
                            "(1 primitive with targets)",
                            "tiny.gltf: 1 camera ignored"));
}

TEST(GltfImport, IgnoredAttributesAndEmptyScenesAreWarnedAbout) {
    ScratchDir dir;
    TinyFile file = triangle_file();
    file.primitive()["attributes"]["TEXCOORD_2"] =
        file.add_accessor(file.add_view(bytes_of<float>({0, 0, 0, 0, 0, 0})), kFloat, 3, "VEC2");
    file.primitive()["attributes"]["_TEMPERATURE"] = 0;
    sim::SceneDesc scene;
    EXPECT_THAT(import_file(file.write(dir), scene).warnings,
                ElementsAre("tiny.gltf: vertex attributes TEXCOORD_2, _TEMPERATURE ignored"));
    file.doc["nodes"][0].erase("mesh");
    const GltfImport empty = import_file(file.write(dir), scene);
    EXPECT_TRUE(empty.instances.empty());
    EXPECT_THAT(empty.warnings, ElementsAre("tiny.gltf: the scene contains no meshes"));
}

TEST(GltfImport, MissingFileIsReported) {
    ScratchDir dir;
    EXPECT_EQ(import_error(dir / "nothing.gltf"), "file not found");
}

TEST(GltfImport, UnknownFileExtensionIsReported) {
    ScratchDir dir;
    EXPECT_EQ(import_error(dir.write("mesh.obj", "v 0 0 0\n")),
              "unknown file extension \".obj\"; expected .gltf or .glb");
}

TEST(GltfImport, MalformedJsonIsReported) {
    ScratchDir dir;
    const std::string message = import_error(dir.write("bad.gltf", "{ \"asset\": { \"version\""));
    EXPECT_THAT(message, HasSubstr("invalid glTF: "));
    EXPECT_THAT(message, HasSubstr("parse error"));
    EXPECT_EQ(message.find('\n'), std::string::npos) << "one line";
}

TEST(GltfImport, RequiredDracoIsRejected) {
    TinyFile file = triangle_file();
    file.doc["extensionsUsed"] = json::array({"KHR_draco_mesh_compression"});
    file.doc["extensionsRequired"] = json::array({"KHR_draco_mesh_compression"});
    file.primitive()["extensions"]["KHR_draco_mesh_compression"] = {
        {"bufferView", 0}, {"attributes", {{"POSITION", 0}}}};
    ScratchDir dir;
    EXPECT_EQ(import_error(file.write(dir)),
              "Draco-compressed meshes are not supported (extension KHR_draco_mesh_compression)");
}

TEST(GltfImport, UsedDracoPrimitiveIsRejected) {
    TinyFile file = triangle_file();
    file.doc["extensionsUsed"] = json::array({"KHR_draco_mesh_compression"});
    file.primitive()["extensions"]["KHR_draco_mesh_compression"] = {
        {"bufferView", 0}, {"attributes", {{"POSITION", 0}}}};
    ScratchDir dir;
    EXPECT_EQ(import_error(file.write(dir)),
              "mesh 0 (\"tri\") primitive 0: Draco-compressed meshes are not supported (extension "
              "KHR_draco_mesh_compression)");
}

TEST(GltfImport, OtherRequiredExtensionsAreRejectedByName) {
    ScratchDir dir;
    TinyFile file = triangle_file();
    file.doc["extensionsRequired"] = json::array({"EXT_meshopt_compression"});
    EXPECT_EQ(import_error(file.write(dir)),
              "meshopt-compressed buffers are not supported (extension EXT_meshopt_compression)");
    file.doc["extensionsRequired"] = json::array({"KHR_texture_basisu"});
    EXPECT_EQ(import_error(file.write(dir)),
              "required extension KHR_texture_basisu is not supported");
}

TEST(GltfImport, NonTrianglePrimitivesAreRejected) {
    ScratchDir dir;
    TinyFile file = triangle_file();
    file.primitive()["mode"] = 1;
    EXPECT_EQ(import_error(file.write(dir)),
              "mesh 0 (\"tri\") primitive 0: mode LINES is not supported; only TRIANGLES, "
              "TRIANGLE_STRIP and TRIANGLE_FAN are");
    file.primitive()["mode"] = 0;
    EXPECT_THAT(import_error(file.write(dir)),
                HasSubstr("primitive 0: mode POINTS is not supported"));
    file.primitive()["mode"] = 9;
    EXPECT_THAT(import_error(file.write(dir)), HasSubstr("primitive 0: unknown mode 9"));
}

TEST(GltfImport, AccessorPastTheEndOfItsDataIsRejected) {
    ScratchDir dir;
    TinyFile file = triangle_file();
    file.doc["accessors"][0]["count"] = 4;  // the view holds 3 vertices (36 bytes)
    EXPECT_EQ(import_error(file.write(dir)),
              "accessor 0 (POSITION of mesh 0 (\"tri\") primitive 0): 4 elements of 12 bytes "
              "(stride 12) from byteOffset 0 run past the end of bufferView 0 (36 bytes)");
    file = triangle_file();
    file.doc["bufferViews"][0]["byteLength"] = 400;  // the buffer has 36 + 6 bytes
    EXPECT_THAT(import_error(file.write(dir)),
                HasSubstr("bufferView 0 (byteOffset 0, byteLength 400) runs past the end of "
                          "buffer 0 (42 bytes)"));
    file = triangle_file();
    file.doc["accessors"][0]["byteOffset"] = 1ull << 62;  // no overflow into a "valid" range
    EXPECT_THAT(import_error(file.write(dir)), HasSubstr("run past the end of bufferView 0"));
}

TEST(GltfImport, OutOfRangeIndexIsRejected) {
    TinyFile bad = triangle_file();
    const int indices = bad.add_accessor(bad.add_view(bytes_of<std::uint16_t>({0, 1, 3})),
                                         kUnsignedShort, 3, "SCALAR");
    bad.primitive()["indices"] = indices;
    ScratchDir dir;
    EXPECT_EQ(import_error(bad.write(dir)),
              "mesh 0 (\"tri\") primitive 0: index 3 (entry 2) is out of range; the primitive "
              "has 3 vertices");
}

TEST(GltfImport, TexCoordBeyondOneIsRejected) {
    const json material = {
        {"name", "m"},
        {"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}, {"texCoord", 2}}}}}};
    TinyFile file = textured_file(material, json::array({{{"uri", "any.png"}}}), json());
    ScratchDir dir;
    EXPECT_EQ(import_error(file.write(dir)),
              "material 0 (\"m\") baseColorTexture: texCoord 2 is not supported (only TEXCOORD_0 "
              "and TEXCOORD_1)");
}

TEST(GltfImport, MissingImageIsNamed) {
    const json material = {{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}};
    TinyFile file = textured_file(material, json::array({{{"uri", "missing.png"}}}), json());
    ScratchDir dir;
    EXPECT_EQ(import_error(file.write(dir)),
              "image 0 \"missing.png\" could not be loaded (missing file or not a decodable "
              "PNG/JPEG)");
}

TEST(GltfImport, InvalidValuesAreRejected) {
    ScratchDir dir;
    TinyFile file = triangle_file();
    file.doc["materials"] = json::array({{{"pbrMetallicRoughness", {{"roughnessFactor", 1.5}}}}});
    file.primitive()["material"] = 0;
    EXPECT_EQ(import_error(file.write(dir)),
              "material 0: roughnessFactor must be in [0, 1], got 1.5");

    file = triangle_file();
    file.doc["nodes"][0]["rotation"] = {0, 0, 0, 2};
    EXPECT_EQ(import_error(file.write(dir)),
              "node 0 (\"tri\"): rotation quaternion is not unit length (norm 2)");

    file = triangle_file();
    file.doc["nodes"][0]["matrix"] = {1, 0, 0, 1, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    EXPECT_THAT(import_error(file.write(dir)), HasSubstr("matrix is not affine"));

    file = triangle_file();
    file.doc["nodes"][0]["children"] = json::array({0});
    EXPECT_EQ(import_error(file.write(dir)),
              "node 0 is reached twice; glTF nodes must form disjoint trees");

    file = triangle_file();
    file.primitive()["attributes"]["NORMAL"] =
        file.add_accessor(file.add_view(bytes_of<float>({0, 0, 1, 0, 0, 1})), kFloat, 2, "VEC3");
    EXPECT_EQ(import_error(file.write(dir)),
              "mesh 0 (\"tri\") primitive 0: NORMAL has 2 elements but POSITION has 3");

    file = triangle_file();
    file.doc["accessors"][1]["count"] = 2;
    EXPECT_EQ(import_error(file.write(dir)),
              "mesh 0 (\"tri\") primitive 0: 2 indices do not form whole triangles (not a "
              "multiple of 3)");
}

TEST(GltfImport, FailedImportLeavesTheSceneUnchanged) {
    TinyFile file = triangle_file();
    file.doc["nodes"].push_back({{"mesh", 0}, {"rotation", {0, 0, 0, 0}}});
    file.doc["scenes"][0]["nodes"] = {0, 1};
    file.doc["materials"] = json::array({{{"name", "m"}}});
    ScratchDir dir;
    sim::SceneDesc scene;
    EXPECT_THROW(import_file(file.write(dir), scene), AssetError);
    EXPECT_TRUE(scene.materials.empty());
    EXPECT_TRUE(scene.prototypes.empty());
    EXPECT_TRUE(scene.instances.empty());
}

// Gives accessor 0 (the positions) a sparse substitution of `count` entries.
void add_sparse(TinyFile& file, int index, int index_type, int count, int byte_offset) {
    const int indices = file.add_view(std::string(4, static_cast<char>(index)));
    const int values = file.add_view(bytes_of<float>({9, 9, 9}));
    file.doc["accessors"][0]["sparse"] = {
        {"count", count},
        {"indices",
         {{"bufferView", indices}, {"componentType", index_type}, {"byteOffset", byte_offset}}},
        {"values", {{"bufferView", values}}}};
}

// Gives the triangle a material whose base colour uses `texture_info`, with one texture
// and one image (never decoded: every case fails before).
void textures(TinyFile& file, const json& texture_info, const json& texture) {
    file.primitive()["material"] = 0;
    file.doc["materials"] =
        json::array({{{"pbrMetallicRoughness", {{"baseColorTexture", texture_info}}}}});
    file.doc["textures"] = json::array({texture});
    file.doc["images"] = json::array({{{"uri", "never_read.png"}}});
}

struct BadCase {
    const char* expected;  // a substring of the message
    std::function<void(TinyFile&)> edit;
};

TEST(GltfImport, MalformedReferencesAndValuesAreRejected) {
    const std::vector<BadCase> cases = {
        {"glTF version \"1.0\" is not supported (expected 2.x)",
         [](TinyFile& f) { f.doc["asset"]["version"] = "1.0"; }},
        {"the file requires glTF 2.1", [](TinyFile& f) { f.doc["asset"]["minVersion"] = "2.1"; }},
        {"scene 5 does not exist (1 scenes)", [](TinyFile& f) { f.doc["scene"] = 5; }},
        {"node 7 does not exist (1 nodes)",
         [](TinyFile& f) { f.doc["scenes"][0]["nodes"] = json::array({7}); }},
        {"node 0: mesh 3 does not exist (1 meshes)",
         [](TinyFile& f) { f.doc["nodes"][0]["mesh"] = 3; }},
        {"mesh 0 (\"tri\"): has no primitives",
         [](TinyFile& f) { f.doc["meshes"][0]["primitives"] = json::array(); }},
        {"primitive 0: material 4 does not exist (0 materials)",
         [](TinyFile& f) { f.primitive()["material"] = 4; }},
        {"primitive 0: has no POSITION attribute",
         [](TinyFile& f) {
             f.primitive()["attributes"] = {{"NORMAL", 0}};
         }},
        {"POSITION of mesh 0 (\"tri\") primitive 0: accessor 9 does not exist (2 accessors)",
         [](TinyFile& f) { f.primitive()["attributes"]["POSITION"] = 9; }},
        {"accessor 0 (POSITION of mesh 0 (\"tri\") primitive 0): type VEC2 is not allowed here "
         "(expected VEC3)",
         [](TinyFile& f) { f.doc["accessors"][0]["type"] = "VEC2"; }},
        {"accessor 0 (POSITION of mesh 0 (\"tri\") primitive 0): componentType INT is not allowed",
         [](TinyFile& f) { f.doc["accessors"][0]["componentType"] = 5124; }},
        {"normalized is not allowed with componentType FLOAT",
         [](TinyFile& f) { f.doc["accessors"][0]["normalized"] = true; }},
        {"accessor 1 (indices of mesh 0 (\"tri\") primitive 0): componentType FLOAT is not "
         "allowed for indices",
         [](TinyFile& f) { f.doc["accessors"][1]["componentType"] = kFloat; }},
        {"count 5000000000 exceeds 2^32 - 1",
         [](TinyFile& f) {
             f.doc["accessors"][0].erase("bufferView");
             f.doc["accessors"][0]["count"] = 5000000000ull;
         }},
        {"accessor 0 (POSITION of mesh 0 (\"tri\") primitive 0): bufferView 5 does not exist (2 "
         "bufferViews)",
         [](TinyFile& f) { f.doc["accessors"][0]["bufferView"] = 5; }},
        {"bufferView 0 refers to buffer 3, which does not exist",
         [](TinyFile& f) { f.doc["bufferViews"][0]["buffer"] = 3; }},
        {"byteStride 8 of bufferView 0 is smaller than the element size 12",
         [](TinyFile& f) { f.doc["bufferViews"][0]["byteStride"] = 8; }},
        {"sparse index 9 (entry 0) is out of range (3 elements)",
         [](TinyFile& f) { add_sparse(f, 9, kUnsignedByte, 1, 0); }},
        {"sparse.indices componentType FLOAT is not allowed",
         [](TinyFile& f) { add_sparse(f, 1, kFloat, 1, 0); }},
        {"sparse.count 5 must be in [1, 3]",
         [](TinyFile& f) { add_sparse(f, 1, kUnsignedByte, 5, 0); }},
        {"sparse byteOffset must be >= 0",
         [](TinyFile& f) { add_sparse(f, 1, kUnsignedByte, 1, -4); }},
        {"accessor 0 (POSITION of mesh 0 (\"tri\") primitive 0) sparse.values: 1 elements of 12 "
         "bytes (stride 12) from byteOffset 0 run past the end of bufferView 2 (4 bytes)",
         [](TinyFile& f) {
             add_sparse(f, 1, kUnsignedByte, 1, 0);
             f.doc["accessors"][0]["sparse"]["values"]["bufferView"] = 2;
         }},
        {"node 0 (\"tri\"): matrix has 15 values; expected 16",
         [](TinyFile& f) { f.doc["nodes"][0]["matrix"] = std::vector<double>(15, 0.0); }},
        {"node 0 (\"tri\"): translation has 2 values; expected 3",
         [](TinyFile& f) {
             f.doc["nodes"][0]["translation"] = {1, 2};
         }},
        {"material 0: emissiveFactor must be in [0, 1], got -1",
         [](TinyFile& f) {
             f.doc["materials"] = json::array({{{"emissiveFactor", {0, -1, 0}}}});
         }},
        {"material 0 baseColorTexture: texture 3 does not exist (1 textures)",
         [](TinyFile& f) {
             textures(f, {{"index", 3}}, {{"source", 0}});
         }},
        {"material 0 baseColorTexture: texture 0 has no usable source image (source -1, 1 images)",
         [](TinyFile& f) {
             textures(f, {{"index", 0}}, json::object());
         }},
        {"material 0 baseColorTexture: sampler 2 does not exist (0 samplers)",
         [](TinyFile& f) {
             textures(f, {{"index", 0}}, {{"source", 0}, {"sampler", 2}});
         }},
        {"sampler 0 wrapT: unknown wrap mode 1234",
         [](TinyFile& f) {
             textures(f, {{"index", 0}}, {{"source", 0}, {"sampler", 0}});
             f.doc["samplers"] = json::array({{{"wrapT", 1234}}});
         }},
    };
    ScratchDir dir;
    for (const BadCase& bad : cases) {
        TinyFile file = triangle_file();
        bad.edit(file);
        EXPECT_THAT(import_error(file.write(dir)), HasSubstr(bad.expected));
    }
}

TEST(GltfImport, PathsThatAreNotGltfFilesAreRejected) {
    ScratchDir dir;
    std::filesystem::create_directories(dir / "folder.gltf");
    EXPECT_EQ(import_error(dir / "folder.gltf"), "not a regular file");
    EXPECT_EQ(import_error(dir.write("model", "{}")),
              "the file name has no extension; expected .gltf or .glb");
}

// --- Limits checked before anything is allocated (issue: a count of 1e9 grew to 7 GB) ---

TEST(GltfLimits, ACountFarBeyondTheBufferIsRefusedBeforeAllocating) {
    ScratchDir dir;
    TinyFile file = triangle_file();
    file.doc["accessors"][0]["count"] = 1000000000;  // 12 GB of VEC3 floats; the view has 36 B
    EXPECT_EQ(import_error(file.write(dir)),
              "accessor 0 (POSITION of mesh 0 (\"tri\") primitive 0): 1000000000 elements of 12 "
              "bytes (stride 12) from byteOffset 0 run past the end of bufferView 0 (36 bytes)");
}

TEST(GltfLimits, AnAccessorWithoutDataAboveTheMemoryLimitIsRefused) {
    ScratchDir dir;
    TinyFile file = triangle_file();
    // No bufferView: 2^31 zero VEC3 elements would take 2^31 x 3 x 8 B = 48 GiB as doubles.
    file.doc["accessors"][0].erase("bufferView");
    file.doc["accessors"][0]["count"] = 1ull << 31;
    EXPECT_EQ(import_error(file.write(dir)),
              "accessor 0 (POSITION of mesh 0 (\"tri\") primitive 0): count 2147483648 without a "
              "bufferView needs 48 GiB, above the memory limit of 16 GiB (raise it with "
              "--memory-limit)");
}

TEST(GltfLimits, ABufferLongerThanItsFileIsRefused) {
    ScratchDir dir;
    dir.write("data.bin", std::string(36, '\0'));
    TinyFile file = triangle_file();
    json doc = json::parse(file.text());
    // 1 TB claimed for a 36-byte file: tinygltf compares the lengths before allocating.
    doc["buffers"] = json::array({{{"uri", "data.bin"}, {"byteLength", 1000000000000}}});
    EXPECT_EQ(import_error(dir.write("big.gltf", doc.dump())),
              "invalid glTF: File size mismatch : " + (dir / "data.bin").string() +
                  ", requestedBytes 1000000000000, but got 36");
}

TEST(GltfLimits, DeeplyNestedJsonIsRefusedBeforeParsing) {
    ScratchDir dir;
    TinyFile file = triangle_file();
    std::string text = file.text();
    // 100000 nested arrays in "extras", which tinygltf would convert recursively.
    const std::string nest = "\"extras\": " + std::string(100000, '[') + std::string(100000, ']');
    text.insert(text.find('{') + 1, nest + ",");
    EXPECT_EQ(import_error(dir.write("deep.gltf", text)),
              "JSON nests deeper than 128 levels at line 1");
    // 128 levels are read.
    text = file.text();
    text.insert(text.find('{') + 1,
                "\"extras\": " + std::string(127, '[') + std::string(127, ']') + ",");
    EXPECT_EQ(import_error(dir.write("ok.gltf", text)), "no exception");
}

TEST(GltfLimits, BrokenGlbContainersAreNamed) {
    ScratchDir dir;
    EXPECT_EQ(import_error(dir.write("short.glb", "glTF")),
              "not a .glb file (expected the magic \"glTF\" and a 12-byte header)");
    std::string glb = depthsim::testing::read_file(data_path("gltf/Box/glTF-Binary/Box.glb"));
    glb[8] = '\xff';  // length, little-endian: now larger than the file
    glb[9] = '\xff';
    glb[10] = '\xff';
    EXPECT_THAT(import_error(dir.write("long.glb", glb)),
                HasSubstr("GLB header gives a length of 16777215 bytes, the file has"));
    glb = depthsim::testing::read_file(data_path("gltf/Box/glTF-Binary/Box.glb"));
    glb[12] = '\xff';  // the JSON chunk's length
    glb[13] = '\xff';
    glb[14] = '\xff';
    EXPECT_EQ(import_error(dir.write("chunk.glb", glb)),
              "the first GLB chunk is not a JSON chunk within the file");
}

TEST(GltfLimits, ImagesLargerThanTheLimitAreRefusedBeforeDecoding) {
    ScratchDir dir;
    // A valid 1 x 1 PNG whose IHDR is then made to claim 20000 x 20000 (1.6 GB as RGBA):
    // refused from the header, never handed to the decoder.
    std::string big = png(1, 1, 2, 8, {1, 2, 3});
    for (int at : {16, 20}) {
        big[at] = 0;
        big[at + 1] = 0;
        big[at + 2] = static_cast<char>(20000 >> 8);
        big[at + 3] = static_cast<char>(20000 & 0xff);
    }
    dir.write("big.png", big);
    dir.write("bitmap.bmp", "BM not an image glTF allows");
    const json material = {{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}};
    TinyFile file = textured_file(material, json::array({{{"uri", "big.png"}}}), json());
    EXPECT_EQ(import_error(file.write(dir)),
              "invalid glTF: image 0: PNG of 20000 x 20000 px is larger than 16384 px a side");
    file = textured_file(material, json::array({{{"uri", "bitmap.bmp"}}}), json());
    EXPECT_EQ(import_error(file.write(dir)),
              "invalid glTF: image 0: not a PNG or JPEG file (glTF 2.0 images are image/png or "
              "image/jpeg)");
}

TEST(GltfLimits, ImageHeadersGiveTheDeclaredSize) {
    const std::string p = png(3, 2, 2, 8, std::vector<std::uint16_t>(18, 7));
    auto header =
        gltf::read_image_header(reinterpret_cast<const unsigned char*>(p.data()), p.size());
    EXPECT_STREQ(header.format, "PNG");
    EXPECT_TRUE(header.complete);
    EXPECT_EQ(header.width, 3);
    EXPECT_EQ(header.height, 2);
    // JPEG: SOI, an APP0 segment to skip, then SOF0 with height 480 and width 640.
    const unsigned char jpeg[] = {0xFF, 0xD8, 0xFF, 0xE0, 0x00, 0x04, 0x00, 0x00, 0xFF,
                                  0xC0, 0x00, 0x11, 0x08, 0x01, 0xE0, 0x02, 0x80, 0x03};
    header = gltf::read_image_header(jpeg, sizeof jpeg);
    EXPECT_STREQ(header.format, "JPEG");
    EXPECT_TRUE(header.complete);
    EXPECT_EQ(header.width, 640);
    EXPECT_EQ(header.height, 480);
    header = gltf::read_image_header(jpeg, 8);  // cut before the frame header
    EXPECT_STREQ(header.format, "JPEG");
    EXPECT_FALSE(header.complete);
    EXPECT_EQ(gltf::read_image_header(jpeg + 1, 8).format, nullptr);
}

}  // namespace
}  // namespace depthsim::scenes
