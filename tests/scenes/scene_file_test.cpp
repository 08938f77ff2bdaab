// The scene-file format: the issue's example shape, transforms, shapes, defaults,
// and one test per rejected input.

#include "scenes/scene_file.h"

#include "sensors/registry.h"
#include "sim/error.h"
#include "sim/png_io.h"
#include "tests/support/test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace depthsim::scenes {
namespace {

using sim::Vec3d;
using ::testing::HasSubstr;

const char* kExampleScene = R"({
  "seed": 7,
  "assets":  [ {"gltf": "models/duck.glb", "transform": {"translation_m": [0, 0, 2], "rotation_deg": [0, 90, 0], "scale": 1.0}} ],
  "objects": [ {"shape": "plane", "size_m": [4, 3], "transform": {"translation_m": [0, 0, 3]},
                "material": {"base_color": [0.8, 0.8, 0.8], "roughness": 0.9}},
               {"shape": "sphere", "radius_m": 0.5, "transform": {"translation_m": [0.5, 0, 2]}},
               {"shape": "box", "size_m": [1, 1, 1], "transform": {"translation_m": [-1, 0, 2.5]}} ],
  "lights":  [ {"type": "point", "position_m": [0, 1.5, 1], "power_w": 20} ],
  "sensors": [ {"name": "cam", "type": "camera", "width": 640, "height": 480,
                "intrinsics": {"fx": 500, "fy": 500, "cx": 319.5, "cy": 239.5},
                "distortion": {"k1": -0.27, "k2": -0.04, "p1": 0.0018, "p2": -0.0003, "k3": 0.24},
                "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1], "up": [0, 1, 0]}} ]
})";

// Loads `text` as a scene file in `dir` (with models/duck.glb available), building
// every sensor as the CLI does.
SceneFile load_text(const testing::ScratchDir& dir, const std::string& text,
                    std::vector<std::unique_ptr<sensors::Sensor>>* built = nullptr) {
    std::filesystem::create_directories(dir / "models");
    std::filesystem::copy_file(testing::data_path("gltf/Box/glTF-Binary/Box.glb"),
                               dir / "models/duck.glb",
                               std::filesystem::copy_options::overwrite_existing);
    const auto path = dir.write("scene.json", text);
    return load_scene_file(path, [&](const sim::Params& block, std::size_t) {
        auto sensor = sensors::make_sensor(block);
        if (built) built->push_back(std::move(sensor));
    });
}

std::string load_error(const std::string& text) {
    testing::ScratchDir dir;
    try {
        load_text(dir, text);
    } catch (const sim::ConfigError& e) {
        std::string message = e.what();
        // Strip the scratch directory so tests can compare whole messages.
        const std::string prefix = (dir / "scene.json").string();
        if (message.rfind(prefix, 0) == 0) message = "scene.json" + message.substr(prefix.size());
        return message;
    }
    return "no error";
}

// A minimal valid scene with `objects` replaced.
std::string with_objects(const std::string& objects) {
    return R"({"objects": )" + objects + R"(, "sensors": [{"name": "c", "type": "camera",
        "width": 4, "height": 4, "intrinsics": {"fx": 2, "fy": 2, "cx": 1.5, "cy": 1.5},
        "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1]}}]})";
}

std::string with_sensor(const std::string& sensor) { return R"({"sensors": [)" + sensor + "]}"; }

TEST(SceneFile, LoadsTheIssueExampleShape) {
    testing::ScratchDir dir;
    std::vector<std::unique_ptr<sensors::Sensor>> built;
    const SceneFile scene = load_text(dir, kExampleScene, &built);
    EXPECT_EQ(scene.seed, 7u);
    ASSERT_EQ(built.size(), 1u);
    EXPECT_EQ(built[0]->name(), "cam");
    // 1 glTF instance + plane + sphere + box.
    EXPECT_EQ(scene.world.instances.size(), 4u);
    EXPECT_EQ(scene.world.lights.size(), 1u);
    EXPECT_EQ(scene.resolved["sensors"][0]["distortion"]["k6"], 0.0);
    EXPECT_EQ(scene.resolved["objects"][1]["material"]["roughness"], 0.5);
}

TEST(SceneFile, RotationIsAppliedXThenYThenZ) {
    testing::ScratchDir dir;
    const SceneFile scene = load_text(dir, with_objects(R"([{"shape": "sphere", "radius_m": 1,
                               "transform": {"rotation_deg": [90, 90, 0]}}])"));
    const sim::Affine3d& xf = scene.world.instances[0].world_from_object;
    // Rx(90) takes +y to +z, then Ry(90) takes +z to +x. (The other order would
    // give Ry first: +y stays +y, then Rx: +y to +z.)
    EXPECT_LT((xf * Vec3d::UnitY() - Vec3d::UnitX()).norm(), 1e-12);
}

