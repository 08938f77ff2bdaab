// Structured-light pattern stacks: Gray code, phase shift, dots, images, and the
// scene-file keys that configure them.

#include "sensors/structured_light/patterns.h"
#include "sim/error.h"
#include "sim/png_io.h"
#include "tests/support/test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <bit>
#include <cmath>

namespace depthsim::sensors {
namespace {

using ::testing::HasSubstr;

PatternStack parse(const std::string& patterns_json, int width, int height,
                   const std::string& file = "scene.json") {
    return pattern_stack_from_json(nlohmann::json::parse("{\"patterns\": " + patterns_json + "}"),
                                   file, width, height, PatternImages::kLoad);
}

std::string config_error(const std::string& patterns_json, int width = 64, int height = 32) {
    try {
        parse(patterns_json, width, height);
    } catch (const sim::ConfigError& e) {
        return e.what();
    }
    return "no ConfigError";
}

TEST(GrayCode, RoundTripsEveryIndex) {
    for (std::uint32_t i = 0; i < (1u << 20); ++i) {
        ASSERT_EQ(gray_decode(gray_encode(i)), i);
    }
    for (std::uint32_t i : {0xfffffffeu, 0xffffffffu, 0x80000000u, 0x12345678u}) {
        EXPECT_EQ(gray_decode(gray_encode(i)), i);
    }
}

TEST(GrayCode, BitCountIsCeilLog2) {
    EXPECT_EQ(gray_bit_count(1), 0);
    EXPECT_EQ(gray_bit_count(2), 1);
    EXPECT_EQ(gray_bit_count(3), 2);
    EXPECT_EQ(gray_bit_count(1024), 10);
    EXPECT_EQ(gray_bit_count(1025), 11);
    EXPECT_EQ(gray_bit_count(1280), 11);
}

// Reads the code of column i (row j) back from the rendered bit images.
std::uint32_t code_at(const std::vector<PatternImage>& images, const PatternStack& stack,
                      const char* axis, int bits, std::size_t pixel) {
    std::uint32_t code = 0;
    for (int b = 0; b < bits; ++b) {
        const int k = *stack.index_of(std::string("gray.") + axis + "." + std::to_string(b));
        code = (code << 1) | (images[k].values[pixel] > 0.5f ? 1u : 0u);
    }
    return code;
}

TEST(GrayCodePatterns, AdjacentColumnsAndRowsDifferInExactlyOneBit) {
    constexpr int kW = 1000;  // not a power of two: 10 bits, codes up to 999 only
    constexpr int kH = 300;
    const PatternStack stack = parse(R"([{"type": "gray_code"}])", kW, kH);
    const std::vector<PatternImage> images = stack.render();
    ASSERT_EQ(images.size(), 2u + 2u * 10u + 2u * 9u);
    const int row = 123;
    for (int i = 0; i < kW; ++i) {
        const std::uint32_t code = code_at(images, stack, "col", 10, row * kW + i);
        ASSERT_EQ(gray_decode(code), static_cast<std::uint32_t>(i));
        if (i + 1 < kW) {
            const std::uint32_t next = code_at(images, stack, "col", 10, row * kW + i + 1);
            ASSERT_EQ(std::popcount(code ^ next), 1) << "column " << i;
        }
    }
    for (int j = 0; j + 1 < kH; ++j) {
        const std::uint32_t code = code_at(images, stack, "row", 9, j * kW + 7);
        const std::uint32_t next = code_at(images, stack, "row", 9, (j + 1) * kW + 7);
        ASSERT_EQ(gray_decode(code), static_cast<std::uint32_t>(j));
        ASSERT_EQ(std::popcount(code ^ next), 1) << "row " << j;
    }
}

TEST(GrayCodePatterns, InversesWhiteAndBlackAreExact) {
    const PatternStack stack = parse(R"([{"type": "gray_code", "axes": "columns"}])", 40, 3);
    const std::vector<PatternImage> images = stack.render();
    EXPECT_EQ(images[0].name, "white");
    EXPECT_EQ(images[1].name, "black");
    for (std::size_t p = 0; p < images[0].values.size(); ++p) {
        EXPECT_EQ(images[0].values[p], 1.0f);
        EXPECT_EQ(images[1].values[p], 0.0f);
    }
    for (int b = 0; b < 6; ++b) {
        const auto& bit = images[*stack.index_of("gray.col." + std::to_string(b))].values;
        const auto& inv = images[*stack.index_of("gray.col." + std::to_string(b) + ".inv")].values;
        for (std::size_t p = 0; p < bit.size(); ++p) ASSERT_EQ(bit[p] + inv[p], 1.0f);
    }
    // Bit 0 is the MSB of 6 bits: columns 32..39 have it set (gray(i) >= 32 iff i >= 32).
    const auto& msb = images[*stack.index_of("gray.col.0")].values;
    EXPECT_EQ(msb[31], 0.0f);
    EXPECT_EQ(msb[32], 1.0f);
}

TEST(PatternStack, NamesFollowTheContract) {
    const PatternStack stack = parse(
        R"([{"type": "gray_code", "axes": "rows", "inverted": false, "white_black": false},
            {"type": "phase_shift", "steps": 3, "periods_px": [8, 12.5], "axes": "both"},
            {"type": "dots"}, {"type": "uniform", "value": 0.25}])",
        8, 4);
    const std::vector<std::string> expected = {"gray.row.0",
                                               "gray.row.1",
                                               "phase.col.p8.s0",
                                               "phase.col.p8.s1",
                                               "phase.col.p8.s2",
                                               "phase.col.p12.5.s0",
                                               "phase.col.p12.5.s1",
                                               "phase.col.p12.5.s2",
                                               "phase.row.p8.s0",
                                               "phase.row.p8.s1",
                                               "phase.row.p8.s2",
                                               "phase.row.p12.5.s0",
                                               "phase.row.p12.5.s1",
                                               "phase.row.p12.5.s2",
                                               "dots",
                                               "uniform"};
    EXPECT_EQ(stack.names(), expected);
    const std::vector<PatternImage> images = stack.render();
    ASSERT_EQ(images.size(), expected.size());
    for (std::size_t k = 0; k < images.size(); ++k) {
        EXPECT_EQ(images[k].name, expected[k]);
        EXPECT_EQ(images[k].values.size(), 32u);
    }
    EXPECT_EQ(images.back().values[5], 0.25f);
}

