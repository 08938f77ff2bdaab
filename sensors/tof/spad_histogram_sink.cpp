#include "sensors/tof/spad_histogram_sink.h"

#include "sensors/tof/cw_correlation_sink.h"
#include "sim/math.h"

#include <algorithm>
#include <cmath>

namespace depthsim::sensors {

namespace {

constexpr double kJitterReach = 6.1;  // exp(-x^2 / 2) < 1e-8 beyond 6.07 sigma
constexpr int kTableSteps = 4096;
constexpr int kQuadratureSteps = 1024;  // even, for Simpson's rule

}  // namespace

ArrivalProfile::ArrivalProfile(const PulseShape& pulse, double jitter_rms_s)
    : m_pulse(pulse),
      m_jitter(jitter_rms_s),
      m_begin(pulse.support_begin_s() - kJitterReach * jitter_rms_s),
      m_end(pulse.support_end_s() + kJitterReach * jitter_rms_s),
      m_step((m_end - m_begin) / kTableSteps) {
    if (m_jitter <= 0.0) return;
    if (pulse.kind() == PulseShape::Kind::kGaussian) {
        m_combined = PulseShape::gaussian(kFwhmPerSigma * std::hypot(pulse.sigma_s(), m_jitter));
        return;
    }
    // G(x) = E_u[F(x - u)], u ~ N(0, sigma_j): Simpson's rule over +-6.1 sigma_j with
    // weights normalised to 1, so G(inf) is the pulse energy exactly.
    std::vector<double> u(kQuadratureSteps + 1), w(kQuadratureSteps + 1);
    const double h = 2.0 * kJitterReach * m_jitter / kQuadratureSteps;
    double total = 0.0;
    for (int i = 0; i <= kQuadratureSteps; ++i) {
        u[i] = -kJitterReach * m_jitter + i * h;
        const double simpson = (i == 0 || i == kQuadratureSteps) ? 1.0 : (i % 2 == 1 ? 4.0 : 2.0);
        w[i] = simpson * std::exp(-0.5 * (u[i] / m_jitter) * (u[i] / m_jitter));
        total += w[i];
    }
    m_table.resize(kTableSteps + 1);
    for (int t = 0; t <= kTableSteps; ++t) {
        const double x = m_begin + t * m_step;
        double g = 0.0;
        for (int i = 0; i <= kQuadratureSteps; ++i) g += w[i] * pulse.cumulative(x - u[i]);
        m_table[t] = g / total;
    }
}

double ArrivalProfile::cumulative(double x) const {
    if (m_jitter <= 0.0) return m_pulse.cumulative(x);
    if (m_combined) {
        // A Gaussian pulse blurred by Gaussian jitter: a wider Gaussian with the same
        // centre and energy (the energy scales with sigma; rescale to the pulse's).
        const double shift = m_combined->centre_s() - m_pulse.centre_s();
        return m_combined->cumulative(x + shift) * (m_pulse.energy_s() / m_combined->energy_s());
    }
    if (x <= m_begin) return 0.0;
    if (x >= m_end) return m_table.back();
    const double f = (x - m_begin) / m_step;
    const auto i = std::min(static_cast<std::size_t>(f), m_table.size() - 2);
    const double a = f - static_cast<double>(i);
    return m_table[i] + a * (m_table[i + 1] - m_table[i]);
}

SpadHistogramSink::SpadHistogramSink(std::size_t pixels, int bins, double bin_width_s,
                                     const ArrivalProfile& profile)
    : m_bins(bins),
      m_bin_width(bin_width_s),
      m_profile(profile),
      m_lambda(pixels * static_cast<std::size_t>(bins), 0.0),
      m_signal(pixels, 0.0),
      m_signal_direct(pixels, 0.0),
      m_ambient(pixels, 0.0) {}

void SpadHistogramSink::add_return(std::size_t pixel, double rate, double length_m, int bounces) {
    if (!std::isfinite(length_m)) {
        add_ambient(pixel, rate);
        return;
    }
    m_signal[pixel] += rate;
    if (bounces == 1) m_signal_direct[pixel] += rate;
    bin(pixel, rate, length_m / kSpeedOfLight);
}

void SpadHistogramSink::add_light_return(std::size_t pixel, std::size_t light, double rate,
                                         double length_m, int bounces) {
    if (light == 0) {
        add_return(pixel, rate, length_m, bounces);
        return;
    }
    route_foreign_return(
        m_foreign, light, rate, length_m, kSpeedOfLight,
        [&](double r, double delay) { bin(pixel, r, delay); },
        [&](double r) { m_ambient[pixel] += r; });
}

void SpadHistogramSink::bin(std::size_t pixel, double rate, double delay) {
    // Only the bins the jittered pulse reaches.
    const double first = std::floor((delay + m_profile.begin_s()) / m_bin_width);
    const double last = std::floor((delay + m_profile.end_s()) / m_bin_width);
    const int b0 = static_cast<int>(std::clamp(first, 0.0, static_cast<double>(m_bins)));
    const int b1 = static_cast<int>(std::clamp(last, -1.0, static_cast<double>(m_bins - 1)));
    double* lambda = m_lambda.data() + pixel * static_cast<std::size_t>(m_bins);
    double lower = m_profile.cumulative(b0 * m_bin_width - delay);
    for (int b = b0; b <= b1; ++b) {
        const double upper = m_profile.cumulative((b + 1) * m_bin_width - delay);
        lambda[b] += rate * (upper - lower);
        lower = upper;
    }
}

void SpadHistogramSink::add_ambient(std::size_t pixel, double rate) { m_ambient[pixel] += rate; }

}  // namespace depthsim::sensors
