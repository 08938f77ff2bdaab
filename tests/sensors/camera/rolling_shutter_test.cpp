// Rolling shutter (a camera's "readout_s", sensors/camera/camera_view.h): row j's exposure
// starts j * readout / height after row 0's, so a vertical edge moving across the image
// is skewed by v * readout; the image and the ground truth of every row follow the same
// row times, whether the edge or the camera moves; flow under a rolling shutter is the
// displacement over one frame period from each row's own time.

#include "sim/scene.h"
#include "tests/support/scene_loading.h"

#include <gtest/gtest.h>

#include <cmath>

namespace depthsim::sensors {
namespace {

constexpr int kWidth = 64, kHeight = 48;
constexpr double kFx = 100.0, kCx = 31.5;
constexpr double kReadout = 0.01;       // s for the 48 rows
constexpr double kExposure = 1e-5;      // s: the edge moves 0.008 px during it
constexpr double kSpeed = 16.0;         // m/s
constexpr double kDepth = 2.0;          // m
constexpr double kEdgeAtZero = 0.0013;  // m: the edge never lands on a pixel centre

// A camera whose axes are the world's (image x right = world +x), 64 x 48 px, fx = 100, the
// point filter, emission only, the rolling shutter of `readout_s`.
std::string camera(double readout_s, const std::string& extra = "") {
    return R"({"name": "cam", "type": "camera", "width": 64, "height": 48,
        "intrinsics": {"fx": 100, "fy": 100, "cx": 31.5, "cy": 23.5},
        "pose": {"position_m": [0, 0, 0], "look_at_m": [0, 0, 1], "up": [0, -1, 0]},
        "exposure_s": 1e-5, "readout_s": )" +
           std::to_string(readout_s) +
           R"(, "render": {"samples_per_pixel": 4, "max_bounces": 0, "pixel_filter": "point"})" +
           extra + "}";
}

// An emitter filling x >= edge at z = 2, moving at `velocity_x` m/s.
std::string lamp(double edge_m, double velocity_x) {
    return R"({"shape": "plane", "size_m": [20, 20], "name": "lamp",
        "transform": {"translation_m": [)" +
           std::to_string(edge_m + 10.0) + R"(, 0, 2]},
        "material": {"emission_w_m2_sr": 1, "base_color": [0, 0, 0]},
        "motion": {"velocity_m_s": [)" +
           std::to_string(velocity_x) + ", 0, 0]}}";
}

sim::Frame render(const std::string& objects, const std::string& camera_block) {
    const testing::LoadedScene l = testing::load_scene(R"({"objects": [)" + objects +
                                                       R"(], "sensors": [)" + camera_block + "]}");
    FrameRequest request;
    request.seed = 5;
    request.frame_period_s = 0.05;
    return std::move(l.sensors.at(0)->capture(*l.scene, request).front().frame);
}

// The first column whose centre sees the lamp in row j when the edge is at x_edge(t) and
// row j's exposure is centred at j * readout / 48 + exposure / 2.
int first_lamp_column(int j, double readout_s, double edge_speed) {
    const double t = j * readout_s / kHeight + 0.5 * kExposure;
    const double u = kCx + kFx * (kEdgeAtZero + edge_speed * t) / kDepth;
    return static_cast<int>(std::ceil(u));
}

void expect_edge(const sim::Frame& frame, double readout_s, double edge_speed) {
    const auto instance = frame.uints("instance");
    const auto r = frame.floats("R");
    for (int j = 0; j < kHeight; ++j) {
        const int first = first_lamp_column(j, readout_s, edge_speed);
        for (int i = 0; i < kWidth; ++i) {
            const std::size_t k = static_cast<std::size_t>(j) * kWidth + i;
            // Ground truth at the row's mid-exposure; the image over the row's window, which
            // no pixel centre's crossing falls into (the edge moves 0.008 px in it and stays
            // 0.06 px or more from every centre): exactly 0 or 1.
            ASSERT_EQ(instance[k], i >= first ? 1u : 0u) << "row " << j << ", column " << i;
            ASSERT_EQ(r[k], i >= first ? 1.0f : 0.0f) << "row " << j << ", column " << i;
        }
    }
}

TEST(RollingShutter, AMovingEdgeIsSkewedBySpeedTimesReadout) {
    const sim::Frame frame = render(lamp(kEdgeAtZero, kSpeed), camera(kReadout));
    expect_edge(frame, kReadout, kSpeed);
    // The skew from the first row to the last: fx v readout (47/48) / Z = 7.83 px.
    const int skew =
        first_lamp_column(kHeight - 1, kReadout, kSpeed) - first_lamp_column(0, kReadout, kSpeed);
    EXPECT_EQ(skew, 8);
    EXPECT_NEAR(kFx * kSpeed * kReadout * (kHeight - 1.0) / kHeight / kDepth, 7.83, 0.01);
    const auto& time = frame.metadata()["time"];
    EXPECT_DOUBLE_EQ(time["readout_s"].get<double>(), kReadout);
    EXPECT_DOUBLE_EQ(time["row_delay_s"].get<double>(), kReadout / kHeight);
}

TEST(RollingShutter, AGlobalShutterKeepsTheEdgeVertical) {
    const sim::Frame frame = render(lamp(kEdgeAtZero, kSpeed), camera(0.0));
    expect_edge(frame, 0.0, kSpeed);
    EXPECT_FALSE(frame.metadata()["time"].contains("readout_s"));
}

TEST(RollingShutter, ACameraMovingTheOtherWaySkewsAStillEdgeAlike) {
    // The camera moving at -16 m/s sees the still edge move at +16 m/s.
    const sim::Frame frame = render(
        lamp(kEdgeAtZero, 0.0), camera(kReadout, R"(, "motion": {"velocity_m_s": [-16, 0, 0]})"));
    expect_edge(frame, kReadout, kSpeed);
}

TEST(RollingShutter, FlowOfATranslatingPlaneIsTheSameInEveryRow) {
    // Constant velocity: each row's displacement over one frame period, from its own time,
    // is fx v period / Z whatever that time.
    const sim::Frame frame =
        render(lamp(-5.0, 0.5), camera(kReadout, R"(, "flow": true, "image": false)"));
    const auto u = frame.floats("flow.u");
    const double expected = kFx * 0.5 * 0.05 / kDepth;
    for (int j = 0; j < kHeight; ++j) {
        for (int i = 0; i < kWidth - 2; ++i) {
            // Float rounding of 1.25 px and the double geometry: 1e-4 px.
            ASSERT_NEAR(u[static_cast<std::size_t>(j) * kWidth + i], expected, 1e-4)
                << i << "," << j;
        }
    }
}

}  // namespace
}  // namespace depthsim::sensors