TEST(PhaseShiftPatterns, ValuesAreTheAnalyticCosine) {
    const PatternStack stack = parse(
        R"([{"type": "phase_shift", "steps": 5, "periods_px": [7], "axes": "both"}])", 50, 20);
    const std::vector<PatternImage> images = stack.render();
    ASSERT_EQ(images.size(), 10u);
    for (int n = 0; n < 5; ++n) {
        for (int j = 0; j < 20; j += 3) {
            for (int i = 0; i < 50; ++i) {
                const double col =
                    0.5 + 0.5 * std::cos(2 * sim::kPi * i / 7.0 - 2 * sim::kPi * n / 5);
                const double row =
                    0.5 + 0.5 * std::cos(2 * sim::kPi * j / 7.0 - 2 * sim::kPi * n / 5);
                // Stored as float: 2^-24 relative rounding on values <= 1.
                ASSERT_NEAR(images[n].values[j * 50 + i], col, 1e-7);
                ASSERT_NEAR(images[5 + n].values[j * 50 + i], row, 1e-7);
            }
        }
    }
    // Least-squares phase of the N samples recovers 2 pi x / p (mod 2 pi).
    for (int i = 0; i < 50; ++i) {
        double s = 0.0;
        double c = 0.0;
        for (int n = 0; n < 5; ++n) {
            s += images[n].values[i] * std::sin(2 * sim::kPi * n / 5);
            c += images[n].values[i] * std::cos(2 * sim::kPi * n / 5);
        }
        const double phase =
            std::remainder(std::atan2(s, c) - 2 * sim::kPi * i / 7.0, 2 * sim::kPi);
        EXPECT_NEAR(phase, 0.0, 1e-6) << i;  // float storage: ~1e-7 per sample
    }
}

