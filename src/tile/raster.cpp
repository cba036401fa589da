// The raster stage's entry point: the tile kernel itself is in raster_kernel.inl, compiled once per
// instruction set.
#include "tessera/detail/raster.h"

#include "simd/dispatch.h"
#include "simd/kernels.h"

namespace tessera {

namespace {

RasterKernel pickRasterKernel() {
    switch (selectedIsa()) {
        case Isa::Avx512: return isa_avx512::rasterTileKernel;
        case Isa::Avx2: return isa_avx2::rasterTileKernel;
        case Isa::Sse4: return isa_sse4::rasterTileKernel;
        case Isa::Baseline: break;
    }
    return isa_baseline::rasterTileKernel;
}

}  // namespace

TileCoverage rasterTile(const TileGrid& grid, const FrameView& frame, int tileX, int tileY,
                        std::span<const SetupTriangle* const> triangles, TileTriangle* prepared, TileVisibility& vis) {
    static const RasterKernel kernel = pickRasterKernel();
    return kernel(grid, frame, tileX, tileY, triangles, prepared, vis);
}

}  // namespace tessera
