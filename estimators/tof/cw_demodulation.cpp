// Least-squares N-tap demodulation (see cw_demodulation.h for the model). Inputs, all
// from the frame's sidecar "tof" block (read in tof_frame.cpp):
//
// | key            | type      | unit | range                           | use                   |
// |----------------|-----------|------|---------------------------------|-----------------------|
// | taps           | int       |      | 3..64                           | N samples per freq.   |
// | tap_phase_deg  | num[taps] | deg  | >= 3 distinct modulo 360        | theta_k of the fit    |
//
// Wiggling of a square-wave (triangle-correlation) sensor, which this demodulator does
// not correct. A triangle of unit peak is
//     tri(x) = 8/pi^2 sum_{m odd} cos(m x) / m^2.
// Bin 1 of an N-point DFT of cos(m (phi - theta_k)), theta_k = 2 pi k / N, is
// (N/2) e^{i m phi} if m = 1 mod N, (N/2) e^{-i m phi} if m = -1 mod N, else 0. For N = 4
// every odd m aliases, and the measured phasor is proportional to
//     e^{i phi} (1 + e^{-4 i phi} / 9 + e^{4 i phi} / 25 + e^{-8 i phi} / 49 + ...),
// so, to first order in the harmonics, the phase error is
//     phi_hat - phi = -(1/9 - 1/25) sin(4 phi) = -(16/225) sin(4 phi)
// and the range error -(16/225) c/(4 pi f) sin(4 phi): period c/(8 f) = (c/(2 f)) / 4
// in range, amplitude 0.0711 c/(4 pi f) (8.5 cm at 20 MHz). Exactly, with t = 2 phi / pi
// in [0, 1) on each quarter period, the four samples are (1-t, t, t-1, -t), so
// phi_hat = atan2(t, 1 - t) + (quarter); its largest error, at t = (1 +- sqrt(4/pi - 1))/2,
// is 0.07108 rad, 0.04% from the first-order 16/225. For other N the aliased harmonics are
// m = N +- 1, 2N +- 1, ...: N = 3 gives -(1/25 - 1/49) sin(6 phi). (Harmonic aliasing of
// sampled correlation: R. Lange, "3D time-of-flight distance measurement with custom
// solid-state image sensors in CMOS/CCD-technology", PhD thesis, Siegen 2000; H. Rapp,
// "Experimental and theoretical investigation of correlating TOF-camera systems",
// Diploma thesis, Heidelberg 2007.)

// Noise. Samples are independent with variance var_k = q_k + s^2 (shot noise on the
// expected charge q_k = B + A cos(phi - theta_k), which includes ambient light and dark
// charge; s^2 = read noise^2 + DN quantisation 1 / (12 K^2)). To first order
// d phi = sum_k g_k dq_k with g_k = (a s_bk - b s_ak) / A^2 (s_a, s_b: the fit's rows),
// which phase_sigma_rad() evaluates for any phases. For evenly spaced phases
// s_ak = (2/N) cos theta_k, s_bk = (2/N) sin theta_k, so g_k = 2 sin(theta_k - phi) / (N A)
// and, with x_k = theta_k - phi,
//     var(phi) = 4 / (N^2 A^2) [ (B + s^2) sum sin^2 x_k + A sum sin^2 x_k cos x_k ].
// sum sin^2 x_k = N / 2 (N >= 3); sin^2 x cos x = (cos x - cos 3x) / 4 sums to 0 unless 3
// is a multiple of N, i.e. N = 3, where it is -(3/4) cos 3 x_0. Hence for N >= 4
//     sigma_phi = sqrt(2 (B + s^2) / N) / A,   sigma_range = c sigma_phi / (4 pi f),
// and N = 3 has the extra factor sqrt(1 - A cos(3 x_0) / (2 (B + s^2))).

#include "estimators/tof/cw_demodulation.h"

#include "sim/error.h"
#include "sim/math.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

