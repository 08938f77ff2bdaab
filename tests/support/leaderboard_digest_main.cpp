// depthsim_leaderboard_digest DIR: prints the digest of a leaderboard output folder
// (leaderboard_digest.h) as JSON, to record a run whose outputs tests compare against
// (tests/data/leaderboard_smoke/README.md says which run and when).

#include "tests/support/leaderboard_digest.h"

#include <cstdio>

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: depthsim_leaderboard_digest DIR\n");
        return 2;
    }
    std::printf("%s\n", depthsim::testing::leaderboard_digest(argv[1]).dump(2).c_str());
    return 0;
}
