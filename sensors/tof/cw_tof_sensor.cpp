// "type": "tof_cw" — a continuous-wave time-of-flight camera (the parameter table
// is in cw_tof_config.cpp).
//
// The transient (sensors/tof/transient.h) is path traced once per frame — once per
// exposure when the sensor moves, each at its own time — and correlated with every
// tap of every frequency (cw_correlation_sink.h). Each correlation sample is then an
// exposure of the EMVA 1288 pixel model: shot noise on signal and ambient, dark
// current, read noise, PRNU and DSNU, saturation, ADC; plus ToF fixed-pattern noise:
// per-pixel, per-sample gain and offset mismatch and a per-pixel phase offset.
//
// Channels: tof.f<i>.tap<k> (DN); ground truth Z, range, P, N, u, v, instance,
// material; tof.path_direct_m (emitter -> surface -> camera through the pixel
// centre), tof.direct_fraction (share of the received signal on one-bounce paths),
// mpi.f<i>.error_m (range decoded from noise-free taps with every path minus the
// range decoded from the direct paths alone).

#include "sensors/tof/cw_tof_sensor.h"

#include "sensors/sensor_block.h"
#include "sensors/tof/cw_correlation_sink.h"
#include "sensors/tof/cw_tof_config.h"
#include "sensors/tof/tof_ground_truth.h"
#include "sensors/tof/tof_sidecar.h"
#include "sim/camera_model.h"
#include "sim/emitters.h"
#include "sim/error.h"
#include "sim/parallel.h"
#include "sim/rng.h"
#include "sim/scene.h"
#include "sim/simd.h"

#include <fmt/format.h>
#include <tbb/blocked_range.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <memory>
#include <mutex>
#include <span>

namespace depthsim::sensors {

namespace {

constexpr float kNaNF = std::numeric_limits<float>::quiet_NaN();
constexpr std::size_t kMaxSamples = 4;  // correlation samples per frequency

// The ToF fixed patterns, drawn once from the serial number (samples 16.. of the
// fixed-pattern stream, after the pixel model's own maps).
struct TofPatterns {
    std::vector<std::vector<float>> gain;    // [sample][pixel]
    std::vector<std::vector<float>> offset;  // [sample][pixel], e-
    std::vector<float> phase;                // [pixel], rad
};

TofPatterns draw_patterns(const CwTofConfig& c, std::size_t pixels) {
    const std::size_t samples = c.modulation_hz.size() * c.tap_phase_rad.size();
    TofPatterns p;
    p.gain.assign(samples, std::vector<float>(pixels, 1.0f));
    p.offset.assign(samples, std::vector<float>(pixels, 0.0f));
    p.phase.assign(pixels, 0.0f);
    const std::uint64_t serial = c.pixel.serial_number;
    for (std::size_t i = 0; i < pixels; ++i) {
        const auto pixel = static_cast<std::uint32_t>(i);
        if (c.phase_offset_rad > 0.0) {
            sim::RandomSequence r(serial, 0, 0, sim::RngPurpose::kFixedPattern, pixel, 16);
            p.phase[i] = static_cast<float>(c.phase_offset_rad * r.normal());
        }
        if (c.tap_gain_mismatch > 0.0 || c.tap_offset_mismatch_e > 0.0) {
            sim::RandomSequence r(serial, 0, 0, sim::RngPurpose::kFixedPattern, pixel, 17);
            for (std::size_t t = 0; t < samples; ++t) {
                p.gain[t][i] =
                    static_cast<float>(std::max(0.0, 1.0 + c.tap_gain_mismatch * r.normal()));
                p.offset[t][i] = static_cast<float>(c.tap_offset_mismatch_e * r.normal());
            }
        }
    }
    return p;
}

// What the exposures of one frame collected: the correlation sinks of the passes (one,
// or one per exposure when moving) and which correlation sample each holds. Kept from
// frame to frame (Workspaces): the sinks are built once and cleared pixel by
// pixel as the next frame is traced.
struct Collected {
    struct Source {
        std::size_t sink = 0;
        std::size_t target = 0;
    };
    std::vector<std::unique_ptr<CwCorrelationSink>> sinks;
    std::vector<Source> source;  // per correlation sample
    /// One light of another sensor (sensors/emission.h) seen in this frame.
    struct Foreign {
        std::size_t emitter = 0;                                // in the scene's EmissionSet
        std::size_t light = 0;                                  // of that emitter
        std::vector<std::unique_ptr<CwCorrelationSink>> sinks;  // per pass, as `sinks`
        /// Per correlation sample: the light's windows inside the sample's exposure.
        std::vector<std::vector<EmissionWindow>> windows;
        /// The distinct modulation frequencies of the windows: targets 2q and 2q + 1 of
        /// the sinks are the in-phase and quadrature sums at frequency q.
        std::vector<double> frequencies;
        /// How one window adds to a correlation sample, everything that does not depend on
        /// the pixel worked out once: |w|, and the correlation with the tap either as the
        /// sinks' target `target` (the sample's own frequency) or as the beat
        /// Re[(I + iQ) factor] of targets `target` (I) and `target + 1` (Q).
        struct Term {
            enum class Kind { kDc, kExact, kBeat };
            Kind kind = Kind::kDc;
            double length_s = 0.0;
            std::size_t target = 0;
            std::complex<double> factor;
        };
        std::vector<std::vector<Term>> terms;  // per correlation sample
    };
    std::vector<Foreign> foreign;
    /// Every return is direct (direct light only): the sinks keep no direct-only sums, and
    /// the direct values are the totals.
    bool all_direct = false;

