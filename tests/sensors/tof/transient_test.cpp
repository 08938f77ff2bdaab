// The transient pass's direct-light packets (sim/direct_light.h) against tracing every sample
// with trace_path: the same expected tap values, pixel by pixel, on a plane at a known
// distance seen through a distorted thin lens with a box filter and lit by the sensor's
// emitter and a NIR sun.

#include "sensors/tof/transient.h"

#include "sensors/tof/cw_correlation_sink.h"
#include "sensors/tof/cw_tof_config.h"
#include "sim/direct_light.h"
#include "sim/emitters.h"
#include "sim/params.h"
#include "sim/scene.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace depthsim::sensors {
namespace {

constexpr double kPlaneZ = 2.0;  // m, in front of the camera at the origin

sim::SceneDesc plane_and_sun() {
    sim::SceneDesc desc;
    sim::Material m;
    m.base_color = {0.6, 0.6, 0.6, 1.0};
    m.nir_reflectance = 0.6;
    m.roughness = 0.8;
    desc.materials.push_back(m);
    sim::TriangleMesh plane;
    const float z = static_cast<float>(kPlaneZ);
    plane.positions = {sim::Vec3f(-5, -5, z), sim::Vec3f(5, -5, z), sim::Vec3f(5, 5, z),
                       sim::Vec3f(-5, 5, z)};
    plane.triangles = {{0, 1, 2}, {0, 2, 3}};
    sim::Prototype p;
    p.geometries.push_back(plane);
    desc.prototypes.push_back(p);
    desc.instances.push_back(sim::Instance{"plane", 0, sim::Affine3d::Identity()});
    sim::DirectionalLight sun;
    sun.direction = sim::Vec3d(0.2, 0.3, 1.0).normalized();
    sun.irradiance_w_m2 = sim::make_spectrum(0.0, 0.0, 0.0, 5.0);
    desc.lights.push_back(sun);
    return desc;
}

CwTofConfig config() {
    return read_cw_tof_config(sim::Params::root(nlohmann::json::parse(R"({
        "name": "tof", "type": "tof_cw", "width": 24, "height": 16,
        "intrinsics": {"fx": 200, "fy": 200, "cx": 11.5, "cy": 7.5},
        "distortion": {"k1": -0.2, "k2": 0.05, "p1": 0.001},
        "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1], "up": [0, -1, 0]},
        "modulation_hz": [80e6, 20e6], "emitter": {"power_w": 5}, "lens": {"f_number": 1.4},
        "render": {"max_bounces": 1, "samples_per_pixel": 4}})"),
                                                "transient_test.json"));
}

struct Rendered {
    std::unique_ptr<CwCorrelationSink> sink;
    sim::PathStats stats;
};

Rendered render(const sim::Scene& scene, const CwTofConfig& c, bool packets) {
    std::vector<CorrelationTarget> targets;
    for (double f : c.modulation_hz) {
        for (double theta : c.tap_phase_rad) targets.push_back({f, theta});
    }
    const std::size_t pixels = static_cast<std::size_t>(c.camera.width) * c.camera.height;
    Rendered r;
    r.sink =
        std::make_unique<CwCorrelationSink>(pixels, targets, c.correlation, std::vector<float>{});
    sim::SceneDesc own_desc;
    own_desc.lights.emplace_back(c.emitter.light(c.camera.world_from_camera));
    const sim::Emitters own(own_desc);
    const sim::CameraModel model(c.camera.width, c.camera.height, c.camera.intrinsics,
                                 c.camera.distortion);
    TransientSettings settings = c.render;
    settings.direct_packets = packets;
    r.stats = render_transient(scene, model, c.lens, c.array, c.camera.world_from_camera, settings,
                               {7, 2, 0}, own, *r.sink);
    return r;
}

TEST(TransientDirectPackets, GiveTheExpectedTapsOfTracingEachSample) {
    const sim::Scene scene(plane_and_sun());
    const CwTofConfig c = config();
    ASSERT_TRUE(sim::direct_light_only(scene, c.render.path));
    const Rendered fast = render(scene, c, true);
    const Rendered slow = render(scene, c, false);
    // The same rays: one camera ray per sample, a shadow ray to each light where it faces.
    EXPECT_EQ(fast.stats.rays, slow.stats.rays);
    EXPECT_EQ(fast.stats.shadow_rays, slow.stats.shadow_rays);
    const std::size_t pixels = static_cast<std::size_t>(c.camera.width) * c.camera.height;
    const std::size_t targets = fast.sink->target_count();
    for (std::size_t i = 0; i < pixels; ++i) {
        // Both passes draw the same camera samples and shade them with the same code in
        // the same order; only Embree's packet traversal replaces its single-ray one. A hit
        // is refined in double precision from its triangle, so the sums agree to rounding
        // (1e-12 relative: a ray on the plane's diagonal may be given the other triangle).
        const double d = slow.sink->signal(i);
        ASSERT_GT(d, 0.0) << "pixel " << i << " sees the lit plane";
        EXPECT_NEAR(fast.sink->signal(i), d, 1e-12 * d) << i;
        EXPECT_NEAR(fast.sink->ambient(i), slow.sink->ambient(i), 1e-12 * slow.sink->ambient(i))
            << i;
        for (std::size_t t = 0; t < targets; ++t) {
            EXPECT_NEAR(fast.sink->correlated(i, t), slow.sink->correlated(i, t), 1e-12 * d)
                << "pixel " << i << " target " << t;
        }
    }
    // And the known distance: the centre pixels' 20 MHz phase is the plane's, 4 pi f z / c
    // for an emitter at the lens, to the spread of path lengths over the footprint: a pixel
    // beside the axis spans angles up to sqrt(2) / 200 rad, so its paths are at most
    // z theta^2 = 0.1 mm longer than 2 z (4e-5 rad at 20 MHz).
    std::vector<double> q(c.tap_phase_rad.size());
    for (const std::size_t i : {7u * 24u + 11u, 8u * 24u + 12u}) {
        for (std::size_t k = 0; k < q.size(); ++k) q[k] = fast.sink->correlated(i, q.size() + k);
        const double phase = demodulate_phase(q.data(), c.tap_phase_rad.data(), q.size());
        const double expected = 4.0 * sim::kPi * 20e6 * kPlaneZ / kSpeedOfLight;
        EXPECT_NEAR(std::remainder(phase - expected, 2.0 * sim::kPi), 0.0, 1e-4) << i;
    }
}

}  // namespace
}  // namespace depthsim::sensors
