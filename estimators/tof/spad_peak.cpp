#include "estimators/tof/spad_peak.h"

#include "sim/error.h"

#include <algorithm>
#include <cmath>

namespace depthsim::estimators::tof {

void coates_correction(std::span<const double> h, double cycles, int dead_bins,
                       std::span<double> out, std::span<double> variance) {
    DS_CHECK(out.size() == h.size() && dead_bins >= 0, "{} {} {}", out.size(), h.size(), dead_bins);
    const std::size_t d = static_cast<std::size_t>(dead_bins);
    double dead = 0.0;
    for (std::size_t b = 0; b < h.size(); ++b) {
        if (d > 0 && b > d) dead -= h[b - d - 1];
        const double armed = cycles - dead;
        // Variance of a bin without information: as if one cycle had been armed.
        double var = 1.0;
        if (armed <= 0.5) {
            out[b] = 0.0;  // no cycle was armed: nothing is known about this bin
        } else if (h[b] >= armed) {
            out[b] = -std::log(0.5 / armed);
            var = 2.0;  // q / (n (1 - q)) at h = n - 1/2
        } else {
            const double hb = std::max(h[b], 0.0);
            out[b] = -std::log1p(-hb / armed);
            var = std::max(hb, 1.0) / (armed * (armed - hb));
        }
        if (!variance.empty()) variance[b] = var;
        if (d > 0) dead += h[b];
    }
}

namespace {

double median(std::span<const double> y) {
    std::vector<double> v(y.begin(), y.end());
    const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    if (v.size() % 2 == 1) return *mid;
    return 0.5 * (*mid + *std::max_element(v.begin(), mid));
}

}  // namespace

HistogramPeak find_peak(std::span<const double> y, std::span<const double> variance,
                        PeakRefinement refinement, int half_window) {
    DS_CHECK(!y.empty() && variance.size() == y.size(), "{} bins, {} variances", y.size(),
             variance.size());
    HistogramPeak p;
    p.background = median(y);
    const int n = static_cast<int>(y.size());
    const auto net = [&](int b) { return b < 0 || b >= n ? 0.0 : y[b] - p.background; };
    p.bin = 0;
    for (int b = 1; b < n; ++b) {
        if (net(b) > net(p.bin)) p.bin = b;
    }
    const int lo = std::max(0, p.bin - half_window), hi = std::min(n - 1, p.bin + half_window);
    double sum = 0.0, moment = 0.0;
    for (int b = lo; b <= hi; ++b) sum += net(b), moment += (b + 0.5) * net(b);
    p.signal = sum;
    p.position = p.bin + 0.5;
    if (refinement == PeakRefinement::kParabolic && p.bin > 0 && p.bin < n - 1) {
        const double a = net(p.bin - 1), c = net(p.bin), e = net(p.bin + 1);
        const double curvature = a - 2.0 * c + e;
        if (curvature < 0.0) p.position += std::clamp(0.5 * (a - e) / curvature, -0.5, 0.5);
    } else if (refinement == PeakRefinement::kCentroid && sum > 0.0) {
        p.position = moment / sum;
    }
    // The centroid's var = sum (b + 1/2 - position)^2 var y_b / S^2 (the parabola is
    // given the same).
    double var = 0.0;
    for (int b = lo; b <= hi; ++b) {
        const double x = b + 0.5 - p.position;
        var += x * x * variance[b];
    }
    p.sigma = sum > 0.0 ? std::sqrt(var) / sum : std::nan("");
    if (refinement == PeakRefinement::kNone) p.sigma = std::hypot(p.sigma, std::sqrt(1.0 / 12.0));
    return p;
}

}  // namespace depthsim::estimators::tof
