// The CW-ToF range estimator (model in cw_tof_estimator.h). Options:
//
// | option                   | CLI                    | type | unit | default   | range       |
// |--------------------------|------------------------|------|------|-----------|-------------|
// | min_amplitude_e          | --min-amplitude        | num  | e-   | 10        | >= 0        |
// | max_range_m              | --max-range            | num  | m    | R_u       | (0, R_u]    |
// | max_residual_m           | --max-residual         | num  | m    | min D / 4 | > 0         |
// | flying_pixel_threshold_m | --flying-pixels        | num  | m    | off       | > 0         |
// | confidence_tolerance_m   | --confidence-tolerance | num  | m    | 0.01      | > 0         |
//
// Output channels (float32 unless noted; NaN where not measured):
//
// | channel          | unit | meaning                                                      |
// |------------------|------|--------------------------------------------------------------|
// | range            | m    | unwrapped range from the camera centre; NaN if invalid       |
// | range_sigma      | m    | its standard deviation under the noise model; NaN if invalid |
// | confidence       | 1    | erf(tau / (sqrt 2 range_sigma)); 0 if invalid                |
// | amplitude        | e-   | mean over frequencies of A_i                                 |
// | intensity        | e-   | mean over frequencies of the offset B_i (ambient + signal/2) |
// | valid            | 0/1  | uint32: 1 where range is a measurement                       |
// | invalid_reason   |      | uint32: bits of InvalidReason (0 if valid)                   |
// | unwrap_residual  | m    | weighted RMS of y_i - h for the chosen wraps (0 for one f)   |
// | f<i>.phase       | rad  | phi_i in [0, 2 pi)                                           |
// | f<i>.range_wrapped | m  | c phi_i / (4 pi f_i) in [0, c / (2 f_i)): half path mod R_i  |
// | f<i>.amplitude   | e-   | A_i                                                          |
//
// Per-frequency channels are written for every pixel, invalid ones included (a saturated
// pixel's phase is what the taps say, not a measurement).

#include "estimators/tof/cw_tof_estimator.h"

#include "estimators/tof/flying_pixels.h"
#include "estimators/tof/offset_range.h"
#include "sim/error.h"
#include "sim/math.h"
#include "sim/parallel.h"

#include <fmt/format.h>
#include <tbb/blocked_range.h>

#include <array>
#include <cmath>
#include <limits>
#include <span>
#include <string>

namespace depthsim::estimators::tof {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// The frame reader's limit on N (tof_frame.cpp).
constexpr std::size_t kMaxTapsPerFrequency = 64;

UnwrapOptions unwrap_options(const TofEstimatorOptions& o) {
    return {o.max_range_m, o.max_residual_m};
}

const TofEstimatorOptions& checked(const TofEstimatorOptions& o) {
    if (!(o.min_amplitude_e >= 0.0) || !std::isfinite(o.min_amplitude_e)) {
        throw sim::UsageError(
            fmt::format("--min-amplitude {:g}: must be >= 0 (electrons)", o.min_amplitude_e));
    }
    if (!(o.confidence_tolerance_m > 0.0) || !std::isfinite(o.confidence_tolerance_m)) {
        throw sim::UsageError(fmt::format("--confidence-tolerance {:g}: must be > 0 (metres)",
                                          o.confidence_tolerance_m));
    }
    if (o.flying_pixel_threshold_m &&
        (!(*o.flying_pixel_threshold_m > 0.0) || !std::isfinite(*o.flying_pixel_threshold_m))) {
        throw sim::UsageError(
            fmt::format("--flying-pixels {:g}: must be > 0 (metres)", *o.flying_pixel_threshold_m));
    }
    return o;
}

std::string reason_name(std::uint32_t bit) {
    switch (bit) {
        case kLowAmplitude:
            return "low_amplitude";
        case kSaturated:
            return "saturated";
        case kUnwrapResidual:
            return "unwrap_residual";
        case kOutOfRange:
            return "out_of_range";
        case kFlyingPixel:
            return "flying_pixel";
        case kNoRay:
            return "no_ray";
        default:
            return "unknown";
    }
}

constexpr std::array<std::uint32_t, 6> kReasons = {kLowAmplitude, kSaturated,   kUnwrapResidual,
                                                   kOutOfRange,   kFlyingPixel, kNoRay};

nlohmann::json optional_json(const std::optional<double>& x) {
    return x ? nlohmann::json(*x) : nlohmann::json();
}

// Adds a float channel holding value(result) of every pixel.
template <typename Result, typename Value>
void add_result_channel(sim::Frame& out, const std::vector<Result>& results,
                        const std::string& name, const char* unit, const char* description,
                        const Value& value) {
    std::span<float> c = out.add_float(name, unit, description);
    for (std::size_t p = 0; p < results.size(); ++p) c[p] = static_cast<float>(value(results[p]));
}

// The sidecar's "statistics": pixel counts, valid and per reason (a pixel may have
// several).
nlohmann::json statistics_json(std::span<const std::uint32_t> valid,
                               std::span<const std::uint32_t> reason) {
    nlohmann::json counts = nlohmann::json::object();
    std::size_t valid_count = 0;
    for (std::size_t p = 0; p < valid.size(); ++p) valid_count += valid[p];
    for (std::uint32_t bit : kReasons) {
        std::size_t count = 0;
        for (std::size_t p = 0; p < reason.size(); ++p) count += (reason[p] & bit) != 0 ? 1 : 0;
        counts[reason_name(bit)] = count;
    }
    return {{"pixels", valid.size()},
            {"valid_pixels", valid_count},
            {"invalid_pixels_by_reason", counts}};
}

}  // namespace

