// The thin-lens aperture. Keys of a lens's "aperture" block read here:
//
// | key          | type | unit | default  | range               | meaning                       |
// |--------------|------|------|----------|---------------------|-------------------------------|
// | shape        | str  |      | "disc"   | disc, polygon, mask | the open area's shape         |
// | blades       | int  |      | required | 3..256              | polygon: number of sides      |
// | rotation_deg | num  | deg  | 0        | finite              | polygon: first vertex, from   |
// |              |      |      |          |                     | +x towards +y (down)          |
// | image        | str  |      | required | a readable image,   | mask: 8/16-bit grey or RGB,   |
// |              |      |      |          | <= 4096 px a side   | relative to the scene file    |
// | invert       | bool |      | false    |                     | mask: transmission 1 - value  |
//
// The size comes from the lens (its f-number or aperture_diameter_m), passed in as
// diameter_m: a disc has that diameter, a polygon that circumscribed diameter, and a
// mask image spans a square of that side (its longer side, if not square), so an
// all-white mask is a square aperture. Mask samples are linear transmission (no sRGB
// decoding): 8-bit values / 255, 16-bit / 65535; RGB is reduced to Rec. 709 luminance,
// alpha is ignored.

#include "sensors/camera/aperture.h"

#include "sim/error.h"
#include "sim/png_io.h"
#include "sim/sampling.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>

namespace depthsim::sensors {

namespace fs = std::filesystem;
using sim::kPi;
using sim::Vec2d;

namespace {

// Points within this fraction of the size of a disc's or polygon's rim count as inside,
// so that rounding in sample() never puts a point of the closed shape outside it.
constexpr double kRimTolerance = 1e-12;
// Samples of a mask keep this fraction of a pixel away from the pixel's edges, so that
// transmission() of a sample is its own pixel's whatever the rounding (a bias of 1e-9
// pixel, far below any physical effect).
constexpr double kPixelInset = 1e-9;
constexpr int kMaxBlades = 256;
constexpr int kMaxMaskSide = 4096;

// Bin k of a piecewise-constant distribution with unnormalised cumulative weights `cdf`
// (n + 1 entries, cdf[0] = 0), chosen with probability (cdf[k+1] - cdf[k]) / cdf[n] by
// inverting the CDF at u in [0,1); `remapped` gets u's position within the bin, in
// [kPixelInset, 1 - kPixelInset], so one random number serves both choices (pbrt-v4's
// PiecewiseConstant1D). Bins of zero weight are never chosen.
std::size_t pick_bin(std::span<const double> cdf, double u, double& remapped) {
    const double total = cdf.back();
    // For u < 1, u * total < total (rounding is monotone and (1 - 2^-53) total rounds
    // below total); the clamp keeps u = 1 inside the table, in the last bin of positive
    // weight.
    const double x = std::min(u * total, std::nextafter(total, 0.0));
    const auto upper = std::upper_bound(cdf.begin() + 1, cdf.end(), x);
    const std::size_t k = static_cast<std::size_t>(upper - cdf.begin()) - 1;
    const double fraction = (x - cdf[k]) / (cdf[k + 1] - cdf[k]);
    remapped = std::clamp(fraction, kPixelInset, 1.0 - kPixelInset);
    return k;
}

std::uint64_t fnv1a64(std::span<const float> values, int width, int height) {
    std::uint64_t hash = 14695981039346656037ull;
    const auto mix = [&hash](const void* data, std::size_t size) {
        const auto* bytes = static_cast<const unsigned char*>(data);
        for (std::size_t i = 0; i < size; ++i) hash = (hash ^ bytes[i]) * 1099511628211ull;
    };
    mix(&width, sizeof width);
    mix(&height, sizeof height);
    mix(values.data(), values.size_bytes());
    return hash;
}

}  // namespace

// The mask's pixel grid and its sampling tables: a marginal distribution over rows and
// one conditional distribution over the columns of each row (pbrt-v4's
// PiecewiseConstant2D), both proportional to transmission, so a sample costs two binary
// searches.
struct Aperture::MaskData {
    int width = 0;
    int height = 0;
    double size_m = 0.0;
    double pitch_m = 0.0;  // side of a (square) pixel
    Vec2d origin_m;        // the top-left corner of pixel (0, 0)
    std::vector<float> transmission;
    std::vector<double> row_cdf;     // height + 1 entries: cumulative row sums
    std::vector<double> column_cdf;  // height rows of width + 1 entries each
    double area_m2 = 0.0;
    double diameter_m = 0.0;
    std::int64_t open_pixels = 0;
    std::uint64_t hash = 0;