TEST(SceneFile, ObjectsMoveByMotionOrKeyframes) {
    testing::ScratchDir dir;
    const SceneFile scene = load_text(dir, with_objects(R"([
        {"shape": "sphere", "radius_m": 1, "transform": {"translation_m": [0, 0, 5]},
         "motion": {"velocity_m_s": [1, 0, 0]}},
        {"shape": "sphere", "radius_m": 1, "animation": {"keyframes": [
            {"time_s": 0, "translation_m": [0, 0, 2]},
            {"time_s": 2, "translation_m": [4, 0, 2], "rotation_deg": [0, 90, 0], "scale": 2}]}},
        {"shape": "sphere", "radius_m": 1}])"));
    const auto& instances = scene.world.instances;
    ASSERT_EQ(instances.size(), 3u);
    EXPECT_TRUE(instances[0].moving());
    EXPECT_LT((instances[0].world_from_object_at(0.5).translation() - Vec3d(0.5, 0, 5)).norm(),
              1e-12);
    // At t = 0 the stored transform is the trajectory's.
    EXPECT_LT((instances[1].world_from_object.translation() - Vec3d(0, 0, 2)).norm(), 1e-12);
    const sim::Affine3d mid = instances[1].world_from_object_at(1.0);
    EXPECT_LT((mid.translation() - Vec3d(2, 0, 2)).norm(), 1e-12);
    // Halfway: 45 degrees about y (slerp) and scale 1.5.
    EXPECT_LT(
        (mid.linear() * Vec3d::UnitX() - 1.5 * Vec3d(std::sqrt(0.5), 0, -std::sqrt(0.5))).norm(),
        1e-12);
    EXPECT_FALSE(instances[2].moving());
}

TEST(SceneFile, AnAssetsNodesMoveTogether) {
    testing::ScratchDir dir;
    const auto with_asset = [](const std::string& asset) {
        std::string text = with_objects("[]");
        return text.insert(1, R"("assets": [)" + asset + "], ");
    };
    const SceneFile still = load_text(dir, with_asset(R"({"gltf": "models/duck.glb",
        "transform": {"translation_m": [1, 0, 3], "rotation_deg": [0, 30, 0]}})"));
    const SceneFile moving = load_text(dir, with_asset(R"({"gltf": "models/duck.glb",
        "transform": {"translation_m": [1, 0, 3], "rotation_deg": [0, 30, 0]},
        "motion": {"velocity_m_s": [0, 2, 0]}})"));
    ASSERT_EQ(still.world.instances.size(), moving.world.instances.size());
    for (std::size_t i = 0; i < still.world.instances.size(); ++i) {
        const sim::Affine3d rest = still.world.instances[i].world_from_object;
        const sim::Affine3d later = moving.world.instances[i].world_from_object_at(0.25);
        // Every node is lifted by 0.5 m and keeps its orientation.
        EXPECT_LT((later.translation() - rest.translation() - Vec3d(0, 0.5, 0)).norm(), 1e-12);
        EXPECT_LT((later.linear() - rest.linear()).norm(), 1e-12);
        EXPECT_LT((moving.world.instances[i].world_from_object.matrix() - rest.matrix()).norm(),
                  1e-12);
    }
}

