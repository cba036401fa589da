// The fast-math variants of the Phong shader (PhongOptions in phong.h), with their error bounds.
#pragma once
#include <cstdint>

namespace tessera {

// pow(x, y) for x in [0, 1], y >= 0 (the specular term).
enum class PowMode : uint8_t {
    Libm,   // std::pow per lane
    Poly6,  // exp2/log2 polynomials: <= 2.5e-6 relative, 1.5e-7 absolute (the default)
    Poly4,  // <= 9e-5 relative, 4e-5 absolute
    Poly2,  // <= 1e-2 relative, 6.4e-3 absolute (measured in tests/simd/simd_test.cpp, on every ISA)
};
// 1/sqrt(x) in normalizations and 1/x in the attenuation.
enum class RsqrtMode : uint8_t {
    Exact,   // IEEE sqrt and divide
    Newton,  // hardware estimate + one Newton step, ~2e-7 relative (the default)
    Fast,    // hardware estimate alone (rsqrt14 on AVX-512: 6e-5, rsqrtps: 3.7e-4)
};

}  // namespace tessera
