// glTF animations and skins (scenes/gltf_animation.h, sim/node_animation.h, sim/skin.h)
// against the glTF 2.0 specification's own evaluation, written out in this test from the
// file's JSON and buffer bytes: the skinned Fox (Khronos sample) walking, a hand-made file
// with STEP, LINEAR and CUBICSPLINE channels on a node hierarchy, clip timing, and the
// errors of malformed animations and of a choice the file does not have.

#include "scenes/gltf_animation.h"

#include "scenes/gltf_import.h"
#include "scenes/scene_file.h"
#include "sim/scene.h"
#include "tests/support/error_message.h"
#include "tests/support/gltf_reference.h"
#include "tests/support/gltf_tiny_file.h"
#include "tests/support/scene_loading.h"
#include "tests/support/test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

namespace depthsim::scenes {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using gltf::AnimationChoice;
using sim::Mat4d;
using sim::Vec3d;
using ::testing::HasSubstr;

constexpr int kUnsignedByte = 5121;
constexpr int kUnsignedShort = 5123;
constexpr int kFloat = 5126;

// ---- The specification's evaluation, independent of the importer ----

// The elements of accessor `index` as doubles (FLOAT, UNSIGNED_SHORT, UNSIGNED_BYTE; not
// normalized), honouring byteOffset and byteStride.
std::vector<std::vector<double>> elements(const json& doc, const std::string& bin, int index) {
    const json& a = doc["accessors"][index];
    const json& view = doc["bufferViews"][a["bufferView"].get<int>()];
    const int components =
        std::map<std::string, int>{{"SCALAR", 1}, {"VEC3", 3}, {"VEC4", 4}, {"MAT4", 16}}.at(
            a["type"].get<std::string>());
    const int type = a["componentType"];
    const std::size_t size = type == kFloat ? 4 : type == kUnsignedShort ? 2 : 1;
    const std::size_t stride =
        view.value("byteStride", static_cast<std::size_t>(components) * size);
    const std::size_t start =
        view.value("byteOffset", std::size_t{0}) + a.value("byteOffset", std::size_t{0});
    std::vector<std::vector<double>> out;
    for (std::size_t i = 0; i < a["count"].get<std::size_t>(); ++i) {
        std::vector<double> e;
        for (int c = 0; c < components; ++c) {
            const char* p = bin.data() + start + i * stride + static_cast<std::size_t>(c) * size;
            if (type == kFloat) {
                float f;
                std::memcpy(&f, p, 4);
                e.push_back(f);
            } else if (type == kUnsignedShort) {
                std::uint16_t u;
                std::memcpy(&u, p, 2);
                e.push_back(u);
            } else {
                e.push_back(static_cast<unsigned char>(*p));
            }
        }
        out.push_back(e);
    }
    return out;
}

// The spec's slerp (Appendix C): the shorter arc, linear where the quaternions nearly agree.
std::vector<double> spec_slerp(std::vector<double> a, std::vector<double> b, double s) {
    double d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
    if (d < 0.0) {
        for (double& x : b) x = -x;
        d = -d;
    }
    std::vector<double> out(4);
    if (d > 0.9995) {
        for (int i = 0; i < 4; ++i) out[i] = a[i] + s * (b[i] - a[i]);
    } else {
        const double theta = std::acos(d);
        const double wa = std::sin((1 - s) * theta) / std::sin(theta);
        const double wb = std::sin(s * theta) / std::sin(theta);
        for (int i = 0; i < 4; ++i) out[i] = wa * a[i] + wb * b[i];
    }
    const double n =
        std::sqrt(out[0] * out[0] + out[1] * out[1] + out[2] * out[2] + out[3] * out[3]);
    for (double& x : out) x /= n;
    return out;
}

// Every node's local matrix at animation time t under animation `anim` (LINEAR channels).
std::vector<Mat4d> spec_globals(const json& doc, const std::string& bin, int anim, double t) {
    json nodes = doc["nodes"];
    for (const json& channel : doc["animations"][anim]["channels"]) {
        const json& sampler = doc["animations"][anim]["samplers"][channel["sampler"].get<int>()];
        EXPECT_EQ(sampler.value("interpolation", "LINEAR"), "LINEAR");
        const auto times = elements(doc, bin, sampler["input"]);
        const auto values = elements(doc, bin, sampler["output"]);
        std::vector<double> v = values.front();
        if (t >= times.back()[0]) {
            v = values.back();
        } else if (t > times.front()[0]) {
            std::size_t k = 0;
            while (times[k + 1][0] <= t) ++k;
            const double s = (t - times[k][0]) / (times[k + 1][0] - times[k][0]);
            const std::string path = channel["target"]["path"];
            if (path == "rotation") {
                v = spec_slerp(values[k], values[k + 1], s);
            } else {
                for (std::size_t i = 0; i < v.size(); ++i) {
                    v[i] = values[k][i] + s * (values[k + 1][i] - values[k][i]);
                }
            }
        }
        nodes[channel["target"]["node"].get<int>()][channel["target"]["path"].get<std::string>()] =
            v;
    }
    std::vector<int> parent(nodes.size(), -1);
    for (std::size_t p = 0; p < nodes.size(); ++p) {
        for (const json& c : nodes[p].value("children", json::array()))
            parent[c.get<int>()] = static_cast<int>(p);
    }
    std::vector<Mat4d> out;
    for (std::size_t i = 0; i < nodes.size(); ++i) {
        Mat4d m = testing::local_matrix(nodes[i]);
        for (int p = parent[i]; p >= 0; p = parent[p]) m = testing::local_matrix(nodes[p]) * m;
        out.push_back(m);
    }
    return out;
}

// The skinned positions of the Fox's mesh 0 at animation time t (spec section 3.7.3).
std::vector<Vec3d> spec_fox_positions(double t, int anim) {
    const fs::path path = testing::data_path("gltf/Fox/glTF/Fox.gltf");
    const json doc = testing::read_gltf_json(path);
    const std::string bin = testing::read_file(path.parent_path() / "Fox.bin");
    const std::vector<Mat4d> globals = spec_globals(doc, bin, anim, t);
    const json& skin = doc["skins"][0];
    const auto ibm = elements(doc, bin, skin["inverseBindMatrices"]);
    std::vector<Mat4d> joint;
    for (std::size_t j = 0; j < skin["joints"].size(); ++j) {
        Mat4d m;
        for (int k = 0; k < 16; ++k) m(k % 4, k / 4) = ibm[j][k];
        joint.push_back(globals[skin["joints"][j].get<int>()] * m);
    }
    const json& attributes = doc["meshes"][0]["primitives"][0]["attributes"];
    const auto positions = elements(doc, bin, attributes["POSITION"]);
    const auto joints = elements(doc, bin, attributes["JOINTS_0"]);
    const auto weights = elements(doc, bin, attributes["WEIGHTS_0"]);
    std::vector<Vec3d> out;
    for (std::size_t v = 0; v < positions.size(); ++v) {
        Mat4d blend = Mat4d::Zero();
        double sum = 0.0;
        for (int k = 0; k < 4; ++k) {
            blend += weights[v][k] * joint[static_cast<std::size_t>(joints[v][k])];
            sum += weights[v][k];
        }
        const Eigen::Vector4d p(positions[v][0], positions[v][1], positions[v][2], 1.0);
        out.push_back((blend * p).head<3>() / sum);
    }
    return out;
}

const sim::TriangleMesh& fox_mesh(const sim::Scene& scene) {
    return std::get<sim::TriangleMesh>(
        scene.prototype(scene.desc().instances[0].prototype).geometries[0]);
}

// The posed positions are stored in float: vertices up to ~130 units from the origin round
// by 130 * 6e-8 = 8e-6; the blend of joint matrices adds double rounding only. 5e-5 units
// (the Fox is ~150 units long) leaves six times that, and a wrong key, joint or weight moves
// vertices by whole units.
constexpr double kFoxTolerance = 5e-5;

TEST(GltfAnimation, WalkingFoxVerticesMatchTheSpecEvaluation) {
    GltfOptions options;
    options.animation.name = "Walk";
    options.animation.timing.loop = false;
    sim::SceneDesc desc;
    import_gltf(testing::data_path("gltf/Fox/glTF/Fox.gltf"), options, "fox", desc);
    ASSERT_EQ(desc.instances.size(), 1u);
    ASSERT_TRUE(desc.prototypes.at(desc.instances[0].prototype).deforms());
    const sim::Scene scene(std::move(desc));
    EXPECT_TRUE(scene.moving());
    for (double t : {0.0, 0.137, 0.41, 0.7083333134651184, 2.0}) {
        const auto posed = scene.posed(t);
        const auto& mesh = fox_mesh(*posed);
        // Walk is animation 1; after its last key (0.708 s) it holds.
        const std::vector<Vec3d> expected = spec_fox_positions(std::min(t, 0.7083333134651184), 1);
        ASSERT_EQ(mesh.positions.size(), expected.size());
        double worst = 0.0;
        for (std::size_t v = 0; v < expected.size(); ++v) {
            worst = std::max(worst, (mesh.positions[v].cast<double>() - expected[v]).norm());
        }
        EXPECT_LT(worst, kFoxTolerance) << "t = " << t;
    }
    // Frames differ: the legs move by whole units between 0 and 0.2 s.
    const auto a = scene.posed(0.0), b = scene.posed(0.2);
    double moved = 0.0;
    for (std::size_t v = 0; v < fox_mesh(*a).positions.size(); ++v) {
        moved = std::max(
            moved,
            static_cast<double>((fox_mesh(*a).positions[v] - fox_mesh(*b).positions[v]).norm()));
    }
    EXPECT_GT(moved, 1.0);
}

TEST(GltfAnimation, FoxWithoutAChosenAnimationShowsItsRestPoseWithAWarning) {
    sim::SceneDesc desc;
    const GltfImport result = import_gltf(testing::data_path("gltf/Fox/glTF/Fox.gltf"),
                                          sim::Affine3d::Identity(), "fox", desc);
    EXPECT_THAT(result.warnings,
                ::testing::ElementsAre("Fox.gltf: 3 animations are not played (choose one with "
                                       "\"gltf_animation\"); rendering the rest pose"));
    ASSERT_EQ(desc.instances.size(), 1u);
    EXPECT_EQ(desc.instances[0].name, "fox/fox");
    const sim::Prototype& prototype = desc.prototypes[desc.instances[0].prototype];
    EXPECT_FALSE(prototype.deforms());
    const auto& mesh = std::get<sim::TriangleMesh>(prototype.geometries[0]);
    EXPECT_EQ(mesh.triangles.size(), 576u);
    // With no channel driving them, the joint matrices are the nodes' rest globals times the
    // inverse binds, which for the Fox is the bind pose: the file's own POSITION values.
    const fs::path path = testing::data_path("gltf/Fox/glTF/Fox.gltf");
    const std::string bin = testing::read_file(path.parent_path() / "Fox.bin");
    const json original = testing::read_gltf_json(path);
    const auto positions =
        elements(original, bin, original["meshes"][0]["primitives"][0]["attributes"]["POSITION"]);
    double worst = 0.0;
    for (std::size_t v = 0; v < positions.size(); ++v) {
        worst = std::max(worst, (mesh.positions[v].cast<double>() -
                                 Vec3d(positions[v][0], positions[v][1], positions[v][2]))
                                    .norm());
    }
    EXPECT_LT(worst, kFoxTolerance);
}

TEST(GltfAnimation, TheDefaultScenesFoxWalks) {
    sim::SceneDesc world =
        load_scene_file(builtin_scene_path(), [](const sim::Params& block, std::size_t) {
            sensors::make_sensor(block);
        }).world;
    const auto fox = std::find_if(world.instances.begin(), world.instances.end(),
                                  [](const sim::Instance& i) { return i.name == "fox/fox"; });
    ASSERT_NE(fox, world.instances.end());
    const std::uint32_t prototype = fox->prototype;
    const std::uint32_t index = static_cast<std::uint32_t>(fox - world.instances.begin());
    const sim::Scene scene(std::move(world));
    ASSERT_TRUE(scene.deforms(index));
    // The Walk cycle (0.708 s) loops: a frame 0.2 s in differs by whole units (cm in the
    // scene's 0.008 scale), and one cycle later the pose is the same again.
    const auto positions = [&](double t) {
        return std::get<sim::TriangleMesh>(scene.posed(t)->prototype(prototype).geometries[0])
            .positions;
    };
    const auto a = positions(0.1), b = positions(0.3), c = positions(0.1 + 0.7083333134651184);
    double moved = 0.0, again = 0.0;
    for (std::size_t v = 0; v < a.size(); ++v) {
        moved = std::max(moved, static_cast<double>((a[v] - b[v]).norm()));
        again = std::max(again, static_cast<double>((a[v] - c[v]).norm()));
    }
    EXPECT_GT(moved, 1.0);
    EXPECT_LT(again, kFoxTolerance);
}

// ---- A hand-made hierarchy with every interpolation ----

// Node 0 "arm" turns about z from 0 to 90 degrees over [0, 1] s (LINEAR); its child node 1
// "tri" carries the triangle, jumps from x = 1 to x = 2 at 0.5 s (STEP) and grows from scale
// 1 to 3 along a CUBICSPLINE with out-tangent 4 at t = 0 and in-tangent -2 at t = 1.
testing::TinyFile animated_file() {
    using testing::bytes_of;
    testing::TinyFile file;
    const int positions =
        file.add_accessor(file.add_view(bytes_of<float>({0, 0, 0, 1, 0, 0, 0, 1, 0})), kFloat, 3,
                          "VEC3", {{"min", {0, 0, 0}}, {"max", {1, 1, 0}}});
    file.doc["meshes"].push_back(
        {{"primitives", json::array({{{"attributes", {{"POSITION", positions}}}}})}});
    file.doc["nodes"] =
        json::array({{{"name", "arm"}, {"children", {1}}}, {{"name", "tri"}, {"mesh", 0}}});
    file.doc["scenes"].push_back({{"nodes", {0}}});
    const float h = static_cast<float>(std::sqrt(0.5));
    const int t01 = file.add_accessor(file.add_view(bytes_of<float>({0, 1})), kFloat, 2, "SCALAR",
                                      {{"min", {0}}, {"max", {1}}});
    const int t05 = file.add_accessor(file.add_view(bytes_of<float>({0, 0.5f})), kFloat, 2,
                                      "SCALAR", {{"min", {0}}, {"max", {0.5}}});
    const int rotations = file.add_accessor(
        file.add_view(bytes_of<float>({0, 0, 0, 1, 0, 0, h, h})), kFloat, 2, "VEC4");
    const int steps =
        file.add_accessor(file.add_view(bytes_of<float>({1, 0, 0, 2, 0, 0})), kFloat, 2, "VEC3");
    // in-tangent, value, out-tangent per key.
    const int cubic = file.add_accessor(
        file.add_view(bytes_of<float>({0, 0, 0, 1, 1, 1, 4, 4, 4, -2, -2, -2, 3, 3, 3, 0, 0, 0})),
        kFloat, 6, "VEC3");
    file.doc["animations"].push_back(
        {{"name", "wave"},
         {"samplers",
          json::array({{{"input", t01}, {"output", rotations}},
                       {{"input", t05}, {"output", steps}, {"interpolation", "STEP"}},
                       {{"input", t01}, {"output", cubic}, {"interpolation", "CUBICSPLINE"}}})},
         {"channels",
          json::array({{{"sampler", 0}, {"target", {{"node", 0}, {"path", "rotation"}}}},
                       {{"sampler", 1}, {"target", {{"node", 1}, {"path", "translation"}}}},
                       {{"sampler", 2}, {"target", {{"node", 1}, {"path", "scale"}}}}})}});
    return file;
}

// The spec's value of the hand-made animation at animation time t.
sim::Affine3d expected_tri(double t) {
    const double s = std::clamp(t, 0.0, 1.0);
    // Slerp about one axis turns at a constant rate: angle s * 90 degrees (float-rounded
    // key: its half-angle is atan2(h, h) with h = float(sqrt(0.5)), exactly 45 degrees).
    const double angle = s * sim::kPi / 2;
    const double x = t < 0.5 ? 1.0 : 2.0;
    // Hermite: (2s^3 - 3s^2 + 1) 1 + (s^3 - 2s^2 + s) 4 + (-2s^3 + 3s^2) 3 + (s^3 - s^2)(-2).
    const double scale = (2 * s * s * s - 3 * s * s + 1) + 4 * (s * s * s - 2 * s * s + s) +
                         3 * (-2 * s * s * s + 3 * s * s) - 2 * (s * s * s - s * s);
    sim::Affine3d out = sim::Affine3d::Identity();
    out.rotate(Eigen::AngleAxisd(angle, Vec3d::UnitZ()));
    out.translate(Vec3d(x, 0, 0));
    out.scale(scale);
    return out;
}

sim::SceneDesc import_animated(const sim::ClipTiming& timing,
                               std::vector<std::string>* warnings = nullptr) {
    testing::ScratchDir dir;
    GltfOptions options;
    options.animation.name = "wave";
    options.animation.timing = timing;
    sim::SceneDesc desc;
    const GltfImport result = import_gltf(animated_file().write(dir), options, "a", desc);
    if (warnings) *warnings = result.warnings;
    return desc;
}

// Float keys (the quaternion's 45 degrees to 3e-8 rad) and double arithmetic: 1e-7.
constexpr double kTransformTolerance = 1e-7;

TEST(GltfAnimation, StepLinearAndCubicSplineChannelsFollowTheSpec) {
    std::vector<std::string> warnings;
    const sim::SceneDesc desc = import_animated({}, &warnings);
    EXPECT_TRUE(warnings.empty()) << warnings.front();
    ASSERT_EQ(desc.instances.size(), 1u);
    const sim::Instance& tri = desc.instances[0];
    EXPECT_TRUE(tri.moving());
    for (double t : {-1.0, 0.0, 0.2, 0.4999, 0.5, 0.73, 1.0, 1.5}) {
        const sim::Affine3d got = tri.world_from_object_at(t);
        EXPECT_TRUE(got.matrix().isApprox(expected_tri(t).matrix(), kTransformTolerance))
            << "t = " << t << "\n"
            << got.matrix() << "\n"
            << expected_tri(t).matrix();
    }
    EXPECT_TRUE(
        tri.world_from_object.matrix().isApprox(expected_tri(0).matrix(), kTransformTolerance));
}

TEST(GltfAnimation, ClipTimingOffsetsScalesAndLoops) {
    // Animation time = offset + speed * t, wrapped into the clip's [0, 1] s.
    const sim::SceneDesc desc = import_animated({0.25, 2.0, true});
    const sim::Instance& tri = desc.instances[0];
    for (double t : {0.0, 0.1, 0.5, 0.8, 3.3}) {
        const double anim = std::fmod(0.25 + 2.0 * t, 1.0);
        EXPECT_TRUE(tri.world_from_object_at(t).matrix().isApprox(expected_tri(anim).matrix(),
                                                                  kTransformTolerance))
            << "t = " << t;
    }
}

TEST(GltfAnimation, AssetMotionCarriesTheAnimatedNodes) {
    testing::ScratchDir dir;
    GltfOptions options;
    options.animation.name = "wave";
    options.trajectory = std::make_shared<const sim::Trajectory>(
        sim::Affine3d(Eigen::Translation3d(0, 0, 5)), sim::Motion{Vec3d(1, 0, 0), Vec3d::Zero()});
    sim::SceneDesc desc;
    import_gltf(animated_file().write(dir), options, "a", desc);
    const double t = 0.3;
    const sim::Affine3d expected = Eigen::Translation3d(t, 0, 5) * expected_tri(t);
    EXPECT_TRUE(desc.instances[0].world_from_object_at(t).matrix().isApprox(expected.matrix(),
                                                                            kTransformTolerance));
}

// ---- Errors ----

std::string import_error(testing::TinyFile file, const AnimationChoice& choice) {
    testing::ScratchDir dir;
    GltfOptions options;
    options.animation = choice;
    sim::SceneDesc desc;
    return testing::message_of<AssetError>(
        [&] { import_gltf(file.write(dir), options, "a", desc); });
}

AnimationChoice named(const std::string& name) {
    AnimationChoice c;
    c.name = name;
    return c;
}

TEST(GltfAnimation, AChoiceTheFileDoesNotHaveIsAnAnimationChoiceError) {
    testing::ScratchDir dir;
    GltfOptions options;
    options.animation = named("jump");
    sim::SceneDesc desc;
    EXPECT_THROW(import_gltf(animated_file().write(dir), options, "a", desc),
                 gltf::AnimationChoiceError);
    EXPECT_EQ(import_error(animated_file(), named("jump")),
              "animation \"jump\" does not exist; the file has 0 \"wave\"");
    AnimationChoice index;
    index.index = 3;
    EXPECT_EQ(import_error(animated_file(), index),
              "animation 3 does not exist; the file has 0 \"wave\"");
}

TEST(GltfAnimation, MalformedAnimationsAreAssetErrors) {
    const AnimationChoice wave = named("wave");
    {
        testing::TinyFile f = animated_file();
        f.doc["animations"][0]["samplers"][2]["interpolation"] = "LINEAR";  // 6 values, 2 keys
        EXPECT_THAT(import_error(f, wave),
                    HasSubstr("animation 0 (\"wave\") channel 2: output has 6 values for 2 keys; "
                              "LINEAR expects 2"));
    }
    {
        testing::TinyFile f = animated_file();
        f.doc["animations"][0]["samplers"][1]["interpolation"] = "BEZIER";
        EXPECT_THAT(import_error(f, wave),
                    HasSubstr("channel 1: interpolation \"BEZIER\" is not one of LINEAR, STEP, "
                              "CUBICSPLINE"));
    }
    {
        testing::TinyFile f = animated_file();
        f.doc["nodes"][0]["matrix"] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
        EXPECT_THAT(import_error(f, wave),
                    HasSubstr("channel 0: node 0 has a matrix, which cannot be animated"));
    }
    {
        testing::TinyFile f = animated_file();
        f.doc["animations"][0]["channels"][1]["target"]["path"] = "scale";
        EXPECT_THAT(import_error(f, wave), HasSubstr("channel 2: node 1 scale is animated twice"));
    }
    {
        testing::TinyFile f = animated_file();
        f.doc["animations"][0]["channels"][0]["sampler"] = 7;
        EXPECT_THAT(import_error(f, wave),
                    HasSubstr("channel 0: sampler 7 does not exist (3 samplers)"));
    }
    {
        // Key times must increase: the second key at 0.
        testing::TinyFile f = animated_file();
        const int times =
            f.add_accessor(f.add_view(testing::bytes_of<float>({0.5f, 0.5f})), kFloat, 2, "SCALAR");
        f.doc["animations"][0]["samplers"][1]["input"] = times;
        EXPECT_THAT(
            import_error(f, wave),
            HasSubstr("channel 1: key time 0.5 (key 1) is not finite and strictly increasing"));
    }
    {
        testing::TinyFile f = animated_file();
        f.doc["nodes"][1]["children"] = {0};
        EXPECT_THAT(import_error(f, wave), HasSubstr("node 0 is its own ancestor"));
    }
}

// ---- The scene file ----

TEST(GltfAnimation, SceneFileNamesTheFieldOfAMissingAnimation) {
    testing::ScratchDir dir;
    const fs::path gltf = animated_file().write(dir, "wave.gltf");
    const std::string message = testing::message_of<sim::ConfigError>([&] {
        testing::load_scene(R"({"assets": [{"gltf": ")" + gltf.string() +
                            R"(", "gltf_animation": {"name": "jump"}}]})");
    });
    EXPECT_THAT(message, HasSubstr("/assets/0/gltf_animation"));
    EXPECT_THAT(message, HasSubstr("animation \"jump\" does not exist; the file has 0 \"wave\""));
    EXPECT_THAT(testing::message_of<sim::ConfigError>([&] {
                    testing::load_scene(R"({"assets": [{"gltf": ")" + gltf.string() +
                                        R"(", "gltf_animation": {"name": "wave", "index": 0}}]})");
                }),
                HasSubstr("give the animation's name or its index, one of the two"));
}

TEST(GltfAnimation, SceneFilePlaysTheChosenClip) {
    testing::ScratchDir dir;
    const fs::path gltf = animated_file().write(dir, "wave.gltf");
    const testing::LoadedScene l = testing::load_scene(
        R"({"assets": [{"gltf": ")" + gltf.string() +
        R"(", "name": "w", "gltf_animation": {"index": 0, "time_offset_s": 0.1, "speed": 0.5, "loop": false}}],
            "sensors": [{"name": "cam", "type": "camera", "width": 4, "height": 4,
                         "intrinsics": {"fx": 4, "fy": 4, "cx": 1.5, "cy": 1.5},
                         "pose": {"position_m": [0, 0, -5], "look_at_m": [0, 0, 0]}}]})");
    const sim::Instance& tri = l.scene->desc().instances.at(0);
    EXPECT_TRUE(tri.world_from_object_at(0.6).matrix().isApprox(expected_tri(0.4).matrix(),
                                                                kTransformTolerance));
    EXPECT_TRUE(tri.world_from_object_at(9.0).matrix().isApprox(expected_tri(1.0).matrix(),
                                                                kTransformTolerance));
}

}  // namespace
}  // namespace depthsim::scenes
