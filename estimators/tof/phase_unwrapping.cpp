// Multi-frequency phase unwrapping (method and failure mode in phase_unwrapping.h).
//
// | option          | CLI            | type | unit | default          | range      |
// |-----------------|----------------|------|------|------------------|------------|
// | max_range_m     | --max-range    | num  | m    | R_u = c/(2 gcd f) | (0, R_u]   |
// | max_residual_m  | --max-residual | num  | m    | min_ij D_ij / 4  | > 0        |
//
// Inputs from the sidecar "tof" block: modulation_hz (1..8 values > 0) and
// speed_of_light_m_s. The search is the brute-force "which wrap counts agree" method of
// multi-frequency AMCW cameras, made exact at O(prod_{i != last} (K_i + 1)) per pixel; the
// gross-error failure mode is analysed for two frequencies in A. P. P. Jongenelen et al.,
// "Analysis of errors in ToF range imaging with dual-frequency modulation", IEEE Trans.
// Instrum. Meas. 60(5), 2011.

#include "estimators/tof/phase_unwrapping.h"

#include "sim/error.h"
#include "sim/math.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace depthsim::estimators::tof {

namespace {

std::uint64_t whole_hz(double f) {
    return std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(f)));
}

// The spread sum_i w_i (y_i - m)^2 of the current choice, its mean and total weight.
struct Spread {
    double cost = 0.0;
    double mean = 0.0;
    double weight = 0.0;
};

}  // namespace

std::uint64_t frequency_gcd_hz(std::span<const double> modulation_hz) {
    std::uint64_t g = 0;
    for (double f : modulation_hz) g = std::gcd(g, whole_hz(f));
    return g;
}

double min_wrong_separation_m(std::span<const double> modulation_hz, double speed_of_light_m_s) {
    double best = sim::kInf;
    for (std::size_t i = 0; i < modulation_hz.size(); ++i) {
        for (std::size_t j = i + 1; j < modulation_hz.size(); ++j) {
            const double fi = static_cast<double>(whole_hz(modulation_hz[i]));
            const double fj = static_cast<double>(whole_hz(modulation_hz[j]));
            const double g = static_cast<double>(std::gcd(whole_hz(fi), whole_hz(fj)));
            best = std::min(best, speed_of_light_m_s * g / (2.0 * fi * fj));
        }
    }
    return best;
}

PhaseUnwrapper::PhaseUnwrapper(std::vector<double> modulation_hz, double speed_of_light_m_s,
                               const UnwrapOptions& options) {
    DS_CHECK(!modulation_hz.empty() && modulation_hz.size() <= kMaxFrequencies, "{} frequencies",
             modulation_hz.size());
    const std::uint64_t g = frequency_gcd_hz(modulation_hz);
    m_unambiguous_m = speed_of_light_m_s / (2.0 * static_cast<double>(g));
    for (double f : modulation_hz) {
        DS_CHECK(f > 0.0, "modulation frequency {}", f);
        m_wrap_m.push_back(speed_of_light_m_s / (2.0 * f));
        m_period_wraps.push_back(static_cast<int>(whole_hz(f) / g));
    }
    if (modulation_hz.size() == 1) m_unambiguous_m = m_wrap_m[0];

    m_max_range_m = options.max_range_m.value_or(m_unambiguous_m);
    if (!(m_max_range_m > 0.0 && m_max_range_m <= m_unambiguous_m * (1.0 + 1e-12))) {
        throw sim::UsageError(fmt::format(
            "--max-range {:g}: must be in (0, {:.6f}] m, the unambiguous range c/(2 gcd(f)) "
            "of the frame's modulation_hz [{}]",
            m_max_range_m, m_unambiguous_m, fmt::join(modulation_hz, ", ")));
    }
    m_periodic = m_max_range_m >= m_unambiguous_m * (1.0 - 1e-12);
    if (m_periodic) m_max_range_m = m_unambiguous_m;

    const double default_residual = min_wrong_separation_m(modulation_hz, speed_of_light_m_s) / 4;
    m_max_residual_m = options.max_residual_m.value_or(default_residual);
    if (!(m_max_residual_m > 0.0)) {
        throw sim::UsageError(
            fmt::format("--max-residual {:g}: must be > 0 (metres)", m_max_residual_m));
    }

    double count = 1.0;
    for (std::size_t i = 0; i < m_wrap_m.size(); ++i) {
        // ceil(M / R_i) wraps cover [0, M); with M = R_u it is exactly f_i / gcd.
        const int wraps = m_periodic
                              ? m_period_wraps[i]
                              : static_cast<int>(std::ceil(m_max_range_m / m_wrap_m[i] - 1e-12));
        m_max_wraps.push_back(std::max(wraps, 1));
        count *= m_max_wraps.back() + 1.0;
        if (m_max_wraps[i] > m_max_wraps[m_last]) m_last = i;
    }
    if (modulation_hz.size() > 1 && count > static_cast<double>(kMaxUnwrapCandidates)) {
        throw sim::UsageError(fmt::format(
            "the frame's modulation_hz [{}] repeat only every {:.6g} m: unwrapping up to "
            "{:.6g} m would test {:.3g} combinations per pixel (at most {}); give a smaller "
            "--max-range",
            fmt::join(modulation_hz, ", "), m_unambiguous_m, m_max_range_m, count,
            kMaxUnwrapCandidates));
    }
    m_candidate_count = modulation_hz.size() == 1 ? 1 : static_cast<std::size_t>(count);
}

