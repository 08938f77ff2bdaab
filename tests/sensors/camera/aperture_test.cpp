// The thin-lens aperture: uniform (or transmission-weighted) sampling checked by chi^2
// tests with fixed seeds, analytic areas and diameters, mask images read from files, and
// every rejection of a bad "aperture" block.

#include "sensors/camera/aperture.h"

#include "sensors/camera/lens.h"
#include "sim/error.h"
#include "sim/params.h"
#include "sim/pfm_io.h"
#include "sim/png_io.h"
#include "sim/rng.h"
#include "tests/support/test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <span>
#include <string>
#include <vector>

namespace depthsim::sensors {
namespace {

namespace fs = std::filesystem;
using sim::kPi;
using sim::Vec2d;
using ::testing::HasSubstr;

// Below 1 by the last bit: the largest double a [0,1) generator can return.
constexpr double kAlmostOne = 1.0 - std::numeric_limits<double>::epsilon() / 2.0;

// `count` aperture samples from the fixed-seed counter-based generator, one random
// sequence per sample as a camera draws them.
std::vector<Vec2d> draw(const Aperture& aperture, int count, std::uint64_t seed) {
    std::vector<Vec2d> out;
    out.reserve(count);
    for (int i = 0; i < count; ++i) {
        sim::RandomSequence rng(seed, 0, 0, sim::RngPurpose::kPixelSamples, 0,
                                static_cast<std::uint32_t>(i));
        const double u1 = rng.uniform();
        const double u2 = rng.uniform();
        out.push_back(aperture.sample(u1, u2));
    }
    return out;
}

// Pearson's statistic of observed counts against expected counts (both per bin).
double chi_squared(const std::vector<double>& observed, const std::vector<double>& expected) {
    double sum = 0.0;
    for (std::size_t i = 0; i < observed.size(); ++i) {
        const double d = observed[i] - expected[i];
        sum += d * d / expected[i];
    }
    return sum;
}

// The chi^2 value exceeded with probability 0.01 at `dof` degrees of freedom, by the
// Wilson-Hilferty cube-root normal approximation (within 0.5% of the exact quantile for
// dof >= 10: e.g. 23.24 vs 23.21 at dof = 10); 2.326348 is the normal 0.99 quantile.
double chi_squared_p01(int dof) {
    const double k = dof;
    const double c = 1.0 - 2.0 / (9.0 * k) + 2.326348 * std::sqrt(2.0 / (9.0 * k));
    return k * c * c * c;
}

// A regular polygon's vertices exactly as the header defines them, for tests that must
// not trust the implementation's own tables.
std::vector<Vec2d> polygon_vertices(int blades, double radius_m, double rotation_rad) {
    std::vector<Vec2d> v;
    for (int k = 0; k < blades; ++k) {
        const double angle = rotation_rad + 2.0 * kPi * k / blades;
        v.emplace_back(radius_m * std::cos(angle), radius_m * std::sin(angle));
    }
    return v;
}

// Inside a convex polygon with vertices in order of increasing angle: on the inner side
// of every edge.
bool inside_convex(const std::vector<Vec2d>& v, const Vec2d& p) {
    for (std::size_t k = 0; k < v.size(); ++k) {
        const Vec2d edge = v[(k + 1) % v.size()] - v[k];
        const Vec2d rel = p - v[k];
        if (edge.x() * rel.y() - edge.y() * rel.x() < 0.0) return false;
    }
    return true;
}

// A 4x4 mask, row-major, top row first, whose four corner pixels are closed; its total
// transmission is 5.6.
const std::vector<float> kMask4x4 = {
    0.0f, 0.25f, 0.5f, 0.0f,   //
    1.0f, 0.0f,  0.0f, 0.75f,  //
    0.5f, 0.5f,  0.0f, 1.0f,   //
    0.0f, 0.1f,  1.0f, 0.0f,   //
};
constexpr double kMaskSizeM = 0.02;

// The pixel (column, row) of a mask with square pixels of `pitch_m` centred on the axis.
std::array<int, 2> pixel_of(const Vec2d& p, int width, int height, double pitch_m) {
    return {static_cast<int>(std::floor(p.x() / pitch_m + 0.5 * width)),
            static_cast<int>(std::floor(p.y() / pitch_m + 0.5 * height))};
}

// The 7x7 MURA-like pattern of tests/data/aperture/mura7.png (Gottesman & Fenimore
// 1989): row 0 closed, column 0 open below it, otherwise open where the quadratic-residue
// characters of row and column agree.
bool mura7_open(int row, int column) {
    const auto residue = [](int i) { return i == 1 || i == 2 || i == 4; };  // squares mod 7
    if (row == 0) return false;
    if (column == 0) return true;
    return residue(row) == residue(column);
}

// Parses `text` as a scene document at `scene` and reads its "aperture" block.
Aperture read(const std::string& text, const fs::path& scene, double diameter_m) {
    const sim::Params root = sim::Params::root(nlohmann::json::parse(text), scene.string());
    return read_aperture(root.optional_object("aperture"), diameter_m);
}

// The ConfigError message read() throws for `text`, or a test failure if it does not throw.
std::string config_error(const std::string& text, const fs::path& scene) {
    try {
        read(text, scene, 0.01);
    } catch (const sim::ConfigError& e) {
        return e.what();
    }
    ADD_FAILURE() << "no ConfigError for " << text;
    return "";
}

TEST(Aperture, DiscSamplesAreUniformOverTheDisc) {
    const double diameter_m = 0.008;
    const double r_m = 0.5 * diameter_m;
    const Aperture disc = Aperture::disc(diameter_m);
    // Equal-area bins: 8 rings of equal (r/R)^2 width times 16 equal sectors.
    constexpr int kRings = 8;
    constexpr int kSectors = 16;
    constexpr int kCount = 200000;
    std::vector<double> observed(kRings * kSectors, 0.0);
    for (const Vec2d& p : draw(disc, kCount, 1234)) {
        ASSERT_GT(disc.transmission(p), 0.0) << p.transpose();
        const double f = p.squaredNorm() / (r_m * r_m);
        ASSERT_LE(f, 1.0 + 1e-12) << p.transpose();  // rounding of cos/sin only
        const int ring = std::min(static_cast<int>(f * kRings), kRings - 1);
        const double phi = std::atan2(p.y(), p.x()) + kPi;  // [0, 2 pi]
        const int sector = std::min(static_cast<int>(phi / (2.0 * kPi) * kSectors), kSectors - 1);
        observed[ring * kSectors + sector] += 1.0;
    }
    const std::vector<double> expected(observed.size(), double(kCount) / observed.size());
    // p > 0.01 for the fixed seed; a map with r = u1 (density ~ 1/r) gives chi^2 ~ 1e5.
    EXPECT_LT(chi_squared(observed, expected), chi_squared_p01(kRings * kSectors - 1));
}

TEST(Aperture, PolygonSamplesAreUniformOverThePolygon) {
    constexpr int kCount = 200000;
    constexpr int kGrid = 24;
    for (int blades : {3, 5, 6, 9}) {
        const double diameter_m = 0.01;
        const double r_m = 0.5 * diameter_m;
        const double rotation_rad = 0.3;
        const Aperture polygon = Aperture::polygon(blades, diameter_m, rotation_rad);
        const std::vector<Vec2d> v = polygon_vertices(blades, r_m, rotation_rad);
        const double area_m2 = 0.5 * blades * r_m * r_m * std::sin(2.0 * kPi / blades);
        // Cells of a grid over the circumscribed square that lie wholly inside the polygon
        // (all four corners inside a convex shape), plus one bin for all the rest.
        const double cell_m = 2.0 * r_m / kGrid;
        std::vector<int> bin_of_cell(kGrid * kGrid, -1);
        std::vector<double> expected;
        for (int j = 0; j < kGrid; ++j) {
            for (int i = 0; i < kGrid; ++i) {
                const Vec2d lo(-r_m + i * cell_m, -r_m + j * cell_m);
                const Vec2d hi = lo + Vec2d::Constant(cell_m);
                if (inside_convex(v, lo) && inside_convex(v, hi) &&
                    inside_convex(v, {lo.x(), hi.y()}) && inside_convex(v, {hi.x(), lo.y()})) {
                    bin_of_cell[j * kGrid + i] = static_cast<int>(expected.size());
                    expected.push_back(kCount * cell_m * cell_m / area_m2);
                }
            }
        }
        const int rest = static_cast<int>(expected.size());
        expected.push_back(kCount * (1.0 - rest * cell_m * cell_m / area_m2));
        std::vector<double> observed(expected.size(), 0.0);
        for (const Vec2d& p : draw(polygon, kCount, 77 + blades)) {
            ASSERT_GT(polygon.transmission(p), 0.0) << "blades " << blades << ": " << p.transpose();
            const int i = std::clamp(static_cast<int>((p.x() + r_m) / cell_m), 0, kGrid - 1);
            const int j = std::clamp(static_cast<int>((p.y() + r_m) / cell_m), 0, kGrid - 1);
            const int bin = bin_of_cell[j * kGrid + i];
            observed[bin < 0 ? rest : bin] += 1.0;
        }
        // p > 0.01 for each fixed seed; with s = u1 instead of sqrt(u1) (too many points
        // near the centre) chi^2 is ~2e5.
        EXPECT_LT(chi_squared(observed, expected),
                  chi_squared_p01(static_cast<int>(expected.size()) - 1))
            << "blades " << blades << ", " << rest << " inner cells";
    }
}

TEST(Aperture, AreasAndDiametersMatchGeometry) {
    const double d_m = 0.012;
    const double r_m = 0.5 * d_m;
    const Aperture disc = Aperture::disc(d_m);
    EXPECT_NEAR(disc.area_m2(), kPi * d_m * d_m / 4.0, 1e-18);  // 1e-18 m^2: rounding only
    EXPECT_DOUBLE_EQ(disc.diameter_m(), d_m);
    for (int blades = 3; blades <= 12; ++blades) {
        const Aperture polygon = Aperture::polygon(blades, d_m, 0.1 * blades);
        const double expected_m2 = 0.5 * blades * r_m * r_m * std::sin(2.0 * kPi / blades);
        EXPECT_NEAR(polygon.area_m2(), expected_m2, 1e-18) << blades;  // m^2, rounding only
        EXPECT_DOUBLE_EQ(polygon.diameter_m(), d_m) << blades;
    }
    const Aperture mask = Aperture::mask(kMask4x4, 4, 4, kMaskSizeM);
    const double pitch_m = kMaskSizeM / 4.0;
    EXPECT_NEAR(mask.area_m2(), 5.6 * pitch_m * pitch_m, 1e-12);  // m^2: float weights (1e-7)
    // The farthest open pixels are edge pixels next to the closed corners: their outer
    // corner is at (s/4, s/2) from the axis.
    EXPECT_NEAR(mask.diameter_m(), 2.0 * std::hypot(kMaskSizeM / 4.0, kMaskSizeM / 2.0),
                1e-15);  // m, rounding only
}

TEST(Aperture, AreaIsTheIntegralOfTransmission) {
    // Midpoint rule on an n x n grid over the bounding square: only the cells the rim
    // crosses are wrong, at most 2 perimeter / h of them, each by at most h^2, so the
    // error is below 2 perimeter h (m^2). A shape whose transmission() disagrees with its
    // area (e.g. the circumscribed disc for a 12-gon, 4.7% more) fails.
    constexpr int kN = 1000;
    const double d_m = 0.01;
    const std::vector<Aperture> shapes = {Aperture::disc(d_m), Aperture::polygon(3, d_m, 0.0),
                                          Aperture::polygon(7, d_m, 2.0),
                                          Aperture::polygon(12, d_m, -0.4)};
    const std::vector<double> perimeters_m = {kPi * d_m, 3 * d_m * std::sin(kPi / 3),
                                              7 * d_m * std::sin(kPi / 7),
                                              12 * d_m * std::sin(kPi / 12)};
    for (std::size_t s = 0; s < shapes.size(); ++s) {
        const double h = d_m / kN;
        double sum = 0.0;
        for (int j = 0; j < kN; ++j) {
            for (int i = 0; i < kN; ++i) {
                sum += shapes[s].transmission(
                    {-0.5 * d_m + (i + 0.5) * h, -0.5 * d_m + (j + 0.5) * h});
            }
        }
        EXPECT_NEAR(sum * h * h, shapes[s].area_m2(), 2.0 * perimeters_m[s] * h)
            << shapes[s].to_json();
    }
}

TEST(Aperture, TransmissionIsOneInsideAndZeroOutside) {
    const double d_m = 0.01;
    const double r_m = 0.5 * d_m;
    const double in = 1.0 - 1e-9;  // 1e-9 of the size: far beyond the rim tolerance (1e-12)
    const double out = 1.0 + 1e-9;
    const Aperture disc = Aperture::disc(d_m);
    for (double angle : {0.0, 1.0, 2.5, -2.0}) {
        const Vec2d dir(std::cos(angle), std::sin(angle));
        EXPECT_EQ(disc.transmission(in * r_m * dir), 1.0) << angle;
        EXPECT_EQ(disc.transmission(out * r_m * dir), 0.0) << angle;
    }
    for (int blades : {3, 5, 8}) {
        // A rotation far beyond one turn exercises the reduction of the angle.
        const double rotation_rad = 100.3;
        const Aperture polygon = Aperture::polygon(blades, d_m, rotation_rad);
        const std::vector<Vec2d> v = polygon_vertices(blades, r_m, rotation_rad);
        for (int k = 0; k < blades; ++k) {
            const Vec2d mid = 0.5 * (v[k] + v[(k + 1) % blades]);
            EXPECT_EQ(polygon.transmission(in * mid), 1.0) << blades << " edge " << k;
            EXPECT_EQ(polygon.transmission(out * mid), 0.0) << blades << " edge " << k;
            EXPECT_EQ(polygon.transmission(in * v[k]), 1.0) << blades << " vertex " << k;
            EXPECT_EQ(polygon.transmission(out * v[k]), 0.0) << blades << " vertex " << k;
        }
        EXPECT_EQ(polygon.transmission(Vec2d::Zero()), 1.0);
    }
    const Aperture mask = Aperture::mask(kMask4x4, 4, 4, kMaskSizeM);
    const double pitch_m = kMaskSizeM / 4.0;
    for (int row = 0; row < 4; ++row) {
        for (int column = 0; column < 4; ++column) {
            const Vec2d centre = pitch_m * Vec2d(column - 1.5, row - 1.5);
            EXPECT_EQ(mask.transmission(centre), kMask4x4[row * 4 + column])
                << column << ", " << row;
        }
    }
    EXPECT_EQ(mask.transmission({0.0, 0.5 * kMaskSizeM * out}), 0.0);  // below the mask
}

TEST(Aperture, MaskSampleFrequenciesFollowTransmission) {
    const Aperture mask = Aperture::mask(kMask4x4, 4, 4, kMaskSizeM);
    const double pitch_m = kMaskSizeM / 4.0;
    constexpr int kCount = 100000;
    std::vector<double> counts(16, 0.0);
    for (const Vec2d& p : draw(mask, kCount, 99)) {
        ASSERT_GT(mask.transmission(p), 0.0) << p.transpose();
        const auto [column, row] = pixel_of(p, 4, 4, pitch_m);
        ASSERT_TRUE(column >= 0 && column < 4 && row >= 0 && row < 4) << p.transpose();
        counts[row * 4 + column] += 1.0;
    }
    std::vector<double> observed;
    std::vector<double> expected;
    for (int i = 0; i < 16; ++i) {
        if (kMask4x4[i] == 0.0f) {
            EXPECT_EQ(counts[i], 0.0) << "closed pixel " << i;
        } else {
            observed.push_back(counts[i]);
            expected.push_back(kCount * kMask4x4[i] / 5.6);
        }
    }
    // p > 0.01 for the fixed seed; uniform frequencies over the 9 open pixels (ignoring
    // the weights) give chi^2 ~ 7e4.
    EXPECT_LT(chi_squared(observed, expected),
              chi_squared_p01(static_cast<int>(observed.size()) - 1));
}

TEST(Aperture, MaskSamplesAreUniformWithinEachPixel) {
    const Aperture mask = Aperture::mask(kMask4x4, 4, 4, kMaskSizeM);
    const double pitch_m = kMaskSizeM / 4.0;
    constexpr int kSub = 8;  // 8 x 8 sub-cells of the position within its pixel
    constexpr int kCount = 100000;
    std::vector<double> observed(kSub * kSub, 0.0);
    for (const Vec2d& p : draw(mask, kCount, 5)) {
        const Vec2d cell = p / pitch_m + Vec2d(2.0, 2.0);
        const Vec2d fraction = cell - cell.array().floor().matrix();
        const int i = std::min(static_cast<int>(fraction.x() * kSub), kSub - 1);
        const int j = std::min(static_cast<int>(fraction.y() * kSub), kSub - 1);
        observed[j * kSub + i] += 1.0;
    }
    const std::vector<double> expected(observed.size(), double(kCount) / observed.size());
    // p > 0.01 for the fixed seed; placing x at fraction^2 in its pixel gives chi^2 ~ 5e4.
    EXPECT_LT(chi_squared(observed, expected), chi_squared_p01(kSub * kSub - 1));
}

TEST(Aperture, MaskRowsRunTopToBottomAndColumnsLeftToRight) {
    // A 4 x 2 mask (not square: its longer side spans size_m) open only at column 3 of
    // row 0: the right end of the top (most negative y) row.
    std::vector<float> t(8, 0.0f);
    t[3] = 1.0f;
    const double size_m = 0.04;
    const Aperture mask = Aperture::mask(t, 4, 2, size_m);
    const double pitch_m = size_m / 4.0;
    for (const Vec2d& p : draw(mask, 2000, 3)) {
        EXPECT_TRUE(p.x() > pitch_m && p.x() < 2.0 * pitch_m) << p.transpose();
        EXPECT_TRUE(p.y() > -pitch_m && p.y() < 0.0) << p.transpose();
    }
    EXPECT_EQ(mask.transmission({1.5 * pitch_m, -0.5 * pitch_m}), 1.0);
    EXPECT_EQ(mask.transmission({1.5 * pitch_m, 0.5 * pitch_m}), 0.0);    // row 1
    EXPECT_EQ(mask.transmission({-1.5 * pitch_m, -0.5 * pitch_m}), 0.0);  // column 0
    EXPECT_EQ(mask.transmission({0.0, 1.5 * pitch_m}), 0.0);              // outside
    EXPECT_DOUBLE_EQ(mask.area_m2(), pitch_m * pitch_m);
    EXPECT_DOUBLE_EQ(mask.diameter_m(), 2.0 * std::hypot(2.0 * pitch_m, pitch_m));
}

TEST(Aperture, ExtremeRandomNumbersStayInsideTheOpenArea) {
    // The corners of [0,1)^2 are where rounding pushes a point onto or over an edge; the
    // mask's last row and column are closed, so u near 1 (or 1 itself, which sample()
    // tolerates) must fall back to open pixels.
    const std::vector<Aperture> shapes = {Aperture::disc(0.01), Aperture::polygon(3, 0.01, 0.0),
                                          Aperture::polygon(7, 0.01, 1.0),
                                          Aperture::mask(kMask4x4, 4, 4, kMaskSizeM),
                                          Aperture::mask({0.0f, 0.0f, 0.3f, 0.0f}, 2, 2, 0.01)};
    const double values[] = {0.0, 1e-300, 1e-17, 0.25, 0.5, 1.0 - 1e-12, kAlmostOne, 1.0};
    for (const Aperture& shape : shapes) {
        for (double u1 : values) {
            for (double u2 : values) {
                const Vec2d p = shape.sample(u1, u2);
                EXPECT_GT(shape.transmission(p), 0.0) << shape.shape_name() << " u = (" << u1
                                                      << ", " << u2 << ") -> " << p.transpose();
            }
        }
    }
}

TEST(Aperture, SamplingIsAPureFunctionOfTheRandomNumbers) {
    const std::vector<Aperture> shapes = {Aperture::disc(0.01), Aperture::polygon(6, 0.01, 0.2),
                                          Aperture::mask(kMask4x4, 4, 4, kMaskSizeM)};
    for (const Aperture& shape : shapes) {
        const Aperture copy = shape;  // NOLINT(performance-unnecessary-copy-initialization)
        const std::vector<Vec2d> forward = draw(shape, 1000, 42);
        // The same numbers in reverse order, from a copy, after other calls: same points.
        for (int i = 999; i >= 0; --i) {
            sim::RandomSequence rng(42, 0, 0, sim::RngPurpose::kPixelSamples, 0,
                                    static_cast<std::uint32_t>(i));
            const double u1 = rng.uniform();
            const double u2 = rng.uniform();
            shape.sample(u2, u1);
            const Vec2d again = copy.sample(u1, u2);
            EXPECT_EQ(again.x(), forward[i].x()) << shape.shape_name() << " sample " << i;
            EXPECT_EQ(again.y(), forward[i].y()) << shape.shape_name() << " sample " << i;
        }
    }
}

TEST(Aperture, ToJsonDescribesTheResolvedShape) {
    const nlohmann::json disc = Aperture::disc(0.004).to_json();
    EXPECT_EQ(disc["shape"], "disc");
    EXPECT_DOUBLE_EQ(disc["diameter_m"].get<double>(), 0.004);
    EXPECT_DOUBLE_EQ(disc["area_m2"].get<double>(), kPi * 0.002 * 0.002);
    // 70 degrees is 10 degrees past one sixth of a turn: the same hexagon as 10 degrees.
    const nlohmann::json hexagon = Aperture::polygon(6, 0.004, sim::radians(70.0)).to_json();
    EXPECT_EQ(hexagon["shape"], "polygon");
    EXPECT_EQ(hexagon["blades"], 6);
    EXPECT_NEAR(hexagon["rotation_deg"].get<double>(), 10.0, 1e-12);  // deg, rounding only
    const nlohmann::json mask = Aperture::mask(kMask4x4, 4, 4, kMaskSizeM).to_json();
    EXPECT_EQ(mask["shape"], "mask");
    EXPECT_EQ(mask["width"], 4);
    EXPECT_EQ(mask["height"], 4);
    EXPECT_EQ(mask["open_pixels"], 9);
    EXPECT_DOUBLE_EQ(mask["pixel_pitch_m"].get<double>(), kMaskSizeM / 4.0);
    std::vector<float> other = kMask4x4;
    other[1] = 0.5f;
    EXPECT_NE(Aperture::mask(other, 4, 4, kMaskSizeM).to_json()["transmission_fnv1a64"],
              mask["transmission_fnv1a64"]);
}

TEST(Aperture, RejectsBadArgumentsAsProgrammerErrors) {
    // The scene-file reader validates user input; direct callers get an InternalError.
    EXPECT_THROW(Aperture::disc(0.0), sim::InternalError);
    EXPECT_THROW(Aperture::disc(sim::kInf), sim::InternalError);
    EXPECT_THROW(Aperture::polygon(2, 0.01, 0.0), sim::InternalError);
    EXPECT_THROW(Aperture::polygon(6, -0.01, 0.0), sim::InternalError);
    EXPECT_THROW(Aperture::mask({0.0f, 0.0f, 0.0f, 0.0f}, 2, 2, 0.01), sim::InternalError);
    EXPECT_THROW(Aperture::mask({1.0f, 1.0f, 1.0f}, 2, 2, 0.01), sim::InternalError);
    EXPECT_THROW(Aperture::mask({1.0f, 1.5f, 1.0f, 1.0f}, 2, 2, 0.01), sim::InternalError);
    EXPECT_THROW(read_aperture(std::nullopt, 0.0), sim::InternalError);
}

TEST(ApertureBlock, DefaultsToADiscOfTheLensDiameter) {
    const fs::path scene = "scene.json";
    for (const char* text :
         {R"({})", R"({"aperture": {}})", R"({"aperture": {"shape": "disc"}})"}) {
        const Aperture a = read(text, scene, 0.005);
        EXPECT_EQ(a.shape_name(), "disc") << text;
        EXPECT_DOUBLE_EQ(a.diameter_m(), 0.005) << text;
    }
}

TEST(ApertureBlock, ReadsAPolygon) {
    const Aperture a =
        read(R"({"aperture": {"shape": "polygon", "blades": 5, "rotation_deg": 30}})", "scene.json",
             0.006);
    const Aperture expected = Aperture::polygon(5, 0.006, sim::radians(30.0));
    EXPECT_EQ(a.to_json(), expected.to_json());
    EXPECT_DOUBLE_EQ(a.diameter_m(), 0.006);
    EXPECT_EQ(a.sample(0.3, 0.7), expected.sample(0.3, 0.7));
}

TEST(ApertureBlock, ReadsTheCodedMaskPngRelativeToTheSceneFile) {
    const testing::ScratchDir dir;
    fs::create_directories(dir / "masks");
    fs::copy_file(testing::data_path("aperture/mura7.png"), dir / "masks/mura7.png");
    const double d_m = 0.014;
    const double pitch_m = d_m / 7.0;
    const std::string absolute = testing::data_path("aperture/mura7.png").string();
    for (const std::string& image : {std::string("masks/mura7.png"), absolute}) {
        const Aperture a = read(R"({"aperture": {"shape": "mask", "image": ")" + image + R"("}})",
                                dir / "scene.json", d_m);
        EXPECT_EQ(a.shape_name(), "mask");
        int open = 0;
        for (int row = 0; row < 7; ++row) {
            for (int column = 0; column < 7; ++column) {
                const double expected = mura7_open(row, column) ? 1.0 : 0.0;
                open += mura7_open(row, column);
                EXPECT_EQ(a.transmission(pitch_m * Vec2d(column - 3.0, row - 3.0)), expected)
                    << image << ": pixel " << column << ", " << row;
            }
        }
        EXPECT_EQ(open, 24);
        EXPECT_NEAR(a.area_m2(), open * pitch_m * pitch_m, 1e-15);  // m^2, rounding only
        // Open pixels reach the bottom-left corner (column 0, row 6) of the square.
        EXPECT_NEAR(a.diameter_m(), std::sqrt(2.0) * d_m, 1e-15);  // m, rounding only
        for (const Vec2d& p : draw(a, 5000, 8)) {
            const auto [column, row] = pixel_of(p, 7, 7, pitch_m);
            ASSERT_TRUE(mura7_open(row, column)) << p.transpose();
        }
    }
}

TEST(ApertureBlock, InvertsAMask) {
    const double d_m = 0.014;
    const double pitch_m = d_m / 7.0;
    const std::string text = R"({"aperture": {"shape": "mask", "image": ")" +
                             testing::data_path("aperture/mura7.png").string() +
                             R"(", "invert": true}})";
    const Aperture a = read(text, "scene.json", d_m);
    for (int row = 0; row < 7; ++row) {
        for (int column = 0; column < 7; ++column) {
            EXPECT_EQ(a.transmission(pitch_m * Vec2d(column - 3.0, row - 3.0)),
                      mura7_open(row, column) ? 0.0 : 1.0)
                << column << ", " << row;
        }
    }
    EXPECT_NEAR(a.area_m2(), 25 * pitch_m * pitch_m, 1e-15);  // m^2, rounding only
}