    std::span<const double> columns(std::size_t row) const {
        const std::size_t stride = static_cast<std::size_t>(width) + 1;
        return std::span<const double>(column_cdf).subspan(row * stride, stride);
    }
};

Aperture Aperture::disc(double diameter_m) {
    DS_CHECK(std::isfinite(diameter_m) && diameter_m > 0.0, "diameter_m = {}", diameter_m);
    return Aperture(Disc{0.5 * diameter_m});
}

Aperture Aperture::polygon(int blades, double diameter_m, double rotation_rad) {
    DS_CHECK(blades >= 3, "blades = {}", blades);
    DS_CHECK(std::isfinite(diameter_m) && diameter_m > 0.0, "diameter_m = {}", diameter_m);
    DS_CHECK(std::isfinite(rotation_rad), "rotation_rad = {}", rotation_rad);
    Polygon p;
    p.blades = blades;
    p.radius_m = 0.5 * diameter_m;
    // A regular n-gon is unchanged by a turn of 2 pi / n: keep the rotation in [0, 2 pi / n).
    const double step = 2.0 * kPi / blades;
    p.rotation_rad = rotation_rad - step * std::floor(rotation_rad / step);
    if (!(p.rotation_rad >= 0.0 && p.rotation_rad < step)) p.rotation_rad = 0.0;  // rounding
    p.apothem_m = p.radius_m * std::cos(kPi / blades);
    p.vertex.resize(static_cast<std::size_t>(blades) + 1);
    for (int k = 0; k < blades; ++k) {
        const double angle = p.rotation_rad + step * k;
        p.vertex[k] = p.radius_m * Vec2d(std::cos(angle), std::sin(angle));
    }
    p.vertex[blades] = p.vertex[0];
    return Aperture(std::move(p));
}

Aperture Aperture::mask(std::vector<float> transmission, int width, int height, double size_m) {
    DS_CHECK(width > 0 && height > 0, "width = {}, height = {}", width, height);
    DS_CHECK(transmission.size() == static_cast<std::size_t>(width) * height,
             "{} values for {} x {} pixels", transmission.size(), width, height);
    DS_CHECK(std::isfinite(size_m) && size_m > 0.0, "size_m = {}", size_m);
    auto data = std::make_shared<MaskData>();
    data->width = width;
    data->height = height;
    data->size_m = size_m;
    data->pitch_m = size_m / std::max(width, height);
    data->origin_m = -0.5 * data->pitch_m * Vec2d(width, height);
    data->row_cdf.assign(static_cast<std::size_t>(height) + 1, 0.0);
    data->column_cdf.assign((static_cast<std::size_t>(width) + 1) * height, 0.0);
    double farthest_m = 0.0;
    for (int y = 0; y < height; ++y) {
        double* cdf = data->column_cdf.data() + static_cast<std::size_t>(y) * (width + 1);
        for (int x = 0; x < width; ++x) {
            const float t = transmission[static_cast<std::size_t>(y) * width + x];
            DS_CHECK(t >= 0.0f && t <= 1.0f, "transmission of pixel ({}, {}) = {}", x, y, t);
            cdf[x + 1] = cdf[x] + t;
            if (t == 0.0f) continue;
            ++data->open_pixels;
            // The pixel's corner farthest from the axis.
            const Vec2d lo = data->origin_m + data->pitch_m * Vec2d(x, y);
            const Vec2d hi = lo + Vec2d::Constant(data->pitch_m);
            farthest_m = std::max(farthest_m, lo.cwiseAbs().cwiseMax(hi.cwiseAbs()).norm());
        }
        data->row_cdf[y + 1] = data->row_cdf[y] + cdf[width];
    }
    DS_CHECK(data->row_cdf.back() > 0.0, "every transmission is 0");
    data->area_m2 = data->row_cdf.back() * data->pitch_m * data->pitch_m;
    data->diameter_m = 2.0 * farthest_m;
    data->hash = fnv1a64(transmission, width, height);
    data->transmission = std::move(transmission);
    return Aperture(Mask{std::move(data)});
}

Vec2d Aperture::sample(double u1, double u2) const {
    switch (m_shape.index()) {
        case 0:
            // Shirley & Chiu's concentric map: area-preserving, and it keeps the strata
            // of stratified input compact.
            return std::get<Disc>(m_shape).radius_m * sim::sample_concentric_disc(u1, u2);
        case 1: {
            // The fan of `blades` equal triangles (centre, v_k, v_k+1): u1 picks one and is
            // reused; sqrt gives the distance fraction from the centre and u2 the position
            // along the edge, a uniform point (Osada et al. 2002, eq. 1).
            const Polygon& p = std::get<Polygon>(m_shape);
            const double scaled = u1 * p.blades;
            const int k = std::min(static_cast<int>(scaled), p.blades - 1);
            const double s = std::sqrt(std::min(scaled - k, 1.0));
            return s * ((1.0 - u2) * p.vertex[k] + u2 * p.vertex[k + 1]);
        }
        default: {
            const MaskData& m = *std::get<Mask>(m_shape).data;
            double fy;
            double fx;
            const std::size_t row = pick_bin(m.row_cdf, u2, fy);
            const std::size_t column = pick_bin(m.columns(row), u1, fx);
            return m.origin_m + m.pitch_m * Vec2d(static_cast<double>(column) + fx,
                                                  static_cast<double>(row) + fy);
        }
    }
}

double Aperture::transmission(const Vec2d& p_m) const {
    switch (m_shape.index()) {
        case 0: {
            const double r = std::get<Disc>(m_shape).radius_m;
            return p_m.norm() <= r * (1.0 + kRimTolerance) ? 1.0 : 0.0;
        }
        case 1: {
            // The edge facing p is that of the sector p's angle falls in; p is inside when
            // its projection on that edge's midpoint direction is within the apothem.
            const Polygon& p = std::get<Polygon>(m_shape);
            const double step = 2.0 * kPi / p.blades;
            const double angle = std::atan2(p_m.y(), p_m.x()) - p.rotation_rad;
            const int k = static_cast<int>(std::floor(angle / step));
            const int sector = ((k % p.blades) + p.blades) % p.blades;
            const Vec2d mid = 0.5 * (p.vertex[sector] + p.vertex[sector + 1]);
            return p_m.dot(mid) <= p.apothem_m * p.apothem_m * (1.0 + kRimTolerance) ? 1.0 : 0.0;
        }
        default: {
            const MaskData& m = *std::get<Mask>(m_shape).data;
            const Vec2d cell = (p_m - m.origin_m) / m.pitch_m;
            const double x = std::floor(cell.x());
            const double y = std::floor(cell.y());
            if (!(x >= 0.0 && x < m.width && y >= 0.0 && y < m.height)) return 0.0;
            return m
                .transmission[static_cast<std::size_t>(y) * m.width + static_cast<std::size_t>(x)];
        }
    }
}

double Aperture::area_m2() const {
    switch (m_shape.index()) {
        case 0: {
            const double r = std::get<Disc>(m_shape).radius_m;
            return kPi * r * r;
        }
        case 1: {
            const Polygon& p = std::get<Polygon>(m_shape);
            return 0.5 * p.blades * p.radius_m * p.radius_m * std::sin(2.0 * kPi / p.blades);
        }
        default:
            return std::get<Mask>(m_shape).data->area_m2;
    }
}

double Aperture::diameter_m() const {
    switch (m_shape.index()) {
        case 0:
            return 2.0 * std::get<Disc>(m_shape).radius_m;
        case 1:
            return 2.0 * std::get<Polygon>(m_shape).radius_m;
        default:
            return std::get<Mask>(m_shape).data->diameter_m;
    }
}

std::string_view Aperture::shape_name() const {
    constexpr std::string_view kNames[] = {"disc", "polygon", "mask"};
    return kNames[m_shape.index()];
}

nlohmann::json Aperture::to_json() const {
    nlohmann::json out = {{"shape", shape_name()}};
    if (const auto* p = std::get_if<Polygon>(&m_shape)) {
        out["blades"] = p->blades;
        out["rotation_deg"] = p->rotation_rad * (180.0 / kPi);
    } else if (const auto* m = std::get_if<Mask>(&m_shape)) {
        const MaskData& d = *m->data;
        out["width"] = d.width;
        out["height"] = d.height;
        out["size_m"] = d.size_m;
        out["pixel_pitch_m"] = d.pitch_m;
        out["open_pixels"] = d.open_pixels;
        out["transmission_fnv1a64"] = fmt::format("{:016x}", d.hash);
    }
    out["diameter_m"] = diameter_m();
    out["area_m2"] = area_m2();
    return out;
}

namespace {

struct MaskSpec {
    fs::path path;  // resolved against the scene file's folder
    bool invert = false;
};

MaskSpec read_mask_spec(const sim::Params& block) {
    const std::string image = block.string("image");
    if (image.empty()) block.fail_value("image", "must be the path of a mask image");
    MaskSpec spec;
    spec.path = fs::path(image);
    if (spec.path.is_relative()) spec.path = fs::path(block.file()).parent_path() / spec.path;
    spec.invert = block.boolean("invert", false);
    return spec;
}

// The factor that maps stored samples to [0, 1]: only integer samples have a known full
// scale, and OpenEXR's 16-bit samples are half floats, not integers.
float full_scale(const sim::Params& block, const MaskSpec& spec, int bits) {
    std::string extension = spec.path.extension().string();
    for (char& c : extension) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if ((bits == 8 || bits == 16) && extension != ".exr") {
        return bits == 8 ? 255.0f : 65535.0f;
    }
    block.fail("image", fmt::format("the mask image {} must have 8- or 16-bit integer samples "
                                    "(PNG, TIFF, PGM), got {}-bit {}samples",
                                    spec.path.string(), bits, extension == ".exr" ? "float " : ""));
}

std::vector<float> load_mask(const sim::Params& block, const MaskSpec& spec, int& width,
                             int& height) {
    sim::ImageF image;
    try {
        image = sim::read_image(spec.path);
    } catch (const sim::IoError& e) {
        block.fail("image", std::string("cannot read the mask image: ") + e.what());
    }
    if (image.width > kMaxMaskSide || image.height > kMaxMaskSide) {
        block.fail("image",
                   fmt::format("the mask image {} must be at most {} pixels per side, "
                               "got {} x {}",
                               spec.path.string(), kMaxMaskSide, image.width, image.height));
    }
    if (image.width <= 0 || image.height <= 0 || image.channels <= 0) {
        block.fail("image", fmt::format("the mask image {} is empty", spec.path.string()));
    }
    const float scale = full_scale(block, spec, image.bits);
    width = image.width;
    height = image.height;
    const std::size_t count = static_cast<std::size_t>(width) * height;
    const std::size_t channels = static_cast<std::size_t>(image.channels);
    std::vector<float> transmission(count);
    bool open = false;
    for (std::size_t i = 0; i < count; ++i) {
        const float* px = image.pixels.data() + i * channels;
        // Rec. 709 luminance for colour images; a grey image's (first) channel otherwise.
        const float value =
            channels >= 3 ? 0.2126f * px[0] + 0.7152f * px[1] + 0.0722f * px[2] : px[0];
        const float t = std::clamp(value / scale, 0.0f, 1.0f);
        transmission[i] = spec.invert ? 1.0f - t : t;
        open = open || transmission[i] > 0.0f;
    }
    if (!open) {
        block.fail("image", fmt::format("the mask image {} has no open pixel (every transmission "
                                        "is 0{})",
                                        spec.path.string(), spec.invert ? " after invert" : ""));
    }
    return transmission;
}

}  // namespace

Aperture read_aperture(const std::optional<sim::Params>& block, double diameter_m) {
    DS_CHECK(std::isfinite(diameter_m) && diameter_m > 0.0, "diameter_m = {}", diameter_m);
    if (!block) return Aperture::disc(diameter_m);
    const sim::Params& b = *block;
    const std::string shape = b.choice("shape", {"disc", "polygon", "mask"}, "disc");
    if (shape == "polygon") {
        const int blades = static_cast<int>(b.integer("blades", 3, kMaxBlades));
        const double rotation_deg = b.number("rotation_deg", 0.0, sim::Range::any());
        b.finish();
        return Aperture::polygon(blades, diameter_m, sim::radians(rotation_deg));
    }
    if (shape == "mask") {
        const MaskSpec spec = read_mask_spec(b);
        b.finish();  // unknown keys first: they are cheaper to fix than the image
        int width = 0;
        int height = 0;
        std::vector<float> transmission = load_mask(b, spec, width, height);
        return Aperture::mask(std::move(transmission), width, height, diameter_m);
    }
    b.finish();
    return Aperture::disc(diameter_m);
}

}  // namespace depthsim::sensors
