#include "tessera/bin.h"

#include <algorithm>

namespace tessera {

TileGrid makeTileGrid(int width, int height) {
    return {width, height, (width + kTileSize - 1) / kTileSize, (height + kTileSize - 1) / kTileSize};
}

void Chunk::clear(int tileCount) {
    triangles.clear();
    bins.resize(size_t(tileCount));
    for (auto& bin : bins) bin.clear();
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

void binTriangles(const TileGrid& grid, size_t first, Chunk& chunk) {
    for (size_t i = first; i < chunk.triangles.size(); ++i) {
        const SetupTriangle& t = chunk.triangles[i];
        const int tx0 = t.minX / kTileSize, tx1 = t.maxX / kTileSize;
        const int ty0 = t.minY / kTileSize, ty1 = t.maxY / kTileSize;
        if (tx0 == tx1 && ty0 == ty1) {
            chunk.bins[size_t(ty0 * grid.tilesX + tx0)].push_back(uint32_t(i));
            continue;
        }
        const Edge edges[3] = {edgeFunction(t, 0), edgeFunction(t, 1), edgeFunction(t, 2)};
        for (int ty = ty0; ty <= ty1; ++ty)
            for (int tx = tx0; tx <= tx1; ++tx)
                if (mayCoverTile(edges, tx, ty)) chunk.bins[size_t(ty * grid.tilesX + tx)].push_back(uint32_t(i));
    }
}

}  // namespace tessera