struct CwTofEstimator::PixelResult {
    double range_m = kNaN;
    double sigma_m = kNaN;
    double confidence = 0.0;
    double residual_m = kNaN;
    std::uint32_t reason = 0;
    std::array<Phasor, kMaxFrequencies> phasors{};
    std::array<double, kMaxFrequencies> wrapped_m{};
};

CwTofEstimator::CwTofEstimator(const TofCalibration& calibration,
                               const TofEstimatorOptions& options)
    : m_calibration(calibration),
      m_options(checked(options)),
      m_demodulator(calibration.tap_phase_rad),
      m_unwrapper(calibration.modulation_hz, calibration.speed_of_light_m_s,
                  unwrap_options(options)) {
    DS_CHECK(calibration.tap_count() <= kMaxTapsPerFrequency, "{} taps", calibration.tap_count());
}

CwTofEstimator::PixelResult CwTofEstimator::estimate_pixel(const TofFrame& frame,
                                                           std::size_t pixel) const {
    const TofCalibration& cal = m_calibration;
    const std::size_t f_count = cal.frequency_count();
    const std::size_t n = cal.tap_count();
    // Read noise and DN quantisation (uniform over one DN = 1/K e-), e-^2.
    const double extra_variance =
        cal.read_noise_e * cal.read_noise_e + 1.0 / (12.0 * cal.gain_dn_per_e * cal.gain_dn_per_e);
    PixelResult r;
    std::array<double, kMaxTapsPerFrequency> electrons{};
    std::array<double, kMaxFrequencies> sigma{};
    for (std::size_t i = 0; i < f_count; ++i) {
        for (std::size_t k = 0; k < n; ++k) {
            const double dn = frame.tap(i, k)[pixel];
            if (dn >= cal.saturation_dn) r.reason |= kSaturated;
            electrons[k] = (dn - cal.black_level_dn) / cal.gain_dn_per_e;
        }
        const Phasor p = m_demodulator.demodulate(std::span<const double>(electrons.data(), n));
        const double metres_per_rad =
            cal.speed_of_light_m_s / (4.0 * sim::kPi * cal.modulation_hz[i]);
        r.phasors[i] = p;
        r.wrapped_m[i] = p.phase_rad * metres_per_rad;
        sigma[i] = metres_per_rad * m_demodulator.phase_sigma_rad(p, extra_variance);
        if (!(p.amplitude_e > 0.0) || p.amplitude_e < m_options.min_amplitude_e ||
            !std::isfinite(sigma[i])) {
            r.reason |= kLowAmplitude;
        }
    }
    if (r.reason != 0) return r;

    const Unwrapped u = m_unwrapper.unwrap(std::span<const double>(r.wrapped_m.data(), f_count),
                                           std::span<const double>(sigma.data(), f_count));
    r.residual_m = u.residual_m;
    if (u.residual_m > m_unwrapper.max_residual_m()) r.reason |= kUnwrapResidual;
    if (!u.in_range) r.reason |= kOutOfRange;
    double range = u.range_m;
    double range_sigma = u.sigma_m;
    if (frame.camera) {
        const sim::Vec3d& ray = frame.camera->pixel_rays()[pixel];
        if (!ray.allFinite()) {
            r.reason |= kNoRay;
        } else {
            const OffsetRange d = range_from_path(2.0 * u.range_m, ray, cal.emitter_offset_m);
            if (!std::isfinite(d.range_m)) r.reason |= kOutOfRange;
            range = d.range_m;
            range_sigma = u.sigma_m * d.slope;
        }
    }
    if (r.reason != 0) return r;
    r.range_m = range;
    r.sigma_m = range_sigma;
    r.confidence = std::erf(m_options.confidence_tolerance_m / (std::sqrt(2.0) * range_sigma));
    return r;
}

