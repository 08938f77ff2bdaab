// The pulsed ToF estimator (model and channels in pulsed_tof_estimator.h).
//
// | output channel  | type    | unit         | meaning                                        |
// |-----------------|---------|--------------|------------------------------------------------|
// | range           | float32 | m            | distance from the camera centre (NaN: invalid) |
// | range_sigma     | float32 | m            | shot-noise std of range                        |
// | confidence      | float32 | 1            | erf(tolerance / (sqrt 2 range_sigma))          |
// | signal          | float32 | e- / counts  | background-subtracted signal used              |
// | background      | float32 | e- / counts  | gated: background exposure; direct: per bin    |
// | valid           | uint32  |              | 1 = measured                                   |
// | invalid_reason  | uint32  |              | PulsedInvalidReason bits                       |

#include "estimators/tof/pulsed_tof_estimator.h"

#include "estimators/tof/gated_ratio.h"
#include "estimators/tof/offset_range.h"
#include "estimators/tof/pulsed_calibration.h"
#include "sim/error.h"
#include "sim/parallel.h"

#include <fmt/format.h>
#include <tbb/blocked_range.h>

#include <cmath>
#include <limits>

namespace depthsim::estimators::tof {

namespace {

constexpr float kNaNF = std::numeric_limits<float>::quiet_NaN();

void check_options(const PulsedEstimatorOptions& o) {
    if (!(o.min_signal_e >= 0.0) || !(o.min_signal_counts >= 0.0)) {
        throw sim::UsageError("--min-signal: must be >= 0");
    }
    if (o.half_window_bins < 0) throw sim::UsageError("--window: must be >= 0 bins");
    if (!(o.confidence_tolerance_m > 0.0) || !std::isfinite(o.confidence_tolerance_m)) {
        throw sim::UsageError("--confidence-tolerance: must be a finite number > 0 (m)");
    }
}

template <typename T>
std::span<const T> channel(const sim::Frame& raw, const std::string& name,
                           const std::string& file) {
    const sim::Channel* c = raw.find(name);
    constexpr bool want_uint = std::is_same_v<T, std::uint32_t>;
    if (c == nullptr) {
        throw sim::ConfigError(file, "",
                               fmt::format("the frame has no channel {} (the sidecar's "
                                           "/tof block asks for it)",
                                           name));
    }
    if ((c->type() == sim::ChannelType::kUint32) != want_uint) {
        throw sim::ConfigError(file, "",
                               fmt::format("channel {} must be {}", name,
                                           want_uint ? "uint32 (DN)" : "float32 (counts)"));
    }
    return std::get<std::vector<T>>(c->data);
}

struct Output {
    std::span<float> range, sigma, confidence, signal, background;
    std::span<std::uint32_t> valid, reason;
};

Output add_channels(sim::Frame& out, bool gated) {
    Output o;
    o.range = out.add_float("range", "m", "estimated distance from the camera centre", kNaNF);
    o.sigma = out.add_float("range_sigma", "m", "shot-noise standard deviation of range", kNaNF);
    o.confidence = out.add_float("confidence", "", "probability that |error| < tolerance");
    o.signal = out.add_float("signal", gated ? "e-" : "counts", "background-subtracted signal");
    o.background = out.add_float("background", gated ? "e-" : "counts",
                                 gated ? "background exposure" : "background per bin");
    o.valid = out.add_uint("valid", "", "1 where range was measured");
    o.reason = out.add_uint("invalid_reason", "",
                            "bits: 1 low signal, 2 saturated, "
                            "4 out of window, 8 no ray");
    return o;
}

sim::Vec3d pixel_ray(const PulsedCalibration& cal, std::size_t i) {
    return cal.camera ? cal.camera->pixel_rays()[i] : sim::Vec3d::UnitZ();
}

// Stores the result of one pixel: `path_m` the optical path, `sigma_path_m` its std.
void finish_pixel(const PulsedCalibration& cal, const PulsedEstimatorOptions& options,
                  std::size_t i, std::uint32_t reason, double path_m, double sigma_path_m,
                  Output& o) {
    if (reason == 0) {
        const OffsetRange d = range_from_path(path_m, pixel_ray(cal, i), cal.emitter_offset_m);
        const double r = d.range_m;
        if (std::isfinite(r)) {
            // sigma_d = (dd/dh) sigma_h, h = l / 2.
            const double sigma = 0.5 * sigma_path_m * d.slope;
            o.range[i] = static_cast<float>(r);
            o.sigma[i] = static_cast<float>(sigma);
            o.confidence[i] = static_cast<float>(
                sigma > 0.0 ? std::erf(options.confidence_tolerance_m / (std::sqrt(2.0) * sigma))
                            : 1.0);
            o.valid[i] = 1;
            return;
        }
        reason = kPulsedNoRay;
    }
    o.reason[i] = reason;
}

void estimate_gated(const sim::Frame& raw, const PulsedCalibration& cal, const std::string& file,
                    const PulsedEstimatorOptions& options, Output& o) {
    std::vector<std::span<const std::uint32_t>> gates;
    for (std::size_t k = 0; k < cal.gates.size(); ++k) {
        gates.push_back(channel<std::uint32_t>(raw, fmt::format("tof.gate{}", k), file));
    }
    const auto background = channel<std::uint32_t>(raw, "tof.background", file);
    const double k = cal.gain_dn_per_e;
    const double quantisation = 1.0 / (12.0 * k * k);
    const double c = cal.speed_of_light_m_s;
    const auto pixel = [&](std::size_t i) {
        std::vector<double> q(gates.size());
        std::uint32_t reason = 0;
        for (std::size_t g = 0; g < gates.size(); ++g) {
            q[g] = (gates[g][i] - cal.black_level_dn) / k;
            if (gates[g][i] >= cal.saturation_dn) reason |= kPulsedSaturated;
        }
        const double b = (background[i] - cal.black_level_dn) / k;
        if (background[i] >= cal.saturation_dn) reason |= kPulsedSaturated;
        const GatedEstimate e = gated_delay(q, b, cal, quantisation);
        o.signal[i] = static_cast<float>(e.signal_e);
        o.background[i] = static_cast<float>(b);
        if (!(e.signal_e >= options.min_signal_e) || !(e.signal_e > 0.0))
            reason |= kPulsedLowSignal;
        else if (!e.in_window)
            reason |= kPulsedOutOfWindow;
        finish_pixel(cal, options, i, reason, c * e.delay_s, c * e.sigma_s, o);
    };
    sim::parallel_for(tbb::blocked_range<std::size_t>(0, raw.pixel_count(), 256),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t i = r.begin(); i < r.end(); ++i) pixel(i);
                      });
}

