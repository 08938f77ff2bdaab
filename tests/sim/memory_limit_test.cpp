#include "sim/memory_limit.h"

#include "sim/error.h"
#include "tests/support/error_message.h"
#include "tests/support/scoped_memory_limit.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace depthsim::sim {
namespace {

TEST(MemoryLimit, SizesParseInPowersOf1024) {
    EXPECT_EQ(parse_memory_size("512", "--m"), 512u);
    EXPECT_EQ(parse_memory_size("4K", "--m"), 4096u);
    EXPECT_EQ(parse_memory_size("512M", "--m"), 512ull << 20);
    EXPECT_EQ(parse_memory_size("16G", "--m"), 16ull << 30);
    EXPECT_EQ(parse_memory_size("16GiB", "--m"), 16ull << 30);
    EXPECT_EQ(parse_memory_size("16gb", "--m"), 16ull << 30);
    EXPECT_EQ(parse_memory_size("1.5T", "--m"), 3ull << 39);
    for (const char* bad : {"", "G", "-1G", "0", "12X", "1e30T", "nan"}) {
        EXPECT_EQ(testing::message_of<UsageError>([&] { parse_memory_size(bad, "--m"); }),
                  std::string("--m: must be a size such as 512M, 16G or 1.5T (powers of 1024), "
                              "got \"") +
                      bad + "\"")
            << bad;
    }
}

TEST(MemoryLimit, BytesAreFormattedInBinaryUnits) {
    EXPECT_EQ(format_bytes(100), "100 B");
    EXPECT_EQ(format_bytes(12 * 1024), "12 KiB");
    EXPECT_EQ(format_bytes(3 * 1024 * 1024 + 300 * 1024), "3.3 MiB");
    EXPECT_EQ(format_bytes(16ull << 30), "16 GiB");
}

TEST(MemoryLimit, AnEstimateAboveTheLimitIsRefusedWithTheEstimate) {
    EXPECT_EQ(memory_limit(), kDefaultMemoryLimit);
    check_memory_estimate(kDefaultMemoryLimit, "x", "s.json", "/sensors/0");  // at the limit
    EXPECT_EQ(testing::message_of<ConfigError>([] {
                  check_memory_estimate(30ull << 30, "transient 30 GiB", "s.json", "/sensors/0");
              }),
              "s.json: /sensors/0: needs an estimated 30 GiB (transient 30 GiB), above the memory "
              "limit of 16 GiB (raise it with --memory-limit)");
    const testing::ScopedMemoryLimit limit(64ull << 30);
    check_memory_estimate(30ull << 30, "x", "s.json", "/sensors/0");
}

}  // namespace
}  // namespace depthsim::sim
