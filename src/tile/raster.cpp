// The raster stage's entry point: the tile kernel itself is in raster_kernel.inl, compiled once per
// instruction set.
#include "tessera/detail/raster.h"

#include "simd/kernels.h"

namespace tessera {

TileCoverage rasterTile(const TileGrid& grid, const FrameView& frame, int tileX, int tileY,
                        std::span<const SetupTriangle* const> triangles, TileTriangle* prepared, TileVisibility& vis) {
    return kernels().rasterTile(grid, frame, tileX, tileY, triangles, prepared, vis);
}

}  // namespace tessera
