// The "projector" block of a sensor.
//
// | key                   | type   | unit | default   | range / meaning                      |
// |-----------------------|--------|------|-----------|--------------------------------------|
// | width, height         | int    | px   | required  | 1..32768                             |
// | intrinsics            | object | px   | required  | fx, fy, cx, cy, skew; or hfov_deg    |
// | distortion            | object |      | all 0     | OpenCV's k1 k2 p1 p2 k3 k4 k5 k6 ... |
// | baseline_m            | number | m    | 0.1       | projector centre at (b, 0, 0) in the |
// |                       |        |      |           | camera frame (x right)               |
// | rotation_deg          | vec3   | deg  | 0 0 0     | projector orientation: rotations     |
// |                       |        |      |           | about camera x, then y, then z       |
// | camera_from_projector | 4x4    | m    |           | instead of baseline_m/rotation_deg:  |
// |                       |        |      |           | rigid, row-major                     |
// | power_w               | number | W    | 1         | > 0, radiant power of a white image  |
// | band                  | string |      | "visible" | "visible" (+ "color" [r, g, b] >= 0, |
// |                       |        |      |           | default 1 1 1) or "nir" (+           |
// |                       |        |      |           | "wavelength_nm" [700, 1700], 850)    |
// | defocus               | object |      | none      | thin lens: aperture_diameter_m > 0   |
// |                       |        |      |           | (or f_number > 0 with focal_length_m |
// |                       |        |      |           | > 0), focus_distance_m > 0 (z-depth) |
// | psf                   | object |      | none      | pixel blur of the optics on the      |
// |                       |        |      |           | image plane: "type": "gaussian"      |
// |                       |        |      |           | (required), "sigma_px" (0, 4] px     |
// | seen_by_other_sensors | bool   |      | true      | the scene's other sensors see its    |
// |                       |        |      |           | light (sensors/emission.h)           |
// | on_frames             | object |      | all       | {"every": n, "first": k}: the frames |
// |                       |        |      |           | it is on; dark on the others         |
//
// Power goes to the pattern's pixels in proportion to their values: pixel (i, j) of
// a W x H image sends power_w * value / (W H) into its own solid angle. Without "psf"
// the pixels are hard boxes (a sinusoid shows as a staircase); with it each pixel's
// light is spread by a Gaussian truncated at 4 sigma (sim/scene_desc.h), as a real
// projector lens spreads a pixel over one to two pixels, keeping its power.

#include "sensors/structured_light/projector.h"

#include "sim/emitters.h"
#include "sim/lens_params.h"
#include "sim/pose.h"

#include <Eigen/Geometry>

