// The instruction-set levels that the library's kernels, and code compiled with tessera_add_isa_objects
// (cmake/tesseraIsa.cmake), are built for, and which one this CPU runs: AVX-512, AVX2 and SSE4 on x86-64,
// NEON (Advanced SIMD) on aarch64, and everywhere the baseline (x86-64's SSE2; on aarch64 no SIMD at all,
// the portable C++ of the lane math).
#pragma once

namespace tessera {

enum class Isa { Avx512, Avx2, Sse4, Neon, Baseline };

// The widest level this CPU has; the environment variable TESSERA_ISA=avx512|avx2|sse4|neon|baseline forces
// a narrower one (for benchmarks and tests; a level of another processor means the baseline).
// Throws std::invalid_argument for another value.
[[nodiscard]] Isa selectedIsa();
// Whether this CPU can run isa's kernels (TESSERA_ISA aside): AVX-512 F/BW/DQ/VL, AVX2 + FMA, SSE4.2 + POPCNT;
// NEON on every aarch64 processor (the architecture requires it).
[[nodiscard]] bool cpuHas(Isa isa);
[[nodiscard]] const char* isaName(Isa isa);

}  // namespace tessera
