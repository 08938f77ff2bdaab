#include "sensors/structured_light/pattern_signals.h"

#include "sensors/camera/pixel_tiles.h"
#include "sim/error.h"
#include "sim/rng.h"

#include <algorithm>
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
    StackRecorder(std::vector<Connection>& connections, std::vector<double>& foreign_e,
                  const Spectrum& electrons_per_joule)
        : m_connections(connections), m_foreign_e(foreign_e), m_epj(electrons_per_joule) {}
    // Joules per unit radiance of this sample (etendue x exposure x lens geometry).
    void set_scale(double scale) { m_scale = scale; }
    double ambient_e() const { return m_ambient_e; }

    void record(const Spectrum& radiance, double, int, int source) override {
        const double electrons = (radiance * m_epj).sum() * m_scale;
        if (source < sim::sensor_source(0)) {
            m_foreign_e[static_cast<std::size_t>(sim::sensor_source(1) - source)] += electrons;
        } else {
            m_ambient_e += electrons;
        }
    }
    void record_projected(const Spectrum& radiance, double, int, int source,
                          std::int64_t pattern_pixel, const sim::Vec2d& uv) override {
        const double electrons = (radiance * m_epj).sum() * m_scale;
        if (source == sim::sensor_source(0)) {
            m_connections.push_back({pattern_pixel, electrons, uv});
        } else if (source < sim::sensor_source(0)) {
            // Another sensor's projector, showing its own pattern.
            m_foreign_e[static_cast<std::size_t>(sim::sensor_source(1) - source)] += electrons;
        } else {
            m_ambient_e += electrons;  // a scene projector shows its own image
        }
    }

  private:
    std::vector<Connection>& m_connections;
    std::vector<double>& m_foreign_e;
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

// What every pixel of one pass reads: render_pattern_signals()'s arguments and the
// projector's blur.
struct StackPass {
    const sim::Scene& scene;
    const sim::CameraModel& model;
    const Lens& lens;
    const SensorArray& array;
    const sim::Affine3d& world_from_camera;
    const ImageSettings& settings;
    const sim::Sampler& sampler;
    const sim::Emitters& projector;
    const std::vector<const std::vector<float>*>& patterns;
    const Shutter* shutter = nullptr;
    double scale = 0.0;  // joules per unit radiance and unit lens geometry, per sample
    double sigma_px = 0.0;
    int projector_width = 0;
    int projector_height = 0;
    sim::SimdLevel simd = sim::SimdLevel::kScalar;  // of the camera rays (camera_samples)
};

// One pixel's projector connections and, for a blurred projector, their footprints
// and white values; reused from pixel to pixel of a tile.
struct PixelScratch {
    std::vector<Connection> connections;
    std::vector<sim::PatternFootprint> footprints;
    std::vector<double> white;  // per connection: the white pattern's footprint value
};

// Traces the samples of pixel (i, j) into `recorder`.
void trace_pixel(const StackPass& pass, int i, int j, StackRecorder& recorder,
                 CameraSampleBatch& batch, sim::PathStats& stats) {
    const CameraRays rays{pass.model,
                          pass.lens,
                          pass.array,
                          pass.world_from_camera,
                          pass.settings.filter,
                          pass.sampler,
                          pass.settings.samples_per_pixel,
                          pass.simd,
                          pass.shutter};
    for_each_camera_sample(
        rays, i, j, batch, [&](sim::SampleSequence& sequence, const CameraSample& sample) {
            recorder.set_scale(pass.scale * sample.geometry);
            sim::trace_path(
                pass.scene, sample.ray, sequence, pass.settings.path,
                {.recorder = &recorder, .stats = &stats, .sensor_emitters = &pass.projector});
        });
}

