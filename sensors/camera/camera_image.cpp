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
PixelSum render_pixel(const sim::Scene& scene, const CameraRays& rays,
                      const ImageSettings& settings, const sim::Emitters* sensor_emitters, int i,
                      int j, CameraSampleBatch& batch, sim::PathStats& stats) {
    PixelSum sum;
    for_each_camera_sample(
        rays, i, j, batch, [&](sim::SampleSequence& sequence, const CameraSample& sample) {
            const Spectrum radiance =
                sim::trace_path(scene, sample.ray, sequence, settings.path,
                                {.stats = &stats, .sensor_emitters = sensor_emitters});
            sum.radiance += radiance;
            sum.weighted += radiance * sample.geometry;
        });
    return sum;
}

}  // namespace

sim::Sampler frame_sampler(const sim::CameraModel& model, int samples_per_pixel,
                           const sim::PathTracerSettings& path, const SampleKey& key) {
    return sim::Sampler(path.sampler, key.seed, key.frame, key.sensor, model.width(),
                        model.height(), samples_per_pixel);
}

namespace {

// Where a camera sample falls: its footprint position `uv` (pixel coordinates) and aperture
// numbers `a`, from the sequence's pixel and aperture pairs; leaves the sequence at
// sim::sample_dim::kPath.
struct SamplePoint {
    Vec2d uv;
    std::array<double, 2> a;
    double time_u = 0.5;  // where in the exposure (with a shutter)
    int row = 0;          // the pixel's row (a rolling shutter's exposure window)
};

SamplePoint draw_sample_point(const Lens& lens, PixelFilter filter, sim::SampleSequence& sequence,
                              int i, int j, const Shutter* shutter) {
    sequence.skip_to(sim::sample_dim::kPixel);
    const auto [du, dv] = sequence.get2d_symmetric();
    sequence.skip_to(sim::sample_dim::kAperture);
    SamplePoint p{Vec2d(i, j), {0.5, 0.5}, 0.5, j};
    if (!aperture_independent(lens)) p.a = sequence.get2d_symmetric();
    if (shutter != nullptr) {
        sequence.skip_to(sim::sample_dim::kTime);
        p.time_u = sequence.get1d();
    }
    sequence.skip_to(sim::sample_dim::kPath);
    // Pixel (i, j) covers [i - 0.5, i + 0.5) x [j - 0.5, j + 0.5).
    if (filter == PixelFilter::kBox) p.uv = Vec2d(i + du - 0.5, j + dv - 0.5);
    return p;
}

// The point filter's chief ray: the pixel centre's, from the table.
std::optional<Vec3d> centre_ray(const sim::CameraModel& model, int i, int j) {
    const Vec3d& centre = model.pixel_rays()[static_cast<std::size_t>(j) * model.width() + i];
    if (!centre.allFinite()) return std::nullopt;
    return centre;
}

// The sample at `p` whose chief ray is `chief`, in the world.
std::optional<CameraSample> finish_sample(const sim::CameraModel& model, const Lens& lens,
                                          const SensorArray& array,
                                          const sim::Affine3d& world_from_camera,
                                          const SamplePoint& p, const std::optional<Vec3d>& chief,
                                          const Shutter* shutter) {
    if (!chief) return std::nullopt;
    const LensRay ray = lens_ray(lens, model.intrinsics(), array.pitch_m, p.uv, *chief,
                                 lens.aperture.sample(p.a[0], p.a[1]));
    if (shutter != nullptr) {
        const double time_s =
            shutter->start_s + p.row * shutter->row_delay_s + p.time_u * shutter->duration_s;
        const sim::Affine3d pose =
            shutter->motion.moving()
                ? sim::Affine3d(shutter->motion.at(shutter->rest, time_s) * shutter->mount)
                : world_from_camera;
        return CameraSample{
            sim::Ray{pose * ray.origin, pose.linear() * ray.direction, 0.0, sim::kInf, time_s},
            ray.geometry};
    }
    return CameraSample{sim::Ray{world_from_camera * ray.origin,
                                 world_from_camera.linear() * ray.direction, 0.0, sim::kInf},
                        ray.geometry};
}

}  // namespace

std::optional<CameraSample> camera_sample(const sim::CameraModel& model, const Lens& lens,
                                          const SensorArray& array,
                                          const sim::Affine3d& world_from_camera,
                                          PixelFilter filter, sim::SampleSequence& sequence, int i,
                                          int j, const Shutter* shutter) {
    const SamplePoint p = draw_sample_point(lens, filter, sequence, i, j, shutter);
    return finish_sample(model, lens, array, world_from_camera, p,
                         filter == PixelFilter::kPoint ? centre_ray(model, i, j) : model.ray(p.uv),
                         shutter);
}

void camera_samples(const sim::CameraModel& model, const Lens& lens, const SensorArray& array,
                    const sim::Affine3d& world_from_camera, PixelFilter filter,
                    std::span<sim::SampleSequence> sequences,
                    std::span<const std::array<int, 2>> pixels, sim::SimdLevel level,
                    std::span<std::optional<CameraSample>> out, const Shutter* shutter) {
    const std::size_t n = sequences.size();
    DS_CHECK(n <= sim::CameraModel::kMaxBatch && pixels.size() == n && out.size() == n,
             "{} sequences, {} pixels, {} outputs", n, pixels.size(), out.size());
    std::array<SamplePoint, sim::CameraModel::kMaxBatch> points;
    std::array<Vec2d, sim::CameraModel::kMaxBatch> uv;
    std::array<std::optional<Vec3d>, sim::CameraModel::kMaxBatch> chief;
    for (std::size_t k = 0; k < n; ++k) {
        points[k] =
            draw_sample_point(lens, filter, sequences[k], pixels[k][0], pixels[k][1], shutter);
        uv[k] = points[k].uv;
    }
    if (filter == PixelFilter::kPoint) {
        for (std::size_t k = 0; k < n; ++k)
            chief[k] = centre_ray(model, pixels[k][0], pixels[k][1]);
    } else {
        model.rays(std::span(uv).first(n), std::span(chief).first(n), level);
    }
    for (std::size_t k = 0; k < n; ++k) {
        out[k] = finish_sample(model, lens, array, world_from_camera, points[k], chief[k], shutter);
    }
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
    const std::string sampler =
        block.choice("sampler", {"independent", "stratified", "sobol", "zsobol"},
                     std::string(sim::sampler_name(path.sampler)));
    sim::parse_sampler(sampler, path.sampler);
    block.finish();
}

CameraImage render_image(const sim::Scene& scene, const sim::CameraModel& model, const Lens& lens,
                         const SensorArray& array, const sim::Affine3d& world_from_camera,
                         const ImageSettings& settings, const SampleKey& key,
                         const sim::Emitters* sensor_emitters, const Shutter* shutter) {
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
    const sim::Sampler sampler =
        frame_sampler(model, settings.samples_per_pixel, settings.path, key);
    const CameraRays rays{model,
                          lens,
                          array,
                          world_from_camera,
                          settings.filter,
                          sampler,
                          settings.samples_per_pixel,
                          sim::simd_level(),
                          shutter};
    image.stats = trace_tiles(width, height, [&](const PixelTile& t, sim::PathStats& stats) {
        CameraSampleBatch batch;
        for (int j = t.y0; j < t.y1; ++j) {
            for (int i = t.x0; i < t.x1; ++i) {
                const PixelSum sum =
                    render_pixel(scene, rays, settings, sensor_emitters, i, j, batch, stats);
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
