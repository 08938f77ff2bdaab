// The parallel wrappers (sim/parallel.h): each does what its TBB call does. Under TSan
// (tools/sanitize.sh thread) these tests also check the edges the wrappers add: the caller
// writes before the call what the bodies read, and reads after it what they wrote, with
// plain (non-atomic) accesses, so a missing edge is a TSan report, which fails the run.

#include "sim/parallel.h"

#include <gtest/gtest.h>
#include <tbb/blocked_range.h>
#include <tbb/blocked_range2d.h>
#include <tbb/partitioner.h>

#include <cstddef>
#include <numeric>
#include <stdexcept>
#include <vector>

namespace depthsim::sim {
namespace {

constexpr int kCount = 10000;

std::vector<int> ramp(int n) {
    std::vector<int> v(static_cast<std::size_t>(n));
    std::iota(v.begin(), v.end(), 1);
    return v;
}

TEST(Parallel, RangeFormSeesTheCallersWritesAndTheCallerSeesTheBodies) {
    const std::vector<int> in = ramp(kCount);  // written by this thread, read by the bodies
    std::vector<int> out(in.size(), 0);
    using Range = tbb::blocked_range<std::size_t>;
    sim::parallel_for(Range(0, in.size(), 64), [&](const Range& r) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) out[i] = 2 * in[i];
    });
    for (std::size_t i = 0; i < in.size(); ++i) ASSERT_EQ(out[i], 2 * in[i]) << "i = " << i;
}

TEST(Parallel, RangeFormTakesAPartitioner) {
    std::vector<int> out(kCount, 0);
    using Range = tbb::blocked_range<int>;
    const auto body = [&](const Range& r) {
        for (int i = r.begin(); i != r.end(); ++i) out[static_cast<std::size_t>(i)] += i;
    };
    sim::parallel_for(Range(0, kCount, 16), body, tbb::simple_partitioner());
    tbb::affinity_partitioner affinity;  // taken by non-const reference
    sim::parallel_for(Range(0, kCount, 16), body, affinity);
    for (int i = 0; i < kCount; ++i) ASSERT_EQ(out[static_cast<std::size_t>(i)], 2 * i);
}

TEST(Parallel, TwoDimensionalRangeCoversEveryCellOnce) {
    constexpr int kRows = 37, kCols = 53;
    std::vector<int> hits(kRows * kCols, 0);
    using Range = tbb::blocked_range2d<int>;
    sim::parallel_for(Range(0, kRows, 4, 0, kCols, 8), [&](const Range& r) {
        for (int y = r.rows().begin(); y != r.rows().end(); ++y) {
            for (int x = r.cols().begin(); x != r.cols().end(); ++x) ++hits[y * kCols + x];
        }
    });
    for (int h : hits) ASSERT_EQ(h, 1);
}

TEST(Parallel, IndexFormCallsEveryIndexOnce) {
    std::vector<int> hits(kCount, 0);
    sim::parallel_for(0, kCount, [&](int i) { ++hits[static_cast<std::size_t>(i)]; });
    for (int h : hits) ASSERT_EQ(h, 1);
}

TEST(Parallel, InvokeRunsEveryFunction) {
    const std::vector<int> in = ramp(kCount);
    long a = 0, b = 0, c = 0;
    sim::parallel_invoke([&] { a = std::accumulate(in.begin(), in.end(), 0L); },
                         [&] { b = static_cast<long>(in.size()); }, [&] { c = in.back(); });
    EXPECT_EQ(a, static_cast<long>(kCount) * (kCount + 1) / 2);
    EXPECT_EQ(b, kCount);
    EXPECT_EQ(c, kCount);
}

TEST(Parallel, TaskGroupTasksSeeWhatCameBeforeTheirRunAndWaitSeesThem) {
    constexpr int kTasks = 64;
    std::vector<int> in(kTasks, 0), out(kTasks, 0);
    TaskGroup group;
    for (int i = 0; i < kTasks; ++i) {
        in[static_cast<std::size_t>(i)] = 3 * i;  // written after the earlier tasks started
        group.run([&in, &out, i] {
            out[static_cast<std::size_t>(i)] = in[static_cast<std::size_t>(i)] + 1;
        });
    }
    group.wait();
    for (int i = 0; i < kTasks; ++i) ASSERT_EQ(out[static_cast<std::size_t>(i)], 3 * i + 1);
}

TEST(Parallel, ABodysExceptionReachesTheCaller) {
    using Range = tbb::blocked_range<int>;
    EXPECT_THROW(sim::parallel_for(Range(0, kCount, 16),
                                   [](const Range& r) {
                                       if (r.begin() <= kCount / 2 && kCount / 2 < r.end())
                                           throw std::runtime_error("body");
                                   }),
                 std::runtime_error);
    TaskGroup group;
    group.run([] { throw std::runtime_error("task"); });
    EXPECT_THROW(group.wait(), std::runtime_error);
}

}  // namespace
}  // namespace depthsim::sim
