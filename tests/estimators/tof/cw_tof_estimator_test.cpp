// The CW-ToF estimator on synthetic frames whose taps are written from known phasors:
// range and its channels, confidence from amplitude, invalidation (low amplitude,
// saturation at the ADC and at the full well), the emitter-offset geometry, the frame
// reader's checks, option errors, and identical output with 1 and 2 threads.

#include "estimators/tof/cw_tof_estimator.h"

#include "estimators/tof/tof_frame.h"
#include "sim/error.h"
#include "sim/math.h"
#include "tests/support/frame_bytes.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstring>
#include <functional>

namespace depthsim::estimators::tof {
namespace {

using ::testing::HasSubstr;

constexpr double kC = 299792458.0;
constexpr int kW = 8;
constexpr int kH = 6;

// The sidecar of a 4-tap, K = 4 DN/e-, 20-bit frame at `frequencies`.
nlohmann::json sidecar(const std::vector<double>& frequencies) {
    return {{"sensor_type", "tof_cw"},
            {"width", kW},
            {"height", kH},
            {"intrinsics", {{"fx", 10.0}, {"fy", 10.0}, {"cx", 3.5}, {"cy", 2.5}}},
            {"tof",
             {{"modulation_hz", frequencies},
              {"taps", 4},
              {"tap_phase_deg", {0, 90, 180, 270}},
              {"black_level_dn", 64},
              {"gain_dn_per_e", 4.0},
              {"adc_max_dn", 1048575},
              {"emitter_offset_m", {0, 0, 0}},
              {"speed_of_light_m_s", kC}}}};
}

// Taps of every pixel from optical path `path_m(pixel)`, offset B and amplitude A (e-),
// rounded to DN as the sensor does.
TofFrame synthetic(const nlohmann::json& meta, const std::function<double(int)>& path_m,
                   const std::function<std::pair<double, double>(int)>& b_a) {
    const auto& tof = meta["tof"];
    const std::vector<double> f = tof["modulation_hz"];
    const std::vector<double> theta_deg = tof["tap_phase_deg"];
    const double k = tof["gain_dn_per_e"], black = tof["black_level_dn"], max = tof["adc_max_dn"];
    FrameFile file{sim::Frame(kW, kH), meta, "synthetic.exr", "synthetic.json"};
    for (std::size_t i = 0; i < f.size(); ++i) {
        for (std::size_t t = 0; t < theta_deg.size(); ++t) {
            std::span<std::uint32_t> c = file.frame.add_uint(tap_channel_name(i, t), "DN", "");
            for (int p = 0; p < kW * kH; ++p) {
                const double phi = 2.0 * sim::kPi * f[i] * path_m(p) / kC;
                const auto [b, a] = b_a(p);
                const double e = b + a * std::cos(phi - sim::radians(theta_deg[t]));
                c[p] = static_cast<std::uint32_t>(std::clamp(std::round(k * e + black), 0.0, max));
            }
        }
    }
    return make_tof_frame(std::move(file));
}

// Distance of x and y on a circle of circumference `period`.
double circular(double x, double y, double period) {
    const double d = std::fmod(std::abs(x - y), period);
    return std::min(d, period - d);
}

// Default options with one change.
TofEstimatorOptions with(const std::function<void(TofEstimatorOptions&)>& change) {
    TofEstimatorOptions o;
    change(o);
    return o;
}

sim::Frame run(const TofFrame& frame, const TofEstimatorOptions& options = {}) {
    return CwTofEstimator(frame.calibration, options).estimate(frame);
}

TEST(CwTofEstimator, DecodesRangeAndWritesEveryDocumentedChannel) {
    const TofFrame frame = synthetic(
        sidecar({80e6, 16e6, 120e6}), [](int p) { return 2.0 * (0.5 + 1.3 * p); },
        [](int) {
            return std::pair{5000.0, 3000.0};
        });
    const sim::Frame out = run(frame);
    for (const char* name : {"range", "range_sigma", "confidence", "amplitude", "intensity",
                             "valid", "invalid_reason", "unwrap_residual", "f0.phase",
                             "f0.range_wrapped", "f0.amplitude", "f2.phase", "f2.range_wrapped"}) {
        EXPECT_NE(out.find(name), nullptr) << name;
    }
    const auto range = out.floats("range");
    for (int p = 0; p < kW * kH; ++p) {
        const double h = 0.5 + 1.3 * p;
        if (h >= kC / 16e6) continue;  // beyond R_u = 18.74 m: aliased, tested elsewhere
        // DN rounding: |dphi| <= 1 / (A K) = 8e-5 rad, times c / (4 pi f) <= 0.12 m/rad,
        // and the weighted mean is better still: 1e-4 m bounds it.
        EXPECT_NEAR(range[p], h, 1e-4) << p;
        EXPECT_EQ(out.uints("valid")[p], 1u);
        EXPECT_NEAR(out.floats("amplitude")[p], 3000.0, 1.0);  // e-, rounding of 1/4 e-
        EXPECT_NEAR(out.floats("intensity")[p], 5000.0, 1.0);
        const double r0 = std::fmod(h, kC / 160e6);
        EXPECT_LT(circular(out.floats("f0.range_wrapped")[p], r0, kC / 160e6), 1e-4);
        EXPECT_LT(
            circular(out.floats("f0.phase")[p], r0 / (kC / 160e6) * 2.0 * sim::kPi, 2.0 * sim::kPi),
            1e-3);
    }
    const nlohmann::json& stats = out.metadata()["statistics"];
    EXPECT_EQ(stats["pixels"], kW * kH);
    EXPECT_EQ(out.metadata()["parameters"]["unambiguous_range_m"], kC / 16e6);
}

TEST(CwTofEstimator, RangeSigmaAndConfidenceFollowTheAmplitude) {
    // sigma_r = c / (4 pi f) sqrt(2 (B + 1 / (12 K^2)) / 4) / A for 4 even taps, one
    // frequency; confidence = erf(tau / (sqrt 2 sigma)).
    const double f = 20e6;
    const TofFrame frame = synthetic(
        sidecar({f}), [](int) { return 6.0; },
        [](int p) {
            return std::pair{2000.0, 40.0 + 40.0 * p};
        });
    const sim::Frame out = run(frame);
    double previous = 0.0;
    for (int p = 0; p < kW * kH; ++p) {
        const double a = 40.0 + 40.0 * p;
        const double sigma =
            kC / (4.0 * sim::kPi * f) * std::sqrt(2.0 * (2000.0 + 1.0 / 192.0) / 4.0) / a;
        // The estimator uses the fitted B and A; DN rounding (1/(2K) = 1/8 e- per tap) moves
        // A by at most (2/N) 4/8 = 1/4 e-, 0.6% of A >= 40, and B by less.
        EXPECT_NEAR(out.floats("range_sigma")[p], sigma, 0.007 * sigma) << p;
        const double confidence = std::erf(0.01 / (std::sqrt(2.0) * sigma));
        EXPECT_NEAR(out.floats("confidence")[p], confidence, 0.01) << p;
        EXPECT_GT(out.floats("confidence")[p], previous);
        previous = out.floats("confidence")[p];
    }
}

TEST(CwTofEstimator, InvalidatesLowAmplitudeAndSaturatedPixels) {
    nlohmann::json meta = sidecar({20e6});
    meta["tof"]["adc_max_dn"] = 40000;
    // Pixel 0: A = 5 e- (< 10); pixel 1: no light at all; pixel 2: B + A = 12000 e- hits
    // the ADC (K = 4: 48064 DN > 40000); others: fine.
    const TofFrame frame = synthetic(
        meta, [](int) { return 3.0; },
        [](int p) {
            if (p == 0) return std::pair{1000.0, 5.0};
            if (p == 1) return std::pair{0.0, 0.0};
            if (p == 2) return std::pair{7000.0, 5000.0};
            return std::pair{1000.0, 500.0};
        });
    const sim::Frame out = run(frame);
    const auto reason = out.uints("invalid_reason");
    EXPECT_EQ(reason[0], kLowAmplitude);
    EXPECT_EQ(reason[1], kLowAmplitude);
    EXPECT_EQ(reason[2], kSaturated);
    EXPECT_EQ(reason[3], 0u);
    for (int p = 0; p < 3; ++p) {
        EXPECT_TRUE(std::isnan(out.floats("range")[p])) << p;
        EXPECT_TRUE(std::isnan(out.floats("range_sigma")[p])) << p;
        EXPECT_EQ(out.floats("confidence")[p], 0.0f) << p;
        EXPECT_EQ(out.uints("valid")[p], 0u) << p;
    }
    EXPECT_EQ(out.metadata()["statistics"]["invalid_pixels_by_reason"]["low_amplitude"], 2);
    EXPECT_EQ(out.metadata()["statistics"]["invalid_pixels_by_reason"]["saturated"], 1);
    EXPECT_EQ(out.metadata()["statistics"]["valid_pixels"], kW * kH - 3);
    // The threshold is a flag: 0 keeps pixel 0 (A = 5 > 0), never the dark pixel 1.
    const sim::Frame lenient =
        run(frame, with([](TofEstimatorOptions& o) { o.min_amplitude_e = 0.0; }));
    EXPECT_EQ(lenient.uints("invalid_reason")[0], 0u);
    EXPECT_EQ(lenient.uints("invalid_reason")[1], kLowAmplitude);
}

TEST(CwTofEstimator, FullWellFromThePixelBlockSaturatesBelowTheAdc) {
    // Full well 10000 e- with read noise 10 e-: taps at or above 64 + 4 (10000 - 30) DN
    // are clipped charge.
    nlohmann::json meta = sidecar({20e6});
    meta["sensor"] = {{"pixel", {{"full_well_e", 10000}, {"read_noise_e", 10}}}};
    // Optical path c / f: phi = 2 pi, so tap 0 (theta = 0) collects B + A.
    const auto in_phase = [](int) { return kC / 20e6; };
    const TofFrame frame = synthetic(meta, in_phase, [](int p) {
        return p == 0 ? std::pair{6000.0, 3975.0} : std::pair{6000.0, 3965.0};
    });
    EXPECT_DOUBLE_EQ(frame.calibration.saturation_dn, 64.0 + 4.0 * (10000.0 - 30.0));
    EXPECT_EQ(frame.calibration.read_noise_e, 10.0);
    const sim::Frame out = run(frame);
    EXPECT_EQ(out.uints("invalid_reason")[0], kSaturated);  // peak tap 9975 e-
    EXPECT_EQ(out.uints("invalid_reason")[1], 0u);          // peak tap 9965 e-
    meta["sensor"]["pixel"]["saturation"] = false;
    EXPECT_EQ(synthetic(
                  meta, [](int) { return 3.0; },
                  [](int) {
                      return std::pair{1.0, 1.0};
                  })
                  .calibration.saturation_dn,
              1048575.0);
}

TEST(CwTofEstimator, EmitterOffsetGeometryRecoversTheRangeAlongThePixelRay) {
    // Emitter 5 cm right of the lens and 1 cm forward: the optical path of a point at range
    // d along pixel ray u is l = d + |d u - e|; the estimator must invert it per pixel.
    nlohmann::json meta = sidecar({80e6, 16e6, 120e6});
    const sim::Vec3d e(0.05, 0.0, 0.01);
    meta["tof"]["emitter_offset_m"] = {e.x(), e.y(), e.z()};
    const sim::CameraModel camera(kW, kH, {10.0, 10.0, 3.5, 2.5, 0.0}, {});
    const auto d_of = [](int p) { return 0.3 + 0.37 * p; };
    const auto path = [&](int p) {
        const sim::Vec3d u = camera.pixel_rays()[static_cast<std::size_t>(p)];
        return d_of(p) + (d_of(p) * u - e).norm();
    };
    const TofFrame frame = synthetic(meta, path, [](int) { return std::pair{5000.0, 3000.0}; });
    ASSERT_TRUE(frame.camera.has_value());
    const sim::Frame out = run(frame);
    for (int p = 0; p < kW * kH; ++p) {
        // As the DN-rounding bound above; dd/dh is within 1% of 1 at these distances.
        EXPECT_NEAR(out.floats("range")[p], d_of(p), 1e-4) << p;
    }
    // Ignoring the offset would be wrong by about half the path difference, > 1 mm here.
    EXPECT_GT(std::abs(path(0) / 2.0 - d_of(0)), 1e-3);
    // With an offset the sidecar must give the intrinsics.
    meta.erase("intrinsics");
    EXPECT_THAT([&] { synthetic(meta, path, [](int) {
                          return std::pair{1.0, 1.0};
                      }); },
                ::testing::ThrowsMessage<sim::ConfigError>(
                    HasSubstr("synthetic.json: /intrinsics: is required")));
}

TEST(CwTofEstimator, FlyingPixelOptionRemovesMixedPixelsAndSaysWhy) {
    // Left half at 1 m, right half at 3 m, column 4 a mixed pixel at 2 m.
    const TofFrame frame = synthetic(
        sidecar({20e6}), [](int p) { return 2.0 * (p % kW < 4    ? 1.0
                                                   : p % kW == 4 ? 2.0
                                                                 : 3.0); },
        [](int) {
            return std::pair{5000.0, 3000.0};
        });
    EXPECT_EQ(run(frame).metadata()["statistics"]["valid_pixels"], kW * kH);
    const sim::Frame out =
        run(frame, with([](TofEstimatorOptions& o) { o.flying_pixel_threshold_m = 0.2; }));
    for (int p = 0; p < kW * kH; ++p) {
        EXPECT_EQ(out.uints("invalid_reason")[p], p % kW == 4 ? kFlyingPixel : 0u) << p;
        EXPECT_EQ(std::isnan(out.floats("range")[p]), p % kW == 4) << p;
    }
}

TEST(CwTofEstimator, RejectsBadOptionsNamingTheFlag) {
    const TofFrame frame = synthetic(
        sidecar({20e6}), [](int) { return 3.0; },
        [](int) {
            return std::pair{100.0, 50.0};
        });
    const auto message = [&](const TofEstimatorOptions& o) {
        try {
            CwTofEstimator(frame.calibration, o);
        } catch (const sim::UsageError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_EQ(message(with([](TofEstimatorOptions& o) { o.min_amplitude_e = -1.0; })),
              "--min-amplitude -1: must be >= 0 (electrons)");
    EXPECT_EQ(message(with([](TofEstimatorOptions& o) { o.confidence_tolerance_m = 0.0; })),
              "--confidence-tolerance 0: must be > 0 (metres)");
    EXPECT_EQ(message(with([](TofEstimatorOptions& o) { o.flying_pixel_threshold_m = -0.5; })),
              "--flying-pixels -0.5: must be > 0 (metres)");
    EXPECT_THAT(message(with([](TofEstimatorOptions& o) { o.max_range_m = 100.0; })),
                HasSubstr("--max-range 100: must be in (0, 7.494811] m"));
}

TEST(CwTofEstimator, OneAndTwoThreadsGiveIdenticalBits) {
    const TofFrame frame = synthetic(
        sidecar({80e6, 16e6, 120e6}), [](int p) { return 1.0 + 0.7 * p; },
        [](int p) {
            return std::pair{300.0 + p, 20.0 + 3.0 * p};
        });
    const auto estimate = [&](std::size_t threads) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
        return run(frame, with([](TofEstimatorOptions& o) { o.flying_pixel_threshold_m = 0.1; }));
    };
    const sim::Frame one = estimate(1);
    const sim::Frame two = estimate(2);
    testing::expect_same_bytes(one, two);
    EXPECT_EQ(one.metadata().dump(), two.metadata().dump());
}

}  // namespace
}  // namespace depthsim::estimators::tof
