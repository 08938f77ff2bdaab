#include "sensors/tof/cw_correlation_sink.h"

#include "sim/error.h"
#include "sim/math.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

namespace depthsim::sensors {

namespace {

// sin and cos of 2 pi x, x in turns (|x| well below 2^50): x less its nearest quarter turn q / 4
// (exact), times 2 pi, into fdlibm's polynomial kernels on [-pi/4, pi/4] (about 1 ulp), then
// rotated by q quarter turns. Several times cheaper than libm's sincos of the whole phase, and
// the same on every machine.
void sincos_turns(double x, double& s, double& c) {
    const double q = std::floor(4.0 * x + 0.5);
    const double r = (x - 0.25 * q) * (2.0 * sim::kPi);
    const double z = r * r;
    const double sr =
        r +
        r * z *
            (-1.66666666666666324348e-01 +
             z * (8.33333333332248946124e-03 +
                  z * (-1.98412698298579493134e-04 +
                       z * (2.75573137070700676789e-06 +
                            z * (-2.50507602534068634195e-08 + z * 1.58969099521155010221e-10)))));
    const double cr =
        1.0 - 0.5 * z +
        z * z *
            (4.16666666666666019037e-02 +
             z * (-1.38888888888741095749e-03 +
                  z * (2.48015872894767294178e-05 +
                       z * (-2.75573143513906633035e-07 +
                            z * (2.08757232129817482790e-09 + z * -1.13596475577881948265e-11)))));
    // sin(r + q pi/2) = sin r, cos r, -sin r, -cos r and cos(r + q pi/2) = cos r, -sin r,
    // -cos r, sin r for q = 0, 1, 2, 3 (mod 4).
    switch (static_cast<int>(q - 4.0 * std::floor(0.25 * q))) {
        case 0:
            s = sr;
            c = cr;
            return;
        case 1:
            s = cr;
            c = -sr;
            return;
        case 2:
            s = -sr;
            c = -cr;
            return;
        default:
            s = -cr;
            c = sr;
            return;
    }
}

}  // namespace

CwCorrelationSink::CwCorrelationSink(std::size_t pixels, std::vector<CorrelationTarget> targets,
                                     const Correlation& correlation,
                                     std::vector<float> pixel_phase_offset_rad, int bins,
                                     double bin_width_m, bool track_direct)
    : m_targets(std::move(targets)),
      m_correlation(correlation),
      m_phase_offset(std::move(pixel_phase_offset_rad)),
      m_track_direct(track_direct),
      m_phasors(correlation.kind() == Correlation::Kind::kSine),
      m_bin_count(bins),
      m_bin_width_m(bin_width_m) {
    DS_CHECK(m_phase_offset.empty() || m_phase_offset.size() == pixels, "{} offsets",
             m_phase_offset.size());
    for (const CorrelationTarget& t : m_targets) {
        // Targets come grouped by frequency: a new group where the frequency changes.
        if (m_group_frequency_hz.empty() || m_group_frequency_hz.back() != t.frequency_hz) {
            m_group_frequency_hz.push_back(t.frequency_hz);
        }
        m_group.push_back(m_group_frequency_hz.size() - 1);
        m_cos_theta.push_back(std::cos(t.phase_rad));
        m_sin_theta.push_back(std::sin(t.phase_rad));
    }
    m_stride = m_phasors ? 2 * m_group_frequency_hz.size() : m_targets.size();
    m_all.assign(pixels * m_stride, 0.0);
    m_direct.assign(track_direct ? pixels * m_stride : 0, 0.0);
    m_signal.assign(pixels, 0.0);
    m_signal_direct.assign(track_direct ? pixels : 0, 0.0);
    m_ambient.assign(pixels, 0.0);
    m_bins.assign(bins > 0 ? pixels * static_cast<std::size_t>(bins) : 0, 0.0f);
}

void CwCorrelationSink::begin_pixel(std::size_t pixel) {
    std::fill_n(m_all.data() + pixel * m_stride, m_stride, 0.0);
    m_signal[pixel] = 0.0;
    m_ambient[pixel] = 0.0;
    if (m_track_direct) {
        std::fill_n(m_direct.data() + pixel * m_stride, m_stride, 0.0);
        m_signal_direct[pixel] = 0.0;
    }
    if (m_bin_count > 0) {
        std::fill_n(m_bins.data() + pixel * static_cast<std::size_t>(m_bin_count), m_bin_count,
                    0.0f);
    }
}

void CwCorrelationSink::add_return(std::size_t pixel, double rate, double length_m, int bounces) {
    if (!std::isfinite(length_m)) {  // a directional source has no delay: unmodulated
        add_ambient(pixel, rate);
        return;
    }
    const double offset = m_phase_offset.empty() ? 0.0 : m_phase_offset[pixel];
    const bool direct = m_track_direct && bounces == 1;
    double* all = m_all.data() + pixel * m_stride;
    double* direct_sums = direct ? m_direct.data() + pixel * m_stride : nullptr;
    const auto add = [&](std::size_t k, double c) {
        all[k] += c;
        if (direct) direct_sums[k] += c;
    };
    if (m_phasors) {
        // One sine and cosine per frequency, not per tap; the phase 2 pi f l / c + offset in
        // turns.
        const double offset_turns = offset / (2.0 * sim::kPi);
        for (std::size_t g = 0; g < m_group_frequency_hz.size(); ++g) {
            double sin_phase, cos_phase;
            sincos_turns(m_group_frequency_hz[g] * length_m / kSpeedOfLight + offset_turns,
                         sin_phase, cos_phase);
            add(2 * g, rate * cos_phase);
            add(2 * g + 1, rate * sin_phase);
        }
    } else {
        for (std::size_t t = 0; t < m_targets.size(); ++t) {
            const double phase =
                2.0 * sim::kPi * m_targets[t].frequency_hz * length_m / kSpeedOfLight + offset;
            add(t, rate * m_correlation(phase - m_targets[t].phase_rad));
        }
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

double demodulate_phase(const double* q, const double* theta, std::size_t n, double* amplitude) {
    return PhaseFit(std::span(theta, n)).phase(q, amplitude);
}

PhaseFit::PhaseFit(std::span<const double> theta) {
    DS_CHECK(theta.size() >= 3, "{} samples", theta.size());
    // Least squares for q_t = B + a cos(theta_t) + b sin(theta_t): (B, a, b) = M^-1 X^T q with
    // M = X^T X, X's rows (1, cos theta_t, sin theta_t); phi = atan2(b, a), A = |(a, b)|
    // (q = B + A cos(phi - theta)).
    Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
    for (const double t : theta) {
        const Eigen::Vector3d row(1.0, std::cos(t), std::sin(t));
        m += row * row.transpose();
    }
    const auto solver = m.ldlt();
    DS_CHECK(solver.info() == Eigen::Success, "tap phases that determine no fit");
    for (const double t : theta) {
        const Eigen::Vector3d x = solver.solve(Eigen::Vector3d(1.0, std::cos(t), std::sin(t)));
        m_cos_row.push_back(x[1]);
        m_sin_row.push_back(x[2]);
    }
}

std::complex<double> PhaseFit::phasor(const double* q) const {
    double a = 0.0, b = 0.0;
    for (std::size_t t = 0; t < m_cos_row.size(); ++t) {
        a += m_cos_row[t] * q[t];
        b += m_sin_row[t] * q[t];
    }
    return {a, b};
}

double PhaseFit::phase(const double* q, double* amplitude) const {
    const std::complex<double> z = phasor(q);
    const double a = z.real(), b = z.imag();
    if (amplitude != nullptr) *amplitude = std::hypot(a, b);
    const double phi = std::atan2(b, a);
    return phi < 0.0 ? phi + 2.0 * sim::kPi : phi;
}

}  // namespace depthsim::sensors