TEST(ApertureBlock, Normalises16BitGreyAndRgbMasks) {
    const testing::ScratchDir dir;
    const std::vector<std::uint16_t> grey16 = {0, 16384, 32768, 65535};
    sim::write_png(dir / "grey16.png", 4, 1, 1, std::span<const std::uint16_t>(grey16));
    const std::vector<std::uint8_t> rgb = {255, 0, 0, 0, 255, 255};  // red, cyan
    sim::write_png(dir / "rgb.png", 2, 1, 3, std::span<const std::uint8_t>(rgb));
    const std::vector<std::uint8_t> grey_alpha = {51, 0, 255, 255};  // alpha is ignored
    sim::write_png(dir / "ga.png", 2, 1, 2, std::span<const std::uint8_t>(grey_alpha));
    const auto mask = [&](const std::string& name) {
        return read(R"({"aperture": {"shape": "mask", "image": ")" + name + R"("}})",
                    dir / "scene.json", 1.0);
    };
    // Pixel centres of a w x 1 mask spanning 1 m: x = (i + 0.5) / w - 0.5, y = 0.
    const Aperture a16 = mask("grey16.png");
    for (int i = 0; i < 4; ++i) {
        EXPECT_FLOAT_EQ(a16.transmission({(i + 0.5) / 4.0 - 0.5, 0.0}), grey16[i] / 65535.0f) << i;
    }
    const Aperture argb = mask("rgb.png");
    EXPECT_FLOAT_EQ(argb.transmission({-0.25, 0.0}), 0.2126f);  // Rec. 709 luminance
    EXPECT_FLOAT_EQ(argb.transmission({0.25, 0.0}), 0.7152f + 0.0722f);
    const Aperture aga = mask("ga.png");
    EXPECT_FLOAT_EQ(aga.transmission({-0.25, 0.0}), 0.2f);
    EXPECT_FLOAT_EQ(aga.transmission({0.25, 0.0}), 1.0f);
}