    /// S_t of every return and of the direct returns alone (e-/s).
    double all(std::size_t sample, std::size_t i) const {
        return sinks[source[sample].sink]->correlated(i, source[sample].target);
    }
    double direct(std::size_t sample, std::size_t i) const {
        return all_direct ? all(sample, i)
                          : sinks[source[sample].sink]->correlated_direct(i, source[sample].target);
    }
    /// Own-light signal of the first exposure, all and direct (e-/s).
    double signal(std::size_t i) const { return sinks.front()->signal(i); }
    double signal_direct(std::size_t i) const {
        return all_direct ? signal(i) : sinks.front()->signal_direct(i);
    }
};

// Buffers kept from one capture to the next: a capture takes one (or makes it) and gives it
// back, so concurrent captures each have their own and none allocates its sinks again.
class Workspaces {
  public:
    std::unique_ptr<Collected> take() const {
        std::lock_guard lock(m_mutex);
        if (m_spare.empty()) return std::make_unique<Collected>();
        std::unique_ptr<Collected> w = std::move(m_spare.back());
        m_spare.pop_back();
        return w;
    }
    void give_back(std::unique_ptr<Collected> w) const {
        std::lock_guard lock(m_mutex);
        m_spare.push_back(std::move(w));
    }

  private:
    mutable std::mutex m_mutex;
    mutable std::vector<std::unique_ptr<Collected>> m_spare;
};

// Pixels per task of the readout: fixed, so the split never depends on the thread count
// (every pixel is a pure function of its key anyway).
constexpr std::size_t kReadoutChunk = 1024;

template <typename F>
void for_each_pixel(std::size_t pixels, const F& f) {
    sim::parallel_for(tbb::blocked_range<std::size_t>(0, pixels, 4096),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t i = r.begin(); i < r.end(); ++i) f(i);
                      });
}