TEST(DotPatterns, AreDeterministicAndDependOnTheSeed) {
    const auto render = [](int seed) {
        return parse(R"([{"type": "dots", "seed": )" + std::to_string(seed) + "}]", 64, 48)
            .render()[0]
            .values;
    };
    EXPECT_EQ(render(3), render(3));
    EXPECT_NE(render(3), render(4));
}

TEST(DotPatterns, DensityMatchesWithinBinomialBounds) {
    constexpr int kW = 320;
    constexpr int kH = 240;
    for (double density : {0.02, 0.1, 0.5}) {
        const std::size_t n = dot_centres({density, 1.0, 9}, kW, kH).size();
        const double pixels = kW * kH;
        // The count is Binomial(pixels, density); 5 sigma: a false failure ~ 6e-7.
        const double sigma = std::sqrt(pixels * density * (1 - density));
        EXPECT_NEAR(static_cast<double>(n), pixels * density, 5 * sigma) << density;
    }
    EXPECT_EQ(dot_centres({1.0, 1.0, 9}, 10, 10).size(), 100u);
}

TEST(DotPatterns, DotsAreDiscsOfTheGivenRadius) {
    constexpr int kW = 200;
    constexpr int kH = 100;
    const DotsSequence dots{0.005, 2.0, 5};
    const std::vector<sim::Vec2d> centres = dot_centres(dots, kW, kH);
    ASSERT_GT(centres.size(), 20u);
    const PatternStack stack({dots}, kW, kH);
    const std::vector<float> image = stack.render()[0].values;
    for (int j = 0; j < kH; ++j) {
        for (int i = 0; i < kW; ++i) {
            double nearest = 1e9;
            for (const sim::Vec2d& c : centres)
                nearest = std::min(nearest, std::hypot(i - c.x(), j - c.y()));
            const float v = image[j * kW + i];
            // Edge ramp: full within r - 0.5 px, dark beyond r + 0.5 px.
            if (nearest <= 1.5) {
                ASSERT_EQ(v, 1.0f) << i << "," << j;
            }
            if (nearest >= 2.5) {
                ASSERT_EQ(v, 0.0f) << i << "," << j;
            }
        }
    }
}

TEST(ImagePatterns, LoadRelativeToTheSceneFile) {
    testing::ScratchDir dir;
    std::vector<std::uint8_t> pixels(6 * 4);
    for (std::size_t i = 0; i < pixels.size(); ++i) pixels[i] = static_cast<std::uint8_t>(i * 10);
    sim::write_png(dir / "p.png", 6, 4, 1, pixels);
    const std::string file = (dir / "scene.json").string();
    const PatternStack stack = parse(R"([{"type": "image", "path": "p.png"}])", 6, 4, file);
    const std::vector<PatternImage> images = stack.render();
    ASSERT_EQ(images.size(), 1u);
    EXPECT_EQ(images[0].name, "image.0");
    EXPECT_FLOAT_EQ(images[0].values[5], 50.0f / 255.0f);
    const std::string wrong = [&] {
        try {
            parse(R"([{"type": "uniform"}, {"type": "image", "path": "p.png"}])", 8, 4, file);
        } catch (const sim::ConfigError& e) {
            return std::string(e.what());
        }
        return std::string("no ConfigError");
    }();
    EXPECT_THAT(wrong, HasSubstr("/patterns/1/path: \"p.png\" is 6x4, the projector is 8x4"));
    EXPECT_THAT(config_error(R"([{"type": "image", "path": "missing.png"}])"),
                HasSubstr("/patterns/0/path: cannot read \"missing.png\""));
}

