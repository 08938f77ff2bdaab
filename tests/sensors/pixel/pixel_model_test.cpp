// The EMVA 1288 pixel model measured the way EMVA 1288 measures a real sensor:
// photon transfer, dark and flat-field non-uniformity, saturation.

#include "sensors/pixel/pixel_model.h"

#include "sim/error.h"
#include "tests/support/sample_stats.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

namespace depthsim::sensors {
namespace {

constexpr int kW = 256;
constexpr int kH = 256;
constexpr std::size_t kN = static_cast<std::size_t>(kW) * kH;

PixelModelParams realistic() {
    PixelModelParams p;
    p.dark_current_e_s = 20.0;
    p.read_noise_e = 3.0;
    p.dsnu_e = 4.0;
    p.prnu = 0.01;
    p.full_well_e = 12000.0;
    p.gain_dn_per_e = 0.3;
    p.black_level_dn = 64.0;
    p.adc_bits = 12;
    p.serial_number = 77;
    return p;
}

std::vector<double> as_double(const std::vector<std::uint32_t>& v) {
    return std::vector<double>(v.begin(), v.end());
}

using testing::mean_of;
using testing::variance_of;

std::vector<double> frame(const PixelModel& model, double signal_e, double exposure_s,
                          std::uint32_t index) {
    const std::vector<double> signal(kN, signal_e);
    return as_double(model.read_out(signal, exposure_s, {5, index, 0}).raw_dn);
}

TEST(PixelModel, PhotonTransferSlopeEqualsSystemGain) {
    const PixelModelParams p = realistic();
    const PixelModel model(p, kW, kH);
    // EMVA 1288 section 6: mean of two frames and half the variance of their
    // difference (fixed-pattern noise cancels), dark-corrected, at 10 exposure
    // levels up to ~70% of saturation.
    const double exposure_s = 0.01;
    const std::vector<double> dark_a = frame(model, 0.0, exposure_s, 0);
    const std::vector<double> dark_b = frame(model, 0.0, exposure_s, 1);
    const auto mean_and_var = [](const std::vector<double>& a, const std::vector<double>& b) {
        std::vector<double> diff(a.size());
        for (std::size_t i = 0; i < a.size(); ++i) diff[i] = a[i] - b[i];
        return std::pair{0.5 * (mean_of(a) + mean_of(b)), 0.5 * variance_of(diff)};
    };
    const auto [dark_mean, dark_var] = mean_and_var(dark_a, dark_b);
    std::vector<double> xs, ys;
    for (int level = 1; level <= 10; ++level) {
        const double signal = 800.0 * level;  // e-
        const auto [m, v] = mean_and_var(frame(model, signal, exposure_s, 10 + 2 * level),
                                         frame(model, signal, exposure_s, 11 + 2 * level));
        xs.push_back(m - dark_mean);
        ys.push_back(v - dark_var);
    }
    // Least-squares slope through the origin, as EMVA 1288 fits K.
    double sxy = 0.0, sxx = 0.0;
    for (std::size_t i = 0; i < xs.size(); ++i) {
        sxy += xs[i] * ys[i];
        sxx += xs[i] * xs[i];
    }
    const double k = sxy / sxx;
    // Each variance has relative standard error sqrt(2 / 65536) = 0.55%; the fit
    // over 10 levels is well inside the issue's 2%.
    EXPECT_NEAR(k / p.gain_dn_per_e, 1.0, 0.02) << "K = " << k;
    // And the dark variance is read noise plus dark shot noise plus quantization.
    const double expected_dark_var =
        p.gain_dn_per_e * p.gain_dn_per_e *
            (p.read_noise_e * p.read_noise_e + p.dark_current_e_s * exposure_s) +
        1.0 / 12.0;
    EXPECT_NEAR(dark_var / expected_dark_var, 1.0, 0.05);
}

// Averages `frames` frames at `signal_e` (the temporal noise then shrinks by 1/frames).
std::vector<double> averaged(const PixelModel& model, double signal_e, int frames,
                             std::uint32_t first) {
    std::vector<double> sum(kN, 0.0);
    for (int f = 0; f < frames; ++f) {
        const std::vector<double> y = frame(model, signal_e, 0.01, first + f);
        for (std::size_t i = 0; i < kN; ++i) sum[i] += y[i];
    }
    for (double& s : sum) s /= frames;
    return sum;
}

TEST(PixelModel, DsnuAndPrnuMeasuredAcrossTheImageMatchTheParameters) {
    const PixelModelParams p = realistic();
    const PixelModel model(p, kW, kH);
    constexpr int kFrames = 16;
    // EMVA 1288 section 8: spatial variance of the averaged image minus the
    // temporal variance left after averaging (sigma_temporal^2 / frames).
    const std::vector<double> dark = averaged(model, 0.0, kFrames, 100);
    const double temporal_dark = p.gain_dn_per_e * p.gain_dn_per_e *
                                     (p.read_noise_e * p.read_noise_e + p.dark_current_e_s * 0.01) +
                                 1.0 / 12.0;
    const double dsnu_dn = std::sqrt(variance_of(dark) - temporal_dark / kFrames);
    // Spatial std over 65536 pixels: relative standard error 0.3%; 5% is the issue's bound.
    EXPECT_NEAR(dsnu_dn / p.gain_dn_per_e / p.dsnu_e, 1.0, 0.05);

    const double signal = 6000.0;  // ~50% of saturation
    const std::vector<double> bright = averaged(model, signal, kFrames, 200);
    std::vector<double> net(kN);
    for (std::size_t i = 0; i < kN; ++i) net[i] = bright[i] - dark[i];
    const double temporal_bright = p.gain_dn_per_e * p.gain_dn_per_e * signal + temporal_dark;
    const double spatial = variance_of(net) - (temporal_bright + temporal_dark) / kFrames;
    const double prnu = std::sqrt(spatial) / mean_of(net);
    EXPECT_NEAR(prnu / p.prnu, 1.0, 0.05);
}

TEST(PixelModel, FixedPatternIsTheSameEveryFrameAndDiffersBetweenSerialNumbers) {
    PixelModelParams p = realistic();
    const PixelModel a(p, kW, kH);
    const PixelModel a_again(p, kW, kH);
    p.serial_number = 78;
    const PixelModel b(p, kW, kH);
    EXPECT_EQ(a.dsnu_map(), a_again.dsnu_map());
    EXPECT_EQ(a.prnu_map(), a_again.prnu_map());
    EXPECT_NE(a.dsnu_map(), b.dsnu_map());
    EXPECT_NE(a.prnu_map(), b.prnu_map());
    // Noise off: two frames are identical and show exactly the fixed pattern.
    p = realistic();
    p.noise = false;
    const PixelModel quiet(p, kW, kH);
    const std::vector<double> signal(kN, 1000.0);
    const auto f0 = quiet.read_out(signal, 0.01, {5, 0, 0});
    const auto f1 = quiet.read_out(signal, 0.01, {5, 1, 0});
    EXPECT_EQ(f0.raw_dn, f1.raw_dn);
    EXPECT_GT(variance_of(as_double(f0.raw_dn)), 1.0) << "PRNU and DSNU are visible";
}

TEST(PixelModel, NoiseOffGivesTheRoundedExpectedValue) {
    PixelModelParams p = realistic();
    p.noise = false;
    const PixelModel model(p, kW, kH);
    std::vector<double> signal(kN);
    for (std::size_t i = 0; i < kN; ++i) signal[i] = 3.0 * static_cast<double>(i % 3000);
    const PixelReadout r = model.read_out(signal, 0.5, {1, 0, 0});
    for (std::size_t i = 0; i < kN; i += 97) {
        const double expected_e =
            std::min(model.prnu_map()[i] * signal[i] + p.dark_current_e_s * 0.5, p.full_well_e) +
            model.dsnu_map()[i];
        // electrons_mean is float32: 1e-7 relative rounding.
        ASSERT_NEAR(r.electrons_mean[i], expected_e, 1e-6 * std::max(1.0, expected_e));
        ASSERT_EQ(r.raw_dn[i], static_cast<std::uint32_t>(std::floor(
                                   p.gain_dn_per_e * r.electrons_mean[i] + p.black_level_dn + 0.5)))
            << i;
    }
}

TEST(PixelModel, SaturationClipsAtFullWellAndAdcAtItsRange) {
    PixelModelParams p = realistic();
    p.dsnu_e = 0.0;
    p.prnu = 0.0;
    p.read_noise_e = 0.0;
    const PixelModel model(p, kW, kH);
    const std::vector<double> over(kN, 5.0 * p.full_well_e);
    const PixelReadout r = model.read_out(over, 0.01, {1, 0, 0});
    const auto full = static_cast<std::uint32_t>(
        std::floor(p.gain_dn_per_e * p.full_well_e + p.black_level_dn + 0.5));
    for (std::size_t i = 0; i < kN; i += 101) {
        ASSERT_EQ(r.raw_dn[i], full);
        ASSERT_FLOAT_EQ(r.electrons_mean[i], static_cast<float>(p.full_well_e));
    }
    // A gain so high that full well exceeds the ADC: clipped at 2^12 - 1.
    p.gain_dn_per_e = 1.0;
    const PixelModel hot(p, kW, kH);
    EXPECT_EQ(hot.read_out(over, 0.01, {1, 0, 0}).raw_dn[0], 4095u);
    // Saturation off: no clip at full well (only the ADC's).
    p.gain_dn_per_e = 0.01;
    p.saturation = false;
    const PixelModel unclipped(p, kW, kH);
    EXPECT_GT(unclipped.read_out(over, 0.01, {1, 0, 0}).raw_dn[0],
              static_cast<std::uint32_t>(0.01 * p.full_well_e + 64.0 + 1.0));
}

TEST(PixelModel, EachTemporalTermCanBeSwitchedOff) {
    PixelModelParams p = realistic();
    p.dsnu_e = 0.0;
    p.prnu = 0.0;
    p.dark_current_e_s = 0.0;
    p.black_level_dn = 100.0;
    p.gain_dn_per_e = 1.0;
    // Shot noise off, read noise on: the variance is read noise^2 + 1/12 (quantization).
    p.shot_noise = false;
    const PixelModel read_only(p, kW, kH);
    const double var_read = variance_of(frame(read_only, 1000.0, 0.01, 0));
    EXPECT_NEAR(var_read / (p.read_noise_e * p.read_noise_e + 1.0 / 12.0), 1.0, 0.03);
    // Read noise off, shot noise on: Poisson, variance = mean.
    p.shot_noise = true;
    p.read_noise_e = 0.0;
    const PixelModel shot_only(p, kW, kH);
    const double var_shot = variance_of(frame(shot_only, 1000.0, 0.01, 0));
    // 65536 samples: relative standard error of a variance sqrt(2/N) = 0.55%.
    EXPECT_NEAR(var_shot / (1000.0 + 1.0 / 12.0), 1.0, 0.03);
    // Both off: exact.
    p.shot_noise = false;
    const PixelModel silent(p, kW, kH);
    EXPECT_EQ(variance_of(frame(silent, 1000.0, 0.01, 0)), 0.0);
}

// Shot noise below the exact-Poisson threshold (sim::kPoissonExactBelow) and above it:
// variance = mean either way, plus 1/12 DN^2 of quantisation at 1 DN/e-.
TEST(PixelModel, ShotNoiseIsPoissonOnBothSidesOfTheExactThreshold) {
    PixelModelParams p = realistic();
    p.dsnu_e = 0.0;
    p.prnu = 0.0;
    p.dark_current_e_s = 0.0;
    p.read_noise_e = 0.0;
    p.black_level_dn = 100.0;
    p.gain_dn_per_e = 1.0;
    const PixelModel model(p, kW, kH);
    for (double signal : {3.0, 12.0, 31.0, 32.0, 90.0}) {
        const std::vector<double> y = frame(model, signal, 0.01, 7);
        // 65536 pixels: the mean's standard error is sqrt(signal / N); the variance's
        // relative standard error sqrt((2 + 1 / signal) / N) <= 0.7%; 5 sigma each.
        EXPECT_NEAR(mean_of(y) - p.black_level_dn, signal, 5.0 * std::sqrt(signal / kN));
        EXPECT_NEAR(variance_of(y) / (signal + 1.0 / 12.0), 1.0,
                    5.0 * std::sqrt((2.0 + 1.0 / signal) / kN))
            << "signal " << signal;
    }
}

// The model in SIMD lanes gives the same bytes at every level this CPU runs, and convert()
// over pieces of any size gives what read_out() gives the whole frame.
TEST(PixelModel, EverySimdLevelAndEverySplitGivesTheSameBytes) {
    const PixelModel model(realistic(), kW, kH);
    std::vector<double> signal(kN);
    std::vector<float> offset(kN);
    for (std::size_t i = 0; i < kN; ++i) {
        // Every regime: none, exact Poisson, the threshold, the approximation, saturation,
        // and a negative value (treated as none).
        const double levels[] = {0.0, 2.0, 17.5, 32.0, 31.99, 400.0, 5e3, 3e4, -5.0};
        signal[i] = levels[i % 9] * (1.0 + 1e-3 * static_cast<double>(i % 7));
        offset[i] = static_cast<float>(i % 5) - 2.0f;
    }
    const NoiseKey key{5, 2, 1, 3};
    const PixelReadout reference =
        model.read_out(signal, 0.01, key, offset, sim::SimdLevel::kScalar);
    for (sim::SimdLevel level : sim::supported_simd_levels()) {
        const PixelReadout r = model.read_out(signal, 0.01, key, offset, level);
        EXPECT_EQ(r.raw_dn, reference.raw_dn) << sim::to_string(level);
        EXPECT_EQ(r.electrons_mean, reference.electrons_mean) << sim::to_string(level);
    }
    const PreparedReadout prepared = model.prepare(0.01, key, sim::detected_simd_level());
    std::vector<std::uint32_t> dn(kN);
    for (std::size_t first = 0, step = 1; first < kN; first += step, step = step % 37 + 3) {
        const std::size_t n = std::min(step, kN - first);
        model.convert(prepared, first, std::span(signal).subspan(first, n),
                      std::span(offset).subspan(first, n), std::span(dn).subspan(first, n));
    }
    EXPECT_EQ(dn, reference.raw_dn);
}

TEST(PixelModel, TemporalNoiseIsKeyedBySeedFrameAndSensor) {
    const PixelModel model(realistic(), kW, kH);
    const std::vector<double> signal(kN, 500.0);
    const auto a = model.read_out(signal, 0.01, {5, 3, 0}).raw_dn;
    EXPECT_EQ(a, model.read_out(signal, 0.01, {5, 3, 0}).raw_dn);
    EXPECT_NE(a, model.read_out(signal, 0.01, {5, 4, 0}).raw_dn);
    EXPECT_NE(a, model.read_out(signal, 0.01, {6, 3, 0}).raw_dn);
    EXPECT_NE(a, model.read_out(signal, 0.01, {5, 3, 1}).raw_dn);
}

TEST(PixelModel, ColumnPatternIsConstantDownEachColumn) {
    PixelModelParams p;
    p.column_fpn_e = 5.0;
    const PixelModel model(p, kW, kH);
    for (int x = 0; x < kW; x += 17) {
        for (int y = 1; y < kH; y += 31) {
            ASSERT_EQ(model.dsnu_map()[y * kW + x], model.dsnu_map()[x]);
        }
    }
    std::vector<double> first_row(model.dsnu_map().begin(), model.dsnu_map().begin() + kW);
    // Std of 256 column offsets: relative standard error 4.4%; 5 sigma = 22%.
    EXPECT_NEAR(std::sqrt(variance_of(first_row)) / p.column_fpn_e, 1.0, 0.22);
}

std::string read_error(const std::string& text) {
    try {
        read_pixel_model(sim::Params::root(nlohmann::json::parse(text), "s.json"));
    } catch (const sim::ConfigError& e) {
        return e.what();
    }
    return "no error";
}

TEST(PixelModel, DatasheetFieldsMapOntoTheModel) {
    const sim::Params block = sim::Params::root(nlohmann::json::parse(R"({
        "emva1288": {"system_gain_dn_per_e": 0.12, "temporal_dark_noise_e": 2.4,
                     "saturation_capacity_e": 10500, "dark_current_e_s": 3.1,
                     "dsnu1288_e": 1.5, "prnu1288_percent": 0.8}})"),
                                                "s.json");
    const PixelModelParams p = read_pixel_model(block);
    block.finish();
    EXPECT_EQ(p.gain_dn_per_e, 0.12);
    EXPECT_EQ(p.read_noise_e, 2.4);
    EXPECT_EQ(p.full_well_e, 10500.0);
    EXPECT_EQ(p.dark_current_e_s, 3.1);
    EXPECT_EQ(p.dsnu_e, 1.5);
    EXPECT_DOUBLE_EQ(p.prnu, 0.008);
    EXPECT_EQ(read_error(R"({"gain_dn_per_e": 1, "emva1288": {"system_gain_dn_per_e": 2}})"),
              "s.json: /gain_dn_per_e: given twice: here and as emva1288/system_gain_dn_per_e");
    EXPECT_EQ(read_error(R"({"emva1288": {"prnu1288_percent": 150}})"),
              "s.json: /emva1288/prnu1288_percent: must be in [0, 100], got 150");
    EXPECT_EQ(read_error(R"({"full_well_e": 0})"), "s.json: /full_well_e: must be > 0, got 0");
    EXPECT_EQ(read_error(R"({"adc_bits": 40})"),
              "s.json: /adc_bits: must be an integer in [1, 32], got 40");
}

}  // namespace
}  // namespace depthsim::sensors
