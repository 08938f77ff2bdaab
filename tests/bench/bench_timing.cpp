#include "tests/bench/bench_timing.h"

#include "sim/error.h"

#include <fmt/format.h>
#include <tbb/info.h>

#include <algorithm>
#include <chrono>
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