TEST(PatternStack, JsonRoundTripsThroughASidecar) {
    const PatternStack stack = parse(
        R"([{"type": "gray_code"}, {"type": "phase_shift", "periods_px": [16, 9]},
            {"type": "dots", "density": 0.2, "seed": 11}])",
        96, 40);
    const nlohmann::json sidecar = {{"sensor_type", "structured_light"},
                                    {"patterns", stack.to_json()}};
    const PatternStack back = pattern_stack_from_json(sidecar, "frame.json", 96, 40);
    EXPECT_EQ(back.names(), stack.names());
    EXPECT_EQ(back.to_json(), stack.to_json());
    const auto a = stack.render();
    const auto b = back.render();
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t k = 0; k < a.size(); ++k) EXPECT_EQ(a[k].values, b[k].values) << k;
    // A sidecar written for another projector size does not match its names.
    EXPECT_THROW(pattern_stack_from_json(sidecar, "frame.json", 200, 40), sim::ConfigError);
}

TEST(PatternStack, AbsentBlockIsOneGrayCodeSequence) {
    const PatternStack stack = pattern_stack_from_json(nlohmann::json::object(), "s.json", 16, 8);
    EXPECT_EQ(stack.size(), 2u + 2u * 4u + 2u * 3u);
}

TEST(PatternStack, BadKeysNameTheirJsonPath) {
    EXPECT_THAT(config_error(R"([{"type": "gray"}])"),
                HasSubstr("scene.json: /patterns/0/type: must be one of"));
    EXPECT_THAT(config_error(R"([{"type": "gray_code", "axis": "rows"}])"),
                HasSubstr("/patterns/0/axis: unknown key"));
    EXPECT_THAT(config_error(R"([{"type": "gray_code", "axes": "diagonal"}])"),
                HasSubstr("/patterns/0/axes: must be one of \"columns\", \"rows\", \"both\""));
    EXPECT_THAT(config_error(R"([{"type": "gray_code", "inverted": 1}])"),
                HasSubstr("/patterns/0/inverted"));
    EXPECT_THAT(config_error(R"([{"type": "uniform"}, {"type": "phase_shift", "steps": 2}])"),
                HasSubstr("/patterns/1/steps: must be an integer in [3, 256], got 2"));
    EXPECT_THAT(config_error(R"([{"type": "phase_shift", "periods_px": []}])"),
                HasSubstr("/patterns/0/periods_px: must be a non-empty array of numbers > 0"));
    EXPECT_THAT(config_error(R"([{"type": "phase_shift", "periods_px": [16, -1]}])"),
                HasSubstr("/patterns/0/periods_px: must be a non-empty array of numbers > 0"));
    EXPECT_THAT(config_error(R"([{"type": "dots", "density": 0}])"),
                HasSubstr("/patterns/0/density: must be in (0, 1], got 0"));
    EXPECT_THAT(config_error(R"([{"type": "dots", "radius_px": -1}])"),
                HasSubstr("/patterns/0/radius_px: must be > 0, got -1"));
    EXPECT_THAT(config_error(R"([{"type": "dots", "seed": -1}])"), HasSubstr("/patterns/0/seed"));
    EXPECT_THAT(config_error(R"([{"type": "uniform", "value": 2}])"),
                HasSubstr("/patterns/0/value: must be in [0, 1], got 2"));
    EXPECT_THAT(config_error(R"([{"type": "image"}])"), HasSubstr("/patterns/0/path: is required"));
    EXPECT_THAT(config_error(R"([])"),
                HasSubstr("/patterns: must hold at least one pattern sequence"));
    EXPECT_THAT(config_error(R"(5)"),
                HasSubstr("/patterns: must be an array of pattern sequences"));
    EXPECT_THAT(config_error(R"([3])"), HasSubstr("/patterns/0: must be an object"));
    EXPECT_THAT(config_error(R"({"sequences": [{"type": "uniform"}], "names": ["white"]})"),
                HasSubstr("/patterns/names: must match the sequences"));
    EXPECT_THAT(
        config_error(R"({"sequences": [{"type": "uniform"}], "names": ["uniform"], "x": 1})"),
        HasSubstr("/patterns/x: unknown key"));
    EXPECT_THAT(config_error(R"({"names": ["uniform"]})"),
                HasSubstr("/patterns/sequences: is required"));
}

}  // namespace
}  // namespace depthsim::sensors
