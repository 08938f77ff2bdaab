// Elements of the scene file's "lights" array.
//
// | type        | keys                                                    |
// |-------------|---------------------------------------------------------|
// | point       | position_m, power_w, profile (optional)                 |
// | spot        | position_m, direction, power_w, inner_angle_deg,        |
// |             | outer_angle_deg                                         |
// | directional | direction (where the light travels), irradiance_w_m2   |
// | ambient     | radiance_w_m2_sr                                        |
// | projector   | width, height, intrinsics, distortion, pose, power_w,   |
// |             | pattern                                                 |
//
// Every light also takes "band": "visible" (default; "color" [r, g, b] >= 0
// multiplies the value per channel) or "nir" (the value goes to the NIR band;
// "wavelength_nm" in [700, 1700], default 850, is recorded).
// A point light's "profile": {"type": "isotropic"} (default), {"type": "cosine",
// "axis": [..], "exponent": n} (cos^n in front, dark behind: a LED), or {"type":
// "table", "axis": [..], "angles_deg": [0, ...], "relative_intensity": [...]}
// (linear between samples, dark beyond the last angle). Power is always the total
// radiant power: the profile only shapes where it goes.

#include "scenes/object_blocks.h"
#include "sim/error.h"
#include "sim/lens_params.h"
#include "sim/png_io.h"
#include "sim/pose.h"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>

