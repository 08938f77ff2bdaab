#pragma once
// What every benchmark in tests/bench/ does alike: the timing flags, one timed run,
// median and minimum over repetitions, the thread counts to compare, the timed rounds
// of a set of variants, and main()'s error handling.

#include <tbb/task_arena.h>

#include <cstddef>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace depthsim::bench {

/// The value of integer flag `flag`, >= 1; throws sim::UsageError naming the flag.
int parse_count(const std::string& flag, const char* value);

/// The timing flags of the benchmarks: --reps N, --warmup N and --only TEXT.
struct TimingFlags {
    int& reps;
    int& warmup;
    std::string& only;
};

/// Reads argv[a] and its value (moving `a` on) into `flags`; false if it is no timing flag.
bool read_timing_flag(int argc, char** argv, int& a, const TimingFlags& flags);

/// A benchmark's main(): `run()`'s status, or 2 after printing "<name>: <what>" if it throws.
int run_benchmark(const char* name, const std::function<int()>& run);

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

/// The Timing of each variant's `run()` over `reps` rounds after `warmup`, on `threads` threads.
// All inside one arena of `threads` threads: TBB work started inside it (the renderers'
// and the raw baselines' parallel_for alike) runs on at most that many threads.
template <typename Variant>
std::vector<Timing> time_variants(const std::vector<Variant>& variants, int threads, int warmup,
                                  int reps) {
    std::vector<std::vector<double>> ms(variants.size());
    tbb::task_arena arena(threads);
    arena.execute([&] {
        for (int w = 0; w < warmup; ++w) {
            for (const Variant& v : variants) v.run();
        }
        for (int r = 0; r < reps; ++r) {
            for (std::size_t k = 0; k < variants.size(); ++k) {
                ms[k].push_back(time_ms(variants[k].run));
            }
        }
    });
    std::vector<Timing> timings;
    for (auto& m : ms) timings.push_back(summarize(std::move(m)));
    return timings;
}

}  // namespace depthsim::bench
