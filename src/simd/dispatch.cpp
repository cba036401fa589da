#include "tessera/cpu.h"

#include "simd/kernels.h"

#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>

namespace tessera {

Isa selectedIsa() {
    const char* forced = std::getenv("TESSERA_ISA");
    const auto want = [&](const char* name) { return forced && std::strcmp(forced, name) == 0; };
    if (forced && !want("avx512") && !want("avx2") && !want("sse4") && !want("neon") && !want("baseline"))
        throw std::invalid_argument(std::string("TESSERA_ISA must be avx512, avx2, sse4, neon or baseline, not ") +
                                    forced);
    if (want("baseline")) return Isa::Baseline;
    if (cpuHas(Isa::Neon)) return !forced || want("neon") ? Isa::Neon : Isa::Baseline;
    if (want("neon")) return Isa::Baseline;
    const bool avx512 = cpuHas(Isa::Avx512), avx2 = cpuHas(Isa::Avx2), sse4 = cpuHas(Isa::Sse4);
    if (avx512 && (!forced || want("avx512"))) return Isa::Avx512;
    if (avx2 && (!forced || want("avx2") || want("avx512"))) return Isa::Avx2;
    if (sse4) return Isa::Sse4;
    return Isa::Baseline;
}

// The kernels built are x86-64's four levels, aarch64's NEON and baseline, elsewhere the baseline alone
// (cmake/tesseraIsa.cmake).
#if defined(__x86_64__)
bool cpuHas(Isa isa) {
    __builtin_cpu_init();
    switch (isa) {
        case Isa::Avx512:
            return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
                   __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl");
        case Isa::Avx2:
            return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
        case Isa::Sse4:
            return __builtin_cpu_supports("sse4.2") && __builtin_cpu_supports("popcnt");
        case Isa::Neon:
            return false;
        case Isa::Baseline:
            break;
    }
    return true;
}
#elif defined(__aarch64__)
bool cpuHas(Isa isa) { return isa == Isa::Neon || isa == Isa::Baseline; }
#else
bool cpuHas(Isa isa) { return isa == Isa::Baseline; }
#endif

const char* isaName(Isa isa) {
    switch (isa) {
        case Isa::Avx512:
            return "avx512";
        case Isa::Avx2:
            return "avx2";
        case Isa::Sse4:
            return "sse4";
        case Isa::Neon:
            return "neon";
        case Isa::Baseline:
            break;
    }
    return "baseline";
}

const Kernels& kernels() {
    static const Kernels& table = [&]() -> const Kernels& {
#if defined(__x86_64__)
        switch (selectedIsa()) {
            case Isa::Avx512:
                return isa_avx512::kKernels;
            case Isa::Avx2:
                return isa_avx2::kKernels;
            case Isa::Sse4:
                return isa_sse4::kKernels;
            default:
                break;
        }
#elif defined(__aarch64__)
        if (selectedIsa() == Isa::Neon) return isa_neon::kKernels;
#endif
        return isa_baseline::kKernels;
    }();
    return table;
}

}  // namespace tessera
