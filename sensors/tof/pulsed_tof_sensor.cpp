// "type": "tof_pulsed" — a pulsed time-of-flight camera (the parameter table is in
// pulsed_tof_config.cpp).
//
// The transient (sensors/tof/transient.h) is path traced once per frame with the
// emitter at its peak power; every gate or TDC bin is then computed from the same
// returns by a TransientSink, so gates and bins cost almost nothing extra.
//
// mode "gated" (indirect ToF): R pulses per frame (`repetitions`); gate k integrates
// [start_k, start_k + width_k) after every trigger, collecting per frame
//   q_k = R (G_k + A width_k)      (G_k: gate_correlation_sink.h, A: ambient e-/s)
// and the background exposure, the same kind of window with the emitter off,
//   q_bg = R A width_bg.
// Each is one exposure of the EMVA 1288 pixel model (pixel_model.h) with an
// integration time of R x width (for the dark current): shot noise, read noise,
// DSNU/PRNU, saturation, ADC. `noise: false` gives expected values.
//
// mode "direct" (SPAD + TDC): `cycles` laser pulses per frame; per cycle and bin the
// mean arrivals lambda_b = returns_b + (A + dark_count_rate) bin_width
// (spad_histogram_sink.h) and the counts of a dead-time limited detector
// (spad_counting.h: pile-up, exact binomial draws; `spad/noise: false` gives the
// expected counts). The histogram is a second file, <frame>_histogram.exr.
//
// Channels, gated: tof.gate<k>, tof.background (DN). Direct: spad.total_counts in the
// frame; hist.b<bbbb> (counts in bin b) in <frame>_histogram.exr. Ground truth (both):
// Z, range, P, N, u, v, instance, material; tof.path_direct_m (emitter -> surface ->
// camera through the pixel centre), tof.direct_fraction (share of the received own
// light on one-bounce paths); direct also spad.signal_per_cycle (own-light photons
// detected per cycle by a detector that is never dead) and spad.background_per_bin
// (ambient + dark photons per bin per cycle).

#include "sensors/tof/pulsed_tof_sensor.h"

#include "sensors/emission.h"
#include "sensors/pixel/pixel_model.h"
#include "sensors/sensor_block.h"
#include "sensors/tof/gate_correlation_sink.h"
#include "sensors/tof/pulsed_tof_config.h"
#include "sensors/tof/spad_counting.h"
#include "sensors/tof/spad_histogram_sink.h"
#include "sensors/tof/tof_ground_truth.h"
#include "sensors/tof/tof_sidecar.h"
#include "sim/camera_model.h"
#include "sim/emitters.h"
#include "sim/interrupt.h"
#include "sim/parallel.h"
#include "sim/rng.h"
#include "sim/scene.h"

#include <fmt/format.h>
#include <tbb/blocked_range.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

namespace depthsim::sensors {

namespace {

// What the transient pass leaves for the ground truth: received own light, all and direct.
struct Received {
    std::vector<double> signal, signal_direct;
};

class PulsedTofSensor final : public Sensor {
  public:
    PulsedTofSensor(PulsedTofConfig config, nlohmann::json resolved)
        : m_c(std::move(config)),
          m_model(camera_model(m_c.camera)),
          m_pixel_model(m_c.pixel, m_c.camera.width, m_c.camera.height),
          m_profile(m_c.pulse, m_c.spad.jitter_rms_s),
          m_resolved(std::move(resolved)) {}

    std::string_view type_name() const override { return "tof_pulsed"; }

    // Measured: 114 B/px gated with 2 gates; 6497 B/px direct with 320 bins and 12935 B/px
    // with 640, so 20 B/px a histogram bin (rates and counts in doubles, the bin channels
    // in floats and in the encoded EXR).
    static MemoryEstimate estimate_memory(const PulsedTofConfig& c) {
        const auto pixels = static_cast<std::uint64_t>(c.camera.width) * c.camera.height;
        MemoryEstimate estimate;
        if (c.mode == PulsedTofConfig::Mode::kGated) {
            estimate.add(fmt::format("{} gates", c.gates.size()), pixels,
                         100.0 + 8.0 * static_cast<double>(c.gates.size()));
        } else {
            estimate.add(fmt::format("histogram of {} bins", c.spad.bins), pixels,
                         100.0 + 20.0 * c.spad.bins);
        }
        return estimate;
    }
    MemoryEstimate memory_estimate() const override { return estimate_memory(m_c); }
    const std::string& name() const override { return m_c.camera.name; }

