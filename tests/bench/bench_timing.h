#pragma once
// What every benchmark in tests/bench/ times alike: integer flags, one timed run,
// median and minimum over repetitions, and the thread counts to compare.

#include <functional>
#include <string>
#include <vector>

namespace depthsim::bench {

/// The value of integer flag `flag`, >= 1; throws sim::UsageError naming the flag.
int parse_count(const std::string& flag, const char* value);

struct Timing {
    double median_ms = 0.0;
    double min_ms = 0.0;
};

/// Median and minimum of the repetitions `ms` (not empty).
Timing summarize(std::vector<double> ms);

/// Wall-clock milliseconds of one call of `run`.
double time_ms(const std::function<void()>& run);

/// 1 and, on a machine with more, TBB's default concurrency.
std::vector<int> one_and_all_threads();

}  // namespace depthsim::bench