TEST(SceneFileErrors, MotionAndAnimationAreChecked) {
    EXPECT_EQ(load_error(with_objects(R"([{"shape": "sphere", "radius_m": 1,
        "motion": {"velocity_m_s": [1, 0, 0]}, "animation": {"keyframes": [{"time_s": 0}]}}])")),
              "scene.json: /objects/0/animation: give either motion or animation, not both");
    EXPECT_EQ(load_error(with_objects(R"([{"shape": "sphere", "radius_m": 1,
        "transform": {"translation_m": [0, 0, 1]},
        "animation": {"keyframes": [{"time_s": 0}]}}])")),
              "scene.json: /objects/0/animation: replaces \"transform\": give the transform in "
              "the keyframes");
    EXPECT_EQ(load_error(with_objects(R"([{"shape": "sphere", "radius_m": 1,
        "animation": {"keyframes": [{"time_s": 1}, {"time_s": 1}]}}])")),
              "scene.json: /objects/0/animation/keyframes/1/time_s: must be later than the "
              "keyframe before (1 s), got 1");
    EXPECT_EQ(
        load_error(with_objects(R"([{"shape": "sphere", "radius_m": 1,
        "animation": {"keyframes": []}}])")),
        "scene.json: /objects/0/animation/keyframes: must hold at least one keyframe, got []");
    EXPECT_EQ(load_error(with_objects(R"([{"shape": "sphere", "radius_m": 1,
        "animation": {"interpolation": "linear"}}])")),
              "scene.json: /objects/0/animation/keyframes: is required");
    EXPECT_THAT(load_error(with_objects(R"([{"shape": "sphere", "radius_m": 1,
        "animation": {"keyframes": [{"time_s": 0}], "interpolation": "spline"}}])")),
                HasSubstr("/objects/0/animation/interpolation"));
    EXPECT_THAT(load_error(with_objects(R"([{"shape": "sphere", "radius_m": 1,
        "animation": {"keyframes": [{"time_s": 0, "scale": 0}]}}])")),
                HasSubstr("/objects/0/animation/keyframes/0/scale: must be > 0"));
    EXPECT_THAT(load_error(with_objects(R"([{"shape": "sphere", "radius_m": 1,
        "motion": {"speed": 1}}])")),
                HasSubstr("/objects/0/motion/speed: unknown key"));
}

TEST(SceneFile, MatrixTransformIsRowMajorAndEqualsTrs) {
    testing::ScratchDir dir;
    const SceneFile scene = load_text(dir, with_objects(R"([
            {"shape": "sphere", "radius_m": 1,
             "transform": {"translation_m": [1, 2, 3], "rotation_deg": [0, 0, 90], "scale": 2}},
            {"shape": "sphere", "radius_m": 1,
             "transform": {"matrix": [[0, -2, 0, 1], [2, 0, 0, 2], [0, 0, 2, 3], [0, 0, 0, 1]]}}])"));
    const sim::Mat4d a = scene.world.instances[0].world_from_object.matrix();
    const sim::Mat4d b = scene.world.instances[1].world_from_object.matrix();
    EXPECT_LT((a - b).norm(), 1e-12) << a << "\n\n" << b;
}

TEST(SceneFile, PlaneSpansLocalXyWithNormalAlongZ) {
    testing::ScratchDir dir;
    const SceneFile scene =
        load_text(dir, with_objects(R"([{"shape": "plane", "size_m": [4, 3]}])"));
    const auto& mesh = std::get<sim::TriangleMesh>(scene.world.prototypes[0].geometries[0]);
    for (const auto& p : mesh.positions) {
        EXPECT_FLOAT_EQ(std::abs(p.x()), 2.0f);
        EXPECT_FLOAT_EQ(std::abs(p.y()), 1.5f);
        EXPECT_EQ(p.z(), 0.0f);
    }
    for (const auto& n : mesh.normals) EXPECT_EQ(n, sim::Vec3f::UnitZ());
    // Winding agrees with the normal: (p1 - p0) x (p2 - p0) points along +z.
    const auto& t = mesh.triangles[0];
    const sim::Vec3f cross = (mesh.positions[t[1]] - mesh.positions[t[0]])
                                 .cross(mesh.positions[t[2]] - mesh.positions[t[0]]);
    EXPECT_GT(cross.z(), 0.0f);
}

TEST(SceneFile, BoxFacesPointOutward) {
    testing::ScratchDir dir;
    const SceneFile scene =
        load_text(dir, with_objects(R"([{"shape": "box", "size_m": [1, 2, 3]}])"));
    const auto& mesh = std::get<sim::TriangleMesh>(scene.world.prototypes[0].geometries[0]);
    ASSERT_EQ(mesh.triangles.size(), 12u);
    for (const auto& t : mesh.triangles) {
        const sim::Vec3f a = mesh.positions[t[0]], b = mesh.positions[t[1]],
                         c = mesh.positions[t[2]];
        const sim::Vec3f centre = (a + b + c) / 3.0f;
        EXPECT_GT((b - a).cross(c - a).dot(centre), 0.0f) << "winding faces outward";
        EXPECT_GT(mesh.normals[t[0]].dot(centre), 0.0f) << "normal faces outward";
        EXPECT_LE(centre.cwiseAbs().maxCoeff(), 1.5f);
    }
}

