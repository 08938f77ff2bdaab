#include "sensors/camera/camera_image.h"

#include "sensors/camera/pixel_tiles.h"
#include "sim/error.h"
#include "sim/rng.h"

namespace depthsim::sensors {

using sim::Spectrum;
using sim::Vec2d;
using sim::Vec3d;

namespace {

struct PixelSum {
    Spectrum radiance = Spectrum::Zero();  // sum of L
    Spectrum weighted = Spectrum::Zero();  // sum of L * geometry (1/m^2)
};

// One pixel's samples: footprint position, aperture point, a path each.
PixelSum render_pixel(const sim::Scene& scene, const sim::CameraModel& model, const Lens& lens,
                      const SensorArray& array, const sim::Affine3d& world_from_camera,
                      const ImageSettings& settings, const SampleKey& key,
                      const sim::Emitters* sensor_emitters, int i, int j, sim::PathStats& stats) {
    const auto pixel = static_cast<std::uint32_t>(static_cast<std::size_t>(j) * model.width() + i);
    PixelSum sum;
    for (int s = 0; s < settings.samples_per_pixel; ++s) {
        const auto sample =
            camera_sample(model, lens, array, world_from_camera, settings.filter, key, i, j, s);
        if (!sample) continue;  // no ray maps there (beyond the lens's fold)
        sim::RandomSequence path_rng(key.seed, key.frame, key.sensor, sim::RngPurpose::kPathTracing,
                                     pixel, static_cast<std::uint32_t>(s));
        const Spectrum radiance =
            sim::trace_path(scene, sample->ray, path_rng, settings.path,
                            {.stats = &stats, .sensor_emitters = sensor_emitters});
        sum.radiance += radiance;
        sum.weighted += radiance * sample->geometry;
    }
    return sum;
}

}  // namespace

std::optional<CameraSample> camera_sample(const sim::CameraModel& model, const Lens& lens,
                                          const SensorArray& array,
                                          const sim::Affine3d& world_from_camera,
                                          PixelFilter filter, const SampleKey& key, int i, int j,
                                          int sample) {
    const std::size_t index = static_cast<std::size_t>(j) * model.width() + i;
    sim::RandomSequence camera_rng(key.seed, key.frame, key.sensor, sim::RngPurpose::kPixelSamples,
                                   static_cast<std::uint32_t>(index),
                                   static_cast<std::uint32_t>(sample));
    const double du = camera_rng.uniform();
    const double dv = camera_rng.uniform();
    const double a1 = camera_rng.uniform();
    const double a2 = camera_rng.uniform();
    Vec2d uv(i, j);
    std::optional<Vec3d> chief;
    if (filter == PixelFilter::kPoint) {
        const Vec3d& centre = model.pixel_rays()[index];
        if (centre.allFinite()) chief = centre;
    } else {
        // Pixel (i, j) covers [i - 0.5, i + 0.5) x [j - 0.5, j + 0.5).
        uv = Vec2d(i + du - 0.5, j + dv - 0.5);
        chief = model.ray(uv);
    }
    if (!chief) return std::nullopt;
    const LensRay ray =
        lens_ray(lens, model.intrinsics(), array.pitch_m, uv, *chief, lens.aperture.sample(a1, a2));
    return CameraSample{sim::Ray{world_from_camera * ray.origin,
                                 world_from_camera.linear() * ray.direction, 0.0, sim::kInf},
                        ray.geometry};
}

void read_render_sampling(const sim::Params& block, int& samples_per_pixel, PixelFilter& filter,
                          sim::PathTracerSettings& path) {
    samples_per_pixel =
        static_cast<int>(block.integer("samples_per_pixel", samples_per_pixel, 1, 65536));
    path.max_bounces = static_cast<int>(block.integer("max_bounces", path.max_bounces, 0, 64));
    path.russian_roulette = block.boolean("russian_roulette", path.russian_roulette);
    path.roulette_after =
        static_cast<int>(block.integer("roulette_after", path.roulette_after, 0, 64));
    filter = block.choice("pixel_filter", {"box", "point"},
                          filter == PixelFilter::kPoint ? "point" : "box") == "point"
                 ? PixelFilter::kPoint
                 : PixelFilter::kBox;
    block.finish();
}

CameraImage render_image(const sim::Scene& scene, const sim::CameraModel& model, const Lens& lens,
                         const SensorArray& array, const sim::Affine3d& world_from_camera,
                         const ImageSettings& settings, const SampleKey& key,
                         const sim::Emitters* sensor_emitters) {
    DS_CHECK(settings.samples_per_pixel >= 1, "{} samples", settings.samples_per_pixel);
    const int width = model.width();
    const int height = model.height();
    CameraImage image;
    image.radiance.assign(static_cast<std::size_t>(width) * height, Spectrum::Zero());
    image.signal_e.assign(image.radiance.size(), 0.0);
    // Power = A_pixel * A_aperture * <L * geometry> (sensors/camera/lens.h), then
    // energy over the exposure through the optics' transmission and fill factor.
    const double pixel_area =
        array.pitch_m * (array.pitch_m * model.intrinsics().fx / model.intrinsics().fy);
    const double etendue_scale = pixel_area * lens.aperture.area_m2() * lens.transmission *
                                 array.fill_factor * settings.exposure_s /
                                 settings.samples_per_pixel;
    // A fixed tile grid; every pixel is a pure function of its key, so neither the
    // thread count nor the order of tiles changes a result.
    image.stats = trace_tiles(width, height, [&](const PixelTile& t, sim::PathStats& stats) {
        for (int j = t.y0; j < t.y1; ++j) {
            for (int i = t.x0; i < t.x1; ++i) {
                const PixelSum sum = render_pixel(scene, model, lens, array, world_from_camera,
                                                  settings, key, sensor_emitters, i, j, stats);
                const std::size_t index = static_cast<std::size_t>(j) * width + i;
                image.radiance[index] = sum.radiance / settings.samples_per_pixel;
                const Spectrum joules = sum.weighted * etendue_scale;
                image.signal_e[index] = (joules * array.electrons_per_joule(i, j)).sum();
            }
        }
    });
    return image;
}

}  // namespace depthsim::sensors
