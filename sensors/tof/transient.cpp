#include "sensors/tof/transient.h"

#include "sensors/camera/ground_truth_render.h"
#include "sim/error.h"
#include "sim/path_tracer.h"
#include "sim/rng.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>

namespace depthsim::sensors {

using sim::Spectrum;
using sim::Vec2d;
using sim::Vec3d;

namespace {

// Routes one path's contributions to the sink: the sensor's own light as returns,
// everything else as ambient, both in photo-electrons per second.
class PixelRecorder final : public sim::PathRecorder {
  public:
    PixelRecorder(TransientSink& sink, std::size_t pixel, const Spectrum& electrons_per_joule)
        : m_sink(sink), m_pixel(pixel), m_epj(electrons_per_joule) {}
    // Power per unit radiance of this sample's pixel-aperture pair (W per W/(m^2 sr)).
    void set_scale(double scale) { m_scale = scale; }

    void record(const Spectrum& radiance, double length_m, int bounces, int source) override {
        const double electrons_per_s = (radiance * m_epj).sum() * m_scale;
        if (source <= sim::sensor_source(0)) {
            m_sink.add_return(m_pixel, electrons_per_s, length_m, bounces);
        } else {
            m_sink.add_ambient(m_pixel, electrons_per_s);
        }
    }

  private:
    TransientSink& m_sink;
    std::size_t m_pixel;
    Spectrum m_epj;
    double m_scale = 0.0;
};

}  // namespace

sim::PathStats render_transient(const sim::Scene& scene, const sim::CameraModel& model,
                                const Lens& lens, const SensorArray& array,
                                const sim::Affine3d& world_from_camera,
                                const TransientSettings& settings, const SampleKey& key,
                                const sim::Emitters& own, TransientSink& sink) {
    DS_CHECK(settings.samples_per_pixel >= 1, "{} samples", settings.samples_per_pixel);
    const int width = model.width();
    const int height = model.height();
    // Power = A_pixel A_aperture <L geometry> (sensors/camera/lens.h), through the
    // optics' transmission and the fill factor; per second of exposure.
    const double pixel_area =
        array.pitch_m * (array.pitch_m * model.intrinsics().fx / model.intrinsics().fy);
    const double scale = pixel_area * lens.aperture.area_m2() * lens.transmission *
                         array.fill_factor / settings.samples_per_pixel;
    std::atomic<std::uint64_t> rays{0}, shadow_rays{0};
    const int tiles_x = (width + kTileSize - 1) / kTileSize;
    const int tiles_y = (height + kTileSize - 1) / kTileSize;
    const auto render_tile = [&](int tile) {
        sim::PathStats stats;
        const int x0 = (tile % tiles_x) * kTileSize;
        const int y0 = (tile / tiles_x) * kTileSize;
        for (int j = y0; j < std::min(y0 + kTileSize, height); ++j) {
            for (int i = x0; i < std::min(x0 + kTileSize, width); ++i) {
                const std::size_t index = static_cast<std::size_t>(j) * width + i;
                const auto pixel = static_cast<std::uint32_t>(index);
                PixelRecorder recorder(sink, index, array.electrons_per_joule(i, j));
                for (int s = 0; s < settings.samples_per_pixel; ++s) {
                    const auto sample = static_cast<std::uint32_t>(s);
                    sim::RandomSequence camera_rng(key.seed, key.frame, key.sensor,
                                                   sim::RngPurpose::kPixelSamples, pixel, sample);
                    const double du = camera_rng.uniform(), dv = camera_rng.uniform();
                    const double a1 = camera_rng.uniform(), a2 = camera_rng.uniform();
                    Vec2d uv(i, j);
                    std::optional<Vec3d> chief;
                    if (settings.filter == PixelFilter::kPoint) {
                        if (model.pixel_rays()[index].allFinite())
                            chief = model.pixel_rays()[index];
                    } else {
                        uv = Vec2d(i + du - 0.5, j + dv - 0.5);
                        chief = model.ray(uv);
                    }
                    if (!chief) continue;
                    const LensRay ray = lens_ray(lens, model.intrinsics(), array.pitch_m, uv,
                                                 *chief, lens.aperture.sample(a1, a2));
                    recorder.set_scale(scale * ray.geometry);
                    const sim::Ray world{world_from_camera * ray.origin,
                                         world_from_camera.linear() * ray.direction, 0.0,
                                         sim::kInf};
                    sim::RandomSequence path_rng(key.seed, key.frame, key.sensor,
                                                 sim::RngPurpose::kPathTracing, pixel, sample);
                    sim::trace_path(
                        scene, world, path_rng, settings.path,
                        {.recorder = &recorder, .stats = &stats, .sensor_emitters = &own});
                }
            }
        }
        rays += stats.rays;  // integer sums: the same whatever the order
        shadow_rays += stats.shadow_rays;
    };
    tbb::parallel_for(tbb::blocked_range<int>(0, tiles_x * tiles_y, 1),
                      [&](const tbb::blocked_range<int>& r) {
                          for (int t = r.begin(); t < r.end(); ++t) render_tile(t);
                      });
    return {rays.load(), shadow_rays.load()};
}

}  // namespace depthsim::sensors