TEST(SceneFile, AssetPathsAreRelativeToTheSceneFile) {
    testing::ScratchDir dir;
    std::filesystem::create_directories(dir / "sub");
    // Load from a different working directory: only the scene's folder matters.
    const auto cwd = std::filesystem::current_path();
    std::filesystem::current_path("/");
    EXPECT_NO_THROW(load_text(dir, kExampleScene));
    std::filesystem::current_path(cwd);
}

TEST(SceneFileErrors, UnknownTopLevelKey) {
    EXPECT_EQ(load_error(R"({"sensor": []})"),
              "scene.json: /sensor: unknown key, expected one of: $schema, assets, description, "
              "frames, lights, objects, seed, sensors");
}

TEST(SceneFileErrors, UnknownKeyInObject) {
    EXPECT_EQ(load_error(with_objects(R"([{"shape": "sphere", "radius_m": 1, "colour": 3}])")),
              "scene.json: /objects/0/colour: unknown key, expected one of: animation, "
              "material, motion, name, radius_m, shape, transform");
}

TEST(SceneFileErrors, UnknownKeyInMaterialAndTransform) {
    EXPECT_THAT(load_error(with_objects(R"([{"shape": "sphere", "radius_m": 1,
                                             "material": {"albedo": 1}}])")),
                HasSubstr("/objects/0/material/albedo: unknown key"));
    EXPECT_THAT(load_error(with_objects(R"([{"shape": "sphere", "radius_m": 1,
                                             "transform": {"translate": [1, 2, 3]}}])")),
                HasSubstr("/objects/0/transform/translate: unknown key"));
}

TEST(SceneFileErrors, NonPositiveSizes) {
    EXPECT_EQ(load_error(with_objects(R"([{"shape": "sphere", "radius_m": -1}])")),
              "scene.json: /objects/0/radius_m: must be > 0, got -1");
    EXPECT_EQ(load_error(with_objects(R"([{"shape": "plane", "size_m": [4, 0]}])")),
              "scene.json: /objects/0/size_m/1: must be > 0, got 0");
    EXPECT_EQ(load_error(with_objects(R"([{"shape": "box", "size_m": [1, 1]}])")),
              "scene.json: /objects/0/size_m: must be an array of 3 numbers, each > 0, got [1,1]");
}

TEST(SceneFileErrors, NonFiniteSize) {
    EXPECT_EQ(load_error(with_objects(R"([{"shape": "sphere", "radius_m": 1e400}])")),
              "scene.json: /objects/0/radius_m: must be a finite number, got '1e400'");
}

TEST(SceneFileErrors, UnknownShapeAndLight) {
    EXPECT_EQ(load_error(with_objects(R"([{"shape": "cone"}])")),
              "scene.json: /objects/0/shape: must be one of \"plane\", \"box\", \"sphere\", "
              "\"disc\", got \"cone\"");
    EXPECT_THAT(load_error(R"({"lights": [{"type": "laser"}], "sensors": []})"),
                HasSubstr("/lights/0/type: must be one of \"point\", \"spot\", \"directional\", "
                          "\"ambient\", \"projector\""));
}

TEST(SceneFileErrors, MaterialOutOfRange) {
    EXPECT_EQ(load_error(with_objects(R"([{"shape": "sphere", "radius_m": 1,
                                           "material": {"roughness": 1.5}}])")),
              "scene.json: /objects/0/material/roughness: must be in [0, 1], got 1.5");
}

TEST(SceneFileErrors, MatrixTogetherWithTrsAndSingularMatrix) {
    EXPECT_THAT(load_error(with_objects(R"([{"shape": "sphere", "radius_m": 1,
        "transform": {"matrix": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]], "scale": 2}}])")),
                HasSubstr("/objects/0/transform/scale: give either matrix or"));
    EXPECT_THAT(load_error(with_objects(R"([{"shape": "sphere", "radius_m": 1,
        "transform": {"matrix": [[1,0,0,0],[0,0,0,0],[0,0,1,0],[0,0,0,1]]}}])")),
                HasSubstr("/objects/0/transform/matrix: must be invertible"));
}

