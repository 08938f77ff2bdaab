#include "estimators/tof/gated_ratio.h"

#include "sim/error.h"

#include <cmath>
#include <limits>

namespace depthsim::estimators::tof {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kBisections = 80;  // the bracket shrinks below 1e-20 s

// The delays over which pair j can see the pulse at all.
void bracket(const PulsedCalibration& cal, std::size_t j, double& lo, double& hi) {
    lo = cal.gates[j].start_s - cal.pulse.support_end_s();
    hi = cal.gates[j + 1].end_s() - cal.pulse.support_begin_s();
}

}  // namespace

double gate_ratio_model(const PulsedCalibration& cal, std::size_t j, double tau) {
    const GateWindow& a = cal.gates[j];
    const GateWindow& b = cal.gates[j + 1];
    const double oa = cal.pulse.overlap(tau, a.start_s, a.end_s());
    const double ob = cal.pulse.overlap(tau, b.start_s, b.end_s());
    if (oa + ob > 0.0) return ob / (oa + ob);
    // Neither gate sees the pulse: before them, or after them.
    return tau + cal.pulse.centre_s() < 0.5 * (a.start_s + b.end_s()) ? 0.0 : 1.0;
}

GatedEstimate gated_delay(std::span<const double> q, double background,
                          const PulsedCalibration& cal, double quantisation_var) {
    DS_CHECK(q.size() == cal.gates.size() && q.size() >= 2, "{} gates", q.size());
    GatedEstimate out;
    const auto net = [&](std::size_t k) {
        return q[k] - background * cal.gates[k].width_s / cal.background_width_s;
    };
    double best = -std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j + 1 < q.size(); ++j) {
        const double s = net(j) + net(j + 1);
        if (s > best) best = s, out.pair = static_cast<int>(j);
    }
    const auto j = static_cast<std::size_t>(out.pair);
    const double q0 = net(j), q1 = net(j + 1);
    out.signal_e = q0 + q1;
    if (!(out.signal_e > 0.0)) {
        out.delay_s = out.sigma_s = kNaN;
        return out;
    }
    const double ratio = q1 / out.signal_e;
    out.in_window = ratio > 0.0 && ratio < 1.0;
    if (!out.in_window) {
        out.delay_s = out.sigma_s = kNaN;
        return out;
    }
    double lo = 0.0, hi = 0.0;
    bracket(cal, j, lo, hi);
    for (int i = 0; i < kBisections && hi - lo > 0.0; ++i) {
        const double mid = 0.5 * (lo + hi);
        (gate_ratio_model(cal, j, mid) < ratio ? lo : hi) = mid;
    }
    out.delay_s = 0.5 * (lo + hi);
    // Ratio variance: r = q1 / (q0 + q1), dr/dq1 = q0 / S^2, dr/dq0 = -q1 / S^2; the
    // background enters both with weight beta_k = width_k / width_bg.
    const double s2 = out.signal_e * out.signal_e;
    const double b0 = cal.gates[j].width_s / cal.background_width_s;
    const double b1 = cal.gates[j + 1].width_s / cal.background_width_s;
    const double v0 = std::max(q[j], 0.0) + quantisation_var;
    const double v1 = std::max(q[j + 1], 0.0) + quantisation_var;
    const double vb = std::max(background, 0.0) + quantisation_var;
    const double dbg = (q1 * b0 - q0 * b1) / s2;  // dr/dB
    const double var_r = (q0 * q0 * v1 + q1 * q1 * v0) / (s2 * s2) + dbg * dbg * vb;
    // d tau / d r from the model, by a central difference over 1e-4 of the pulse.
    const double h = 1e-4 * cal.pulse.width_s();
    const double slope =
        (gate_ratio_model(cal, j, out.delay_s + h) - gate_ratio_model(cal, j, out.delay_s - h)) /
        (2.0 * h);
    out.sigma_s = slope > 0.0 ? std::sqrt(var_r) / slope : kNaN;
    return out;
}

}  // namespace depthsim::estimators::tof
