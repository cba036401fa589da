// Bin stage: sorts setup triangles into the screen tiles they may cover.
// Triangles are set up and binned in fixed-size chunks, each with its own bins, so the front end
// runs in parallel; a tile reads the chunks in order, which keeps draw order independent of the
// thread count.
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "tessera/setup.h"

namespace tessera {

inline constexpr int kTileSize = 64;  // pixels; the unit of parallel work
static_assert(kTileSize % 16 == 0, "tiles descend in 16x16 and 4x4 blocks");

struct TileGrid {
    int width = 0, height = 0;    // framebuffer size in pixels
    int tilesX = 0, tilesY = 0;
    int count() const { return tilesX * tilesY; }
};
TileGrid makeTileGrid(int width, int height);

// Setup output and bins of one chunk of source triangles.
struct Chunk {
    std::vector<SetupTriangle> triangles;
    std::vector<std::vector<uint32_t>> bins;  // per tile: indices into triangles, in draw order
    void clear(int tileCount);
};

// Bins triangles [first, end) of chunk.triangles.
void binTriangles(const TileGrid& grid, size_t first, Chunk& chunk);

}  // namespace tessera
