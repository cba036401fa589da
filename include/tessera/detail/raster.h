// Raster stage: for one tile, resolves visibility of all its triangles before any shading
// (a tile-local visibility buffer: depth + triangle slot per pixel), so each visible pixel is
// shaded once whatever the draw order. Descends 64 -> 16 -> 4, skipping what lies outside an edge.
#pragma once
#include <cstdint>
#include <span>

#include "tessera/detail/bin.h"
#include "tessera/detail/isa.h"
#include "tessera/shader.h"

namespace tessera {

inline constexpr int kBlocksPerTileRow = kTileSize / kBlockSize;
inline constexpr uint32_t kNoTriangle = ~0u;

// Tile-local buffers, block-linear: pixel (i, j) of the tile is at
// ((j/4)*16 + i/4) * 16 + (j%4)*4 + i%4, so one 4x4 block is 16 consecutive values.
struct alignas(64) TileVisibility {
    float depth[kTileSize * kTileSize];        // reversed-Z, 0 = nothing drawn
    uint32_t triangle[kTileSize * kTileSize];  // slot in the tile's triangle list, or kNoTriangle
};

inline namespace TESSERA_ISA_NAMESPACE {

inline int tileOffset(int i, int j) {
    return ((j >> 2) * kBlocksPerTileRow + (i >> 2)) * kBatchLanes + (j & 3) * 4 + (i & 3);
}

}  // namespace TESSERA_ISA_NAMESPACE

// What a rasterized tile holds.
struct TileCoverage {
    int visiblePixels = 0;
    float nearDepth = 0, farDepth = 0;  // reversed-Z: nearDepth >= farDepth; both 0 when nothing is visible
};

// What the raster stage computes of a triangle that reaches the tile and the shade stage needs again.
struct TileTriangle {
    VertexDepths depths;  // vertexDepths
    double inverseArea;   // inverseDoubleArea: the division of screenBarycentrics
};

// Rasterizes triangles (in draw order, from frame's chunks) into vis; tile (tileX, tileY) of the grid. On equal depth
// the triangle drawn first stays. prepared[s] receives TileTriangle of triangles[s] if it reaches the tile. skip
// (may be null): triangles[s] with skip[s] != 0 are left out (alpha-tested and blended ones, drawn later by
// render.h). Compiled once per instruction set; the widest the CPU has runs.
TileCoverage rasterTile(const TileGrid& grid, const FrameView& frame, int tileX, int tileY,
                        std::span<const SetupTriangle* const> triangles, const uint8_t* skip, TileTriangle* prepared,
                        TileVisibility& vis);

// The pixels of the tile that tri covers and their depths, exactly as rasterTile computes them, in
// TileVisibility's block order: depth[p] = -1 where tri does not cover p. prepared receives its
// TileTriangle. False (depth untouched) if tri misses the tile.
bool coverTriangle(const TileGrid& grid, const FrameView& frame, int tileX, int tileY, const SetupTriangle& tri,
                   TileTriangle& prepared, float (&depth)[kTileSize * kTileSize]);

// Counts what vis holds: visible pixels and their depth range.
TileCoverage tileCoverage(const TileVisibility& vis);

// info's visible pixels and depth range from coverage.
inline void setCoverage(TileInfo& info, const TileCoverage& coverage) {
    info.visiblePixels = coverage.visiblePixels;
    info.nearDepth = coverage.nearDepth;
    info.farDepth = coverage.farDepth;
    info.empty = coverage.visiblePixels == 0;
}

}  // namespace tessera
