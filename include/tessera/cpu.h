// The x86-64 instruction-set levels that the library's kernels, and code compiled with
// tessera_add_isa_objects (cmake/tesseraIsa.cmake), are built for; and which one this CPU runs.
#pragma once

namespace tessera {

enum class Isa { Avx512, Avx2, Sse4, Baseline };

// The widest level this CPU has; the environment variable TESSERA_ISA=avx512|avx2|sse4|baseline forces a
// narrower one (for benchmarks and tests). Throws std::invalid_argument for another value.
[[nodiscard]] Isa selectedIsa();
// Whether this CPU can run isa's kernels (TESSERA_ISA aside): AVX-512 F/BW/DQ/VL, AVX2 + FMA, SSE4.2 + POPCNT.
[[nodiscard]] bool cpuHas(Isa isa);
[[nodiscard]] const char* isaName(Isa isa);

}  // namespace tessera
