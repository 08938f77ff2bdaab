#pragma once
// The camera lens: pinhole or thin lens, its aperture, and the geometry that turns
// radiance into the power a pixel receives.
//
// Geometry (camera frame, metres): the lens is the plane z = 0 with its aperture
// centred on the axis; the sensor is the plane at image distance s' = fx * pixel pitch
// behind it (the intrinsics describe the camera as calibrated, in its focused
// state), drawn here as its unflipped virtual image at z = +s'. A thin lens focused
// at distance s then has focal length f = s' s / (s + s') (1/f = 1/s + 1/s'); a
// pinhole has f = s'. The aperture diameter is f / N. A pixel of area A_p receives
// the power
//
//   Phi = integral over the pixel and the aperture of L * cos(theta_p) cos(theta_a) / d^2,
//
// with d the distance between the two points and the angles from the axis (the
// planes are parallel, so both cosines are s'/d). Sampling both uniformly gives
// Phi ~ A_p A_a <L s'^2 / d^4>: the cos^4 falloff of natural vignetting emerges from
// this geometry rather than being applied.

#include "sensors/camera/aperture.h"
#include "sim/camera_model.h"
#include "sim/math.h"
#include "sim/params.h"

#include <nlohmann/json.hpp>

#include <optional>

namespace depthsim::sensors {

enum class LensModel { kPinhole, kThinLens };

struct Lens {
    LensModel model = LensModel::kPinhole;
    double image_distance_m = 0.0;  // s' = fx * pixel pitch
    double focal_length_m = 0.0;    // f (thin lens: s' s / (s + s'))
    double f_number = 2.8;          // f / aperture diameter
    double focus_distance_m = 0.0;  // thin lens: z-depth in focus (m); pinhole: infinity
    double transmission = 1.0;      // fraction of light the optics pass, [0, 1]
    bool vignetting = true;         // false: every pixel gets the on-axis etendue
    Aperture aperture = Aperture::disc(1e-3);

    /// The resolved lens block for sidecars.
    nlohmann::json to_json() const;
};

/// Reads a camera's "lens" block (absent: a pinhole at f/2.8, transmission 1):
/// "model" ("pinhole" | "thin_lens"), "f_number" or "aperture_diameter_m",
/// "focus_distance_m" (thin lens), "transmission", "vignetting", "aperture"
/// (sensors/camera/aperture.h), for a sensor at `image_distance_m` (fx * pitch).
/// Throws ConfigError.
Lens read_lens(const std::optional<sim::Params>& block, double image_distance_m,
               double default_f_number = 2.8);

/// A camera ray for one sample: origin and unit direction in the camera frame,
/// and the geometric factor cos(theta_p) cos(theta_a) / d^2 (1/m^2) of its pair of
/// sensor and aperture points.
struct LensRay {
    sim::Vec3d origin{0.0, 0.0, 0.0};
    sim::Vec3d direction{0.0, 0.0, 1.0};
    double geometry = 0.0;
};

/// Whether a lens's rays and geometry factors do not depend on the aperture point: a
/// pinhole (its rays all leave the centre) whose aperture is a disc, or without
/// vignetting. Its geometry factor is then the aperture's exact mean, and no
/// aperture point needs drawing.
bool aperture_independent(const Lens& lens);

/// The mean over a disc aperture of radius `r` of the geometry factor s^2 / d^4
/// (cos(theta_p) cos(theta_a) / d^2) of a sensor point at distance `s` from the
/// aperture plane and `h` off the axis, in closed form.
double mean_disc_geometry(double s, double h, double r);

/// The ray for sensor position `uv` (pixel coordinates) whose chief ray (through
/// the lens centre, from the distortion model) is `chief` (unit, camera frame), and
/// aperture point `aperture_m` (lens plane, m). A pinhole traces the chief ray from
/// the lens centre; a thin lens traces from the aperture point toward the point of
/// the chief ray at the focus distance. The geometry factor is the aperture point's,
/// or the exact mean over the aperture where aperture_independent(lens).
LensRay lens_ray(const Lens& lens, const sim::Intrinsics& k, double pixel_pitch_m,
                 const sim::Vec2d& uv, const sim::Vec3d& chief, const sim::Vec2d& aperture_m);

/// Circle-of-confusion diameter (px) of a thin lens for a point at z-depth `z_m`:
/// c = D s' |1/z - 1/s| / pitch = D fx |1/z - 1/s| (the image of z forms at z' with
/// 1/z' = 1/f - 1/z; the cone of half-width D/2 converging there is D |z' - s'| / z'
/// wide at the sensor), with D the aperture diameter; 0 for a pinhole.
double circle_of_confusion_px(const Lens& lens, double pixel_pitch_m, double z_m);

}  // namespace depthsim::sensors