    std::vector<SensorFrame> capture(const sim::Scene& scene,
                                     const FrameRequest& request) const override {
        sim::Frame frame(m_c.camera.width, m_c.camera.height);
        std::vector<SensorFrame> out;
        Received received;
        if (m_c.mode == PulsedTofConfig::Mode::kGated) {
            received = capture_gated(scene, request, frame);
        } else {
            sim::Frame histogram(m_c.camera.width, m_c.camera.height);
            received = capture_direct(scene, request, frame, histogram);
            describe(request, histogram.metadata());
            histogram.metadata()["content"] = "SPAD/TDC histogram, channels hist.b<bbbb>";
            out.push_back(SensorFrame{"", std::move(histogram), "_histogram"});
        }
        if (m_c.ground_truth) {
            const PhaseTimer timer(request.timing, CapturePhase::kGroundTruth);
            add_ground_truth(scene, request, received, frame);
        }
        describe(request, frame.metadata());
        out.insert(out.begin(), SensorFrame{"", std::move(frame), ""});
        return out;
    }

  private:
    std::size_t pixels() const {
        return static_cast<std::size_t>(m_c.camera.width) * m_c.camera.height;
    }

    // The camera's pose at scene time t, moved by "motion".
    sim::Affine3d pose_at(double time_s) const {
        return m_c.motion.at(m_c.camera.world_from_camera, time_s);
    }
    // The middle of the frame's pulse train [t, t + exposure].
    double mid_s(const FrameRequest& request) const {
        return request.time_s + 0.5 * m_c.exposure_s();
    }

    // The emitter at its mean power, at the camera pose `pose`.
    sim::PointLight mean_light(const sim::Affine3d& pose) const {
        sim::PointLight light = m_c.emitter.light(pose);
        light.power_w *= m_c.pulse.energy_s() / m_c.pulse_period_s();
        return light;
    }

  public:
    // The pulse train of every frame the emitter is on.
    std::optional<SensorEmission> emission() const override {
        if (!m_c.emitter.seen_by_others) return std::nullopt;
        SensorEmission e;
        e.light_at = [this](std::size_t, double t) -> sim::Light { return mean_light(pose_at(t)); };
        EmissionWindow w{0.0, m_c.exposure_s(), 0, 0.0, 0.0};
        w.pulse_period_s = m_c.pulse_period_s();
        w.peak_over_mean = m_c.pulse_period_s() / m_c.pulse.energy_s();
        e.frame_windows.push_back(w);
        e.on_frames = m_c.emitter.on_frames;
        return e;
    }

  private:
    // Other sensors' lights on during the frame's pulse train (appended to `desc` after the
    // sensor's own, at time t) and how each reaches the sink (foreign_pulses.h).
    ForeignPulseParts add_foreign(const FrameRequest& request, double t,
                                  sim::SceneDesc& desc) const {
        ForeignPulseParts parts;
        if (request.emissions == nullptr) return parts;
        const EmissionSet& set = *request.emissions;
        const double t0 = request.time_s, t1 = request.time_s + m_c.exposure_s();
        const double period = m_c.pulse_period_s();
        for (std::size_t e : set.others_on(request.sensor_index, t0, t1)) {
            std::vector<std::size_t> lights;
            for (const EmissionWindow& w : set.windows(e, t0, t1)) {
                auto it = std::find(lights.begin(), lights.end(), w.light);
                if (it == lights.end()) {
                    lights.push_back(w.light);
                    parts.emplace_back();
                    desc.lights.push_back(set.emitter(e).emission.light_at(w.light, t));
                    it = lights.end() - 1;
                }
                std::vector<ForeignPulsePart>& light_parts =
                    parts[parts.size() - lights.size() +
                          static_cast<std::size_t>(it - lights.begin())];
                ForeignPulsePart part;
                part.scale = (w.end_s - w.start_s) / (t1 - t0);
                if (w.pulse_period_s > 0.0 &&
                    std::fabs(w.pulse_period_s - period) <= 1e-12 * period) {
                    // Its pulses come this long after each of our triggers, one a period.
                    part.pulsed = true;
                    part.scale *= w.peak_over_mean;
                    part.delay_s = std::fmod(w.pulse_origin_s - request.time_s, period);
                    if (part.delay_s < 0.0) part.delay_s += period;
                }
                light_parts.push_back(part);
            }
        }
        return parts;
    }

