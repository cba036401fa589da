// Phong kernels for the avx512 instruction set (flags set per file in CMakeLists.txt).
#define TESSERA_ISA_NAMESPACE isa_avx512
#include "phong_kernels.inl"
