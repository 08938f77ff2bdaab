#pragma once
// The correlation waveform of a continuous-wave ToF pixel: what one correlation
// sample (tap) measures as a function of the phase difference x = phi - theta
// between the returning light and the tap's demodulation signal. Normalised to zero
// mean and peak 1 at x = 0, 2 pi periodic, so a tap measures
//
//   q = (signal / 2) (1 + contrast * C(phi - theta)) + ambient / 2
//
// (50% duty demodulation: half the light reaches each tap on average).
//   sine       C(x) = cos x: sinusoidal light (or its first harmonic) — no wiggling.
//   square     square light and square demodulation: a triangle wave, whose odd
//              harmonics (1/9, 1/25, ...) alias into 4-tap demodulation as the
//              "wiggling" error.
//   trapezoid  trapezoidal light (rise and fall each `rise_fraction` of a half
//              period) with square demodulation: a smoothed triangle, by numerical
//              correlation.
//   table      samples of C over one period [0, 2 pi) given by the user (a measured
//              correlation), normalised and linearly interpolated.

#include <string>
#include <vector>

namespace depthsim::sensors {

class Correlation {
  public:
    enum class Kind { kSine, kSquare, kTrapezoid, kTable };

    static Correlation sine();
    static Correlation square();
    /// `rise_fraction` in (0, 1]: 1 is a triangle-shaped light.
    static Correlation trapezoid(double rise_fraction);
    /// At least 8 samples over one period, not all equal.
    static Correlation table(std::vector<double> samples);

    /// C(x), x in radians (any value).
    double operator()(double x) const;

    Kind kind() const { return m_kind; }
    std::string name() const;
    /// The normalised samples of a table or trapezoid (empty for sine and square).
    const std::vector<double>& samples() const { return m_samples; }

  private:
    Correlation(Kind kind, std::vector<double> samples)
        : m_kind(kind), m_samples(std::move(samples)) {}

    Kind m_kind;
    std::vector<double> m_samples;  // one period, uniformly spaced from x = 0
};

}  // namespace depthsim::sensors
