// One path-tracing pass for a whole pattern stack equals rendering every pattern on
// its own (sensors/structured_light/pattern_signals.h).

#include "sensors/structured_light/pattern_signals.h"

#include "scenes/scene_file.h"
#include "sensors/camera/camera_image.h"
#include "sensors/camera/lens.h"
#include "sensors/pixel/sensor_array.h"
#include "sensors/structured_light/projector.h"
#include "sim/emitters.h"
#include "sim/params.h"
#include "sim/rng.h"
#include "sim/scene.h"
#include "tests/support/test_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace depthsim::sensors {
namespace {

// A concave corner (a back wall and a side wall) under dim ambient light.
std::unique_ptr<sim::Scene> corner_scene() {
    const testing::ScratchDir dir;
    const std::string json = R"({"seed": 1, "objects": [
        {"shape": "plane", "size_m": [3, 3], "transform": {"translation_m": [0, 0, 1.5]},
         "material": {"base_color": [0.8, 0.7, 0.6], "roughness": 1}},
        {"shape": "plane", "size_m": [3, 3],
         "transform": {"translation_m": [0.5, 0, 1.0], "rotation_deg": [0, 90, 0]},
         "material": {"base_color": [0.6, 0.8, 0.7], "roughness": 0.5}}],
        "lights": [{"type": "ambient", "radiance_w_m2_sr": 0.05}],
        "sensors": [{"name": "unused"}]})";
    scenes::SceneFile file = scenes::load_scene_file(
        dir.write("scene.json", json),
        [](const sim::Params& block, std::size_t) { block.string("name"); });
    return std::make_unique<sim::Scene>(std::move(file.world));
}

// Renders three random patterns as one stack and each on its own with the projector
// `extra` keys; checks they agree.
void expect_stack_equals_direct_renders(const std::string& extra) {
    const auto scene = corner_scene();
    const Projector projector = read_projector(sim::Params::root(
        nlohmann::json::parse(R"({"width": 40, "height": 30, "intrinsics": {"hfov_deg": 60},
            "power_w": 0.5, "baseline_m": 0.1, "rotation_deg": [0, 10, 0])" +
                              extra + "}"),
        "test.json"));
    const sim::CameraModel model(24, 16, {20.0, 20.0, 11.5, 7.5, 0.0}, {});
    const sim::Params empty = sim::Params::root(nlohmann::json::object(), "test.json");
    const SensorArray array = read_sensor_array(empty);
    const Lens lens = read_lens(std::nullopt, model.intrinsics().fx * array.pitch_m);
    ImageSettings settings;
    settings.samples_per_pixel = 4;
    settings.path.max_bounces = 3;
    const SampleKey key{5, 2, 1};
    const sim::Affine3d world_from_camera = sim::Affine3d::Identity();
    // Three random patterns (some pixels exactly 0, which the direct render skips).
    std::vector<std::vector<float>> patterns(3, std::vector<float>(40 * 30));
    for (std::size_t k = 0; k < patterns.size(); ++k) {
        sim::RandomSequence r(9, 0, 0, sim::RngPurpose::kFixedPattern, static_cast<uint32_t>(k), 0);
        for (float& v : patterns[k]) v = r.uniform() < 0.2 ? 0.0f : static_cast<float>(r.uniform());
    }
    std::vector<const std::vector<float>*> pointers;
    for (const auto& p : patterns) pointers.push_back(&p);
    sim::SceneDesc white;
    white.lights.emplace_back(projector.light(world_from_camera, std::vector<float>(40 * 30, 1.f)));
    const sim::Emitters white_emitters(white);
    const PatternSignals stack = render_pattern_signals(
        *scene, model, lens, array, world_from_camera, settings, key, white_emitters, pointers);
    ASSERT_EQ(stack.signal_e.size(), 3u);
    double lit = 0.0;
    for (std::size_t k = 0; k < patterns.size(); ++k) {
        sim::SceneDesc desc;
        desc.lights.emplace_back(projector.light(world_from_camera, patterns[k]));
        const sim::Emitters own(desc);
        const CameraImage direct =
            render_image(*scene, model, lens, array, world_from_camera, settings, key, &own);
        for (std::size_t i = 0; i < direct.signal_e.size(); ++i) {
            // The same paths summed in another order: rounding only (1e-12 relative);
            // any difference in the random numbers used would show at O(1).
            EXPECT_NEAR(stack.signal_e[k][i], direct.signal_e[i], 1e-12 * direct.signal_e[i])
                << "pattern " << k << ", pixel " << i;
            lit += direct.signal_e[i];
        }
        // The ambient-only render is darker: the projector contributes.
        const CameraImage ambient =
            render_image(*scene, model, lens, array, world_from_camera, settings, key);
        double sum_ambient = 0.0, sum_direct = 0.0;
        for (std::size_t i = 0; i < direct.signal_e.size(); ++i) {
            sum_ambient += ambient.signal_e[i];
            sum_direct += direct.signal_e[i];
        }
        EXPECT_GT(sum_direct, 1.5 * sum_ambient) << k;
    }
    EXPECT_GT(lit, 0.0);
}

TEST(PatternSignals, EqualRenderingEachPatternOnItsOwn) { expect_stack_equals_direct_renders(""); }

TEST(PatternSignals, EqualRenderingEachPatternOnItsOwnWithPixelBlurAndDefocus) {
    // A blurred pixel's light is a weighted sum of its neighbours' (sim::pattern_footprint),
    // still linear in the pattern; 1.2 px reaches 5 px, so the hfov-60 image's border
    // light spills beyond it too. Defocus adds the aperture point's 2 dimensions.
    expect_stack_equals_direct_renders(
        R"(, "psf": {"type": "gaussian", "sigma_px": 1.2},
            "defocus": {"aperture_diameter_m": 0.01, "focus_distance_m": 0.8})");
}

}  // namespace
}  // namespace depthsim::sensors
