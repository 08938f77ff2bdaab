#include "sensors/tof/transient.h"

#include "sensors/camera/pixel_tiles.h"
#include "sim/error.h"
#include "sim/path_tracer.h"
#include "sim/rng.h"

namespace depthsim::sensors {

using sim::Spectrum;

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
    // Power = A_pixel A_aperture <L geometry> (sensors/camera/lens.h), through the
    // optics' transmission and the fill factor; per second of exposure.
    const double pixel_area =
        array.pitch_m * (array.pitch_m * model.intrinsics().fx / model.intrinsics().fy);
    const double scale = pixel_area * lens.aperture.area_m2() * lens.transmission *
                         array.fill_factor / settings.samples_per_pixel;
    const sim::Sampler sampler =
        frame_sampler(model, settings.samples_per_pixel, settings.path, key);
    return trace_tiles(width, model.height(), [&](const PixelTile& t, sim::PathStats& stats) {
        for (int j = t.y0; j < t.y1; ++j) {
            for (int i = t.x0; i < t.x1; ++i) {
                const std::size_t index = static_cast<std::size_t>(j) * width + i;
                PixelRecorder recorder(sink, index, array.electrons_per_joule(i, j));
                for (int s = 0; s < settings.samples_per_pixel; ++s) {
                    sim::SampleSequence sequence = sampler.sequence(i, j, s);
                    const auto sample = camera_sample(model, lens, array, world_from_camera,
                                                      settings.filter, sequence, i, j);
                    if (!sample) continue;
                    recorder.set_scale(scale * sample->geometry);
                    sim::trace_path(
                        scene, sample->ray, sequence, settings.path,
                        {.recorder = &recorder, .stats = &stats, .sensor_emitters = &own});
                }
            }
        }
    });
}

}  // namespace depthsim::sensors
