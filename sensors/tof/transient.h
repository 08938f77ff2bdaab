#pragma once
// The transient of a ToF camera, rendered once per (sub-)frame: for every pixel, the
// light of the sensor's own emitter that reaches it, split into returns with their
// optical path lengths (emitter -> surfaces -> pixel), and the unmodulated ambient
// light of every other source. Path tracing over the pixel footprint and the lens
// aperture, as for the camera image (sensors/camera/camera_image.h), with the
// contributions converted to photo-electrons per second. Every tap, frequency and
// gate is then computed from these returns by a TransientSink, so they cost almost
// nothing extra.

#include "sensors/camera/camera_image.h"
#include "sensors/camera/lens.h"
#include "sensors/pixel/sensor_array.h"
#include "sim/camera_model.h"
#include "sim/direct_light.h"
#include "sim/emitters.h"
#include "sim/scene.h"

#include <cstdint>

namespace depthsim::sensors {

/// Receives the transient. Calls for one pixel come from one thread at a time (a
/// pixel's tile), so sinks may write per-pixel state without locks.
class TransientSink {
  public:
    virtual ~TransientSink() = default;
    /// Called once per frame for every pixel before its returns, from the thread that
    /// then adds them: a sink kept from frame to frame clears the pixel's sums here.
    virtual void begin_pixel(std::size_t pixel) { (void)pixel; }
    /// A return of the sensor's own light: `electrons_per_s` photo-electrons per
    /// second of exposure, over optical path `length_m`, after `bounces` surfaces.
    virtual void add_return(std::size_t pixel, double electrons_per_s, double length_m,
                            int bounces) = 0;
    /// Unmodulated light from every other source (photo-electrons per second).
    virtual void add_ambient(std::size_t pixel, double electrons_per_s) = 0;
    /// A return of light `light` of the emitters render_transient() was given: 0 is the
    /// sensor's own light (add_return), the others other sensors' lights it sees
    /// (sensors/emission.h), which a sink that does not follow them ignores.
    virtual void add_light_return(std::size_t pixel, std::size_t light, double electrons_per_s,
                                  double length_m, int bounces) {
        if (light == 0) add_return(pixel, electrons_per_s, length_m, bounces);
    }
};

struct TransientSettings {
    /// Samples spread over this exposure (motion blur; the scene over it, sim::Scene::during),
    /// if set (not a scene-file key: the sensor sets it per frame).
    const Shutter* shutter = nullptr;
    int samples_per_pixel = 4;
    PixelFilter filter = PixelFilter::kBox;
    sim::PathTracerSettings path;
    /// Where sim::direct_light_only() holds, trace the samples as Embree packets
    /// (sim/direct_light.h); false traces every sample with sim::trace_path, one ray at a
    /// time (not a scene-file key: for tests that compare the two).
    bool direct_packets = true;
    /// Sees every packet the direct-light pass traces, from the pass's threads (not a
    /// scene-file key: for benchmarks that trace the same rays with raw Embree calls).
    sim::PacketObserver* packet_observer = nullptr;
};

/// Renders the transient of `model` at `world_from_camera`, with `own` the sensor's
/// emitters (already placed in the world): light 0 its own, any further ones other
/// sensors' lights whose returns the sink receives by add_light_return. Thread-safe; uses TBB; a pure function
/// of its arguments and `key`. Returns the rays traced. With direct light only
/// (sim::direct_light_only), the camera samples of each 4 x 4 pixel block are traced as
/// one Embree packet, their shadow rays as one packet per light.
sim::PathStats render_transient(const sim::Scene& scene, const sim::CameraModel& model,
                                const Lens& lens, const SensorArray& array,
                                const sim::Affine3d& world_from_camera,
                                const TransientSettings& settings, const SampleKey& key,
                                const sim::Emitters& own, TransientSink& sink);

}  // namespace depthsim::sensors