// Where one pass's transient goes: the sensor's own light and the ambient to its sink,
// each other sensor's light (light k > 0 of the pass's emitters) to that light's sink.
class PassSink final : public TransientSink {
  public:
    PassSink(CwCorrelationSink& own, std::vector<CwCorrelationSink*> foreign)
        : m_own(own), m_foreign(std::move(foreign)) {}
    void begin_pixel(std::size_t pixel) override {
        m_own.begin_pixel(pixel);
        for (CwCorrelationSink* f : m_foreign) f->begin_pixel(pixel);
    }
    void add_return(std::size_t pixel, double electrons_per_s, double length_m,
                    int bounces) override {
        m_own.add_return(pixel, electrons_per_s, length_m, bounces);
    }
    void add_ambient(std::size_t pixel, double electrons_per_s) override {
        m_own.add_ambient(pixel, electrons_per_s);
    }
    void add_light_return(std::size_t pixel, std::size_t light, double electrons_per_s,
                          double length_m, int bounces) override {
        if (light == 0) {
            m_own.add_return(pixel, electrons_per_s, length_m, bounces);
        } else {
            m_foreign[light - 1]->add_return(pixel, electrons_per_s, length_m, bounces);
        }
    }

  private:
    CwCorrelationSink& m_own;
    std::vector<CwCorrelationSink*> m_foreign;
};

// Two modulation frequencies are the same one (the same number in two sensor blocks).
bool same_frequency(double a, double b) { return std::fabs(a - b) <= 1e-12 * std::max(a, b); }

class CwTofSensor final : public Sensor {
  public:
    CwTofSensor(CwTofConfig config, nlohmann::json resolved)
        : m_c(std::move(config)),
          m_model(camera_model(m_c.camera)),
          m_pixel_model(m_c.pixel, m_c.camera.width, m_c.camera.height),
          m_patterns(
              draw_patterns(m_c, static_cast<std::size_t>(m_c.camera.width) * m_c.camera.height)),
          m_resolved(std::move(resolved)) {}

    std::string_view type_name() const override { return "tof_cw"; }

    // Measured: 257 B/px with one frequency of 4 taps and 552 B/px with three, so about
    // 37 B/px a correlation sample (sinks in doubles, electrons, raw) over 110 B/px of
    // ground truth and signals; the transient adds 8 B/px a bin (3763 B/px with 400 bins).
    static MemoryEstimate estimate_memory(const CwTofConfig& c) {
        const auto pixels = static_cast<std::uint64_t>(c.camera.width) * c.camera.height;
        const std::size_t samples = c.modulation_hz.size() * c.tap_phase_rad.size();
        MemoryEstimate estimate;
        estimate.add(fmt::format("{} correlation samples", samples), pixels,
                     110.0 + 37.0 * static_cast<double>(samples));
        if (c.transient_bins > 0) {
            estimate.add(fmt::format("transient of {} bins", c.transient_bins), pixels,
                         8.0 * c.transient_bins);
        }
        return estimate;
    }
    MemoryEstimate memory_estimate() const override { return estimate_memory(m_c); }
    const std::string& name() const override { return m_c.camera.name; }

    // The emitter on during every exposure of the frames it is on, modulated at the
    // exposure's frequency.
    std::optional<SensorEmission> emission() const override {
        if (!m_c.emitter.seen_by_others) return std::nullopt;
        SensorEmission e;
        e.light_at = [this](std::size_t, double t) -> sim::Light {
            return m_c.emitter.light(m_c.motion.at(m_c.camera.world_from_camera, t));
        };
        for (const SubFrame& s : m_c.subframes()) {
            e.frame_windows.push_back({s.start_s, s.start_s + m_c.exposure_s[s.frequency], 0,
                                       m_c.modulation_hz[s.frequency],
                                       m_c.emitter.modulation_phase_rad});
        }
        e.on_frames = m_c.emitter.on_frames;
        return e;
    }