TEST(SceneFileErrors, SensorsRequired) {
    EXPECT_EQ(load_error(R"({"objects": []})"),
              "scene.json: /sensors: is required (an array of sensor objects)");
    EXPECT_EQ(load_error(R"({"sensors": []})"),
              "scene.json: /sensors: must list at least one sensor");
}

TEST(SceneFileErrors, UnknownSensorType) {
    EXPECT_EQ(load_error(with_sensor(R"({"name": "l", "type": "lidar"})")),
              "scene.json: /sensors/0/type: unknown sensor type, expected one of \"camera\", "
              "\"stereo\", \"tof_cw\", \"tof_pulsed\", \"structured_light\", got \"lidar\"");
}

TEST(SceneFileErrors, BadIntrinsics) {
    const auto camera = [](const std::string& intrinsics) {
        return with_sensor(R"({"name": "c", "type": "camera", "width": 8, "height": 8,
            "intrinsics": )" +
                           intrinsics +
                           R"(, "pose": {"position_m": [0,0,0], "look_at_m": [0,0,1]}})");
    };
    EXPECT_EQ(load_error(camera(R"({"fx": -5, "fy": 5, "cx": 3.5, "cy": 3.5})")),
              "scene.json: /sensors/0/intrinsics/fx: must be > 0, got -5");
    EXPECT_EQ(load_error(camera(R"({"fx": 5, "fy": 0, "cx": 3.5, "cy": 3.5})")),
              "scene.json: /sensors/0/intrinsics/fy: must be > 0, got 0");
    EXPECT_EQ(load_error(camera(R"({"fx": 5, "fy": 5, "cx": 1e999, "cy": 3.5})")),
              "scene.json: /sensors/0/intrinsics/cx: must be a finite number, got '1e999'");
    EXPECT_EQ(load_error(camera(R"({"fx": 5, "fy": 5, "cy": 3.5})")),
              "scene.json: /sensors/0/intrinsics/cx: is required");
    EXPECT_EQ(load_error(camera(R"({"hfov_deg": 180})")),
              "scene.json: /sensors/0/intrinsics/hfov_deg: must be in (0, 180), got 180");
}

TEST(SceneFileErrors, BadImageSizeAndName) {
    EXPECT_EQ(load_error(with_sensor(R"({"name": "c", "type": "camera", "width": 0})")),
              "scene.json: /sensors/0/width: must be an integer in [1, 32768], got 0");
    EXPECT_THAT(load_error(with_sensor(R"({"name": "../x", "type": "camera"})")),
                HasSubstr("/sensors/0/name: must be 1-128 letters"));
}

TEST(SceneFileErrors, DegeneratePose) {
    const auto camera = [](const std::string& pose) {
        return with_sensor(R"({"name": "c", "type": "camera", "width": 8, "height": 8,
            "intrinsics": {"fx": 5, "fy": 5, "cx": 3.5, "cy": 3.5}, "pose": )" +
                           pose + "}");
    };
    EXPECT_EQ(load_error(camera(R"({"position_m": [1,2,3], "look_at_m": [1,2,3]})")),
              "scene.json: /sensors/0/pose/look_at_m: must differ from position_m");
    EXPECT_EQ(load_error(camera(R"({"position_m": [0,0,0], "look_at_m": [0,5,0]})")),
              "scene.json: /sensors/0/pose/up: must not be parallel to the view direction");
    EXPECT_THAT(
        load_error(camera(R"({"world_from_camera": [[2,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]})")),
        HasSubstr("/sensors/0/pose/world_from_camera: must be a rigid transform"));
}

std::string with_light(const std::string& light) {
    return R"({"lights": [)" + light + R"(], "sensors": [{"name": "c", "type": "camera",
        "width": 4, "height": 4, "intrinsics": {"fx": 2, "fy": 2, "cx": 1.5, "cy": 1.5},
        "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1]}}]})";
}