sim::Frame CwTofEstimator::estimate(const TofFrame& frame) const {
    const TofCalibration& cal = m_calibration;
    DS_CHECK(frame.calibration.modulation_hz == cal.modulation_hz &&
                 frame.calibration.tap_phase_rad == cal.tap_phase_rad &&
                 frame.taps.size() == cal.frequency_count() * cal.tap_count(),
             "frame {} does not have the estimator's calibration", frame.exr_name);
    std::vector<PixelResult> results = estimate_pixels(frame);
    if (m_options.flying_pixel_threshold_m) remove_flying_pixels(frame, results);
    sim::Frame out(frame.width, frame.height);
    out.metadata() = describe(frame);
    add_channels(results, out);
    return out;
}

std::vector<CwTofEstimator::PixelResult> CwTofEstimator::estimate_pixels(
    const TofFrame& frame) const {
    const std::size_t pixels = static_cast<std::size_t>(frame.width) * frame.height;
    std::vector<PixelResult> results(pixels);
    sim::parallel_for(tbb::blocked_range<std::size_t>(0, pixels, 256),
                      [&](const tbb::blocked_range<std::size_t>& block) {
                          for (std::size_t p = block.begin(); p < block.end(); ++p) {
                              results[p] = estimate_pixel(frame, p);
                          }
                      });
    return results;
}

void CwTofEstimator::remove_flying_pixels(const TofFrame& frame,
                                          std::vector<PixelResult>& results) const {
    const std::size_t pixels = results.size();
    std::vector<double> range(pixels);
    std::vector<std::uint8_t> valid(pixels);
    for (std::size_t p = 0; p < pixels; ++p) {
        range[p] = results[p].range_m;
        valid[p] = results[p].reason == 0 ? 1 : 0;
    }
    const std::vector<std::uint8_t> flying = find_flying_pixels(
        range, valid, frame.width, frame.height, *m_options.flying_pixel_threshold_m);
    for (std::size_t p = 0; p < pixels; ++p) {
        if (flying[p] == 0) continue;
        results[p].reason |= kFlyingPixel;
        results[p].range_m = results[p].sigma_m = kNaN;
        results[p].confidence = 0.0;
    }
}

void CwTofEstimator::add_channels(const std::vector<PixelResult>& results, sim::Frame& out) const {
    const TofCalibration& cal = m_calibration;
    const std::size_t pixels = results.size();
    const auto fill = [&](const std::string& name, const char* unit, const char* description,
                          auto value) {
        add_result_channel(out, results, name, unit, description, value);
    };
    const double f_count = static_cast<double>(cal.frequency_count());
    fill("range", "m", "unwrapped range from the camera centre (NaN: invalid)",
         [](const PixelResult& r) { return r.range_m; });
    fill("range_sigma", "m", "standard deviation of range under the shot/read-noise model",
         [](const PixelResult& r) { return r.sigma_m; });
    fill("confidence", "", "probability that |range error| <= confidence_tolerance_m",
         [](const PixelResult& r) { return r.confidence; });
    fill("amplitude", "e-", "mean demodulated amplitude over the frequencies",
         [&](const PixelResult& r) {
             double sum = 0.0;
             for (std::size_t i = 0; i < cal.frequency_count(); ++i)
                 sum += r.phasors[i].amplitude_e;
             return sum / f_count;
         });
    fill("intensity", "e-", "mean demodulated offset over the frequencies (ambient + signal / 2)",
         [&](const PixelResult& r) {
             double sum = 0.0;
             for (std::size_t i = 0; i < cal.frequency_count(); ++i) sum += r.phasors[i].offset_e;
             return sum / f_count;
         });
    std::span<std::uint32_t> valid = out.add_uint("valid", "", "1 where range is a measurement");
    std::span<std::uint32_t> reason =
        out.add_uint("invalid_reason", "",
                     "bits: 1 low amplitude, 2 saturated, 4 unwrap residual, 8 out of range, "
                     "16 flying pixel, 32 no ray");
    for (std::size_t p = 0; p < pixels; ++p) {
        valid[p] = results[p].reason == 0 ? 1 : 0;
        reason[p] = results[p].reason;
    }
    fill("unwrap_residual", "m",
         "weighted RMS disagreement of the frequencies with the unwrapped half path",
         [](const PixelResult& r) { return r.residual_m; });
    add_frequency_channels(results, out);
    out.metadata()["statistics"] = statistics_json(valid, reason);
}

