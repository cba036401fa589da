#include "tessera/detail/bin.h"

#include <algorithm>
#include <utility>

namespace tessera {

TileGrid makeTileGrid(int width, int height) {
    return {width, height, (width + kTileSize - 1) / kTileSize, (height + kTileSize - 1) / kTileSize};
}

void Chunk::clear(int tileCount) {
    triangles.clear();
    clipped.clear();
    binned.clear();
    binStart.assign(size_t(tileCount) + 1, 0);
    skipped = 0;
}

namespace {

// False if some edge is negative at every pixel centre of the tile (trivial reject).
bool mayCoverTile(const Edge (&edges)[3], int tileX, int tileY) {
    const int64_t x0 = int64_t(tileX) * kTileSize * kSubpixelScale + kSubpixelScale / 2;
    const int64_t y0 = int64_t(tileY) * kTileSize * kSubpixelScale + kSubpixelScale / 2;
    constexpr int64_t kSpan = int64_t(kTileSize - 1) * kSubpixelScale;
    for (const Edge& e : edges) {
        const int64_t x = e.a > 0 ? x0 + kSpan : x0, y = e.b > 0 ? y0 + kSpan : y0;  // corner maximizing E
        if (e.a * x + e.b * y + e.c < 0) return false;
    }
    return true;
}

}  // namespace

void binTriangles(const TileGrid& grid, Chunk& chunk) {
    // (tile, triangle) pairs in draw order, then a counting sort by tile (stable).
    thread_local std::vector<std::pair<uint32_t, uint16_t>> pairs;
    pairs.clear();
    for (size_t i = 0; i < chunk.triangles.size(); ++i) {
        const SetupTriangle& t = chunk.triangles[i];
        const PixelBounds b = pixelBounds(t, grid.width, grid.height);
        const int tx0 = b.minX / kTileSize, tx1 = b.maxX / kTileSize;
        const int ty0 = b.minY / kTileSize, ty1 = b.maxY / kTileSize;
        if (tx0 == tx1 && ty0 == ty1) {
            pairs.push_back({uint32_t(ty0 * grid.tilesX + tx0), uint16_t(i)});
            continue;
        }
        const Edge edges[3] = {edgeFunction(t, 0), edgeFunction(t, 1), edgeFunction(t, 2)};
        for (int ty = ty0; ty <= ty1; ++ty)
            for (int tx = tx0; tx <= tx1; ++tx)
                if (mayCoverTile(edges, tx, ty)) pairs.push_back({uint32_t(ty * grid.tilesX + tx), uint16_t(i)});
    }
    std::vector<uint32_t>& start = chunk.binStart;
    start.assign(size_t(grid.count()) + 1, 0);
    for (const auto& p : pairs) ++start[p.first + 1];
    for (size_t t = 0; t < size_t(grid.count()); ++t) start[t + 1] += start[t];
    chunk.binned.resize(pairs.size());
    for (const auto& p : pairs) chunk.binned[start[p.first]++] = p.second;
    for (size_t t = size_t(grid.count()); t > 0; --t) start[t] = start[t - 1];  // the fill moved each start to the next
    start[0] = 0;
}

}  // namespace tessera
