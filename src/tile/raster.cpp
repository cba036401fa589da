// The raster stage's entry point: the tile kernel itself is in raster_kernel.inl, compiled once per
// instruction set.
#include "tessera/detail/raster.h"

#include "simd/kernels.h"

namespace tessera {

TileCoverage rasterTile(const TileGrid& grid, const FrameView& frame, int tileX, int tileY,
                        std::span<const SetupTriangle* const> triangles, const uint8_t* skip, TileTriangle* prepared,
                        TileVisibility& vis) {
    return kernels().rasterTile(grid, frame, tileX, tileY, triangles, skip, prepared, vis);
}

bool coverTriangle(const TileGrid& grid, const FrameView& frame, int tileX, int tileY, const SetupTriangle& tri,
                   TileTriangle& prepared, float (&depth)[kTileSize * kTileSize]) {
    return kernels().coverTriangle(grid, frame, tileX, tileY, tri, prepared, depth);
}

TileCoverage tileCoverage(const TileVisibility& vis) { return kernels().tileCoverage(vis); }

}  // namespace tessera
