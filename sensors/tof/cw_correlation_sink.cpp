#include "sensors/tof/cw_correlation_sink.h"

#include "sim/error.h"
#include "sim/math.h"

#include <Eigen/Dense>

#include <cmath>

namespace depthsim::sensors {

CwCorrelationSink::CwCorrelationSink(std::size_t pixels, std::vector<CorrelationTarget> targets,
                                     const Correlation& correlation,
                                     std::vector<float> pixel_phase_offset_rad, int bins,
                                     double bin_width_m, bool track_direct)
    : m_targets(std::move(targets)),
      m_correlation(correlation),
      m_phase_offset(std::move(pixel_phase_offset_rad)),
      m_track_direct(track_direct),
      m_all(pixels * m_targets.size(), 0.0),
      m_direct(track_direct ? pixels * m_targets.size() : 0, 0.0),
      m_signal(pixels, 0.0),
      m_signal_direct(track_direct ? pixels : 0, 0.0),
      m_ambient(pixels, 0.0),
      m_bin_count(bins),
      m_bin_width_m(bin_width_m),
      m_bins(bins > 0 ? pixels * static_cast<std::size_t>(bins) : 0, 0.0f) {
    DS_CHECK(m_phase_offset.empty() || m_phase_offset.size() == pixels, "{} offsets",
             m_phase_offset.size());
    for (const CorrelationTarget& t : m_targets) {
        m_cos_theta.push_back(std::cos(t.phase_rad));
        m_sin_theta.push_back(std::sin(t.phase_rad));
    }
}

void CwCorrelationSink::add_return(std::size_t pixel, double rate, double length_m, int bounces) {
    if (!std::isfinite(length_m)) {  // a directional source has no delay: unmodulated
        add_ambient(pixel, rate);
        return;
    }
    const std::size_t n = m_targets.size();
    const double offset = m_phase_offset.empty() ? 0.0 : m_phase_offset[pixel];
    const bool direct = m_track_direct && bounces == 1;
    const bool sine = m_correlation.kind() == Correlation::Kind::kSine;
    double frequency = -1.0, cos_phase = 0.0, sin_phase = 0.0, phase = 0.0;
    for (std::size_t t = 0; t < n; ++t) {
        const CorrelationTarget& target = m_targets[t];
        if (target.frequency_hz != frequency) {  // targets come grouped by frequency
            frequency = target.frequency_hz;
            phase = 2.0 * sim::kPi * frequency * length_m / kSpeedOfLight + offset;
            if (sine) {
                cos_phase = std::cos(phase);
                sin_phase = std::sin(phase);
            }
        }
        // cos(phi - theta) = cos phi cos theta + sin phi sin theta: one sine and cosine
        // per frequency, not per tap.
        const double c = rate * (sine ? cos_phase * m_cos_theta[t] + sin_phase * m_sin_theta[t]
                                      : m_correlation(phase - target.phase_rad));
        m_all[pixel * n + t] += c;
        if (direct) m_direct[pixel * n + t] += c;
    }
    m_signal[pixel] += rate;
    if (direct) m_signal_direct[pixel] += rate;
    if (m_bin_count > 0) {
        const double b = std::floor(length_m / m_bin_width_m);
        if (b >= 0.0 && b < m_bin_count) {
            m_bins[pixel * static_cast<std::size_t>(m_bin_count) + static_cast<std::size_t>(b)] +=
                static_cast<float>(rate);
        }
    }
}

void CwCorrelationSink::add_ambient(std::size_t pixel, double rate) { m_ambient[pixel] += rate; }

double CwCorrelationSink::correlated(std::size_t pixel, std::size_t target) const {
    return m_all[pixel * m_targets.size() + target];
}

double CwCorrelationSink::correlated_direct(std::size_t pixel, std::size_t target) const {
    return m_track_direct ? m_direct[pixel * m_targets.size() + target] : 0.0;
}

double demodulate_phase(const double* q, const double* theta, std::size_t n, double* amplitude) {
    DS_CHECK(n >= 3, "{} samples", n);
    // Least squares for q_t = B + a cos(theta_t) + b sin(theta_t): phi = atan2(b, a),
    // A = |(a, b)| (q = B + A cos(phi - theta)).
    Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    for (std::size_t t = 0; t < n; ++t) {
        const Eigen::Vector3d row(1.0, std::cos(theta[t]), std::sin(theta[t]));
        m += row * row.transpose();
        v += row * q[t];
    }
    const Eigen::Vector3d x = m.ldlt().solve(v);
    if (amplitude != nullptr) *amplitude = std::hypot(x[1], x[2]);
    const double phi = std::atan2(x[2], x[1]);
    return phi < 0.0 ? phi + 2.0 * sim::kPi : phi;
}

}  // namespace depthsim::sensors