// Half the extent of the jittered pulse, in bins, plus one: the centroid window.
int auto_half_window(const PulsedCalibration& cal) {
    const sensors::PulseShape& p = cal.pulse;
    const double jitter = 3.0 * cal.jitter_rms_s;
    const double half = p.kind() == sensors::PulseShape::Kind::kGaussian
                            ? 3.0 * std::hypot(p.sigma_s(), cal.jitter_rms_s)
                            : 0.5 * p.width_s() + 0.5 * p.rise_s() + jitter;
    return static_cast<int>(std::ceil(half / cal.bin_width_s)) + 1;
}

void estimate_direct(const sim::Frame& raw, const PulsedCalibration& cal, const std::string& file,
                     const PulsedEstimatorOptions& options, Output& o) {
    std::vector<std::span<const float>> bins;
    for (int b = 0; b < cal.bins; ++b) {
        bins.push_back(channel<float>(raw, fmt::format("hist.b{:04d}", b), file));
    }
    const double cycles = static_cast<double>(cal.cycles);
    const int window =
        options.half_window_bins > 0 ? options.half_window_bins : auto_half_window(cal);
    const double c = cal.speed_of_light_m_s;
    const auto pixel = [&](std::size_t i) {
        std::vector<double> h(bins.size()), y(bins.size()), variance(bins.size());
        for (std::size_t b = 0; b < bins.size(); ++b) h[b] = bins[b][i];
        double scale = 1.0;  // from y to counts
        if (options.pileup_correction) {
            coates_correction(h, cycles, cal.dead_bins, y, variance);
            scale = cycles;
        } else {
            y = h;
            for (std::size_t b = 0; b < h.size(); ++b)
                variance[b] = std::max(h[b], 1.0);  // Poisson
        }
        const HistogramPeak p = find_peak(y, variance, options.refinement, window);
        o.signal[i] = static_cast<float>(p.signal * scale);
        o.background[i] = static_cast<float>(p.background * scale);
        std::uint32_t reason = 0;
        if (!(p.signal * scale >= options.min_signal_counts) || !(p.signal > 0.0)) {
            reason |= kPulsedLowSignal;
        } else if (p.bin == 0 || p.bin == cal.bins - 1) {
            reason |= kPulsedOutOfWindow;
        }
        const double arrival = cal.histogram_start_s + p.position * cal.bin_width_s;
        const double delay = arrival - cal.pulse.centre_s();
        finish_pixel(cal, options, i, reason, c * delay, c * p.sigma * cal.bin_width_s, o);
    };
    sim::parallel_for(tbb::blocked_range<std::size_t>(0, raw.pixel_count(), 64),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t i = r.begin(); i < r.end(); ++i) pixel(i);
                      });
}

