#pragma once
// Multi-frequency phase unwrapping by exhaustive search.
//
// Frequency i measures the half optical path h only modulo its wrap interval
// R_i = c / (2 f_i): r_i = h mod R_i. The search picks the integers n_i that make the
// unwrapped values y_i = r_i + n_i R_i agree best, i.e. minimise the weighted spread
// sum_i w_i (y_i - m)^2 about their weighted mean m, with inverse-variance weights
// w_i = 1 / sigma_i^2 (sigma_i from the amplitude and offset of frequency i, which also
// favours high frequencies: sigma_i is proportional to 1 / f_i); m is the result.
//
// Search space: n_i = 0 .. ceil(M / R_i) (one wrap more than needed, so a cluster that
// straddles M is found), where M is the maximum range, by default the unambiguous range
// R_u = c / (2 gcd(f)) after which every frequency repeats (frequencies rounded to whole
// hertz). The search is exact but cheap: for fixed n of all frequencies but the one with
// the most wraps, the best n of that one is the candidate nearest the others' weighted
// mean (the spread grows by w W / (w + W) (y - m)^2 when a point y of weight w joins
// points of total weight W and mean m). With M = R_u the result is taken modulo R_u;
// with a smaller M a result >= M is flagged out of range. With one frequency there is
// nothing to unwrap: the result is r_0.
//
// Residual: sqrt(sum_i w_i (y_i - m)^2 / sum_i w_i), the weighted RMS deviation (the
// spread the search minimises, per unit weight), so a noisy low frequency, which
// naturally strays by several of its own sigma, hardly counts. Two frequencies disagree at
// a wrong choice of n by a nonzero multiple of c (n_i / f_i - n_j / f_j) / 2, at least
// D_ij = c gcd(f_i, f_j) / (2 f_i f_j); such a pair alone has residual
// D_ij sqrt(w_i w_j) / (w_i + w_j), D_ij / 2 for equal weights, and right choices have 0
// without noise; the default limit is min D / 4, halfway for equal weights.
//
// Failure mode: noise of the order of min D / 4 makes a wrong combination fit better. The
// result then jumps by the weighted mean of whole wrap intervals a_i R_i (a_i integers,
// a_i R_i nearly equal), e.g. about 1.7 m for 80 and 100 MHz, a gross error, not a small
// one; only part of these pixels have a residual above the limit (a wrong wrap of a
// frequency much noisier than the others may pass it). Targets beyond M alias
// into [0, M) when M = R_u.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace depthsim::estimators::tof {

/// Most modulation frequencies a frame may have.
inline constexpr std::size_t kMaxFrequencies = 8;
/// Most combinations (product of candidates per frequency) the search may have.
inline constexpr std::size_t kMaxUnwrapCandidates = 1'000'000;

/// User choices of the unwrapping search; absent means the documented default.
struct UnwrapOptions {
    std::optional<double> max_range_m;     ///< M (half path, m); default R_u
    std::optional<double> max_residual_m;  ///< residual limit (m); default min D / 4
};

/// The unwrapped half path of one pixel.
struct Unwrapped {
    double range_m = 0.0;     ///< m: weighted mean of y_i, in [0, R_u) when M = R_u
    double residual_m = 0.0;  ///< weighted RMS of y_i - m, m (0 for one frequency)
    double sigma_m = 0.0;     ///< 1 / sqrt(sum_i w_i): standard deviation of m if n is right
    bool in_range = true;     ///< false if m >= M (possible only when M < R_u)
    std::array<int, kMaxFrequencies> wraps{};  ///< n_i
};

/// The search for one set of frequencies; immutable, unwrap() is thread-safe.
class PhaseUnwrapper {
  public:
    /// Throws sim::UsageError naming the option (--max-range, --max-residual) when
    /// max_range_m is not in (0, R_u] or max_residual_m is not > 0, or when the search
    /// would exceed kMaxUnwrapCandidates (it then asks for a smaller --max-range).
    PhaseUnwrapper(std::vector<double> modulation_hz, double speed_of_light_m_s,
                   const UnwrapOptions& options);

    /// Number of frequencies F.
    std::size_t frequency_count() const { return m_wrap_m.size(); }
    /// R_i = c / (2 f_i), m.
    double wrap_interval_m(std::size_t i) const { return m_wrap_m[i]; }
    /// R_u = c / (2 gcd(f)), m.
    double unambiguous_range_m() const { return m_unambiguous_m; }
    /// The maximum range M searched, m.
    double max_range_m() const { return m_max_range_m; }
    /// The residual limit, m (+inf for one frequency).
    double max_residual_m() const { return m_max_residual_m; }
    /// Number of combinations of n considered per pixel, prod_i (ceil(M / R_i) + 1).
    std::size_t candidate_count() const { return m_candidate_count; }

    /// Unwraps wrapped half paths `wrapped_m` (r_i in [0, R_i)) with standard deviations
    /// `sigma_m` (> 0, finite), one per frequency.
    Unwrapped unwrap(std::span<const double> wrapped_m, std::span<const double> sigma_m) const;

  private:
    using Wraps = std::array<int, kMaxFrequencies>;       // n_i
    using Weights = std::array<double, kMaxFrequencies>;  // w_i = 1 / sigma_i^2

    Unwrapped single(double wrapped_m, double sigma_m) const;
    /// The n of the least spread (the first found among equals).
    Wraps best_wraps(std::span<const double> wrapped_m, const Weights& w) const;
    /// Steps the odometer n over every frequency but m_last; false after the last.
    bool advance(Wraps& n) const;
    /// The weighted mean, its sigma and the residual at wraps `n`, modulo R_u if periodic.
    Unwrapped combine(std::span<const double> wrapped_m, const Weights& w, Wraps n) const;

    std::vector<double> m_wrap_m;
    std::vector<int> m_max_wraps;     // ceil(M / R_i)
    std::vector<int> m_period_wraps;  // R_u / R_i = f_i / gcd
    double m_unambiguous_m = 0.0;
    double m_max_range_m = 0.0;
    double m_max_residual_m = 0.0;
    bool m_periodic = true;  // M == R_u: results are taken modulo R_u
    std::size_t m_candidate_count = 1;
    std::size_t m_last = 0;  // the frequency with the most wraps, solved in closed form
};

/// Greatest common divisor of the frequencies rounded to whole hertz (at least 1 Hz each).
std::uint64_t frequency_gcd_hz(std::span<const double> modulation_hz);

/// min over pairs i < j of c gcd(f_i, f_j) / (2 f_i f_j), m (+inf for one frequency): the
/// smallest disagreement of two frequencies at a wrong unwrapping.
double min_wrong_separation_m(std::span<const double> modulation_hz, double speed_of_light_m_s);

}  // namespace depthsim::estimators::tof
