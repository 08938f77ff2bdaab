#pragma once
// The image of a camera: path-traced radiance integrated over each pixel's
// footprint (box filter) and the lens aperture, and the photo-electrons it
// produces (sensors/camera/lens.h for the geometry, sensors/pixel/sensor_array.h
// for the photosites). The EMVA 1288 pixel model then turns the electrons into DN.

#include "sensors/camera/lens.h"
#include "sensors/pixel/sensor_array.h"
#include "sim/camera_model.h"
#include "sim/params.h"
#include "sim/path_tracer.h"
#include "sim/pose.h"
#include "sim/scene.h"
#include "sim/spectrum.h"

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace depthsim::sensors {

enum class PixelFilter {
    kBox,    // samples uniform over the pixel's footprint
    kPoint,  // every sample through the pixel centre (aligned with ground truth)
};

struct ImageSettings {
    int samples_per_pixel = 16;
    PixelFilter filter = PixelFilter::kBox;
    sim::PathTracerSettings path;
    double exposure_s = 0.01;
};

/// Reads the sampling keys of a "render" block — samples_per_pixel, max_bounces (1 =
/// direct light only), russian_roulette, roulette_after, pixel_filter ("box" or
/// "point"), sampler (sim/sampler.h) — into the fields given, whose current values are the defaults; then
/// refuses any other key. Shared by every sensor that path traces. Throws ConfigError.
void read_render_sampling(const sim::Params& block, int& samples_per_pixel, PixelFilter& filter,
                          sim::PathTracerSettings& path);

/// The randomness key of one frame of one sensor.
struct SampleKey {
    std::uint64_t seed = 0;
    std::uint32_t frame = 0;
    std::uint32_t sensor = 0;
};

struct CameraImage {
    std::vector<sim::Spectrum> radiance;  // mean radiance over samples, W/(m^2 sr) per band
    std::vector<double> signal_e;         // expected photo-electrons (before the pixel model)
    sim::PathStats stats;                 // rays traced for the image
};

/// An exposure in which every sample of a pixel has its own time: start_s + u duration_s,
/// u the sample's sim::sample_dim::kTime number, the camera at `motion.at(rest, time)`
/// (at the pose the caller passes when it does not move). The samples' rays carry their
/// time (sim::Ray::time_s), for a scene over the exposure (sim::Scene::during): motion blur.
struct Shutter {
    double start_s = 0.0;
    double duration_s = 0.0;
    sim::Motion motion;
    /// The pose at t = 0 of what moves: the camera, or the rig that carries it.
    sim::Affine3d rest = sim::Affine3d::Identity();
    /// The camera's place on that rig (identity for a camera that moves by itself): at time
    /// t the camera is at motion.at(rest, t) * mount.
    sim::Affine3d mount = sim::Affine3d::Identity();
    /// Rolling shutter: row j's exposure starts j * row_delay_s after start_s (0: global).
    double row_delay_s = 0.0;
};

/// Renders the image of a camera (lens model `lens`, distortion `model`, photosites
/// `array`) at `world_from_camera`, lit by the scene's lights and, if given, the
/// sensor's own emitters `sensor_emitters` (a projector; sim::PathContext), with samples
/// spread over the exposure of `shutter` if given. Thread-safe; uses TBB; a pure function
/// of its arguments and `key`.
CameraImage render_image(const sim::Scene& scene, const sim::CameraModel& model, const Lens& lens,
                         const SensorArray& array, const sim::Affine3d& world_from_camera,
                         const ImageSettings& settings, const SampleKey& key,
                         const sim::Emitters* sensor_emitters = nullptr,
                         const Shutter* shutter = nullptr);

/// One camera sample: the world ray and its lens geometry factor (1/m^2,
/// sensors/camera/lens.h).
struct CameraSample {
    sim::Ray ray;
    double geometry = 0.0;
};

/// The sampler of one frame of a sensor whose render has these settings.
sim::Sampler frame_sampler(const sim::CameraModel& model, int samples_per_pixel,
                           const sim::PathTracerSettings& path, const SampleKey& key);

/// The ray of pixel (i, j) for the sample whose sequence is `sequence` (at dimension
/// 0): its footprint position (from `filter`) and aperture point, the
/// sim::sample_dim::kPixel and kAperture pairs, drawn centrally symmetric
/// (sim/sampler.h) so that what is linear across the pixel and the aperture
/// integrates exactly; nullopt where no ray maps onto the position (beyond the
/// lens's fold); with a `shutter`, its time (the kTime number) and the pose then. Leaves
/// `sequence` at sim::sample_dim::kPath. The reference for one
/// sample: every camera-based pass draws its rays through camera_samples or
/// for_each_camera_sample below, which give these bits, so passes agree sample by sample.
std::optional<CameraSample> camera_sample(const sim::CameraModel& model, const Lens& lens,
                                          const SensorArray& array,
                                          const sim::Affine3d& world_from_camera,
                                          PixelFilter filter, sim::SampleSequence& sequence, int i,
                                          int j, const Shutter* shutter = nullptr);

/// camera_sample() of pixel pixels[k] = (i, j) with sequences[k], for every k (at most
/// sim::CameraModel::kMaxBatch), with the same bits: the box filter's rays computed together
/// in SIMD lanes at `level` (sim::CameraModel::rays). For the camera rays of a packet.
void camera_samples(const sim::CameraModel& model, const Lens& lens, const SensorArray& array,
                    const sim::Affine3d& world_from_camera, PixelFilter filter,
                    std::span<sim::SampleSequence> sequences,
                    std::span<const std::array<int, 2>> pixels, sim::SimdLevel level,
                    std::span<std::optional<CameraSample>> out, const Shutter* shutter = nullptr);

/// What a camera-based pass draws its samples with: the camera, the frame's sampler, and
/// the SIMD level of camera_samples.
struct CameraRays {
    const sim::CameraModel& model;
    const Lens& lens;
    const SensorArray& array;
    const sim::Affine3d& world_from_camera;
    PixelFilter filter;
    const sim::Sampler& sampler;
    int samples_per_pixel;
    sim::SimdLevel simd;
    const Shutter* shutter = nullptr;  // samples spread over an exposure, if set
};

/// The scratch of for_each_camera_sample, kept from pixel to pixel (no allocation per pixel).
struct CameraSampleBatch {
    std::vector<sim::SampleSequence> sequences;
    std::array<std::array<int, 2>, sim::CameraModel::kMaxBatch> pixels;
    std::array<std::optional<CameraSample>, sim::CameraModel::kMaxBatch> samples;
};

/// Calls f(sequence, sample) for samples 0, 1, ... of pixel (i, j) in order, for each that
/// has a ray, with `sequence` at sim::sample_dim::kPath: what camera_sample gives sample by
/// sample, the rays drawn up to sim::CameraModel::kMaxBatch at a time (camera_samples).
template <typename F>
void for_each_camera_sample(const CameraRays& c, int i, int j, CameraSampleBatch& batch,
                            const F& f) {
    const int spp = c.samples_per_pixel;
    const int chunk = static_cast<int>(sim::CameraModel::kMaxBatch);
    for (int first = 0; first < spp; first += chunk) {
        const int n = spp - first < chunk ? spp - first : chunk;
        batch.sequences.clear();
        for (int s = first; s < first + n; ++s) {
            batch.sequences.push_back(c.sampler.sequence(i, j, s));
            batch.pixels[static_cast<std::size_t>(s - first)] = {i, j};
        }
        const auto count = static_cast<std::size_t>(n);
        camera_samples(c.model, c.lens, c.array, c.world_from_camera, c.filter,
                       std::span(batch.sequences), std::span(batch.pixels).first(count), c.simd,
                       std::span(batch.samples).first(count), c.shutter);
        for (std::size_t k = 0; k < count; ++k) {
            if (batch.samples[k]) f(batch.sequences[k], *batch.samples[k]);
        }
    }
}

}  // namespace depthsim::sensors
