// Phong kernels for the sse4 instruction set (flags set per file in CMakeLists.txt).
#define TESSERA_ISA_NAMESPACE isa_sse4
#include "phong_kernels.inl"
