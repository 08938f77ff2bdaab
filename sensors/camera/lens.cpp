// The camera lens. Keys of a camera's "lens" block:
//
// | key                 | type   | unit | default   | range / meaning                          |
// |---------------------|--------|------|-----------|------------------------------------------|
// | model               | string |      | "pinhole" | "pinhole" or "thin_lens"                 |
// | f_number            | number | 1    | 2.8       | > 0; or aperture_diameter_m, not both    |
// | aperture_diameter_m | number | m    | f / 2.8   | > 0                                      |
// | focus_distance_m    | number | m    | required  | thin lens only; > 0, z-depth in focus    |
// | transmission        | number | 1    | 1         | [0, 1], lens and filter losses           |
// | vignetting          | bool   |      | true      | false: on-axis etendue for every pixel   |
// | aperture            | object |      | disc      | shape (sensors/camera/aperture.h)        |

#include "sensors/camera/lens.h"

#include "sim/error.h"

#include <fmt/format.h>

#include <cmath>

namespace depthsim::sensors {

using sim::Range;
using sim::Vec2d;
using sim::Vec3d;

nlohmann::json Lens::to_json() const {
    nlohmann::json j = {{"model", model == LensModel::kPinhole ? "pinhole" : "thin_lens"},
                        {"focal_length_m", focal_length_m},
                        {"f_number", f_number},
                        {"image_distance_m", image_distance_m},
                        {"transmission", transmission},
                        {"vignetting", vignetting},
                        {"aperture", aperture.to_json()}};
    if (model == LensModel::kThinLens) j["focus_distance_m"] = focus_distance_m;
    return j;
}

Lens read_lens(const std::optional<sim::Params>& block, double image_distance_m,
               double default_f_number) {
    Lens lens;
    lens.f_number = default_f_number;
    lens.image_distance_m = image_distance_m;
    lens.focal_length_m = image_distance_m;
    if (!block) {
        lens.aperture = Aperture::disc(lens.focal_length_m / lens.f_number);
        return lens;
    }
    const std::string model = block->choice("model", {"pinhole", "thin_lens"}, "pinhole");
    lens.model = model == "thin_lens" ? LensModel::kThinLens : LensModel::kPinhole;
    if (lens.model == LensModel::kThinLens) {
        lens.focus_distance_m = block->number("focus_distance_m", Range::positive());
        // 1/f = 1/s + 1/s'.
        lens.focal_length_m =
            image_distance_m * lens.focus_distance_m / (lens.focus_distance_m + image_distance_m);
    } else if (block->has("focus_distance_m")) {
        block->fail("focus_distance_m", "applies to model \"thin_lens\" only");
    }
    const double focal_length_m = lens.focal_length_m;
    if (block->has("aperture_diameter_m")) {
        if (block->has("f_number")) {
            block->fail("f_number", "give either f_number or aperture_diameter_m, not both");
        }
        const double diameter = block->number("aperture_diameter_m", Range::positive());
        lens.f_number = focal_length_m / diameter;
        block->record("f_number", lens.f_number);
    } else {
        lens.f_number = block->number("f_number", default_f_number, Range::positive());
    }
    lens.transmission = block->number("transmission", 1.0, Range::closed(0.0, 1.0));
    lens.vignetting = block->boolean("vignetting", true);
    lens.aperture =
        read_aperture(block->optional_object("aperture"), focal_length_m / lens.f_number);
    block->finish();
    return lens;
}

namespace {

// cos(theta_p) cos(theta_a) / d^2 with both cosines s' / d, for d^2 = `d2`.
double geometry_factor(double s, double d2) { return s * s / (d2 * d2); }

}  // namespace

bool aperture_independent(const Lens& lens) {
    return lens.model == LensModel::kPinhole &&
           (!lens.vignetting || lens.aperture.shape_name() == "disc");
}

double mean_disc_geometry(double s, double h, double r) {
    // The configuration factor of a disc of radius r seen from a parallel element at
    // distance s and offset h (Siegel & Howell, "Thermal radiation heat transfer",
    // factor B-13): integral of cos cos / (pi d^2) = (1 - a / b) / 2 with
    // a = s^2 + h^2 - r^2, b = sqrt((s^2 + h^2 + r^2)^2 - 4 r^2 h^2). Since
    // b^2 - a^2 = 4 r^2 s^2, the mean of s^2 / d^4 over the disc's area pi r^2 is
    // 2 s^2 / (b (b + a)), without cancellation for small apertures (r = 0: 1 / s^2).
    const double s2 = s * s, h2 = h * h, r2 = r * r;
    const double a = s2 + h2 - r2;
    const double b = std::sqrt((s2 + h2 + r2) * (s2 + h2 + r2) - 4.0 * r2 * h2);
    return 2.0 * s2 / (b * (b + a));
}

LensRay lens_ray(const Lens& lens, const sim::Intrinsics& k, double pitch_m, const Vec2d& uv,
                 const Vec3d& chief, const Vec2d& aperture_m) {
    LensRay ray;
    const double s = lens.image_distance_m;
    // The sensor point of pixel coordinates uv on the virtual sensor at z = s'. Pixel
    // pitch is `pitch_m` across rows; fx/fy gives the pitch down columns.
    const double pitch_y = pitch_m * k.fx / k.fy;
    const Vec3d sensor((uv.x() - k.cx) * pitch_m, (uv.y() - k.cy) * pitch_y, s);
    const Vec3d lens_point(aperture_m.x(), aperture_m.y(), 0.0);
    if (lens.model == LensModel::kPinhole) {
        ray.direction = chief;
        if (!lens.vignetting) {
            ray.geometry = geometry_factor(s, s * s);
        } else if (aperture_independent(lens)) {
            ray.geometry =
                mean_disc_geometry(s, sensor.head<2>().norm(), lens.aperture.diameter_m() / 2);
        } else {
            ray.geometry = geometry_factor(s, (sensor - lens_point).squaredNorm());
        }
        return ray;
    }
    ray.geometry =
        geometry_factor(s, lens.vignetting ? (sensor - lens_point).squaredNorm() : s * s);
    // Every ray from the sensor point through the lens meets the chief ray at the
    // focus plane z = focus_distance (the thin-lens conjugate of the sensor plane).
    const Vec3d focus = chief * (lens.focus_distance_m / chief.z());
    ray.origin = lens_point;
    ray.direction = (focus - lens_point).normalized();
    return ray;
}

double circle_of_confusion_px(const Lens& lens, double pitch_m, double z_m) {
    if (lens.model == LensModel::kPinhole) return 0.0;
    const double inverse_z = std::isfinite(z_m) ? 1.0 / z_m : 0.0;  // +inf: 1/z = 0
    return lens.aperture.diameter_m() * lens.image_distance_m *
           std::fabs(inverse_z - 1.0 / lens.focus_distance_m) / pitch_m;
}

}  // namespace depthsim::sensors