    std::vector<SensorFrame> capture(const sim::Scene& scene,
                                     const FrameRequest& request) const override {
        std::unique_ptr<Collected> collected = m_workspaces.take();
        collect(scene, request, *collected);
        sim::Frame frame(m_c.camera.width, m_c.camera.height);
        {
            const PhaseTimer timer(request.timing, CapturePhase::kSensorModel);
            read_out(request, *collected, frame);
        }
        if (m_c.ground_truth) {
            const PhaseTimer timer(request.timing, CapturePhase::kGroundTruth);
            add_ground_truth(scene, request, *collected, frame);
        }
        describe(request, frame.metadata());
        std::vector<SensorFrame> out;
        out.push_back(SensorFrame{"", std::move(frame), ""});
        if (m_c.transient_bins > 0) out.push_back(transient_frame(request, *collected));
        m_workspaces.give_back(std::move(collected));
        return out;
    }

  private:
    std::size_t pixels() const {
        return static_cast<std::size_t>(m_c.camera.width) * m_c.camera.height;
    }
    std::size_t sample_count() const { return m_c.modulation_hz.size() * m_c.tap_phase_rad.size(); }
    std::size_t sample_index(std::size_t f, std::size_t k) const {
        return f * m_c.tap_phase_rad.size() + k;
    }

    // The sensor's own light at a pose (dark on the frames its emitter is off), then the
    // other sensors' lights `foreign` at time t, as an emitter set for the path tracer.
    struct OwnLight {
        sim::SceneDesc desc;
        std::unique_ptr<sim::Emitters> emitters;
    };
    std::unique_ptr<OwnLight> own_light(const sim::Affine3d& world_from_camera, bool on,
                                        const FrameRequest& request,
                                        const std::vector<Collected::Foreign>& foreign,
                                        double t) const {
        auto own = std::make_unique<OwnLight>();
        sim::PointLight light = m_c.emitter.light(world_from_camera);
        if (!on) light.power_w = sim::Spectrum::Zero();
        own->desc.lights.emplace_back(light);
        for (const Collected::Foreign& f : foreign) {
            own->desc.lights.push_back(
                request.emissions->emitter(f.emitter).emission.light_at(f.light, t));
        }
        own->emitters = std::make_unique<sim::Emitters>(own->desc);
        return own;
    }

    // The other sensors' lights on during this frame's exposures, and where each is on.
    std::vector<Collected::Foreign> foreign_lights(const FrameRequest& request,
                                                   const std::vector<SubFrame>& subframes) const {
        std::vector<Collected::Foreign> out;
        if (request.emissions == nullptr) return out;
        const EmissionSet& set = *request.emissions;
        const auto window_of = [&](const SubFrame& s) {
            const double start = request.time_s + s.start_s;
            return std::pair(start, start + m_c.exposure_s[s.frequency]);
        };
        const double t0 = window_of(subframes.front()).first;
        double t1 = t0;
        for (const SubFrame& s : subframes) t1 = std::max(t1, window_of(s).second);
        for (std::size_t e : set.others_on(request.sensor_index, t0, t1)) {
            std::vector<Collected::Foreign> lights;  // of this emitter, by light index
            const auto light_entry = [&](std::size_t light) -> Collected::Foreign& {
                for (Collected::Foreign& f : lights) {
                    if (f.light == light) return f;
                }
                Collected::Foreign f;
                f.emitter = e;
                f.light = light;
                f.windows.assign(sample_count(), {});
                lights.push_back(std::move(f));
                return lights.back();
            };
            for (const SubFrame& s : subframes) {
                const auto [b0, b1] = window_of(s);
                for (const EmissionWindow& w : set.windows(e, b0, b1)) {
                    Collected::Foreign& f = light_entry(w.light);
                    for (std::size_t k : s.samples) {
                        f.windows[sample_index(s.frequency, k)].push_back(w);
                    }
                    if (w.frequency_hz > 0.0 &&
                        std::none_of(f.frequencies.begin(), f.frequencies.end(),
                                     [&](double q) { return same_frequency(q, w.frequency_hz); })) {
                        f.frequencies.push_back(w.frequency_hz);
                    }
                }
            }
            for (Collected::Foreign& f : lights) out.push_back(std::move(f));
        }
        return out;
    }

