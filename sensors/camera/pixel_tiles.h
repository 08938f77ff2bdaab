#pragma once
// The fixed grid of square pixel tiles every camera pass (image, ground truth, pattern
// stack, transient) splits its work into: one TBB task a tile, whatever the thread
// count, so which pixels share a task never depends on it.

#include "sim/interrupt.h"
#include "sim/parallel.h"
#include "sim/path_tracer.h"

#include <tbb/blocked_range.h>

#include <algorithm>
#include <atomic>
#include <cstdint>

namespace depthsim::sensors {

/// Side of the square pixel tiles, px; fixed, so the split never depends on the thread
/// count.
inline constexpr int kTileSize = 16;

/// One tile: pixels [x0, x1) x [y0, y1).
struct PixelTile {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

/// Calls `f(tile)` for every tile of a `width` x `height` image, on TBB threads. Throws
/// sim::Interrupted before a tile once SIGINT or SIGTERM has arrived (sim/interrupt.h).
template <typename F>
void for_each_tile(int width, int height, const F& f) {
    const int tiles_x = (width + kTileSize - 1) / kTileSize;
    const int tiles_y = (height + kTileSize - 1) / kTileSize;
    using Tiles = tbb::blocked_range<int>;
    sim::parallel_for(Tiles(0, tiles_x * tiles_y, 1), [&](const Tiles& r) {
        for (int t = r.begin(); t < r.end(); ++t) {
            sim::check_interrupt();
            const int x0 = (t % tiles_x) * kTileSize;
            const int y0 = (t / tiles_x) * kTileSize;
            f(PixelTile{x0, y0, std::min(x0 + kTileSize, width), std::min(y0 + kTileSize, height)});
        }
    });
}

/// for_each_tile() for a path-traced pass: `f(tile, stats)` counts its rays into its
/// tile's `stats`; returns the sum over the tiles (integers: the same in any order).
template <typename F>
sim::PathStats trace_tiles(int width, int height, const F& f) {
    std::atomic<std::uint64_t> rays{0}, shadow_rays{0};
    for_each_tile(width, height, [&](const PixelTile& tile) {
        sim::PathStats stats;
        f(tile, stats);
        rays += stats.rays;
        shadow_rays += stats.shadow_rays;
    });
    return {rays.load(), shadow_rays.load()};
}

}  // namespace depthsim::sensors
