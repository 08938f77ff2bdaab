#include "sensors/tof/correlation.h"

#include "sim/error.h"
#include "sim/math.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace depthsim::sensors {

using sim::kPi;

namespace {

// x reduced to [0, 2 pi).
double wrap(double x) {
    const double period = 2.0 * kPi;
    const double r = std::fmod(x, period);
    return r < 0.0 ? r + period : r;
}

// Zero mean, peak (largest |value|, at its sign) 1, and rotated so the maximum is at
// index 0 (x = 0: a return in phase with the tap gives the largest sample).
std::vector<double> normalise(std::vector<double> v) {
    const double mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
    for (double& x : v) x -= mean;
    const auto peak = std::max_element(v.begin(), v.end());
    DS_CHECK(*peak > 0.0, "a constant correlation");
    const double scale = *peak;
    std::rotate(v.begin(), peak, v.end());
    for (double& x : v) x /= scale;
    return v;
}

}  // namespace

Correlation Correlation::sine() { return Correlation(Kind::kSine, {}); }

Correlation Correlation::square() { return Correlation(Kind::kSquare, {}); }

Correlation Correlation::trapezoid(double rise_fraction) {
    DS_CHECK(rise_fraction > 0.0 && rise_fraction <= 1.0, "rise fraction {}", rise_fraction);
    // Light: +1 for most of a half period, -1 for the other, with linear edges of
    // rise_fraction * (half period); demodulation: a square wave. C(x) is their
    // circular cross-correlation, sampled at 4096 phases (Riemann sum over 4096).
    constexpr int kN = 4096;
    const double edge = rise_fraction * 0.5;  // fraction of a period per edge
    const auto light = [&](double u) {        // u in [0, 1): one period
        if (u < edge) return -1.0 + 2.0 * u / edge;
        if (u < 0.5) return 1.0;
        if (u < 0.5 + edge) return 1.0 - 2.0 * (u - 0.5) / edge;
        return -1.0;
    };
    std::vector<double> c(kN, 0.0);
    for (int shift = 0; shift < kN; ++shift) {
        double sum = 0.0;
        for (int t = 0; t < kN; ++t) {
            const double demod = ((t + shift) % kN) < kN / 2 ? 1.0 : -1.0;
            sum += light((t + 0.5) / kN) * demod;
        }
        c[shift] = sum / kN;
    }
    return Correlation(Kind::kTrapezoid, normalise(std::move(c)));
}

Correlation Correlation::table(std::vector<double> samples) {
    DS_CHECK(samples.size() >= 8, "{} samples", samples.size());
    return Correlation(Kind::kTable, normalise(std::move(samples)));
}

double Correlation::operator()(double x) const {
    switch (m_kind) {
        case Kind::kSine:
            return std::cos(x);
        case Kind::kSquare: {
            // The correlation of two square waves: a triangle, 1 at 0, -1 at pi.
            const double w = wrap(x);
            return 1.0 - 2.0 * std::min(w, 2.0 * kPi - w) / kPi;
        }
        case Kind::kTrapezoid:
        case Kind::kTable: {
            const double n = static_cast<double>(m_samples.size());
            const double u = wrap(x) / (2.0 * kPi) * n;
            const std::size_t i = static_cast<std::size_t>(u) % m_samples.size();
            const std::size_t j = (i + 1) % m_samples.size();
            const double w = u - std::floor(u);
            return (1.0 - w) * m_samples[i] + w * m_samples[j];
        }
    }
    return 0.0;
}

std::string Correlation::name() const {
    switch (m_kind) {
        case Kind::kSine:
            return "sine";
        case Kind::kSquare:
            return "square";
        case Kind::kTrapezoid:
            return "trapezoid";
        case Kind::kTable:
            return "table";
    }
    return "sine";
}

}  // namespace depthsim::sensors
