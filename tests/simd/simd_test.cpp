// The lane math of simd.h (pow, log2, exp2, 1/sqrt, 1/x) against double precision, on every
// instruction set this CPU has: each one's code differs (AVX-512 has its own exponent split and
// scaling, NEON its own estimates, aarch64's baseline the portable fallbacks), so each is measured (support/simd_errors.cpp, compiled once per set) and checked here.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "tessera/cpu.h"
#include "support/simd_errors.h"
#include "tessera/detail/simd.h"

using namespace tessera;
using namespace tessera::test;

namespace {

struct Measured {
    std::string isa;
    SimdErrors errors;
};

// The measurements of every instruction set the CPU has (the default flags' always), once.
const std::vector<Measured>& measured() {
    static const std::vector<Measured> all = [] {
        std::vector<Measured> m{{"default", test::isa_default::measureSimd()}};
#if defined(__x86_64__)
        if (cpuHas(Isa::Avx2)) m.push_back({"avx2", test::simdtest_avx2::measureSimd()});
        if (cpuHas(Isa::Avx512)) m.push_back({"avx512", test::simdtest_avx512::measureSimd()});
#elif defined(__aarch64__)
        m.push_back({"baseline", test::simdtest_baseline::measureSimd()});
#endif
        return m;
    }();
    return all;
}

void checkPow(PowMode mode, double relBound, double absBound) {
    for (const Measured& m : measured()) {
        for (int j = 0; j < kPowExponents; ++j) {
            const PowErrors& e = m.errors.pow[int(mode)][j];
            INFO(m.isa << " (" << m.errors.lanes << " lanes), y = " << kPowExponentValues[j] << ": max relative error "
                       << e.maxRel << ", max absolute error " << e.maxAbs);
            CHECK(e.finite);
            CHECK(e.maxRel <= relBound);
            CHECK(e.maxAbs <= absBound);
            CHECK(e.exactEnds);  // 0^0 = 1, 0^y = 0, 1^y = 1 exactly
        }
    }
}

}  // namespace

// Documented bounds: relative error over results >= 1e-6, absolute error over all of [0, 1] (the
// shaded value is pow * Ms * Ls, so the absolute error is what reaches a pixel). Measured maxima on
// support/simd_errors.cpp's inputs, then the bound:
//   Libm : 5.9e-8 rel / 3.0e-8 abs   -> 1.2e-7 / 6e-8  (float rounding of the result)
//   Poly6: 2.5e-6 rel / 1.5e-7 abs   -> 5e-6 / 3e-7    (float rounding of y * log2(x), up to |y log2 x| = 126;
//                                                       simd.h's "~2e-7 relative" holds only for small y log2 x)
//   Poly4: 8.7e-5 rel / 4.0e-5 abs   -> 2e-4 / 8e-5    (simd.h says ~5e-5)
//   Poly2: 1.0e-2 rel / 6.4e-3 abs   -> 2e-2 / 1e-2    (1.6 8-bit units; simd.h says ~1e-3)
TEST_CASE("simd: vpow<Poly6> against std::pow", "[simd]") { checkPow(PowMode::Poly6, 5e-6, 3e-7); }
TEST_CASE("simd: vpow<Poly4> against std::pow", "[simd]") { checkPow(PowMode::Poly4, 2e-4, 8e-5); }
TEST_CASE("simd: vpow<Poly2> against std::pow", "[simd]") { checkPow(PowMode::Poly2, 2e-2, 1e-2); }
TEST_CASE("simd: vpow<Libm> is std::pow with 0^0 = 1", "[simd]") { checkPow(PowMode::Libm, 1.2e-7, 6e-8); }

TEST_CASE("simd: vrsqrt variants against 1/sqrt", "[simd]") {
    // Exact: 1/sqrt in float, <= 1 ulp of each operation; Newton: estimate + one step; Fast: the
    // hardware estimate alone (rsqrtps: 1.5 * 2^-12 = 3.7e-4; rsqrt14: 2^-14).
    for (const Measured& m : measured()) {
        const ModeErrors& e = m.errors.rsqrt;
        INFO(m.isa << ": max relative error: exact " << e.exact << ", newton " << e.newton << ", fast " << e.fast);
        CHECK(e.exact <= 1.2e-7);
        CHECK(e.newton <= 5e-7);
        CHECK(e.fast <= 3.7e-4);
    }
    // The double overload is 1/sqrt.
    CHECK(vrsqrt<RsqrtMode::Fast>(2.0) == 1.0 / std::sqrt(2.0));
}