TEST(SceneFileLights, EveryTypeLoadsWithItsBand) {
    testing::ScratchDir dir;
    const SceneFile scene = load_text(dir, with_light(R"(
        {"type": "point", "position_m": [0, 1, 0], "power_w": 2, "color": [1, 0.5, 0]},
        {"type": "point", "position_m": [0, 1, 0], "power_w": 3, "band": "nir", "wavelength_nm": 940,
         "profile": {"type": "cosine", "axis": [0, -1, 0], "exponent": 2}},
        {"type": "spot", "position_m": [0, 2, 0], "direction": [0, -1, 0], "power_w": 5,
         "inner_angle_deg": 10, "outer_angle_deg": 20},
        {"type": "directional", "direction": [0, -1, 0], "irradiance_w_m2": 100},
        {"type": "ambient", "radiance_w_m2_sr": 0.1, "band": "nir"},
        {"type": "projector", "width": 8, "height": 6, "intrinsics": {"hfov_deg": 40},
         "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1]}, "power_w": 1})"));
    ASSERT_EQ(scene.world.lights.size(), 6u);
    const auto& rgb = std::get<sim::PointLight>(scene.world.lights[0]);
    EXPECT_EQ(rgb.power_w[sim::kGreen], 1.0);
    EXPECT_EQ(rgb.power_w[sim::kNir], 0.0);
    const auto& ir = std::get<sim::PointLight>(scene.world.lights[1]);
    EXPECT_EQ(ir.power_w[sim::kNir], 3.0);
    EXPECT_EQ(ir.power_w[sim::kRed], 0.0);
    EXPECT_EQ(ir.profile.kind, sim::EmissionProfile::Kind::kCosinePower);
    const auto& spot = std::get<sim::PointLight>(scene.world.lights[2]);
    EXPECT_EQ(spot.profile.kind, sim::EmissionProfile::Kind::kSpot);
    EXPECT_NEAR(spot.profile.outer_rad, sim::radians(20.0), 1e-15);
    const auto& projector = std::get<sim::ProjectorLight>(scene.world.lights[5]);
    EXPECT_EQ(projector.pattern.size(), 48u);
    EXPECT_EQ(projector.pattern[0], 1.0f) << "uniform white by default";
}

TEST(SceneFileLights, ProjectorReadsItsPatternImage) {
    testing::ScratchDir dir;
    // A 4x2 grey PNG written with OpenImageIO's own writer through depthsim's.
    const std::vector<std::uint8_t> grey = {0, 255, 0, 255, 255, 0, 255, 0};
    std::vector<std::uint8_t> rgb;
    for (std::uint8_t g : grey) rgb.insert(rgb.end(), {g, g, g});
    sim::write_png(dir / "stripes.png", 4, 2, 3, rgb);
    const SceneFile scene = load_text(dir, with_light(R"({"type": "projector", "width": 4,
        "height": 2, "intrinsics": {"hfov_deg": 40}, "pose": {"position_m": [0, 0, 0],
        "look_at_m": [0, 0, 1]}, "power_w": 1, "pattern": {"image": "stripes.png"}})"));
    const auto& p = std::get<sim::ProjectorLight>(scene.world.lights[0]);
    for (int i = 0; i < 8; ++i) EXPECT_EQ(p.pattern[i], grey[i] / 255.0f) << i;
}

TEST(SceneFileErrors, BadLights) {
    EXPECT_EQ(load_error(with_light(R"({"type": "spot", "position_m": [0, 0, 0],
        "direction": [0, 0, 1], "power_w": 1, "inner_angle_deg": 30, "outer_angle_deg": 20})")),
              "scene.json: /lights/0/inner_angle_deg: must be < outer_angle_deg (20), got 30");
    EXPECT_EQ(
        load_error(with_light(R"({"type": "point", "position_m": [0, 0, 0], "power_w": -1})")),
        "scene.json: /lights/0/power_w: must be >= 0, got -1");
    EXPECT_EQ(load_error(with_light(R"({"type": "point", "position_m": [0, 0, 0], "power_w": 1,
        "band": "nir", "color": [1, 0, 0]})")),
              "scene.json: /lights/0/color: applies to the visible band only");
    EXPECT_EQ(load_error(with_light(R"({"type": "point", "position_m": [0, 0, 0], "power_w": 1,
        "wavelength_nm": 850})")),
              "scene.json: /lights/0/wavelength_nm: applies to band \"nir\" only");
    EXPECT_EQ(load_error(with_light(R"({"type": "point", "position_m": [0, 0, 0], "power_w": 1,
        "band": "uv"})")),
              "scene.json: /lights/0/band: must be one of \"visible\", \"nir\", got \"uv\"");
    EXPECT_EQ(load_error(with_light(R"({"type": "directional", "direction": [0, 0, 0],
        "irradiance_w_m2": 1})")),
              "scene.json: /lights/0/direction: must be a non-zero vector, got [0,0,0]");
    EXPECT_THAT(load_error(with_light(R"({"type": "point", "position_m": [0, 0, 0], "power_w": 1,
        "profile": {"type": "table", "axis": [0, 0, 1], "angles_deg": [0, 30, 20],
                    "relative_intensity": [1, 1, 0]}})")),
                HasSubstr("/lights/0/profile/angles_deg: must increase strictly from 0"));
    EXPECT_THAT(load_error(with_light(R"({"type": "point", "position_m": [0, 0, 0], "power_w": 1,
        "profile": {"type": "table", "axis": [0, 0, 1], "angles_deg": [0, 30],
                    "relative_intensity": [1]}})")),
                HasSubstr("/lights/0/profile/relative_intensity: must be an array of 2 values"));
    EXPECT_THAT(load_error(with_light(R"({"type": "point", "position_m": [0, 0, 0], "power_w": 1,
        "profile": {"type": "cosine", "exponent": 2}})")),
                HasSubstr("/lights/0/profile/axis: is required"));
    EXPECT_THAT(load_error(with_light(R"({"type": "projector", "width": 4, "height": 2,
        "intrinsics": {"hfov_deg": 40}, "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1]},
        "power_w": 1, "pattern": {"image": "missing.png"}})")),
                HasSubstr("/lights/0/pattern/image: cannot read \"missing.png\""));
}

TEST(SceneFileErrors, ProjectorPatternOfTheWrongSize) {
    testing::ScratchDir dir;
    std::vector<std::uint8_t> rgb(3 * 3 * 3, 128);
    sim::write_png(dir / "small.png", 3, 3, 3, rgb);
    try {
        load_text(dir, with_light(R"({"type": "projector", "width": 4, "height": 2,
            "intrinsics": {"hfov_deg": 40}, "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1]},
            "power_w": 1, "pattern": {"image": "small.png"}})"));
        FAIL() << "no error";
    } catch (const sim::ConfigError& e) {
        EXPECT_THAT(e.what(), HasSubstr("/lights/0/pattern/image: \"small.png\" is 3x3, the "
                                        "projector is 4x2"));
    }
}

TEST(SceneFileErrors, BadMaterialEmissionAndModel) {
    EXPECT_EQ(load_error(with_objects(R"([{"shape": "sphere", "radius_m": 1,
        "material": {"model": "glass"}}])")),
              "scene.json: /objects/0/material/model: must be one of \"gltf\", \"lambertian\", "
              "\"mirror\", \"absorber\", got \"glass\"");
    EXPECT_EQ(load_error(with_objects(R"([{"shape": "sphere", "radius_m": 1,
        "material": {"emission_w_m2_sr": [1, -1, 0]}}])")),
              "scene.json: /objects/0/material/emission_w_m2_sr/1: must be >= 0, got -1");
    EXPECT_EQ(load_error(with_objects(R"([{"shape": "sphere", "radius_m": 1,
        "material": {"nir_reflectance": 1.5}}])")),
              "scene.json: /objects/0/material/nir_reflectance: must be in [0, 1], got 1.5");
}

