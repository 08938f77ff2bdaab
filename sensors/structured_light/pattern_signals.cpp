#include "sensors/structured_light/pattern_signals.h"

#include "sensors/camera/ground_truth_render.h"
#include "sim/error.h"
#include "sim/rng.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <variant>

namespace depthsim::sensors {

using sim::Spectrum;

namespace {

struct Connection {
    std::int64_t pattern_pixel;
    double electrons;  // for a white pattern pixel
    sim::Vec2d uv;     // the projector image point the light left from, px
};

// Splits one pixel's contributions into pattern-independent electrons and projector
// connections, in the order the paths made them (a fixed order: deterministic sums).
class StackRecorder final : public sim::PathRecorder {
  public:
    StackRecorder(std::vector<Connection>& connections, const Spectrum& electrons_per_joule)
        : m_connections(connections), m_epj(electrons_per_joule) {}
    // Joules per unit radiance of this sample (etendue x exposure x lens geometry).
    void set_scale(double scale) { m_scale = scale; }
    double ambient_e() const { return m_ambient_e; }

    void record(const Spectrum& radiance, double, int, int) override {
        m_ambient_e += (radiance * m_epj).sum() * m_scale;
    }
    void record_projected(const Spectrum& radiance, double, int, int source,
                          std::int64_t pattern_pixel, const sim::Vec2d& uv) override {
        const double electrons = (radiance * m_epj).sum() * m_scale;
        if (source <= sim::sensor_source(0)) {
            m_connections.push_back({pattern_pixel, electrons, uv});
        } else {
            m_ambient_e += electrons;  // a scene projector shows its own image
        }
    }

  private:
    std::vector<Connection>& m_connections;
    Spectrum m_epj;
    double m_scale = 0.0;
    double m_ambient_e = 0.0;
};

// The sum of a footprint's weights: the value of an all-white pattern there.
double footprint_weight(const sim::PatternFootprint& f) {
    double columns = 0.0, rows = 0.0;
    for (int a = 0; a < f.columns; ++a) columns += f.column_weight[a];
    for (int b = 0; b < f.rows; ++b) rows += f.row_weight[b];
    return columns * rows;
}

}  // namespace

PatternSignals render_pattern_signals(const sim::Scene& scene, const sim::CameraModel& model,
                                      const Lens& lens, const SensorArray& array,
                                      const sim::Affine3d& world_from_camera,
                                      const ImageSettings& settings, const SampleKey& key,
                                      const sim::Emitters& projector,
                                      const std::vector<const std::vector<float>*>& patterns) {
    DS_CHECK(settings.samples_per_pixel >= 1, "{} samples", settings.samples_per_pixel);
    const int width = model.width();
    const int height = model.height();
    const std::size_t pixels = static_cast<std::size_t>(width) * height;
    PatternSignals out;
    out.signal_e.assign(patterns.size(), std::vector<double>(pixels, 0.0));
    // Energy = A_pixel A_aperture <L geometry> x transmission x fill factor x exposure
    // (as render_image).
    const double pixel_area =
        array.pitch_m * (array.pitch_m * model.intrinsics().fx / model.intrinsics().fy);
    const double scale = pixel_area * lens.aperture.area_m2() * lens.transmission *
                         array.fill_factor * settings.exposure_s / settings.samples_per_pixel;
    // A blurred projector's light at an image point is a weighted sum of the pixels
    // around it (sim::pattern_footprint), linear in the pattern like a box pixel's. The
    // white pattern's value there is the footprint's weight sum (1 inside the image,
    // less where part of the blur falls beyond it), which the connection's electrons
    // already hold, so pattern k scales them by value_k / weight sum.
    DS_CHECK(projector.desc().lights.size() == 1 &&
                 std::holds_alternative<sim::ProjectorLight>(projector.desc().lights[0]),
             "the sensor's emitters must be one projector");
    const auto& light = std::get<sim::ProjectorLight>(projector.desc().lights[0]);
    const double sigma_px = light.psf_sigma_px;
    const int projector_width = light.lens->width();
    const int projector_height = light.lens->height();
    std::atomic<std::uint64_t> rays{0}, shadow_rays{0};
    const int tiles_x = (width + kTileSize - 1) / kTileSize;
    const int tiles_y = (height + kTileSize - 1) / kTileSize;
    const auto render_tile = [&](int tile) {
        sim::PathStats stats;
        std::vector<Connection> connections;
        std::vector<sim::PatternFootprint> footprints;
        std::vector<double> white;  // per connection: the white pattern's footprint value
        const int x0 = (tile % tiles_x) * kTileSize;
        const int y0 = (tile / tiles_x) * kTileSize;
        for (int j = y0; j < std::min(y0 + kTileSize, height); ++j) {
            for (int i = x0; i < std::min(x0 + kTileSize, width); ++i) {
                const std::size_t index = static_cast<std::size_t>(j) * width + i;
                connections.clear();
                StackRecorder recorder(connections, array.electrons_per_joule(i, j));
                for (int s = 0; s < settings.samples_per_pixel; ++s) {
                    const auto sample = camera_sample(model, lens, array, world_from_camera,
                                                      settings.filter, key, i, j, s);
                    if (!sample) continue;
                    recorder.set_scale(scale * sample->geometry);
                    sim::RandomSequence path_rng(
                        key.seed, key.frame, key.sensor, sim::RngPurpose::kPathTracing,
                        static_cast<std::uint32_t>(index), static_cast<std::uint32_t>(s));
                    sim::trace_path(
                        scene, sample->ray, path_rng, settings.path,
                        {.recorder = &recorder, .stats = &stats, .sensor_emitters = &projector});
                }
                if (sigma_px > 0.0) {
                    footprints.clear();
                    white.clear();
                    for (const Connection& c : connections) {
                        footprints.push_back(sim::pattern_footprint(sigma_px, projector_width,
                                                                    projector_height, c.uv));
                        white.push_back(footprint_weight(footprints.back()));
                    }
                }
                for (std::size_t k = 0; k < patterns.size(); ++k) {
                    const std::vector<float>& pattern = *patterns[k];
                    double sum = recorder.ambient_e();
                    for (std::size_t c = 0; c < connections.size(); ++c) {
                        const double value =
                            sigma_px > 0.0
                                ? sim::footprint_value(footprints[c], pattern, projector_width) /
                                      white[c]
                                : pattern[static_cast<std::size_t>(connections[c].pattern_pixel)];
                        sum += connections[c].electrons * value;
                    }
                    out.signal_e[k][index] = sum;
                }
            }
        }
        rays += stats.rays;  // integer sums: the same whatever the order
        shadow_rays += stats.shadow_rays;
    };
    // A fixed tile grid; every pixel is a pure function of its key.
    tbb::parallel_for(tbb::blocked_range<int>(0, tiles_x * tiles_y, 1),
                      [&](const tbb::blocked_range<int>& r) {
                          for (int t = r.begin(); t < r.end(); ++t) render_tile(t);
                      });
    out.stats = {rays.load(), shadow_rays.load()};
    return out;
}

}  // namespace depthsim::sensors
