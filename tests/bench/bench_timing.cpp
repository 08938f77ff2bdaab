#include "tests/bench/bench_timing.h"

#include "sim/error.h"

#include <fmt/format.h>
#include <tbb/info.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>

namespace depthsim::bench {

int parse_count(const std::string& flag, const char* value) {
    try {
        std::size_t used = 0;
        const int n = std::stoi(value, &used);
        if (used == std::string(value).size() && n >= 1) return n;
    } catch (const std::exception&) {
    }
    throw sim::UsageError(fmt::format("{}: expected an integer >= 1, got '{}'", flag, value));
}

bool read_timing_flag(int argc, char** argv, int& a, const TimingFlags& flags) {
    const std::string flag = argv[a];
    if (a + 1 >= argc) return false;
    if (flag == "--reps") {
        flags.reps = parse_count(flag, argv[++a]);
    } else if (flag == "--warmup") {
        flags.warmup = parse_count(flag, argv[++a]);
    } else if (flag == "--only") {
        flags.only = argv[++a];
    } else {
        return false;
    }
    return true;
}

int run_benchmark(const char* name, const std::function<int()>& run) {
    try {
        return run();
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%s: %s\n", name, e.what());
        return 2;
    }
}

Timing summarize(std::vector<double> ms) {
    std::sort(ms.begin(), ms.end());
    const std::size_t n = ms.size();
    const double median = n % 2 ? ms[n / 2] : 0.5 * (ms[n / 2 - 1] + ms[n / 2]);
    return {median, ms.front()};
}

double time_ms(const std::function<void()>& run) {
    const auto start = std::chrono::steady_clock::now();
    run();
    const auto stop = std::chrono::steady_clock::now();
    return std::chrono::duration<double, std::milli>(stop - start).count();
}

std::vector<int> one_and_all_threads() {
    std::vector<int> counts{1};
    if (tbb::info::default_concurrency() > 1) counts.push_back(tbb::info::default_concurrency());
    return counts;
}

}  // namespace depthsim::bench
