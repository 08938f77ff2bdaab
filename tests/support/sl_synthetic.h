#pragma once
// Synthetic structured-light captures for the decoder's tests: a distorted camera and a
// distorted, verged projector look at a tilted plane with a chequered albedo; each camera
// pixel's centre ray hits the plane at a point whose projector coordinate is computed
// analytically, and the rendered pattern images (sensors/structured_light/patterns.h) are
// sampled there bilinearly (projector pixel centres at integer coordinates). Optional
// EMVA-style noise: Poisson shot noise (as a Gaussian of variance = mean, electrons),
// Gaussian read noise, gain and 12-bit quantisation, from the counter-based RNG.
//
// Header-only, used by tests/estimators and tests/tools (which do not link the estimators).

#include "sensors/structured_light/patterns.h"
#include "sim/camera_model.h"
#include "sim/lens_params.h"
#include "sim/math.h"
#include "sim/pose.h"
#include "sim/rng.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace depthsim::testing {

struct SlRig {
    int width = 240;  // camera
    int height = 180;
    sim::Intrinsics camera_k{220.0, 221.0, 119.5, 89.5, 0.0};
    sim::Distortion camera_d{-0.08, 0.02, 0.001, -0.0005, 0.0};
    int projector_width = 256;
    int projector_height = 192;
    sim::Intrinsics projector_k{240.0, 240.0, 127.5, 95.5, 0.0};
    sim::Distortion projector_d{0.04, -0.01, 0.0, 0.0, 0.0};
    double baseline_m = 0.2;
    double verge_deg = 11.0;  // projector yawed toward the camera's axis
    // Plane n . X = d in the camera frame.
    sim::Vec3d plane_normal = sim::Vec3d(0.15, -0.1, -1.0).normalized();
    double plane_z_m = 1.0;  // where the optical axis meets it
    nlohmann::json patterns = nlohmann::json::array({{{"type", "gray_code"}}});

    sim::Affine3d camera_from_projector() const {
        sim::Affine3d t = sim::Affine3d::Identity();
        t.linear() =
            Eigen::AngleAxisd(-sim::radians(verge_deg), sim::Vec3d::UnitY()).toRotationMatrix();
        t.translation() = sim::Vec3d(baseline_m, 0.0, 0.0);
        return t;
    }

    /// The calibration / sidecar keys of this rig.
    nlohmann::json sidecar(double gain = 0.4, double read_noise_e = 5.0,
                           double black = 64.0) const {
        const sim::CameraModel proj(projector_width, projector_height, projector_k, projector_d);
        const sensors::PatternStack stack = sensors::pattern_stack_from_json(
            {{"patterns", patterns}}, "rig.json", projector_width, projector_height);
        return {{"sensor_type", "structured_light"},
                {"width", width},
                {"height", height},
                {"intrinsics", sim::intrinsics_json(camera_k)},
                {"distortion", sim::distortion_json(camera_d)},
                {"adc_max_dn", 4095},
                {"sensor",
                 {{"pixel",
                   {{"gain_dn_per_e", gain},
                    {"read_noise_e", read_noise_e},
                    {"black_level_dn", black}}}}},
                {"projector",
                 {{"width", projector_width},
                  {"height", projector_height},
                  {"intrinsics", sim::intrinsics_json(projector_k)},
                  {"distortion", sim::distortion_json(projector_d)},
                  {"camera_from_projector", sim::matrix4_json(camera_from_projector().matrix())}}},
                {"patterns", stack.to_json()}};
    }
};

struct SlNoise {
    bool enabled = false;
    double white_e = 6000.0;   // lit signal of albedo 1 at pattern value 1, electrons
    double ambient_e = 300.0;  // unpatterned light, electrons
    double gain_dn_per_e = 0.4;
    double read_noise_e = 5.0;
    double black_level_dn = 64.0;
    double adc_max_dn = 4095.0;
    std::uint64_t seed = 7;
};

struct SlSynthetic {
    std::vector<std::vector<float>> planes;  // DN, stack order
    std::vector<float> proj_u, proj_v, z_m, shadow;
};

