// The per-pixel kernels, compiled once per instruction set (kernels.cpp), each inside its own namespace
// and with every other symbol local to its object (cmake/tesseraIsa.cmake), so that no code is shared
// between them; and the one table of them that runs, picked once.
#pragma once
#include <span>

#include "tessera/detail/raster.h"

namespace tessera {

class Renderer;
struct Camera;
struct Framebuffer;
struct PhongFrame;    // shading/phong_shader.h
struct PhongOptions;  // tessera/phong.h

// One instruction set's entry points.
struct Kernels {
    // The raster stage's tile (raster.h: rasterTile).
    TileCoverage (*rasterTile)(const TileGrid&, const FrameView&, int tileX, int tileY,
                               std::span<const SetupTriangle* const>, const uint8_t* skip, TileTriangle* prepared,
                               TileVisibility&);
    // One triangle's coverage of a tile (raster.h: coverTriangle).
    bool (*coverTriangle)(const TileGrid&, const FrameView&, int tileX, int tileY, const SetupTriangle&,
                          TileTriangle& prepared, float* depth);
    // What a tile's visibility holds (raster.h: tileCoverage).
    TileCoverage (*tileCoverage)(const TileVisibility&);
    // A whole frame of the Phong shader's fast path (phong.h: renderPhong).
    void (*renderPhong)(Renderer&, const PhongFrame&, std::span<const Draw>, const Camera&, const PhongOptions&,
                        bool textured, Framebuffer&);
};

// The kernels of selectedIsa() (tessera/cpu.h), chosen on the first call.
const Kernels& kernels();

namespace isa_avx512 {
extern const Kernels kKernels;
}
namespace isa_avx2 {
extern const Kernels kKernels;
}
namespace isa_sse4 {
extern const Kernels kKernels;
}
namespace isa_neon {
extern const Kernels kKernels;
}
namespace isa_baseline {
extern const Kernels kKernels;
}

}  // namespace tessera