const char* refinement_name(PeakRefinement r) {
    switch (r) {
        case PeakRefinement::kNone:
            return "none";
        case PeakRefinement::kParabolic:
            return "parabolic";
        case PeakRefinement::kCentroid:
            return "centroid";
    }
    return "none";
}

}  // namespace

sim::Frame estimate_pulsed(const sim::Frame& raw, const nlohmann::json& metadata,
                           const std::string& file, const PulsedEstimatorOptions& options) {
    check_options(options);
    const PulsedCalibration cal = read_pulsed_calibration(metadata, file);
    if (metadata.contains("width") && metadata.contains("height") &&
        (metadata["width"] != raw.width() || metadata["height"] != raw.height())) {
        throw sim::ConfigError(file, "",
                               fmt::format("width x height {} x {} must equal the "
                                           "frame's {} x {}",
                                           metadata["width"].dump(), metadata["height"].dump(),
                                           raw.width(), raw.height()));
    }
    if (cal.camera &&
        (cal.camera->width() != raw.width() || cal.camera->height() != raw.height())) {
        throw sim::ConfigError(file, "", "intrinsics do not match the frame size");
    }
    const bool gated = cal.mode == PulsedCalibration::Mode::kGated;
    sim::Frame out(raw.width(), raw.height());
    Output o = add_channels(out, gated);
    if (gated) {
        estimate_gated(raw, cal, file, options, o);
    } else {
        estimate_direct(raw, cal, file, options, o);
    }
    std::size_t valid = 0;
    for (std::uint32_t v : o.valid) valid += v;
    nlohmann::json& meta = out.metadata();
    meta["method"] = gated ? "tof_pulsed_gated_ratio" : "tof_pulsed_direct_peak";
    meta["input"] = file;
    meta["parameters"] = {{"min_signal_e", options.min_signal_e},
                          {"min_signal_counts", options.min_signal_counts},
                          {"pileup_correction", options.pileup_correction},
                          {"refinement", refinement_name(options.refinement)},
                          {"half_window_bins", options.half_window_bins},
                          {"confidence_tolerance_m", options.confidence_tolerance_m}};
    meta["tof"] = metadata.at("tof");
    for (const char* key : {"width", "height", "intrinsics", "distortion", "world_from_camera"}) {
        if (metadata.contains(key)) meta[key] = metadata[key];
    }
    meta["statistics"] = {{"valid_pixels", valid}, {"pixels", raw.pixel_count()}};
    return out;
}

}  // namespace depthsim::estimators::tof