    // The targets of a foreign light's sinks: in-phase and quadrature sums at each of its
    // frequencies, then one per correlation sample whose frequency it shares, at the
    // sample's tap phase shifted by the modulations' phase difference.
    std::vector<CorrelationTarget> foreign_targets(Collected::Foreign& f) const {
        using Term = Collected::Foreign::Term;
        std::vector<CorrelationTarget> targets;
        for (double q : f.frequencies) {
            targets.push_back({q, 0.0});
            targets.push_back({q, 0.5 * sim::kPi});
        }
        f.terms.assign(sample_count(), {});
        for (std::size_t fb = 0; fb < m_c.modulation_hz.size(); ++fb) {
            const double tap_hz = m_c.modulation_hz[fb];
            for (std::size_t k = 0; k < m_c.tap_phase_rad.size(); ++k) {
                const std::size_t sample = sample_index(fb, k);
                const double theta = m_c.tap_phase_rad[k];
                std::size_t exact = std::string::npos;
                for (const EmissionWindow& w : f.windows[sample]) {
                    Term term;
                    term.length_s = w.end_s - w.start_s;
                    const double dphi = w.phase_rad - m_c.emitter.modulation_phase_rad;
                    if (w.frequency_hz > 0.0 && same_frequency(w.frequency_hz, tap_hz)) {
                        if (exact == std::string::npos) {
                            exact = targets.size();
                            targets.push_back({tap_hz, theta + dphi});
                        }
                        term.kind = Term::Kind::kExact;
                        term.target = exact;
                    } else if (w.frequency_hz > 0.0) {
                        term.kind = Term::Kind::kBeat;
                        term.target =
                            2 * static_cast<std::size_t>(
                                    std::find_if(f.frequencies.begin(), f.frequencies.end(),
                                                 [&](double x) {
                                                     return same_frequency(x, w.frequency_hz);
                                                 }) -
                                    f.frequencies.begin());
                        const double omega = 2.0 * sim::kPi * (w.frequency_hz - tap_hz);
                        const std::complex<double> turn =
                            (std::exp(std::complex<double>(0.0, -omega * w.end_s)) -
                             std::exp(std::complex<double>(0.0, -omega * w.start_s))) /
                            std::complex<double>(0.0, -omega * term.length_s);
                        term.factor = std::exp(std::complex<double>(0.0, -(theta + dphi))) * turn;
                    }
                    f.terms[sample].push_back(term);
                }
            }
        }
        return targets;
    }

