// The per-pixel kernels of the raster and shade stages, compiled once per instruction set by
// tessera_add_isa_objects (cmake/tesseraIsa.cmake), which defines TESSERA_ISA_NAMESPACE as isa_<level>
// and keeps every other symbol local to the object; dispatch.cpp picks one table at run time.
#ifndef TESSERA_ISA_NAMESPACE
#error "src/simd/kernels.cpp is compiled only through tessera_add_isa_objects"
#endif
#include "tile/raster_kernel.inl"
#include "shading/phong_kernels.inl"

namespace tessera::TESSERA_ISA_NAMESPACE {

extern const Kernels kKernels = {rasterTileKernel, coverTriangleKernel, tileCoverageKernel, renderPhongKernel};

}  // namespace tessera::TESSERA_ISA_NAMESPACE
