// The per-pixel kernels of the raster and shade stages for the baseline instruction set (flags set per
// file in CMakeLists.txt); dispatch.cpp picks one set at run time.
#define TESSERA_ISA_NAMESPACE isa_baseline
#include "raster_kernel.inl"
#include "phong_kernels.inl"