    // Renders the transient (once, or once per exposure when moving) into `out`'s sinks.
    void collect(const sim::Scene& scene, const FrameRequest& request, Collected& out) const {
        const std::vector<SubFrame> subframes = m_c.subframes();
        out.source.assign(sample_count(), {});
        const SampleKey key{request.seed, static_cast<std::uint32_t>(request.frame),
                            request.sensor_index};
        // Sequential exposures see the scene, and the camera, at their own times.
        const bool per_exposure = m_c.motion.moving() || scene.moving();
        const std::size_t passes = per_exposure ? subframes.size() : 1;
        const bool fresh = out.sinks.empty();
        // With one bounce every return of the sensor's light has one surface: no separate
        // direct-only sums are needed for the ground truth.
        out.all_direct = m_c.render.path.max_bounces <= 1;
        // Other sensors' lights: their own sinks, built for this frame's windows.
        out.foreign = foreign_lights(request, subframes);
        std::vector<std::vector<CorrelationTarget>> foreign_targets_of;
        for (Collected::Foreign& f : out.foreign) foreign_targets_of.push_back(foreign_targets(f));
        const bool own_on = m_c.emitter.on_frames.selects(request.frame);
        for (std::size_t pass = 0; pass < passes; ++pass) {
            // The samples this pass serves: one exposure's, or all of them.
            std::vector<std::size_t> exposures;
            if (per_exposure) {
                exposures.push_back(pass);
            } else {
                for (std::size_t s = 0; s < subframes.size(); ++s) exposures.push_back(s);
            }
            std::vector<CorrelationTarget> targets;
            for (std::size_t s : exposures) {
                for (std::size_t k : subframes[s].samples) {
                    out.source[sample_index(subframes[s].frequency, k)] = {pass, targets.size()};
                    targets.push_back(
                        {m_c.modulation_hz[subframes[s].frequency], m_c.tap_phase_rad[k]});
                }
            }
            const SubFrame& first = subframes[exposures.front()];
            const double t = request.time_s + first.start_s + 0.5 * m_c.exposure_s[first.frequency];
            const sim::Affine3d pose = m_c.motion.at(m_c.camera.world_from_camera, t);
            const auto own = own_light(pose, own_on, request, out.foreign, t);
            std::vector<CwCorrelationSink*> foreign_sinks;
            for (std::size_t l = 0; l < out.foreign.size(); ++l) {
                out.foreign[l].sinks.push_back(std::make_unique<CwCorrelationSink>(
                    pixels(), foreign_targets_of[l], m_c.correlation, m_patterns.phase, 0, 0.0,
                    false));
                foreign_sinks.push_back(out.foreign[l].sinks.back().get());
            }
            if (fresh) {
                out.sinks.push_back(std::make_unique<CwCorrelationSink>(
                    pixels(), targets, m_c.correlation, m_patterns.phase,
                    pass == 0 ? m_c.transient_bins : 0, m_c.transient_bin_width_m,
                    m_c.ground_truth && !out.all_direct));
            }
            // Every exposure reuses the same pixel and aperture samples, as a real pixel's
            // taps share its footprint: sampling noise is common to all taps and cancels
            // in the phase; only the scene (and the pose) differ between exposures.
            const PhaseTimer timer(request.timing, CapturePhase::kRender);
            const std::unique_ptr<sim::Scene> posed = scene.moving() ? scene.posed(t) : nullptr;
            PassSink sink(*out.sinks[pass], std::move(foreign_sinks));
            render_transient(posed ? *posed : scene, m_model, m_c.lens, m_c.array, pose, m_c.render,
                             key, *own->emitters, sink);
        }
    }

    // The taps: for each correlation sample t, the expected electrons
    // q_t = exposure ((D + contrast S_t) / 2 + A / 2) x gain mismatch, through the pixel
    // model, a chunk of pixels at a time (the electrons are never stored for the frame).
    void read_out(const FrameRequest& request, const Collected& collected,
                  sim::Frame& frame) const {
        const sim::SimdLevel level = sim::simd_level();
        std::vector<std::span<std::uint32_t>> dn;
        std::vector<PreparedReadout> readouts;
        for (std::size_t f = 0; f < m_c.modulation_hz.size(); ++f) {
            for (std::size_t k = 0; k < m_c.tap_phase_rad.size(); ++k) {
                const std::size_t sample = sample_index(f, k);
                dn.push_back(frame.add_uint(
                    fmt::format("tof.f{}.tap{}", f, k), "DN",
                    fmt::format("correlation sample {} at {:.6g} MHz, tap phase {:.6g} deg", k,
                                m_c.modulation_hz[f] * 1e-6,
                                m_c.tap_phase_rad[k] * 180.0 / sim::kPi)));
                readouts.push_back(m_pixel_model.prepare(
                    m_c.exposure_s[f],
                    NoiseKey{request.seed, static_cast<std::uint32_t>(request.frame),
                             request.sensor_index, static_cast<std::uint32_t>(sample)},
                    level));
            }
        }
        const std::size_t chunks = (pixels() + kReadoutChunk - 1) / kReadoutChunk;
        sim::parallel_for(tbb::blocked_range<std::size_t>(0, chunks, 1),
                          [&](const tbb::blocked_range<std::size_t>& r) {
                              for (std::size_t c = r.begin(); c < r.end(); ++c) {
                                  read_out_chunk(collected, readouts, dn, c * kReadoutChunk);
                              }
                          });
    }