    // The transient of the frame's pulse train: where something moves, every sample at its
    // own time in it (motion blur), the emitter placed at its middle; other sensors' light
    // through `sink`'s foreign parts. The emitter is dark on the frames it is off.
    template <typename Sink>
    void trace(const sim::Scene& scene, const FrameRequest& request, Sink& sink) const {
        sim::SceneDesc desc;
        const sim::Affine3d world_from_camera = pose_at(mid_s(request));
        sim::PointLight own_light = m_c.emitter.light(world_from_camera);
        if (!m_c.emitter.on_frames.selects(request.frame))
            own_light.power_w = sim::Spectrum::Zero();
        desc.lights.emplace_back(own_light);
        sink.set_foreign(add_foreign(request, mid_s(request), desc));
        const sim::Emitters own(desc);
        const SampleKey key{request.seed, static_cast<std::uint32_t>(request.frame),
                            request.sensor_index};
        const PhaseTimer timer(request.timing, CapturePhase::kRender);
        if (!scene.moving() && !m_c.motion.moving()) {
            render_transient(scene, m_model, m_c.lens, m_c.array, world_from_camera, m_c.render,
                             key, own, sink);
            return;
        }
        const Shutter shutter{request.time_s, m_c.exposure_s(), m_c.motion,
                              m_c.camera.world_from_camera};
        TransientSettings settings = m_c.render;
        settings.shutter = &shutter;
        const std::unique_ptr<sim::Scene> during =
            scene.during(request.time_s, request.time_s + m_c.exposure_s());
        render_transient(*during, m_model, m_c.lens, m_c.array, world_from_camera, settings, key,
                         own, sink);
    }

    NoiseKey noise_key(const FrameRequest& request, std::size_t readout) const {
        return NoiseKey{request.seed, static_cast<std::uint32_t>(request.frame),
                        request.sensor_index, static_cast<std::uint32_t>(readout)};
    }

    Received capture_gated(const sim::Scene& scene, const FrameRequest& request,
                           sim::Frame& frame) const {
        GateCorrelationSink sink(pixels(), m_c.gates, m_c.pulse);
        trace(scene, request, sink);
        const PhaseTimer timer(request.timing, CapturePhase::kSensorModel);
        const double reps = static_cast<double>(m_c.repetitions);
        std::vector<double> mean(pixels());
        for (std::size_t k = 0; k <= m_c.gates.size(); ++k) {
            const bool background = k == m_c.gates.size();
            const Gate& gate = background ? m_c.background : m_c.gates[k];
            for (std::size_t i = 0; i < pixels(); ++i) {
                const double own = background ? 0.0 : sink.gated(i, k);
                mean[i] = reps * (own + sink.ambient(i) * gate.width_s);
            }
            PixelReadout r =
                m_pixel_model.read_out(mean, reps * gate.width_s, noise_key(request, k));
            frame.add(sim::Channel{
                background ? std::string("tof.background") : fmt::format("tof.gate{}", k), "DN",
                background
                    ? fmt::format("emitter off, window of {:.6g} ns, {} repetitions",
                                  gate.width_s * 1e9, m_c.repetitions)
                    : fmt::format("gate [{:.6g}, {:.6g}) ns after the trigger, {} repetitions",
                                  gate.start_s * 1e9, gate.end_s() * 1e9, m_c.repetitions),
                std::move(r.raw_dn)});
        }
        return received_of(sink);
    }

    Received capture_direct(const sim::Scene& scene, const FrameRequest& request, sim::Frame& frame,
                            sim::Frame& histogram) const {
        const SpadParams& s = m_c.spad;
        SpadHistogramSink sink(pixels(), s.bins, s.bin_width_s, m_profile);
        trace(scene, request, sink);
        {
            const PhaseTimer timer(request.timing, CapturePhase::kSensorModel);
            add_histogram(count_detections(request, sink), frame, histogram);
        }
        if (m_c.ground_truth) {
            const PhaseTimer timer(request.timing, CapturePhase::kGroundTruth);
            add_spad_ground_truth(sink, frame);
        }
        return received_of(sink);
    }

    // The detections of every pixel and bin over the frame's cycles (pixel-major):
    // dead-time limited counts of the mean arrivals returns + (ambient + dark) x bin width.
    std::vector<double> count_detections(const FrameRequest& request,
                                         const SpadHistogramSink& sink) const {
        const SpadParams& s = m_c.spad;
        const std::size_t bins = static_cast<std::size_t>(s.bins);
        std::vector<double> counts(pixels() * bins);
        const int dead = s.dead_bins();
        const auto pixel_counts = [&](std::size_t i) {
            const double background = (sink.ambient(i) + s.dark_count_rate_hz) * s.bin_width_s;
            std::vector<double> lambda(sink.returns(i).begin(), sink.returns(i).end());
            for (double& l : lambda) l += background;
            const std::span<double> out(counts.data() + i * bins, bins);
            if (s.noise) {
                sim::RandomSequence rng(request.seed, static_cast<std::uint32_t>(request.frame),
                                        request.sensor_index, sim::RngPurpose::kSensorNoise,
                                        static_cast<std::uint32_t>(i), 0);
                sample_counts(lambda, dead, static_cast<std::uint64_t>(s.cycles), rng, out);
            } else {
                expected_detections(lambda, dead, out);
                for (double& c : out) c *= static_cast<double>(s.cycles);
            }
        };
        sim::parallel_for(tbb::blocked_range<std::size_t>(0, pixels(), 64),
                          [&](const tbb::blocked_range<std::size_t>& r) {
                              sim::check_interrupt();
                              for (std::size_t i = r.begin(); i < r.end(); ++i) pixel_counts(i);
                          });
        return counts;
    }