TEST(ApertureBlock, RejectsAnUnknownShape) {
    const std::string message = config_error(R"({"aperture": {"shape": "star"}})", "scene.json");
    EXPECT_THAT(message, HasSubstr("scene.json: /aperture/shape: must be one of"));
    EXPECT_THAT(message, HasSubstr("polygon"));
    EXPECT_THAT(message, HasSubstr("\"star\""));
}

TEST(ApertureBlock, RejectsFewerThanThreeBlades) {
    const std::string message =
        config_error(R"({"aperture": {"shape": "polygon", "blades": 2}})", "scene.json");
    EXPECT_THAT(message, HasSubstr("scene.json: /aperture/blades: "));
    EXPECT_THAT(message, HasSubstr("3"));
    EXPECT_THAT(message, HasSubstr("got 2"));
    EXPECT_THAT(config_error(R"({"aperture": {"shape": "polygon"}})", "scene.json"),
                HasSubstr("scene.json: /aperture/blades: is required"));
}

TEST(ApertureBlock, RejectsAMissingMaskImage) {
    const testing::ScratchDir dir;
    const std::string message = config_error(
        R"({"aperture": {"shape": "mask", "image": "masks/none.png"}})", dir / "scene.json");
    EXPECT_THAT(message, HasSubstr((dir / "scene.json").string() + ": /aperture/image: "));
    EXPECT_THAT(message, HasSubstr((dir / "masks/none.png").string()));
    EXPECT_THAT(message, HasSubstr("No such file or directory"));
    EXPECT_THAT(config_error(R"({"aperture": {"shape": "mask", "image": ""}})", "scene.json"),
                HasSubstr("scene.json: /aperture/image: must be the path of a mask image"));
    EXPECT_THAT(config_error(R"({"aperture": {"shape": "mask"}})", "scene.json"),
                HasSubstr("scene.json: /aperture/image: is required"));
}