inline float bilinear(const std::vector<float>& image, int w, int h, double u, double v) {
    const double x = std::clamp(u, 0.0, w - 1.0);
    const double y = std::clamp(v, 0.0, h - 1.0);
    const int x0 = std::min(static_cast<int>(x), w - 2 < 0 ? 0 : w - 2);
    const int y0 = std::min(static_cast<int>(y), h - 2 < 0 ? 0 : h - 2);
    const int x1 = std::min(x0 + 1, w - 1);
    const int y1 = std::min(y0 + 1, h - 1);
    const double fx = x - x0;
    const double fy = y - y0;
    const auto at = [&](int i, int j) {
        return static_cast<double>(image[static_cast<std::size_t>(j) * w + i]);
    };
    return static_cast<float>((1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x1, y0)) +
                              fy * ((1 - fx) * at(x0, y1) + fx * at(x1, y1)));
}

/// Renders the rig's pattern stack onto its plane as seen by its camera.
inline SlSynthetic render_plane(const SlRig& rig, const SlNoise& noise) {
    const sim::CameraModel camera(rig.width, rig.height, rig.camera_k, rig.camera_d);
    const sim::CameraModel projector(rig.projector_width, rig.projector_height, rig.projector_k,
                                     rig.projector_d);
    const sensors::PatternStack stack = sensors::pattern_stack_from_json(
        {{"patterns", rig.patterns}}, "rig.json", rig.projector_width, rig.projector_height);
    const std::vector<sensors::PatternImage> images = stack.render();
    const sim::Affine3d projector_from_camera = rig.camera_from_projector().inverse();
    const double plane_d = rig.plane_normal.dot(sim::Vec3d(0, 0, rig.plane_z_m));
    const std::size_t n = static_cast<std::size_t>(rig.width) * rig.height;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    SlSynthetic out;
    out.proj_u.assign(n, nan);
    out.proj_v.assign(n, nan);
    out.z_m.assign(n, std::numeric_limits<float>::infinity());
    out.shadow.assign(n, 1.0f);
    out.planes.assign(images.size(), std::vector<float>(n, 0.0f));
    for (std::size_t p = 0; p < n; ++p) {
        const sim::Vec3d& ray = camera.pixel_rays()[p];
        const double t = plane_d / rig.plane_normal.dot(ray);
        const sim::Vec3d point = t * ray;
        out.z_m[p] = static_cast<float>(point.z());
        // Chequered albedo, 5 cm squares, so the decoder cannot rely on uniform reflectance.
        const bool dark = (static_cast<int>(std::floor(point.x() / 0.05)) +
                           static_cast<int>(std::floor(point.y() / 0.05))) %
                              2 !=
                          0;
        const double albedo = dark ? 0.35 : 0.9;
        const std::optional<sim::Vec2d> uv = projector.project(projector_from_camera * point);
        // Lit between the outermost pixel centres: beyond them bilinear sampling has no
        // neighbour, and the fringes would not be the ones the decoder assumes.
        const bool lit = uv && uv->x() >= 0.0 && uv->x() <= rig.projector_width - 1.0 &&
                         uv->y() >= 0.0 && uv->y() <= rig.projector_height - 1.0;
        if (lit) {
            out.proj_u[p] = static_cast<float>(uv->x());
            out.proj_v[p] = static_cast<float>(uv->y());
            out.shadow[p] = 0.0f;
        }
        for (std::size_t k = 0; k < images.size(); ++k) {
            const double pattern = lit ? bilinear(images[k].values, rig.projector_width,
                                                  rig.projector_height, uv->x(), uv->y())
                                       : 0.0;
            const double mean_e = albedo * (noise.ambient_e + noise.white_e * pattern);
            double electrons = mean_e;
            if (noise.enabled) {
                sim::RandomSequence rng(noise.seed, static_cast<std::uint32_t>(k), 0,
                                        sim::RngPurpose::kSensorNoise,
                                        static_cast<std::uint32_t>(p), 0);
                electrons += std::sqrt(mean_e) * rng.normal() + noise.read_noise_e * rng.normal();
                const double dn =
                    std::round(noise.black_level_dn + noise.gain_dn_per_e * electrons);
                out.planes[k][p] = static_cast<float>(std::clamp(dn, 0.0, noise.adc_max_dn));
            } else {
                out.planes[k][p] =
                    static_cast<float>(noise.black_level_dn + noise.gain_dn_per_e * electrons);
            }
        }
    }
    return out;
}

}  // namespace depthsim::testing