namespace depthsim::scenes {

using sim::Range;
using sim::Spectrum;
using sim::Vec3d;

namespace {

// The spectrum a light puts `value` into, from its "band" and "color".
Spectrum band_spectrum(const sim::Params& block, double value) {
    const std::string band = block.choice("band", {"visible", "nir"}, "visible");
    if (band == "nir") {
        if (block.has("color")) block.fail("color", "applies to the visible band only");
        block.number("wavelength_nm", 850.0, Range::closed(700.0, 1700.0));
        return sim::make_spectrum(0.0, 0.0, 0.0, value);
    }
    if (block.has("wavelength_nm")) block.fail("wavelength_nm", "applies to band \"nir\" only");
    const Vec3d color = block.vec3("color", Vec3d::Ones(), Range::non_negative());
    return sim::make_spectrum(value * color.x(), value * color.y(), value * color.z(), 0.0);
}

Vec3d unit_direction(const sim::Params& block, const char* key) {
    const Vec3d d = block.vec3(key);
    if (!(d.norm() > 0.0)) block.fail_value(key, "must be a non-zero vector");
    return d.normalized();
}

sim::EmissionProfile read_profile(const sim::Params& block) {
    sim::EmissionProfile p;
    const std::string type = block.choice("type", {"isotropic", "cosine", "table"}, "isotropic");
    if (type == "isotropic") {
        block.finish();
        return p;
    }
    p.axis = unit_direction(block, "axis");
    if (type == "cosine") {
        p.kind = sim::EmissionProfile::Kind::kCosinePower;
        p.exponent = block.number("exponent", 1.0, Range::closed(0.0, 1e4));
    } else {
        p.kind = sim::EmissionProfile::Kind::kTable;
        const nlohmann::json& angles = block.raw("angles_deg");
        const nlohmann::json& values = block.raw("relative_intensity");
        if (!angles.is_array() || angles.size() < 2) {
            block.fail_value("angles_deg", "must be an array of at least 2 angles");
        }
        if (!values.is_array() || values.size() != angles.size()) {
            block.fail_value(
                "relative_intensity",
                fmt::format("must be an array of {} values (one per angle)", angles.size()));
        }
        for (std::size_t i = 0; i < angles.size(); ++i) {
            const bool ok = angles[i].is_number() && angles[i].get<double>() >= 0.0 &&
                            angles[i].get<double>() <= 180.0 &&
                            (i == 0 ? angles[i].get<double>() == 0.0
                                    : angles[i].get<double>() > angles[i - 1].get<double>());
            if (!ok) {
                block.fail_value("angles_deg",
                                 "must increase strictly from 0 to at most 180 degrees");
            }
            if (!values[i].is_number() || !(values[i].get<double>() >= 0.0)) {
                block.fail_value("relative_intensity", "must hold numbers >= 0");
            }
            p.table_angle_rad.push_back(sim::radians(angles[i].get<double>()));
            p.table_value.push_back(values[i].get<double>());
        }
        double peak = 0.0;
        for (double v : p.table_value) peak = std::max(peak, v);
        if (!(peak > 0.0)) block.fail_value("relative_intensity", "must not be all zero");
    }
    block.finish();
    return p;
}

void read_spot(const sim::Params& block, sim::PointLight& light) {
    light.profile.kind = sim::EmissionProfile::Kind::kSpot;
    light.profile.axis = unit_direction(block, "direction");
    const double outer = block.number("outer_angle_deg", Range::open(0.0, 180.0));
    const double inner = block.number("inner_angle_deg", 0.0, Range::closed(0.0, 180.0));
    if (!(inner < outer)) {
        block.fail_value("inner_angle_deg", fmt::format("must be < outer_angle_deg ({:g})", outer));
    }
    light.profile.inner_rad = sim::radians(inner);
    light.profile.outer_rad = sim::radians(outer);
}

std::vector<float> read_pattern(const std::optional<sim::Params>& block, int width, int height) {
    const std::size_t pixels = static_cast<std::size_t>(width) * height;
    if (!block) return std::vector<float>(pixels, 1.0f);
    if (!block->has("image")) {
        block->choice("type", {"uniform"}, "uniform");
        const double value = block->number("value", 1.0, Range::closed(0.0, 1.0));
        block->finish();
        return std::vector<float>(pixels, static_cast<float>(value));
    }
    const std::string relative = block->string("image");
    block->finish();
    const std::filesystem::path path =
        std::filesystem::path(block->file()).parent_path() / relative;
    sim::ImageF image;
    try {
        image = sim::read_image(path);
    } catch (const sim::IoError& e) {
        block->fail("image", fmt::format("cannot read \"{}\": {}", relative, e.what()));
    }
    if (image.width != width || image.height != height) {
        block->fail("image", fmt::format("\"{}\" is {}x{}, the projector is {}x{}", relative,
                                         image.width, image.height, width, height));
    }
    // Integer images hold their stored values (0..255, 0..65535); floats are as given.
    const double scale = image.bits == 8 ? 1.0 / 255.0 : image.bits == 16 ? 1.0 / 65535.0 : 1.0;
    std::vector<float> pattern(pixels);
    for (std::size_t i = 0; i < pixels; ++i) {
        pattern[i] =
            static_cast<float>(std::clamp(image.pixels[i * image.channels] * scale, 0.0, 1.0));
    }
    return pattern;
}

sim::ProjectorLight read_projector(const sim::Params& block) {
    sim::ProjectorLight light;
    const int width = static_cast<int>(block.integer("width", 1, 32768));
    const int height = static_cast<int>(block.integer("height", 1, 32768));
    const sim::Intrinsics k = sim::read_intrinsics(block.object("intrinsics"), width, height);
    sim::Distortion d;
    if (const auto distortion = block.optional_object("distortion")) {
        d = sim::read_distortion(*distortion);
    }
    light.lens = std::make_shared<const sim::CameraModel>(width, height, k, d);
    light.world_from_projector = sim::read_pose(block.object("pose"), "world_from_projector");
    light.pattern = read_pattern(block.optional_object("pattern"), width, height);
    light.power_w = band_spectrum(block, block.number("power_w", Range::non_negative()));
    return light;
}

}  // namespace

void read_light(const sim::Params& block, sim::SceneDesc& world) {
    const std::string type =
        block.choice("type", {"point", "spot", "directional", "ambient", "projector"});
    if (type == "point" || type == "spot") {
        sim::PointLight light;
        light.position_m = block.vec3("position_m");
        light.power_w = band_spectrum(block, block.number("power_w", Range::non_negative()));
        if (type == "spot") {
            read_spot(block, light);
        } else if (const auto profile = block.optional_object("profile")) {
            light.profile = read_profile(*profile);
        }
        world.lights.emplace_back(light);
    } else if (type == "directional") {
        sim::DirectionalLight light;
        light.direction = unit_direction(block, "direction");
        light.irradiance_w_m2 =
            band_spectrum(block, block.number("irradiance_w_m2", Range::non_negative()));
        world.lights.emplace_back(light);
    } else if (type == "ambient") {
        sim::AmbientLight light;
        light.radiance_w_m2_sr =
            band_spectrum(block, block.number("radiance_w_m2_sr", Range::non_negative()));
        world.lights.emplace_back(light);
    } else {
        world.lights.emplace_back(read_projector(block));
    }
    block.finish();
}

}  // namespace depthsim::scenes
