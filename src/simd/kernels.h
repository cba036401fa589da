// The kernels compiled once per instruction set (kernels.cpp), each inside its own namespace and with
// every other symbol local to its object (cmake/tesseraIsa.cmake), so that no code is shared between them.
#pragma once
#include "shading/phong_shader.h"
#include "tessera/detail/raster.h"

namespace tessera {

using PhongKernel = void (*)(Renderer&, const PhongFrame&, std::span<const Draw>, const Camera&, const PhongOptions&,
                             bool textured, Framebuffer&);
using RasterKernel = TileCoverage (*)(const TileGrid&, const FrameView&, int, int, std::span<const SetupTriangle* const>, TileTriangle*,
                                     TileVisibility&);

#define TESSERA_DECLARE_KERNELS(ns)                                                                                   \
    namespace ns {                                                                                                    \
    void renderPhongKernel(Renderer&, const PhongFrame&, std::span<const Draw>, const Camera&, const PhongOptions&,   \
                           bool, Framebuffer&);                                                                       \
    TileCoverage rasterTileKernel(const TileGrid&, const FrameView&, int, int, std::span<const SetupTriangle* const>,        \
                                  TileTriangle*, TileVisibility&);                                                \
    }
TESSERA_DECLARE_KERNELS(isa_avx512)
TESSERA_DECLARE_KERNELS(isa_avx2)
TESSERA_DECLARE_KERNELS(isa_sse4)
TESSERA_DECLARE_KERNELS(isa_baseline)
#undef TESSERA_DECLARE_KERNELS

}  // namespace tessera