void CwTofEstimator::add_frequency_channels(const std::vector<PixelResult>& results,
                                            sim::Frame& out) const {
    const TofCalibration& cal = m_calibration;
    for (std::size_t i = 0; i < cal.frequency_count(); ++i) {
        const std::string f = fmt::format("f{}.", i);
        const std::string mhz = fmt::format("{:.6g} MHz", cal.modulation_hz[i] * 1e-6);
        add_result_channel(out, results, f + "phase", "rad",
                           ("demodulated phase in [0, 2 pi) at " + mhz).c_str(),
                           [i](const PixelResult& r) { return r.phasors[i].phase_rad; });
        add_result_channel(out, results, f + "range_wrapped", "m",
                           ("half optical path modulo c / (2 f) at " + mhz).c_str(),
                           [i](const PixelResult& r) { return r.wrapped_m[i]; });
        add_result_channel(out, results, f + "amplitude", "e-",
                           ("demodulated amplitude at " + mhz).c_str(),
                           [i](const PixelResult& r) { return r.phasors[i].amplitude_e; });
    }
}

nlohmann::json CwTofEstimator::describe(const TofFrame& frame) const {
    const TofCalibration& cal = m_calibration;
    nlohmann::json wraps = nlohmann::json::array();
    for (std::size_t i = 0; i < cal.frequency_count(); ++i) {
        wraps.push_back(m_unwrapper.wrap_interval_m(i));
    }
    nlohmann::json phases = nlohmann::json::array();
    for (double p : cal.tap_phase_rad) phases.push_back(p * 180.0 / sim::kPi);
    nlohmann::json meta;
    meta["estimate_type"] = "tof_cw_range";
    meta["width"] = frame.width;
    meta["height"] = frame.height;
    meta["method"] = {
        {"demodulation", "least-squares first harmonic (DFT bin 1 for evenly spaced taps)"},
        {"unwrapping", "exhaustive search of wrap counts, inverse-variance weighted mean"},
        {"range", cal.emitter_offset_m.isZero()
                      ? "half optical path"
                      : "d + |d u - e| = optical path, along the pixel ray"},
        {"noise_model", "shot noise on every sample + read noise + DN quantisation"},
        {"flying_pixel_filter", m_options.flying_pixel_threshold_m ? "on" : "off"}};
    meta["parameters"] = {
        {"min_amplitude_e", m_options.min_amplitude_e},
        {"max_range_m", m_unwrapper.max_range_m()},
        {"max_residual_m", cal.frequency_count() > 1 ? nlohmann::json(m_unwrapper.max_residual_m())
                                                     : nlohmann::json()},
        {"flying_pixel_threshold_m", optional_json(m_options.flying_pixel_threshold_m)},
        {"confidence_tolerance_m", m_options.confidence_tolerance_m},
        {"unambiguous_range_m", m_unwrapper.unambiguous_range_m()},
        {"wrap_interval_m", wraps},
        {"unwrap_candidates", m_unwrapper.candidate_count()},
        {"saturation_dn", cal.saturation_dn},
        {"read_noise_e", cal.read_noise_e}};
    meta["input"] = {
        {"exr", frame.exr_name},
        {"metadata", frame.metadata_name},
        {"sensor_type", "tof_cw"},
        {"modulation_hz", cal.modulation_hz},
        {"tap_phase_deg", phases},
        {"waveform", cal.waveform},
        {"emitter_offset_m",
         {cal.emitter_offset_m.x(), cal.emitter_offset_m.y(), cal.emitter_offset_m.z()}}};
    if (!cal.exposure_s.empty()) meta["input"]["exposure_s"] = cal.exposure_s;
    if (cal.waveform != "sine") {
        meta["warnings"] = {"waveform " + cal.waveform +
                            ": harmonics alias into the first-harmonic fit (wiggling error, not "
                            "corrected)"};
    }
    // What a user needs to turn ranges into points without the input at hand.
    for (const char* key :
         {"frame", "seed", "time_s", "intrinsics", "distortion", "distortion_model",
          "world_from_camera", "camera_frame", "pixel_convention", "scene", "program"}) {
        if (frame.metadata.contains(key)) meta["input"][key] = frame.metadata[key];
    }
    meta["units"] = {{"length", "m"}, {"charge", "e-"}, {"phase", "rad"}};
    meta["program"] = {{"name", "depthsim"}, {"version", DEPTHSIM_VERSION}};
    return meta;
}

}  // namespace depthsim::estimators::tof
