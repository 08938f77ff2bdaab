#include "estimators/structured_light/phase_decoder.h"

#include "sim/error.h"
#include "sim/math.h"
#include "sim/parallel.h"

#include <fmt/format.h>
#include <tbb/blocked_range.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

namespace depthsim::estimators::structured_light {

namespace {

void add_axis(const sensors::PatternStack& stack, const sensors::PhaseShiftSequence& s,
              const char* axis, PhaseAxisLayout& layout) {
    for (double period : s.periods_px) {
        const bool known = std::any_of(layout.periods.begin(), layout.periods.end(),
                                       [&](const PhasePeriod& p) { return p.period_px == period; });
        if (known) continue;
        PhasePeriod p{period, {}};
        for (int n = 0; n < s.steps; ++n) {
            p.steps.push_back(*stack.index_of(fmt::format("phase.{}.p{:g}.s{}", axis, period, n)));
        }
        layout.periods.push_back(std::move(p));
    }
}

// sin and cos of every step of every period of an axis.
struct StepTables {
    std::vector<std::vector<double>> sines, cosines;  // [period][step]
    explicit StepTables(const PhaseAxisLayout& layout)
        : sines(layout.periods.size()), cosines(layout.periods.size()) {
        for (std::size_t k = 0; k < layout.periods.size(); ++k) {
            const std::size_t steps = layout.periods[k].steps.size();
            for (std::size_t s = 0; s < steps; ++s) {
                const double delta =
                    2.0 * sim::kPi * static_cast<double>(s) / static_cast<double>(steps);
                sines[k].push_back(std::sin(delta));
                cosines[k].push_back(std::cos(delta));
            }
        }
    }
};

// The fringe of period k at pixel p: its wrapped coordinate (px, in [0, period)), or
// nullopt where its amplitude is below modulation_sigmas times its noise.
std::optional<double> wrapped_coordinate(std::span<const std::span<const float>> planes,
                                         const PhasePeriod& period, const StepTables& tables,
                                         std::size_t k, std::size_t p, const PixelNoise& noise,
                                         const PhaseDecodeOptions& options) {
    const std::size_t steps = period.steps.size();
    double s = 0.0;
    double c = 0.0;
    double mean = 0.0;
    for (std::size_t i = 0; i < steps; ++i) {
        const double value = planes[period.steps[i]][p];
        s += value * tables.sines[k][i];
        c += value * tables.cosines[k][i];
        mean += value;
    }
    mean /= static_cast<double>(steps);
    const double amplitude = 2.0 / static_cast<double>(steps) * std::hypot(s, c);
    const double sigma_b = std::sqrt(noise.variance_dn2(mean) * 2.0 / static_cast<double>(steps));
    if (!(amplitude > options.modulation_sigmas * sigma_b) || amplitude <= 0.0) {
        return std::nullopt;
    }
    double phase = std::atan2(s, c);
    if (phase < 0.0) phase += 2.0 * sim::kPi;
    return period.period_px * phase / (2.0 * sim::kPi);
}

}  // namespace

PhaseLayout phase_layout(const sensors::PatternStack& stack) {
    PhaseLayout layout;
    for (const sensors::PatternSequence& sequence : stack.sequences()) {
        const auto* s = std::get_if<sensors::PhaseShiftSequence>(&sequence);
        if (s == nullptr) continue;
        if (s->axes != sensors::PatternAxes::kRows) add_axis(stack, *s, "col", layout.columns);
        if (s->axes != sensors::PatternAxes::kColumns) add_axis(stack, *s, "row", layout.rows);
    }
    for (PhaseAxisLayout* a : {&layout.columns, &layout.rows}) {
        std::sort(
            a->periods.begin(), a->periods.end(),
            [](const PhasePeriod& l, const PhasePeriod& r) { return l.period_px > r.period_px; });
    }
    return layout;
}

std::vector<float> decode_phase(std::span<const std::span<const float>> planes, int width,
                                int height, const PhaseAxisLayout& layout,
                                std::span<const std::int32_t> gray_index, const PixelNoise& noise,
                                const PhaseDecodeOptions& options, std::span<DecodeReason> reason) {
    const std::size_t n = static_cast<std::size_t>(width) * height;
    DS_CHECK(gray_index.size() == n && reason.size() == n, "sizes");
    std::vector<float> out(n, std::numeric_limits<float>::quiet_NaN());
    const StepTables tables(layout);
    // From the coarsest period to the finest, each unwrapped by the estimate so far.
    const auto decode_pixel = [&](std::size_t p) {
        if (reason[p] != DecodeReason::kValid || gray_index[p] < 0) return;
        double estimate = gray_index[p];
        for (std::size_t k = 0; k < layout.periods.size(); ++k) {
            const PhasePeriod& period = layout.periods[k];
            const std::optional<double> wrapped =
                wrapped_coordinate(planes, period, tables, k, p, noise, options);
            if (!wrapped) {
                reason[p] = DecodeReason::kLowModulation;
                return;
            }
            estimate =
                *wrapped + period.period_px * std::round((estimate - *wrapped) / period.period_px);
        }
        if (!(std::abs(estimate - gray_index[p]) <= options.max_gray_mismatch_px)) {
            reason[p] = DecodeReason::kPhaseMismatch;
            return;
        }
        out[p] = static_cast<float>(estimate);
    };
    sim::parallel_for(tbb::blocked_range<int>(0, height, 4), [&](const tbb::blocked_range<int>& r) {
        for (int y = r.begin(); y != r.end(); ++y) {
            for (int x = 0; x < width; ++x) decode_pixel(static_cast<std::size_t>(y) * width + x);
        }
    });
    return out;
}

}  // namespace depthsim::estimators::structured_light