TEST_CASE("simd: vrcp variants against 1/x, under FTZ/DAZ", "[simd]") {
    // Newton: estimate + one step; Fast: the estimate alone (rcpps: 1.5 * 2^-12; rcp14: 2^-14). Under
    // FTZ/DAZ like the render threads, the Newton correction flushes to 0 for x beyond about 2^114
    // (results below 2^-114 keep the estimate's error); x = inf gives (nearly) 0.
    for (const Measured& m : measured()) {
        const ModeErrors& e = m.errors.rcp;
        INFO(m.isa << ": max relative error: exact " << e.exact << ", newton " << e.newton << ", fast " << e.fast);
        CHECK(e.exact <= 6e-8);
        CHECK(e.newton <= 3e-7);
        CHECK(e.fast <= 3.7e-4);
        CHECK(m.errors.rcpOfInfinity);
    }
}

TEST_CASE("simd: vrsqrt<Newton> under FTZ/DAZ (the render threads' mode)", "[simd]") {
    // 0.5 * a is below FLT_MIN for a < 2^-125: flushed to zero it would cost the Newton step.
    for (const Measured& m : measured()) {
        INFO(m.isa << ": max relative error " << m.errors.rsqrtNewtonFtz);
        CHECK(m.errors.rsqrtNewtonFtz <= 5e-7);
    }
}

TEST_CASE("simd: log2 and exp2 polynomials", "[simd]") {
    for (const Measured& m : measured()) {
        const SimdErrors& e = m.errors;
        INFO(m.isa << ": log2: " << e.log2[0] << " " << e.log2[1] << " " << e.log2[2] << "; exp2: " << e.exp2[0] << " "
                   << e.exp2[1] << " " << e.exp2[2]);
        // Bounds: the truncated atanh series (2 t^(2k+1) / (2k+1) / ln 2 with |t| < 0.172) plus float
        // rounding; the Taylor series of e^u, |u| <= ln2 / 2 (u^(n+1) / (n+1)!) plus float rounding.
        CHECK(e.log2[0] <= 2e-7);
        CHECK(e.log2[1] <= 3e-6);
        CHECK(e.log2[2] <= 1.2e-4);
        CHECK(e.exp2[0] <= 4e-7);
        CHECK(e.exp2[1] <= 6e-5);
        CHECK(e.exp2[2] <= 1.2e-2);
        // Below 2^-126 exp2 flushes to zero; at 0 it is exactly 1.
        CHECK(e.exp2Ends);
    }
}

TEST_CASE("simd: encodeUnorm8 on lanes is framebuffer.h's encodeUnorm8 (clamp, NaN to 0, nearest, ties up)", "[simd]") {
    for (const Measured& m : measured()) {
        INFO(m.isa << ": " << m.errors.encodeMismatches << " lanes differ");
        CHECK(m.errors.encodeMismatches == 0);
    }
}

TEST_CASE("simd: greaterBits, lessBits and equalBits are the ordered compares, one bit per lane", "[simd]") {
    for (const Measured& m : measured()) {
        INFO(m.isa << ": " << m.errors.compareMismatches << " bits differ");
        CHECK(m.errors.compareMismatches == 0);
        CHECK(m.errors.allLanesMask);
    }
}

TEST_CASE("simd: powInteger (x^n by squaring, n <= 256) within n ulps, exact at 0 and 1", "[simd]") {
    // Each squaring doubles the base's relative error: x^n carries up to about (n - 1) roundings' worth.
    for (const Measured& m : measured()) {
        INFO(m.isa << ": relative error up to " << m.errors.powIntegerRel
                   << " n ulps; at n = 32: " << m.errors.powInteger32Rel);
        CHECK(m.errors.powIntegerRel <= 1.0);
        CHECK(m.errors.powIntegerEnds);
    }
}
