// The material "texture" block: every key read into the procedural texture, and
// every rejected input named by its JSON path in one line.

#include "scenes/scene_file.h"
#include "sim/error.h"
#include "tests/support/error_message.h"
#include "tests/support/test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace depthsim::scenes {
namespace {

using ::testing::HasSubstr;

SceneFile load_material(const std::string& material) {
    const testing::ScratchDir dir;
    return load_scene_file(dir.write("scene.json", R"({"objects": [{"shape": "plane",
        "size_m": [1, 1], "material": )" + material + R"(}], "sensors": [{}]})"),
                           [](const sim::Params&, std::size_t) {});
}

std::string error_of(const std::string& material) {
    return testing::message_of<sim::ConfigError>([&] { load_material(material); });
}

TEST(TextureBlock, ReadsEveryKey) {
    const SceneFile s = load_material(R"({"texture": {"type": "stripes", "space": "object",
        "axis": "z", "period": 0.3, "duty": 0.25, "color0": [0, 0.5, 1], "color1": [1, 1, 0],
        "roughness": [0.2, 0.9], "nir_reflectance": [0.1, 0.7]}})");
    const sim::ProceduralTexture& t = s.world.materials.at(0).procedural;
    EXPECT_EQ(t.kind, sim::ProceduralTexture::Kind::kStripes);
    EXPECT_EQ(t.space, sim::TextureSpace::kObject);
    EXPECT_EQ(t.axis, 2);
    EXPECT_EQ(t.period, 0.3);
    EXPECT_EQ(t.duty, 0.25);
    EXPECT_EQ(t.color0, sim::Vec3d(0, 0.5, 1));
    EXPECT_EQ(t.color1, sim::Vec3d(1, 1, 0));
    EXPECT_TRUE(t.mix_roughness);
    EXPECT_EQ(t.roughness, sim::Vec2d(0.2, 0.9));
    EXPECT_TRUE(t.mix_nir);
    EXPECT_EQ(t.nir_reflectance, sim::Vec2d(0.1, 0.7));

    const SceneFile n = load_material(
        R"({"texture": {"type": "value_noise", "scale": 0.2, "octaves": 3, "gain": 0.7, "seed": 9}})");
    const sim::ProceduralTexture& v = n.world.materials.at(0).procedural;
    EXPECT_EQ(v.kind, sim::ProceduralTexture::Kind::kValueNoise);
    EXPECT_EQ(v.space, sim::TextureSpace::kUv);
    EXPECT_EQ(v.scale, 0.2);
    EXPECT_EQ(v.octaves, 3);
    EXPECT_EQ(v.gain, 0.7);
    EXPECT_EQ(v.seed, 9u);
    EXPECT_FALSE(v.mix_roughness);
    EXPECT_EQ(n.resolved["objects"][0]["material"]["texture"]["color0"][0], 0.1);
}

TEST(TextureBlock, RejectsBadKeysWithTheirPath) {
    const std::string at = "/objects/0/material/texture/";
    EXPECT_THAT(error_of(R"({"texture": {"type": "checker", "duty": 0.5}})"),
                HasSubstr(at + "duty: unknown key"));
    EXPECT_THAT(error_of(R"({"texture": {"type": "dots"}})"),
                HasSubstr(at + "type: must be one of"));
    EXPECT_THAT(error_of(R"({"texture": {"type": "stripes", "axis": "z"}})"),
                HasSubstr(at + "axis: must be one of"));
    EXPECT_THAT(error_of(R"({"texture": {"type": "stripes", "duty": 1}})"),
                HasSubstr(at + "duty: must be in (0, 1), got 1"));
    EXPECT_THAT(error_of(R"({"texture": {"type": "checker", "period": 0}})"),
                HasSubstr(at + "period: must be > 0, got 0"));
    EXPECT_THAT(error_of(R"({"texture": {"type": "value_noise", "octaves": 17}})"),
                HasSubstr(at + "octaves: must be"));
    EXPECT_THAT(error_of(R"({"texture": {"type": "value_noise", "gain": 0}})"),
                HasSubstr(at + "gain: must be"));
    EXPECT_THAT(error_of(R"({"texture": {"type": "checker", "color1": [2, 0, 0]}})"),
                HasSubstr(at + "color1"));
    EXPECT_THAT(error_of(R"({"texture": {"type": "checker", "roughness": [0.5]}})"),
                HasSubstr(at + "roughness"));
    EXPECT_THAT(error_of(R"({"texture": {"type": "checker", "space": "screen"}})"),
                HasSubstr(at + "space: must be one of"));
    EXPECT_THAT(error_of(R"({"texture": {"space": "uv"}})"), HasSubstr(at + "type: is required"));
    EXPECT_THAT(error_of(R"({"base_color": [1, 0, 0], "texture": {"type": "checker"}})"),
                HasSubstr("/objects/0/material/base_color: cannot be given with \"texture\""));
    EXPECT_THAT(error_of(R"({"texture": "checker"})"), HasSubstr("/objects/0/material/texture"));
}

}  // namespace
}  // namespace depthsim::scenes