Unwrapped PhaseUnwrapper::single(double wrapped_m, double sigma_m) const {
    Unwrapped out;
    out.range_m = wrapped_m;
    out.sigma_m = sigma_m;
    out.in_range = m_periodic || wrapped_m < m_max_range_m;
    return out;
}

Unwrapped PhaseUnwrapper::unwrap(std::span<const double> wrapped_m,
                                 std::span<const double> sigma_m) const {
    const std::size_t f_count = m_wrap_m.size();
    DS_CHECK(wrapped_m.size() == f_count && sigma_m.size() == f_count, "{} / {} values for {}",
             wrapped_m.size(), sigma_m.size(), f_count);
    if (f_count == 1) return single(wrapped_m[0], sigma_m[0]);
    Weights w{};
    for (std::size_t i = 0; i < f_count; ++i) w[i] = 1.0 / (sigma_m[i] * sigma_m[i]);
    return combine(wrapped_m, w, best_wraps(wrapped_m, w));
}

PhaseUnwrapper::Wraps PhaseUnwrapper::best_wraps(std::span<const double> wrapped_m,
                                                 const Weights& w) const {
    const std::size_t f_count = m_wrap_m.size();
    Wraps n{};  // odometer over every frequency but m_last
    Wraps best_n{};
    double best_cost = sim::kInf;
    while (true) {
        Spread s;
        for (std::size_t i = 0; i < f_count; ++i) {
            if (i == m_last) continue;
            const double y = wrapped_m[i] + n[i] * m_wrap_m[i];
            s.weight += w[i];
            s.mean += w[i] * y;
        }
        s.mean /= s.weight;
        for (std::size_t i = 0; i < f_count; ++i) {
            if (i == m_last) continue;
            const double d = wrapped_m[i] + n[i] * m_wrap_m[i] - s.mean;
            s.cost += w[i] * d * d;
        }
        // The best wrap of the last frequency is the one nearest the others' mean.
        const double k = std::round((s.mean - wrapped_m[m_last]) / m_wrap_m[m_last]);
        n[m_last] = static_cast<int>(std::clamp(k, 0.0, double(m_max_wraps[m_last])));
        const double d = wrapped_m[m_last] + n[m_last] * m_wrap_m[m_last] - s.mean;
        s.cost += w[m_last] * s.weight / (w[m_last] + s.weight) * d * d;
        if (s.cost < best_cost) {
            best_cost = s.cost;
            best_n = n;
        }
        if (!advance(n)) return best_n;
    }
}

bool PhaseUnwrapper::advance(Wraps& n) const {
    const std::size_t f_count = m_wrap_m.size();
    for (std::size_t i = 0; i < f_count; ++i) {
        if (i == m_last) continue;
        if (++n[i] <= m_max_wraps[i]) return true;
        n[i] = 0;
    }
    return false;
}

Unwrapped PhaseUnwrapper::combine(std::span<const double> wrapped_m, const Weights& w,
                                  Wraps best_n) const {
    const std::size_t f_count = m_wrap_m.size();
    Unwrapped out;
    double weight = 0.0;
    for (std::size_t i = 0; i < f_count; ++i) {
        out.range_m += w[i] * (wrapped_m[i] + best_n[i] * m_wrap_m[i]);
        weight += w[i];
    }
    out.range_m /= weight;
    out.sigma_m = 1.0 / std::sqrt(weight);
    double spread = 0.0;
    for (std::size_t i = 0; i < f_count; ++i) {
        const double d = wrapped_m[i] + best_n[i] * m_wrap_m[i] - out.range_m;
        spread += w[i] * d * d;
    }
    out.residual_m = std::sqrt(spread / weight);
    if (m_periodic && out.range_m >= m_unambiguous_m) {
        // The cluster lies one common period up: the same answer modulo R_u.
        out.range_m -= m_unambiguous_m;
        for (std::size_t i = 0; i < f_count; ++i) best_n[i] -= m_period_wraps[i];
    }
    out.in_range = m_periodic || out.range_m < m_max_range_m;
    out.wraps = best_n;
    return out;
}

}  // namespace depthsim::estimators::tof
