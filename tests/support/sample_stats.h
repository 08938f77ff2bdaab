#pragma once
// Sample statistics for the tests that check noise against a model (EMVA 1288 photon
// transfer, shot and read noise).

#include <cstddef>
#include <numeric>
#include <vector>

namespace depthsim::testing {

/// The mean of `v` (not empty).
inline double mean_of(const std::vector<double>& v) {
    return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

/// The unbiased sample variance of `v` (n - 1 in the denominator; at least 2 values).
inline double variance_of(const std::vector<double>& v) {
    const double m = mean_of(v);
    double s = 0.0;
    for (double x : v) s += (x - m) * (x - m);
    return s / static_cast<double>(v.size() - 1);
}

}  // namespace depthsim::testing