    void read_out_chunk(const Collected& collected, const std::vector<PreparedReadout>& readouts,
                        const std::vector<std::span<std::uint32_t>>& dn, std::size_t first) const {
        const std::size_t n = std::min(kReadoutChunk, pixels() - first);
        double mean_e[kReadoutChunk];
        for (std::size_t sample = 0; sample < sample_count(); ++sample) {
            const CwCorrelationSink& sink = *collected.sinks[collected.source[sample].sink];
            const std::size_t t = collected.source[sample].target;
            const double exposure = readouts[sample].exposure_s;
            const float* gain = m_patterns.gain[sample].data() + first;
            for (std::size_t k = 0; k < n; ++k) {
                const std::size_t i = first + k;
                const double q =
                    exposure *
                        (0.5 * (sink.signal(i) + m_c.modulation_contrast * sink.correlated(i, t)) +
                         0.5 * sink.ambient(i)) +
                    foreign_electrons(collected, sample, i);
                mean_e[k] = q * gain[k];
            }
            m_pixel_model.convert(readouts[sample], first, std::span(mean_e, n),
                                  std::span(m_patterns.offset[sample]).subspan(first, n),
                                  dn[sample].subspan(first, n));
        }
    }

    // The electrons other sensors' lights add to correlation sample `sample` of pixel i:
    // over each window w a light is on inside the sample's exposure, |w| (D + contrast K) / 2
    // with D its signal rate and K its correlation with the tap: exact at the sample's own
    // frequency (the modulations' phase difference is constant); at another frequency the
    // beat of the in-phase and quadrature sums, Re[(I + iQ) e^-i(theta + dphi)] averaged
    // over w as e^-i 2 pi (f_light - f_tap) t turns (exact for the sine correlation; the
    // first harmonic of others); unmodulated light adds D alone.
    double foreign_electrons(const Collected& c, std::size_t sample, std::size_t i) const {
        using Term = Collected::Foreign::Term;
        double q = 0.0;
        for (const Collected::Foreign& f : c.foreign) {
            if (f.terms[sample].empty()) continue;
            const CwCorrelationSink& sink = *f.sinks[c.source[sample].sink];
            const double d = sink.signal(i);
            for (const Term& term : f.terms[sample]) {
                double k = 0.0;
                if (term.kind == Term::Kind::kExact) {
                    k = sink.correlated(i, term.target);
                } else if (term.kind == Term::Kind::kBeat) {
                    const std::complex<double> p(sink.correlated(i, term.target),
                                                 sink.correlated(i, term.target + 1));
                    k = std::real(p * term.factor);
                }
                q += 0.5 * term.length_s * (d + m_c.modulation_contrast * k);
            }
        }
        return q;
    }

    // The frame's exposures, from the first one's start to the last one's end (scene time).
    std::pair<double, double> exposure_window(const FrameRequest& request) const {
        const std::vector<SubFrame> subframes = m_c.subframes();
        double end = subframes.front().start_s;
        for (const SubFrame& s : subframes) {
            end = std::max(end, s.start_s + m_c.exposure_s[s.frequency]);
        }
        return {request.time_s + subframes.front().start_s, request.time_s + end};
    }

