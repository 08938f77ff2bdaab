#pragma once
// ln|Γ(x)| for samplers that run on many threads at once.

#include <math.h>

namespace depthsim::sim {

/// ln|Γ(x)|, the value std::lgamma returns. glibc's lgamma also stores the sign of Γ(x) in
/// the global `signgam`, a data race when two threads call it (ThreadSanitizer found it in
/// the Poisson and binomial samplers that the sensors call per pixel); lgamma_r, the same
/// computation, returns the sign through its argument instead.
inline double log_gamma(double x) {
    int sign = 0;
    return ::lgamma_r(x, &sign);
}

}  // namespace depthsim::sim
