#pragma once
// The temporal shape of a pulsed-ToF laser pulse, s(t), with peak 1 and its centre
// at t = w / 2 for a full width at half maximum w, so every shape lines up with the
// rectangular pulse on [0, w). t = 0 is the laser trigger; a return over optical
// path l arrives as s(t - l / c).
//
//   rectangular  s = 1 on [0, w)                                  energy integral w
//   gaussian     s = exp(-(t - w/2)^2 / (2 sigma^2)),
//                sigma = w / (2 sqrt(2 ln 2))                      sigma sqrt(2 pi) = 1.0645 w
//   trapezoid    linear edges, each rising (falling) 0 -> 1 over r, centred on
//                t = 0 and t = w, flat in between; 0 < r <= w   w
//
// A pulse of peak optical power P carries the energy P * energy_s(). Overlaps with a
// window (a gate or a histogram bin) are exact, from the closed-form cumulative.

#include <nlohmann/json.hpp>

#include <string>

namespace depthsim::sensors {

/// Full width at half maximum of a Gaussian per standard deviation, 2 sqrt(2 ln 2).
inline constexpr double kFwhmPerSigma = 2.3548200450309493;

class PulseShape {
  public:
    enum class Kind { kRectangular, kGaussian, kTrapezoid };

    static PulseShape rectangular(double width_s);
    static PulseShape gaussian(double fwhm_s);
    /// `rise_s` in (0, width_s]: the duration of each linear edge.
    static PulseShape trapezoid(double width_s, double rise_s);

    /// s(t), peak 1.
    double operator()(double t_s) const;
    /// F(x) = integral of s over (-inf, x], seconds.
    double cumulative(double x_s) const;
    /// F(inf): pulse energy per watt of peak power (J/W = s).
    double energy_s() const;
    /// Integral of s(t - delay) over the window [start, end), seconds.
    double overlap(double delay_s, double start_s, double end_s) const {
        return cumulative(end_s - delay_s) - cumulative(start_s - delay_s);
    }
    /// An interval holding every non-negligible part of s (beyond it s < 1e-8).
    double support_begin_s() const;
    double support_end_s() const;

    Kind kind() const { return m_kind; }
    double width_s() const { return m_width; }
    double rise_s() const { return m_rise; }
    double sigma_s() const;  ///< Gaussian sigma (0 for the other shapes)
    /// The centre of the pulse, w / 2 (its centroid: every shape is symmetric).
    double centre_s() const { return 0.5 * m_width; }
    std::string name() const;
    /// {"pulse_shape", "pulse_width_s", ["pulse_rise_s"], "pulse_energy_s"}.
    nlohmann::json to_json() const;

  private:
    PulseShape(Kind kind, double width_s, double rise_s)
        : m_kind(kind), m_width(width_s), m_rise(rise_s) {}

    Kind m_kind;
    double m_width;
    double m_rise;
};

}  // namespace depthsim::sensors
