// scenes/scene.schema.json agrees with the loader: every scene the project ships
// validates, and inputs the loader rejects for their shape are rejected by the
// schema too. Runs Debian's python3-jsonschema.

#include "tests/support/test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

namespace depthsim::testing {
namespace {

namespace fs = std::filesystem;

struct Validation {
    int exit_code;
    std::string output;
};

Validation validate(const std::vector<fs::path>& files) {
    std::string command = "/usr/bin/python3 '" +
                          source_path("tests/scenes/validate_schema.py").string() + "' '" +
                          source_path("scenes/scene.schema.json").string() + "'";
    for (const fs::path& f : files) command += " '" + f.string() + "'";
    command += " 2>&1";
    Validation v{-1, {}};
    FILE* pipe = ::popen(command.c_str(), "r");
    if (pipe == nullptr) return v;
    char buffer[4096];
    while (std::fgets(buffer, sizeof buffer, pipe)) v.output += buffer;
    const int status = ::pclose(pipe);
    v.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return v;
}

std::vector<fs::path> shipped_scenes() {
    std::vector<fs::path> files;
    for (const char* folder : {"scenes/builtin", "examples"}) {
        for (const auto& e : fs::directory_iterator(source_path(folder))) {
            if (e.path().extension() == ".json") files.push_back(e.path());
        }
    }
    std::sort(files.begin(), files.end());
    return files;
}

TEST(SceneSchema, EveryShippedSceneValidates) {
    const auto files = shipped_scenes();
    ASSERT_GE(files.size(), 2u);
    const Validation v = validate(files);
    EXPECT_EQ(v.exit_code, 0) << v.output;
}

TEST(SceneSchema, RejectsWhatTheLoaderRejects) {
    ScratchDir dir;
    const std::string camera = R"({"name": "c", "type": "camera", "width": 8, "height": 8,
        "intrinsics": {"fx": 5, "fy": 5, "cx": 3.5, "cy": 3.5},
        "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1]}})";
    std::vector<std::pair<std::string, std::string>> cases = {
        {"valid", R"({"sensors": [)" + camera + "]}"},
        {"unknown_top_key", R"({"sensor": [], "sensors": [)" + camera + "]}"},
        {"no_sensors", R"({"objects": []})"},
        {"negative_radius",
         R"({"objects": [{"shape": "sphere", "radius_m": -1}], "sensors": [)" + camera + "]}"},
        {"plane_size_3",
         R"({"objects": [{"shape": "plane", "size_m": [1, 2, 3]}], "sensors": [)" + camera + "]}"},
        {"unknown_object_key",
         R"({"objects": [{"shape": "box", "size_m": [1, 1, 1], "colour": 1}], "sensors": [)" +
             camera + "]}"},
        {"matrix_and_scale",
         R"({"objects": [{"shape": "box", "size_m": [1, 1, 1], "transform": {"scale": 2,
            "matrix": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}}], "sensors": [)" +
             camera + "]}"},
        {"unknown_sensor_type", R"({"sensors": [{"name": "l", "type": "lidar"}]})"},
        {"negative_fx", R"({"sensors": [)" +
                            std::string(camera).replace(camera.find("\"fx\": 5"), 7, "\"fx\": -5") +
                            "]}"},
        {"point_light_without_power",
         R"({"lights": [{"type": "point", "position_m": [0, 0, 0]}], "sensors": [)" + camera +
             "]}"},
    };
    const std::string rig = R"({"name": "r", "type": "stereo", "width": 8, "height": 8,
        "intrinsics": {"fx": 5, "fy": 5, "cx": 3.5, "cy": 3.5},
        "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1]})";
    const std::vector<std::pair<std::string, std::string>> stereo_cases = {
        {"valid_rig", R"({"sensors": [)" + rig + R"(, "baseline_m": 0.1, "middlebury": true}]})"},
        {"valid_texture", R"({"objects": [{"shape": "plane", "size_m": [1, 1], "material":
            {"texture": {"type": "stripes", "axis": "v", "duty": 0.2}}}], "sensors": [)" +
                              camera + "]}"},
        {"rig_without_baseline", R"({"sensors": [)" + rig + "}]}"},
        {"valid_ground_truth_channels", R"({"sensors": [)" + camera.substr(0, camera.size() - 1) +
                                            R"(, "ground_truth_channels": ["Z", "N"]}]})"},
        {"ground_truth_channel_unknown", R"({"sensors": [)" + camera.substr(0, camera.size() - 1) +
                                             R"(, "ground_truth_channels": ["depth"]}]})"},
        {"rig_ground_truth_channels",
         R"({"sensors": [)" + rig + R"(, "baseline_m": 0.1, "ground_truth_channels": ["Z"]}]})"},
        {"rig_unknown_key", R"({"sensors": [)" + rig + R"(, "baseline_m": 0.1, "verge": 1}]})"},
        {"rig_disc_unknown_key",
         R"({"sensors": [)" + rig + R"(, "baseline_m": 0.1, "disc": {"gap": 1}}]})"},
        {"texture_with_base_color", R"({"objects": [{"shape": "plane", "size_m": [1, 1], "material":
            {"base_color": [1, 1, 1], "texture": {"type": "checker"}}}], "sensors": [)" +
                                        camera + "]}"},
        {"texture_unknown_type", R"({"objects": [{"shape": "plane", "size_m": [1, 1], "material":
            {"texture": {"type": "dots"}}}], "sensors": [)" +
                                     camera + "]}"},
    };
    for (const auto& [name, text] : stereo_cases) cases.emplace_back(name, text);
    for (const auto& [name, text] : cases) {
        const Validation v = validate({dir.write(name + ".json", text)});
        EXPECT_EQ(v.exit_code, name.starts_with("valid") ? 0 : 1) << name << ": " << v.output;
    }
}

}  // namespace
}  // namespace depthsim::testing
