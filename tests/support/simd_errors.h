// The lane math of simd.h measured against double precision, once per instruction set: simd_errors.cpp
// is compiled with each set's flags (tests/CMakeLists.txt) into its own namespace, and simd_test.cpp
// (default flags) checks the results of those the CPU has. Measuring and checking are apart because
// nothing compiled for AVX-512 may run, not even Catch2's registration, before the CPU is checked.
#pragma once
#include <cstdint>

namespace tessera::test {

inline constexpr int kPowModes = 4;      // PowMode Libm, Poly6, Poly4, Poly2
inline constexpr int kPowExponents = 8;  // simd_errors.cpp's kExponents
inline constexpr float kPowExponentValues[kPowExponents] = {0.0f, 1e-3f, 1.0f, 8.0f, 32.0f, 128.0f, 2048.0f, 1e4f};

struct PowErrors {
    double maxRel = 0;      // over exact results >= 1e-6
    double maxAbs = 0;      // over all x in [0, 1]
    bool finite = true;     // every result
    bool exactEnds = true;  // 0^0 = 1, 0^y = 0, 1^y = 1 exactly
};

// Largest relative error of the Exact, Newton and Fast modes of a reciprocal function.
struct ModeErrors {
    double exact = 0, newton = 0, fast = 0;
};

struct SimdErrors {
    int lanes = 0;         // kSimdLanes of the instruction set
    double log2[3] = {};   // log2Poly<4>, <3>, <2>: absolute error scaled by max(1, |log2 x|)
    double exp2[3] = {};   // exp2Poly<6>, <4>, <2>: relative error over [-126, 127]
    bool exp2Ends = true;  // exp2(-200) = 0 and exp2(0) = 1 exactly
    PowErrors pow[kPowModes][kPowExponents];
    ModeErrors rsqrt, rcp;      // vrsqrt over [2^-125, 2^125], vrcp over [2^-125, 2^100] under FTZ/DAZ
    bool rcpOfInfinity = true;  // vrcp(inf) in [0, 3e-39] in every mode
    double rsqrtNewtonFtz = 0;  // vrsqrt<Newton> near FLT_MIN under FTZ/DAZ
    int encodeMismatches = 0;   // lanes where encodeUnorm8 differs from framebuffer.h's (double) encodeUnorm8
    int compareMismatches = 0;  // bits where greaterBits, lessBits, equalBits differ from the scalar compares
    double powIntegerRel =
        0;  // powInteger (phong.h), n <= 256, x^n in [0.01, 1]: relative error against double pow, in n ulps (2^-24)
    double powInteger32Rel = 0;  // the same for n = 32, as a relative error
    bool powIntegerEnds = true;  // x^0 = 1, 0^n = 0 (n > 0), 1^n = 1 exactly
    bool allLanesMask = true;    // kAllLanes<VFloat> has one bit per lane
};

namespace isa_default {
SimdErrors measureSimd();
}
namespace simdtest_avx2 {
SimdErrors measureSimd();
}
namespace simdtest_avx512 {
SimdErrors measureSimd();
}
namespace simdtest_baseline {  // aarch64: the portable C++ of simd.h, compiled without Advanced SIMD
SimdErrors measureSimd();
}

}  // namespace tessera::test
