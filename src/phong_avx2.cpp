// Phong kernels for the avx2 instruction set (flags set per file in CMakeLists.txt).
#define TESSERA_ISA_NAMESPACE isa_avx2
#include "phong_kernels.inl"
