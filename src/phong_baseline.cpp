// Phong kernels for the baseline instruction set (flags set per file in CMakeLists.txt).
#define TESSERA_ISA_NAMESPACE isa_baseline
#include "phong_kernels.inl"