TEST(ApertureBlock, RejectsAnAllBlackMask) {
    const testing::ScratchDir dir;
    const std::vector<std::uint8_t> black(16, 0);
    sim::write_png(dir / "black.png", 4, 4, 1, std::span<const std::uint8_t>(black));
    const std::vector<std::uint8_t> white(16, 255);
    sim::write_png(dir / "white.png", 4, 4, 1, std::span<const std::uint8_t>(white));
    const std::string message = config_error(
        R"({"aperture": {"shape": "mask", "image": "black.png"}})", dir / "scene.json");
    EXPECT_THAT(message, HasSubstr((dir / "scene.json").string() + ": /aperture/image: "));
    EXPECT_THAT(message, HasSubstr((dir / "black.png").string() + " has no open pixel"));
    EXPECT_THAT(
        config_error(R"({"aperture": {"shape": "mask", "image": "white.png", "invert": true}})",
                     dir / "scene.json"),
        HasSubstr("has no open pixel (every transmission is 0 after invert)"));
}

TEST(ApertureBlock, RejectsUnknownKeys) {
    // Keys of another shape are unknown too: blades mean nothing to a disc.
    EXPECT_THAT(config_error(R"({"aperture": {"shape": "disc", "blades": 6}})", "scene.json"),
                HasSubstr("scene.json: /aperture/blades: unknown key"));
    EXPECT_THAT(config_error(R"({"aperture": {"shape": "polygon", "blades": 6, "radius": 1}})",
                             "scene.json"),
                HasSubstr("scene.json: /aperture/radius: unknown key"));
    // Before the image is read: the unknown key is reported, not the missing file.
    EXPECT_THAT(config_error(R"({"aperture": {"shape": "mask", "image": "x.png", "inverted": 1}})",
                             "scene.json"),
                HasSubstr("scene.json: /aperture/inverted: unknown key"));
}

