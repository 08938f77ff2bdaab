#include "sensors/tof/transient.h"

#include "sensors/camera/pixel_tiles.h"
#include "sim/direct_light.h"
#include "sim/error.h"
#include "sim/path_tracer.h"
#include "sim/rng.h"

#include <array>
#include <optional>
#include <vector>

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
            m_sink.add_light_return(m_pixel,
                                    static_cast<std::size_t>(sim::sensor_source(0) - source),
                                    electrons_per_s, length_m, bounces);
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

// Side of the square pixel blocks of one packet (4 x 4 = RayTracer::kPacketSize rays).
constexpr int kBlock = 4;
static_assert(kBlock * kBlock == sim::RayTracer::kPacketSize);

// What one packet's lanes refer to: their recorders and light numbers.
struct BlockLanes {
    std::array<std::optional<PixelRecorder>, sim::RayTracer::kPacketSize> recorders;
    std::array<sim::DirectLightRay, sim::RayTracer::kPacketSize> rays;
    std::vector<double> numbers;                 // light numbers, light_number_count() per lane
    std::vector<sim::SampleSequence> sequences;  // (no default value: cleared and refilled)
    std::array<std::array<int, 2>, sim::RayTracer::kPacketSize> pixels;
    std::array<std::optional<CameraSample>, sim::RayTracer::kPacketSize> samples;
};

// The direct-light pass (sim::direct_light_only): each tile in 4 x 4 pixel blocks, one packet
// per block and sample; sample s of every pixel of a block before sample s + 1, so that each
// pixel receives its samples in order, as the general pass gives them.
class DirectPass {
  public:
    DirectPass(const sim::Scene& scene, const sim::CameraModel& model, const Lens& lens,
               const SensorArray& array, const sim::Affine3d& world_from_camera,
               const TransientSettings& settings, const sim::Sampler& sampler,
               const sim::Emitters& own, TransientSink& sink, double scale)
        : m_scene(scene),
          m_model(model),
          m_lens(lens),
          m_array(array),
          m_pose(world_from_camera),
          m_settings(settings),
          m_sampler(sampler),
          m_own(own),
          m_sink(sink),
          m_scale(scale),
          m_draws(sim::light_sampling_draws(scene.emitters(), &own)),
          m_numbers_per_lane(sim::light_number_count(scene.emitters(), &own)),
          m_simd(sim::simd_level()) {}

    void trace_tile(const PixelTile& t, sim::PathStats& stats) const {
        for (int j = t.y0; j < t.y1; ++j) {
            for (int i = t.x0; i < t.x1; ++i) m_sink.begin_pixel(pixel_index(i, j));
        }
        BlockLanes lanes;
        lanes.numbers.assign(m_draws ? m_numbers_per_lane * sim::RayTracer::kPacketSize : 0, 0.0);
        for (int by = t.y0; by < t.y1; by += kBlock) {
            for (int bx = t.x0; bx < t.x1; bx += kBlock) {
                for (int s = 0; s < m_settings.samples_per_pixel; ++s) {
                    trace_block(t, bx, by, s, lanes, stats);
                }
            }
        }
    }

  private:
    std::size_t pixel_index(int i, int j) const {
        return static_cast<std::size_t>(j) * m_model.width() + i;
    }

    // Sample s of the block's pixels (clipped to the tile) as one packet, its camera rays
    // computed together (camera_samples: the bits camera_sample gives one at a time).
    void trace_block(const PixelTile& t, int bx, int by, int s, BlockLanes& lanes,
                     sim::PathStats& stats) const {
        std::size_t count = 0;
        lanes.sequences.clear();
        for (int j = by; j < std::min(by + kBlock, t.y1); ++j) {
            for (int i = bx; i < std::min(bx + kBlock, t.x1); ++i) {
                lanes.sequences.push_back(m_sampler.sequence(i, j, s));
                lanes.pixels[count++] = {i, j};
            }
        }
        camera_samples(m_model, m_lens, m_array, m_pose, m_settings.filter,
                       std::span(lanes.sequences).first(count),
                       std::span(lanes.pixels).first(count), m_simd,
                       std::span(lanes.samples).first(count), m_settings.shutter);
        std::size_t n = 0;
        for (std::size_t k = 0; k < count; ++k) {
            const auto& sample = lanes.samples[k];
            if (!sample) continue;
            const auto [i, j] = lanes.pixels[k];
            const std::size_t index = pixel_index(i, j);
            PixelRecorder& recorder =
                lanes.recorders[n].emplace(m_sink, index, m_array.electrons_per_joule(i, j));
            recorder.set_scale(m_scale * sample->geometry);
            std::span<double> numbers;
            if (m_draws) {
                numbers =
                    std::span(lanes.numbers).subspan(n * m_numbers_per_lane, m_numbers_per_lane);
                sim::draw_light_numbers(m_scene.emitters(), &m_own, lanes.sequences[k], numbers);
            }
            lanes.rays[n++] = sim::DirectLightRay{sample->ray, &recorder, numbers};
        }
        sim::trace_direct_packet(m_scene, std::span(lanes.rays).first(n), &m_own, stats,
                                 m_settings.packet_observer);
    }

    const sim::Scene& m_scene;
    const sim::CameraModel& m_model;
    const Lens& m_lens;
    const SensorArray& m_array;
    const sim::Affine3d& m_pose;
    const TransientSettings& m_settings;
    const sim::Sampler& m_sampler;
    const sim::Emitters& m_own;
    TransientSink& m_sink;
    double m_scale;
    bool m_draws;
    std::size_t m_numbers_per_lane;
    sim::SimdLevel m_simd;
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
    if (settings.direct_packets && sim::direct_light_only(scene, settings.path)) {
        const DirectPass pass(scene, model, lens, array, world_from_camera, settings, sampler, own,
                              sink, scale);
        return trace_tiles(width, model.height(), [&](const PixelTile& t, sim::PathStats& stats) {
            pass.trace_tile(t, stats);
        });
    }
    const CameraRays rays{model,
                          lens,
                          array,
                          world_from_camera,
                          settings.filter,
                          sampler,
                          settings.samples_per_pixel,
                          sim::simd_level(),
                          settings.shutter};
    return trace_tiles(width, model.height(), [&](const PixelTile& t, sim::PathStats& stats) {
        CameraSampleBatch batch;
        for (int j = t.y0; j < t.y1; ++j) {
            for (int i = t.x0; i < t.x1; ++i) {
                const std::size_t index = static_cast<std::size_t>(j) * width + i;
                sink.begin_pixel(index);
                PixelRecorder recorder(sink, index, array.electrons_per_joule(i, j));
                for_each_camera_sample(
                    rays, i, j, batch,
                    [&](sim::SampleSequence& sequence, const CameraSample& sample) {
                        recorder.set_scale(scale * sample.geometry);
                        sim::trace_path(
                            scene, sample.ray, sequence, settings.path,
                            {.recorder = &recorder, .stats = &stats, .sensor_emitters = &own});
                    });
            }
        }
    });
}

}  // namespace depthsim::sensors
