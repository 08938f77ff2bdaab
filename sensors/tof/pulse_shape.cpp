#include "sensors/tof/pulse_shape.h"

#include "sim/error.h"
#include "sim/math.h"

#include <algorithm>
#include <cmath>

namespace depthsim::sensors {

namespace {

// exp(-x^2 / 2) < 1e-8 beyond |x| = 6.07 sigma.
constexpr double kGaussianReach = 6.1;

}  // namespace

PulseShape PulseShape::rectangular(double width_s) {
    DS_CHECK(width_s > 0.0, "width {}", width_s);
    return PulseShape(Kind::kRectangular, width_s, 0.0);
}

PulseShape PulseShape::gaussian(double fwhm_s) {
    DS_CHECK(fwhm_s > 0.0, "width {}", fwhm_s);
    return PulseShape(Kind::kGaussian, fwhm_s, 0.0);
}

PulseShape PulseShape::trapezoid(double width_s, double rise_s) {
    DS_CHECK(width_s > 0.0 && rise_s > 0.0 && rise_s <= width_s, "width {} rise {}", width_s,
             rise_s);
    return PulseShape(Kind::kTrapezoid, width_s, rise_s);
}

double PulseShape::sigma_s() const {
    return m_kind == Kind::kGaussian ? m_width / kFwhmPerSigma : 0.0;
}

double PulseShape::operator()(double t) const {
    switch (m_kind) {
        case Kind::kRectangular:
            return t >= 0.0 && t < m_width ? 1.0 : 0.0;
        case Kind::kGaussian: {
            const double x = (t - centre_s()) / sigma_s();
            return std::exp(-0.5 * x * x);
        }
        case Kind::kTrapezoid: {
            // Edges centred on 0 and w: 0 at -r/2, 1 at r/2; 1 at w - r/2, 0 at w + r/2.
            const double h = 0.5 * m_rise;
            if (t <= -h || t >= m_width + h) return 0.0;
            if (t < h) return (t + h) / m_rise;
            if (t > m_width - h) return (m_width + h - t) / m_rise;
            return 1.0;
        }
    }
    return 0.0;
}

double PulseShape::cumulative(double x) const {
    switch (m_kind) {
        case Kind::kRectangular:
            return std::clamp(x, 0.0, m_width);
        case Kind::kGaussian: {
            const double sigma = sigma_s();
            const double z = (x - centre_s()) / sigma;
            return sigma * std::sqrt(2.0 * sim::kPi) * 0.5 * std::erfc(-z / std::sqrt(2.0));
        }
        case Kind::kTrapezoid: {
            const double r = m_rise, h = 0.5 * r;
            const double t0 = -h, t1 = h, t2 = m_width - h, t3 = m_width + h;
            if (x <= t0) return 0.0;
            if (x < t1) return (x - t0) * (x - t0) / (2.0 * r);
            if (x < t2) return h + (x - t1);
            if (x < t3) return m_width - (t3 - x) * (t3 - x) / (2.0 * r);
            return m_width;
        }
    }
    return 0.0;
}

double PulseShape::energy_s() const {
    return m_kind == Kind::kGaussian ? sigma_s() * std::sqrt(2.0 * sim::kPi) : m_width;
}

double PulseShape::support_begin_s() const {
    switch (m_kind) {
        case Kind::kRectangular:
            return 0.0;
        case Kind::kGaussian:
            return centre_s() - kGaussianReach * sigma_s();
        case Kind::kTrapezoid:
            return -0.5 * m_rise;
    }
    return 0.0;
}

double PulseShape::support_end_s() const { return m_width - support_begin_s(); }

std::string PulseShape::name() const {
    switch (m_kind) {
        case Kind::kRectangular:
            return "rectangular";
        case Kind::kGaussian:
            return "gaussian";
        case Kind::kTrapezoid:
            return "trapezoid";
    }
    return "rectangular";
}

nlohmann::json PulseShape::to_json() const {
    nlohmann::json j = {{"pulse_shape", name()},
                        {"pulse_width_s", m_width},
                        {"pulse_energy_s", energy_s()},
                        {"pulse_centre_s", centre_s()}};
    if (m_kind == Kind::kTrapezoid) j["pulse_rise_s"] = m_rise;
    return j;
}

}  // namespace depthsim::sensors