// The pixel's electrons under every pattern: its ambient electrons plus each
// connection's, scaled by the pattern's value where the connection left the projector.
void weigh_patterns(const StackPass& pass, double ambient_e, PixelScratch& p, std::size_t index,
                    PatternSignals& out) {
    if (pass.sigma_px > 0.0) {
        p.footprints.clear();
        p.white.clear();
        for (const Connection& c : p.connections) {
            p.footprints.push_back(sim::pattern_footprint(pass.sigma_px, pass.projector_width,
                                                          pass.projector_height, c.uv));
            p.white.push_back(footprint_weight(p.footprints.back()));
        }
    }
    for (std::size_t k = 0; k < pass.patterns.size(); ++k) {
        const std::vector<float>& pattern = *pass.patterns[k];
        double sum = ambient_e;
        for (std::size_t c = 0; c < p.connections.size(); ++c) {
            const double value =
                pass.sigma_px > 0.0
                    ? sim::footprint_value(p.footprints[c], pattern, pass.projector_width) /
                          p.white[c]
                    : pattern[static_cast<std::size_t>(p.connections[c].pattern_pixel)];
            sum += p.connections[c].electrons * value;
        }
        out.signal_e[k][index] = sum;
    }
}

}  // namespace

PatternSignals render_pattern_signals(const sim::Scene& scene, const sim::CameraModel& model,
                                      const Lens& lens, const SensorArray& array,
                                      const sim::Affine3d& world_from_camera,
                                      const ImageSettings& settings, const SampleKey& key,
                                      const sim::Emitters& projector,
                                      const std::vector<const std::vector<float>*>& patterns,
                                      const Shutter* shutter) {
    DS_CHECK(settings.samples_per_pixel >= 1, "{} samples", settings.samples_per_pixel);
    DS_CHECK(!projector.desc().lights.empty() &&
                 std::holds_alternative<sim::ProjectorLight>(projector.desc().lights[0]),
             "the sensor's first emitter must be its projector");
    const std::size_t foreign = projector.desc().lights.size() - 1;
    const int width = model.width();
    const int height = model.height();
    PatternSignals out;
    out.signal_e.assign(patterns.size(),
                        std::vector<double>(static_cast<std::size_t>(width) * height, 0.0));
    out.foreign_e.assign(foreign,
                         std::vector<double>(static_cast<std::size_t>(width) * height, 0.0));
    // Energy = A_pixel A_aperture <L geometry> x transmission x fill factor x exposure
    // (as render_image).
    const double pixel_area =
        array.pitch_m * (array.pitch_m * model.intrinsics().fx / model.intrinsics().fy);
    // A blurred projector's light at an image point is a weighted sum of the pixels
    // around it (sim::pattern_footprint), linear in the pattern like a box pixel's. The
    // white pattern's value there is the footprint's weight sum (1 inside the image,
    // less where part of the blur falls beyond it), which the connection's electrons
    // already hold, so pattern k scales them by value_k / weight sum.
    const auto& light = std::get<sim::ProjectorLight>(projector.desc().lights[0]);
    const sim::Sampler sampler =
        frame_sampler(model, settings.samples_per_pixel, settings.path, key);
    const StackPass pass{.scene = scene,
                         .model = model,
                         .lens = lens,
                         .array = array,
                         .world_from_camera = world_from_camera,
                         .settings = settings,
                         .sampler = sampler,
                         .projector = projector,
                         .patterns = patterns,
                         .shutter = shutter,
                         .scale = pixel_area * lens.aperture.area_m2() * lens.transmission *
                                  array.fill_factor * settings.exposure_s /
                                  settings.samples_per_pixel,
                         .sigma_px = light.psf_sigma_px,
                         .projector_width = light.lens->width(),
                         .projector_height = light.lens->height(),
                         .simd = sim::simd_level()};
    // A fixed tile grid; every pixel is a pure function of its key.
    out.stats = trace_tiles(width, height, [&](const PixelTile& t, sim::PathStats& stats) {
        PixelScratch scratch;
        CameraSampleBatch batch;
        std::vector<double> foreign_e(foreign);
        for (int j = t.y0; j < t.y1; ++j) {
            for (int i = t.x0; i < t.x1; ++i) {
                const std::size_t index = static_cast<std::size_t>(j) * width + i;
                scratch.connections.clear();
                std::fill(foreign_e.begin(), foreign_e.end(), 0.0);
                StackRecorder recorder(scratch.connections, foreign_e,
                                       array.electrons_per_joule(i, j));
                trace_pixel(pass, i, j, recorder, batch, stats);
                weigh_patterns(pass, recorder.ambient_e(), scratch, index, out);
                for (std::size_t f = 0; f < foreign; ++f) out.foreign_e[f][index] = foreign_e[f];
            }
        }
    });
    return out;
}

}  // namespace depthsim::sensors