    // Ground truth is of the middle of the frame's exposures: the scene and the camera then.
    void add_ground_truth(const sim::Scene& scene, const FrameRequest& request, const Collected& c,
                          sim::Frame& frame) const {
        const auto [start_s, end_s] = exposure_window(request);
        const double mid_s = 0.5 * (start_s + end_s);
        const std::unique_ptr<sim::Scene> posed =
            scene.moving() && scene.time_s() != mid_s ? scene.posed(mid_s) : nullptr;
        add_tof_ground_truth(
            posed ? *posed : scene, m_model, m_c.motion.at(m_c.camera.world_from_camera, mid_s),
            m_c.emitter.offset_m,
            [&](std::size_t i) { return std::pair(c.signal(i), c.signal_direct(i)); }, frame);
        const std::size_t n = m_c.tap_phase_rad.size();
        const PhaseFit fit(m_c.tap_phase_rad);
        for (std::size_t f = 0; f < m_c.modulation_hz.size(); ++f) {
            auto error = frame.add_float(fmt::format("mpi.f{}.error_m", f), "m",
                                         "range from noise-free taps with every path minus "
                                         "with the direct paths alone",
                                         kNaNF);
            const double ambiguity = kSpeedOfLight / (2.0 * m_c.modulation_hz[f]);
            for_each_pixel(pixels(), [&](std::size_t i) {
                if (!(c.signal_direct(i) > 0.0)) return;
                if (c.all_direct) {  // the same returns: no multipath error
                    error[i] = 0.0f;
                    return;
                }
                double all[kMaxSamples], direct[kMaxSamples];
                for (std::size_t k = 0; k < n; ++k) {
                    all[k] = c.all(sample_index(f, k), i);
                    direct[k] = c.direct(sample_index(f, k), i);
                }
                // The phase difference in (-pi, pi], as range: the argument of
                // z_all conj(z_direct), one arc tangent.
                const std::complex<double> d = fit.phasor(all) * std::conj(fit.phasor(direct));
                error[i] = static_cast<float>(std::arg(d) / (2.0 * sim::kPi) * ambiguity);
            });
        }
    }

    SensorFrame transient_frame(const FrameRequest& request, const Collected& c) const {
        sim::Frame frame(m_c.camera.width, m_c.camera.height);
        const std::size_t bins = static_cast<std::size_t>(m_c.transient_bins);
        const std::vector<float>& binned = c.sinks.front()->bins();
        for (std::size_t b = 0; b < bins; ++b) {
            std::vector<float> values(pixels());
            for (std::size_t i = 0; i < pixels(); ++i) values[i] = binned[i * bins + b];
            frame.add(sim::Channel{
                fmt::format("transient.b{:04d}", b), "e-/s",
                fmt::format("own-light photo-electron rate over optical path "
                            "[{:.6g}, {:.6g}) m",
                            b * m_c.transient_bin_width_m, (b + 1) * m_c.transient_bin_width_m),
                std::move(values)});
        }
        nlohmann::json& meta = frame.metadata();
        meta["sensor_type"] = "tof_cw_transient";
        meta["bins"] = m_c.transient_bins;
        meta["bin_width_m"] = m_c.transient_bin_width_m;
        meta["binned_quantity"] = "optical path length (emitter -> surfaces -> camera)";
        meta["frame"] = request.frame;
        return SensorFrame{"", std::move(frame), "_transient"};
    }

    void describe(const FrameRequest& request, nlohmann::json& meta) const {
        const auto [start_s, end_s] = exposure_window(request);
        const double mid_s = 0.5 * (start_s + end_s);
        describe_tof_sensor({"tof_cw", m_c.tof_json(m_pixel_model), &m_pixel_model, "tof.f0.tap0"},
                            m_c.camera, m_c.motion.at(m_c.camera.world_from_camera, mid_s),
                            m_c.lens, m_c.array, m_resolved, request, meta);
        // The span of the frame's exposures (tof.timing lists each); ground truth and
        // world_from_camera are of its middle.
        meta["time"] = {
            {"exposure_start_s", start_s}, {"exposure_mid_s", mid_s}, {"exposure_end_s", end_s}};
    }

    CwTofConfig m_c;
    sim::CameraModel m_model;
    PixelModel m_pixel_model;
    TofPatterns m_patterns;
    nlohmann::json m_resolved;
    Workspaces m_workspaces;
};

}  // namespace

std::unique_ptr<Sensor> make_cw_tof_sensor(const sim::Params& block) {
    return build_sensor<CwTofSensor>(block, read_cw_tof_config(block));
}

}  // namespace depthsim::sensors