TEST(SceneFileErrors, BadCameraOpticsAndSensor) {
    const auto camera = [](const std::string& extra) {
        return with_sensor(R"({"name": "c", "type": "camera", "width": 8, "height": 8,
            "intrinsics": {"fx": 5, "fy": 5, "cx": 3.5, "cy": 3.5},
            "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1]}, )" +
                           extra + "}");
    };
    EXPECT_EQ(load_error(camera(R"("lens": {"model": "thin_lens"})")),
              "scene.json: /sensors/0/lens/focus_distance_m: is required");
    EXPECT_EQ(load_error(camera(R"("lens": {"f_number": 2, "aperture_diameter_m": 0.001})")),
              "scene.json: /sensors/0/lens/f_number: give either f_number or aperture_diameter_m, "
              "not both");
    EXPECT_EQ(load_error(camera(R"("lens": {"f_number": 0})")),
              "scene.json: /sensors/0/lens/f_number: must be > 0, got 0");
    EXPECT_EQ(load_error(camera(R"("lens": {"focus_distance_m": 2})")),
              "scene.json: /sensors/0/lens/focus_distance_m: applies to model \"thin_lens\" only");
    EXPECT_EQ(load_error(camera(R"("lens": {"transmission": 1.2})")),
              "scene.json: /sensors/0/lens/transmission: must be in [0, 1], got 1.2");
    EXPECT_EQ(load_error(camera(R"("exposure_s": 0)")),
              "scene.json: /sensors/0/exposure_s: must be > 0, got 0");
    EXPECT_EQ(load_error(camera(R"("render": {"samples_per_pixel": 0})")),
              "scene.json: /sensors/0/render/samples_per_pixel: must be an integer in [1, 65536], "
              "got 0");
    EXPECT_EQ(load_error(camera(R"("render": {"pixel_filter": "gauss"})")),
              "scene.json: /sensors/0/render/pixel_filter: must be one of \"box\", \"point\", got "
              "\"gauss\"");
    EXPECT_EQ(load_error(camera(R"("pixel": {"color_filter": "RGBW"})")),
              "scene.json: /sensors/0/pixel/color_filter: must be one of \"mono\", \"RGGB\", "
              "\"BGGR\", \"GRBG\", \"GBRG\", got \"RGBW\"");
    EXPECT_EQ(load_error(camera(R"("pixel": {"quantum_efficiency": {"R": 1.5}})")),
              "scene.json: /sensors/0/pixel/quantum_efficiency/R: must be in [0, 1], got 1.5");
    EXPECT_EQ(load_error(camera(R"("pixel": {"fill_factor": 0})")),
              "scene.json: /sensors/0/pixel/fill_factor: must be in (0, 1], got 0");
    EXPECT_THAT(load_error(camera(R"("pixel": {"pitch": 3e-6})")),
                HasSubstr("/sensors/0/pixel/pitch: unknown key"));
    EXPECT_EQ(load_error(camera(R"("image": false, "ground_truth": false)")),
              "scene.json: /sensors/0/image: image and ground_truth cannot both be false");
}

