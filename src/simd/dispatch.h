// Run-time choice of the instruction set for the kernels compiled once per set (kernels.cpp).
#pragma once

namespace tessera {

enum class Isa { Avx512, Avx2, Sse4, Baseline };

// The widest set this CPU has; TESSERA_ISA=avx512|avx2|sse4|baseline forces a narrower one (for
// benchmarks and tests). Throws std::invalid_argument for another value.
Isa selectedIsa();
// Whether this CPU can run isa's kernels (TESSERA_ISA aside): AVX-512 F/BW/DQ/VL, AVX2 + FMA, SSE4.2 + POPCNT.
bool cpuHas(Isa isa);
const char* isaName(Isa isa);

}  // namespace tessera