    // The histogram's bins as channels of `histogram`, and their sum in `frame`.
    void add_histogram(const std::vector<double>& counts, sim::Frame& frame,
                       sim::Frame& histogram) const {
        const SpadParams& s = m_c.spad;
        const std::size_t bins = static_cast<std::size_t>(s.bins);
        auto total =
            frame.add_float("spad.total_counts", "counts",
                            fmt::format("detections in the histogram over {} cycles", s.cycles));
        for (std::size_t b = 0; b < bins; ++b) {
            std::vector<float> values(pixels());
            for (std::size_t i = 0; i < pixels(); ++i) {
                values[i] = static_cast<float>(counts[i * bins + b]);
                total[i] += values[i];  // in bin order: the same sum on every run
            }
            histogram.add(sim::Channel{
                fmt::format("hist.b{:04d}", b), "counts",
                fmt::format("detections in [{:.6g}, {:.6g}) ns after the "
                            "trigger over {} cycles",
                            b * s.bin_width_s * 1e9, (b + 1) * s.bin_width_s * 1e9, s.cycles),
                std::move(values)});
        }
    }

    void add_spad_ground_truth(const SpadHistogramSink& sink, sim::Frame& frame) const {
        const SpadParams& s = m_c.spad;
        auto signal = frame.add_float("spad.signal_per_cycle", "photons",
                                      "own-light photons detected per cycle by a never-dead "
                                      "detector (ground truth)");
        auto background =
            frame.add_float("spad.background_per_bin", "photons",
                            "ambient + dark photons per bin per cycle (ground truth)");
        for (std::size_t i = 0; i < pixels(); ++i) {
            double sum = 0.0;
            for (double l : sink.returns(i)) sum += l;
            signal[i] = static_cast<float>(sum);
            background[i] =
                static_cast<float>((sink.ambient(i) + s.dark_count_rate_hz) * s.bin_width_s);
        }
    }

    template <typename Sink>
    Received received_of(const Sink& sink) const {
        Received r;
        r.signal.resize(pixels());
        r.signal_direct.resize(pixels());
        for (std::size_t i = 0; i < pixels(); ++i) {
            r.signal[i] = sink.signal(i);
            r.signal_direct[i] = sink.signal_direct(i);
        }
        return r;
    }

    // Ground truth is of the middle of the frame's pulse train: the scene and camera then.
    void add_ground_truth(const sim::Scene& scene, const FrameRequest& request,
                          const Received& received, sim::Frame& frame) const {
        const double mid = mid_s(request);
        const std::unique_ptr<sim::Scene> posed =
            scene.moving() && scene.time_s() != mid ? scene.posed(mid) : nullptr;
        add_tof_ground_truth(
            posed ? *posed : scene, m_model, pose_at(mid), m_c.emitter.offset_m,
            [&](std::size_t i) { return std::pair(received.signal[i], received.signal_direct[i]); },
            frame);
    }

    void describe(const FrameRequest& request, nlohmann::json& meta) const {
        // Gates are read out in DN; a SPAD's histogram is counted.
        const PixelModel* dn_readout =
            m_c.mode == PulsedTofConfig::Mode::kGated ? &m_pixel_model : nullptr;
        describe_tof_sensor({"tof_pulsed", m_c.tof_json(dn_readout), dn_readout, "tof.gate0"},
                            m_c.camera, pose_at(mid_s(request)), m_c.lens, m_c.array, m_resolved,
                            request, meta);
        // The pulse train: pulses x period from the frame's time; ground truth and
        // world_from_camera are of its middle.
        meta["time"] = {{"exposure_start_s", request.time_s},
                        {"exposure_mid_s", mid_s(request)},
                        {"exposure_end_s", request.time_s + m_c.exposure_s()}};
    }

    PulsedTofConfig m_c;
    sim::CameraModel m_model;
    PixelModel m_pixel_model;
    ArrivalProfile m_profile;
    nlohmann::json m_resolved;
};

}  // namespace

std::unique_ptr<Sensor> make_pulsed_tof_sensor(const sim::Params& block) {
    return build_sensor<PulsedTofSensor>(block, read_pulsed_tof_config(block));
}

}  // namespace depthsim::sensors