TEST(ApertureBlock, RejectsFloatAndOversizedMasks) {
    const testing::ScratchDir dir;
    const std::vector<float> values = {0.0f, 0.5f, 1.0f, 1.0f};
    sim::write_pfm(dir / "float.pfm", 4, 1, 1, values);
    const std::string message = config_error(
        R"({"aperture": {"shape": "mask", "image": "float.pfm"}})", dir / "scene.json");
    EXPECT_THAT(message, HasSubstr((dir / "scene.json").string() + ": /aperture/image: "));
    EXPECT_THAT(message, HasSubstr("must have 8- or 16-bit integer samples"));
    EXPECT_THAT(message, HasSubstr("got 32-bit"));
    const std::vector<std::uint8_t> wide(4097, 255);
    sim::write_png(dir / "wide.png", 4097, 1, 1, std::span<const std::uint8_t>(wide));
    EXPECT_THAT(
        config_error(R"({"aperture": {"shape": "mask", "image": "wide.png"}})", dir / "scene.json"),
        HasSubstr("must be at most 4096 pixels per side, got 4097 x 1"));
}

}  // namespace
}  // namespace depthsim::sensors

namespace depthsim::sensors {
namespace {

// The pinhole's exact aperture integral (sensors/camera/lens.h) against a quadrature of
// s^2 / d^4 over the disc: the midpoint rule on a 400 x 400 polar grid, whose error
// (second order in the cell size, on an integrand that varies by < 2x over the disc) is
// below 1e-5 relative.
TEST(PinholeAperture, MeanDiscGeometryIsTheDiscIntegralOfTheGeometryFactor) {
    const double s = 1.0;
    for (double r : {0.01, 0.2, 0.42}) {          // f/50, f/2.5, f/1.2
        for (double h : {0.0, 0.1, 0.58, 1.5}) {  // on the axis to 56 degrees off it
            constexpr int kN = 400;
            double sum = 0.0;
            for (int a = 0; a < kN; ++a) {
                const double rho = r * (a + 0.5) / kN;
                for (int b = 0; b < kN; ++b) {
                    const double phi = 2.0 * sim::kPi * (b + 0.5) / kN;
                    const double dx = h - rho * std::cos(phi), dy = rho * std::sin(phi);
                    const double d2 = s * s + dx * dx + dy * dy;
                    sum += s * s / (d2 * d2) * rho;
                }
            }
            const double mean = sum * (r / kN) * (2.0 * sim::kPi / kN) / (sim::kPi * r * r);
            EXPECT_NEAR(mean_disc_geometry(s, h, r), mean, 1e-5 * mean) << r << " " << h;
        }
    }
    // A vanishing aperture is the pinhole's own cos^4 / s'^2.
    EXPECT_NEAR(mean_disc_geometry(2.0, 1.0, 0.0), 4.0 / std::pow(5.0, 2.0), 1e-15);
}

}  // namespace
}  // namespace depthsim::sensors