TEST(SceneFileErrors, BadGroundTruthChannels) {
    const auto camera = [](const std::string& extra) {
        return with_sensor(R"({"name": "c", "type": "camera", "width": 8, "height": 8,
            "intrinsics": {"fx": 5, "fy": 5, "cx": 3.5, "cy": 3.5},
            "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1]}, )" +
                           extra + "}");
    };
    const std::string expected =
        "scene.json: /sensors/0/ground_truth_channels: must be a non-empty array of distinct "
        "names from [\"Z\",\"range\",\"P\",\"N\",\"uv\",\"instance\",\"material\"], got ";
    EXPECT_EQ(load_error(camera(R"("ground_truth_channels": ["Z", "depth"])")),
              expected + "\"depth\"");
    EXPECT_EQ(load_error(camera(R"("ground_truth_channels": [])")), expected + "[]");
    EXPECT_EQ(load_error(camera(R"("ground_truth_channels": "Z")")), expected + "\"Z\"");
    EXPECT_EQ(load_error(camera(R"("ground_truth_channels": ["N", 3])")), expected + "3");
    EXPECT_EQ(load_error(camera(R"("ground_truth_channels": ["N", "uv", "N"])")),
              expected + "\"N\" twice");
    EXPECT_EQ(load_error(camera(R"("ground_truth": false, "ground_truth_channels": ["Z"])")),
              "scene.json: /sensors/0/ground_truth_channels: needs \"ground_truth\": true");
    EXPECT_EQ(load_error(camera(R"("ground_truth": false, "flow": true)")),
              "scene.json: /sensors/0/flow: needs \"ground_truth\": true");
    EXPECT_EQ(load_error(camera(R"("ground_truth": false, "motion_blur_mask": true)")),
              "scene.json: /sensors/0/motion_blur_mask: needs \"ground_truth\": true");
    EXPECT_EQ(load_error(camera(R"("readout_s": -1)")),
              "scene.json: /sensors/0/readout_s: must be >= 0, got -1");
    // A camera's key: a stereo rig's views render every channel.
    EXPECT_THAT(load_error(with_sensor(R"({"name": "r", "type": "stereo", "width": 8,
        "height": 8, "intrinsics": {"fx": 5, "fy": 5, "cx": 3.5, "cy": 3.5},
        "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1]}, "baseline_m": 0.1,
        "ground_truth_channels": ["Z"]})")),
                HasSubstr("/sensors/0/ground_truth_channels: unknown key"));
}

TEST(SceneFileErrors, MissingAsset) {
    EXPECT_EQ(load_error(R"({"assets": [{"gltf": "models/missing.glb"}], "sensors": []})"),
              "scene.json: /assets/0/gltf: cannot load \"models/missing.glb\": file not found");
}

}  // namespace
}  // namespace depthsim::scenes