namespace depthsim::sensors {

using sim::Range;
using sim::Vec3d;

namespace {

void read_band(const sim::Params& block, Projector& p) {
    p.band = block.choice("band", {"visible", "nir"}, "visible");
    if (p.band == "nir") {
        if (block.has("color")) block.fail("color", "applies to the visible band only");
        p.wavelength_nm = block.number("wavelength_nm", 850.0, Range::closed(700.0, 1700.0));
    } else {
        if (block.has("wavelength_nm")) block.fail("wavelength_nm", "applies to band \"nir\" only");
        p.color = block.vec3("color", Vec3d::Ones(), Range::non_negative());
        if (!(p.color.maxCoeff() > 0.0)) block.fail_value("color", "must not be all 0");
    }
}

void read_defocus(const sim::Params& block, Projector& p) {
    const bool by_diameter = block.has("aperture_diameter_m");
    if (by_diameter == block.has("f_number")) {
        block.fail("", "give either aperture_diameter_m or f_number (with focal_length_m)");
    }
    if (by_diameter) {
        if (block.has("focal_length_m")) {
            block.fail("focal_length_m", "goes with f_number, not aperture_diameter_m");
        }
        p.aperture_diameter_m = block.number("aperture_diameter_m", Range::positive());
    } else {
        const double n = block.number("f_number", Range::positive());
        p.aperture_diameter_m = block.number("focal_length_m", Range::positive()) / n;
    }
    p.focus_distance_m = block.number("focus_distance_m", Range::positive());
    block.finish();
}

void read_psf(const sim::Params& block, Projector& p) {
    block.choice("type", {"gaussian"});
    p.psf_sigma_px = block.number("sigma_px", Range{0.0, sim::kMaxPsfSigmaPx, true, false});
    block.finish();
}

sim::Affine3d baseline_pose(const sim::Params& block) {
    const double baseline_m = block.number("baseline_m", 0.1, Range::any());
    const Vec3d deg = block.vec3("rotation_deg", Vec3d::Zero());
    sim::Affine3d pose = sim::Affine3d::Identity();
    pose.linear() = (Eigen::AngleAxisd(sim::radians(deg.z()), Vec3d::UnitZ()) *
                     Eigen::AngleAxisd(sim::radians(deg.y()), Vec3d::UnitY()) *
                     Eigen::AngleAxisd(sim::radians(deg.x()), Vec3d::UnitX()))
                        .toRotationMatrix();
    pose.translation() = Vec3d(baseline_m, 0.0, 0.0);
    return pose;
}

}  // namespace

sim::Spectrum Projector::power_spectrum() const {
    return band == "nir" ? sim::make_spectrum(0.0, 0.0, 0.0, power_w)
                         : sim::make_spectrum(power_w * color.x(), power_w * color.y(),
                                              power_w * color.z(), 0.0);
}

sim::ProjectorLight Projector::light(const sim::Affine3d& world_from_camera,
                                     std::vector<float> pattern) const {
    sim::ProjectorLight l;
    l.world_from_projector = world_from_camera * camera_from_projector;
    l.lens = lens;
    l.pattern = std::move(pattern);
    l.power_w = power_spectrum();
    l.aperture_diameter_m = aperture_diameter_m;
    l.focus_distance_m = focus_distance_m;
    l.psf_sigma_px = psf_sigma_px;
    return l;
}

nlohmann::json Projector::to_json(const sim::Affine3d& world_from_camera) const {
    nlohmann::json j = {
        {"width", width},
        {"height", height},
        {"intrinsics", sim::intrinsics_json(intrinsics)},
        {"distortion", sim::distortion_json(distortion)},
        {"distortion_model", "opencv"},
        {"camera_from_projector", sim::matrix4_json(camera_from_projector.matrix())},
        {"world_from_projector",
         sim::matrix4_json((world_from_camera * camera_from_projector).matrix())},
        {"projector_frame", "opencv: x right, y down, z forward"},
        {"pixel_convention", "centre of pixel (i, j) at (u, v) = (i, j)"},
        {"power_w", power_w},
        {"band", band},
        {"seen_by_other_sensors", seen_by_others},
        {"on_frames", on_frames.to_json()},
    };
    if (band == "nir") {
        j["wavelength_nm"] = wavelength_nm;
    } else {
        j["color"] = {color.x(), color.y(), color.z()};
    }
    j["defocus"] = aperture_diameter_m > 0.0
                       ? nlohmann::json{{"aperture_diameter_m", aperture_diameter_m},
                                        {"focus_distance_m", focus_distance_m}}
                       : nlohmann::json(nullptr);
    j["psf"] = psf_sigma_px > 0.0 ? nlohmann::json{{"type", "gaussian"},
                                                   {"sigma_px", psf_sigma_px},
                                                   {"truncated_at_sigmas", 4}}
                                  : nlohmann::json(nullptr);
    return j;
}

Projector read_projector(const sim::Params& block) {
    Projector p;
    constexpr std::int64_t kMaxSide = 32768;
    p.width = static_cast<int>(block.integer("width", 1, kMaxSide));
    p.height = static_cast<int>(block.integer("height", 1, kMaxSide));
    p.intrinsics = sim::read_intrinsics(block.object("intrinsics"), p.width, p.height);
    if (const auto d = block.optional_object("distortion")) {
        p.distortion = sim::read_distortion(*d);
    } else {
        block.record("distortion", sim::distortion_json(p.distortion));
    }
    p.power_w = block.number("power_w", 1.0, Range::positive());
    p.seen_by_others = block.boolean("seen_by_other_sensors", true);
    p.on_frames = read_frame_selection(block);
    read_band(block, p);
    if (const auto defocus = block.optional_object("defocus")) read_defocus(*defocus, p);
    if (const auto psf = block.optional_object("psf")) read_psf(*psf, p);
    p.lens =
        std::make_shared<const sim::CameraModel>(p.width, p.height, p.intrinsics, p.distortion);
    if (block.has("camera_from_projector")) {
        if (block.has("baseline_m") || block.has("rotation_deg")) {
            block.fail("camera_from_projector",
                       "give either camera_from_projector or baseline_m/rotation_deg, not both");
        }
        // read_pose checks rigidity and finishes the block: every other key is read.
        p.camera_from_projector = sim::read_pose(block, "camera_from_projector");
    } else {
        p.camera_from_projector = baseline_pose(block);
        block.finish();
    }
    return p;
}

}  // namespace depthsim::sensors