namespace depthsim::estimators::tof {

namespace {

constexpr double kTwoPi = 2.0 * sim::kPi;
constexpr double kPhaseTolerance = 1e-9;  // rad; phases closer than this are the same phase

double wrap_two_pi(double x) {
    double y = std::fmod(x, kTwoPi);
    if (y < 0.0) y += kTwoPi;
    // fmod of a tiny negative value plus 2 pi rounds to 2 pi itself.
    return y >= kTwoPi ? 0.0 : y;
}

// The phases modulo 2 pi, sorted.
std::vector<double> sorted_phases(std::span<const double> phases) {
    std::vector<double> out;
    for (double p : phases) out.push_back(wrap_two_pi(p));
    std::sort(out.begin(), out.end());
    return out;
}

bool is_evenly_spaced(std::span<const double> phases) {
    const std::vector<double> sorted = sorted_phases(phases);
    const double step = kTwoPi / static_cast<double>(sorted.size());
    for (std::size_t k = 0; k < sorted.size(); ++k) {
        const double next = k + 1 < sorted.size() ? sorted[k + 1] : sorted[0] + kTwoPi;
        if (std::abs(next - sorted[k] - step) > kPhaseTolerance) return false;
    }
    return true;
}

}  // namespace

std::size_t distinct_phase_count(std::span<const double> tap_phase_rad) {
    const std::vector<double> sorted = sorted_phases(tap_phase_rad);
    std::size_t count = 0;
    for (std::size_t k = 0; k < sorted.size(); ++k) {
        if (k == 0 || sorted[k] - sorted[k - 1] > kPhaseTolerance) ++count;
    }
    // 0 and 2 pi - epsilon are one phase.
    if (count > 1 && sorted.front() + kTwoPi - sorted.back() <= kPhaseTolerance) --count;
    return count;
}

CwDemodulator::CwDemodulator(std::span<const double> tap_phase_rad)
    : m_phases(tap_phase_rad.begin(), tap_phase_rad.end()) {
    DS_CHECK(distinct_phase_count(tap_phase_rad) >= 3, "need >= 3 distinct tap phases, got {} taps",
             tap_phase_rad.size());
    const std::size_t n = m_phases.size();
    Eigen::MatrixXd m(n, 3);
    for (std::size_t k = 0; k < n; ++k) {
        m(k, 0) = 1.0;
        m(k, 1) = std::cos(m_phases[k]);
        m(k, 2) = std::sin(m_phases[k]);
    }
    // Three distinct points on the unit circle are never collinear, so M has rank 3 and
    // the normal matrix is invertible.
    const Eigen::Matrix3d normal_inverse = (m.transpose() * m).inverse();
    const Eigen::MatrixXd solve = normal_inverse * m.transpose();
    for (std::size_t k = 0; k < n; ++k) {
        m_solve_offset.push_back(solve(0, k));
        m_solve_a.push_back(solve(1, k));
        m_solve_b.push_back(solve(2, k));
    }
    m_evenly_spaced = is_evenly_spaced(tap_phase_rad);
}

Phasor CwDemodulator::demodulate(std::span<const double> electrons) const {
    DS_CHECK(electrons.size() == m_phases.size(), "{} samples for {} taps", electrons.size(),
             m_phases.size());
    Phasor p;
    for (std::size_t k = 0; k < electrons.size(); ++k) {
        p.offset_e += m_solve_offset[k] * electrons[k];
        p.a_e += m_solve_a[k] * electrons[k];
        p.b_e += m_solve_b[k] * electrons[k];
    }
    p.amplitude_e = std::hypot(p.a_e, p.b_e);
    // q_k = B + A cos(phi - theta_k) = B + a cos(theta_k) + b sin(theta_k), so
    // (a, b) = A (cos phi, sin phi).
    p.phase_rad = wrap_two_pi(std::atan2(p.b_e, p.a_e));
    return p;
}

double CwDemodulator::phase_sigma_rad(const Phasor& p, double extra_variance_e2) const {
    const double a2 = p.amplitude_e * p.amplitude_e;
    if (!(a2 > 0.0)) return sim::kInf;
    // phi = atan2(b, a), so d phi = (a db - b da) / A^2 with da = sum_k s_ak dq_k and
    // db = sum_k s_bk dq_k (the solve rows): var(phi) = sum_k g_k^2 var(q_k) with
    // g_k = (a s_bk - b s_ak) / A^2, the samples being independent.
    double variance = 0.0;
    for (std::size_t k = 0; k < m_phases.size(); ++k) {
        const double expected =
            p.offset_e + p.a_e * std::cos(m_phases[k]) + p.b_e * std::sin(m_phases[k]);
        const double g = (p.a_e * m_solve_b[k] - p.b_e * m_solve_a[k]) / a2;
        variance += g * g * (std::max(expected, 0.0) + extra_variance_e2);
    }
    return std::sqrt(variance);
}

}  // namespace depthsim::estimators::tof
