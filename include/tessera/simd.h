// Lane math for shaders written once over the lane type: `double` (the scalar double-precision
// reference) or VFloat (float lanes as wide as the translation unit's registers: 16 with AVX-512,
// 8 with AVX, 4 with SSE; a 16-fragment batch is shaded in 16 / kSimdLanes steps). Native width
// matters: GCC 12 scalarizes compares and selects of vectors wider than the target's registers.
// No -ffast-math: NaN and Inf keep IEEE semantics, and every guard below is written for them.
#pragma once
#include <cmath>
#include <cstdint>
#include <cstring>

#if defined(__SSE2__)
#include <immintrin.h>
#endif

#include "tessera/isa.h"
#include "tessera/raster.h"


namespace tessera {
inline namespace TESSERA_ISA_NAMESPACE {

#if defined(__AVX512F__)
#define TESSERA_SIMD_LANES 16
#elif defined(__AVX__)
#define TESSERA_SIMD_LANES 8
#else
#define TESSERA_SIMD_LANES 4
#endif
inline constexpr int kSimdLanes = TESSERA_SIMD_LANES;
static_assert(kBatchLanes % kSimdLanes == 0, "a batch is a whole number of SIMD steps");

typedef float VFloat __attribute__((vector_size(4 * TESSERA_SIMD_LANES)));
typedef int32_t VInt __attribute__((vector_size(4 * TESSERA_SIMD_LANES)));  // also the mask type of VFloat compares

#define TESSERA_INLINE inline __attribute__((always_inline))

// pow(x, y) for x in [0, 1], y >= 0 (the specular term).
enum class PowMode : uint8_t {
    Libm,    // std::pow per lane
    Poly6,   // exp2/log2 polynomials: <= 2.5e-6 relative, 1.5e-7 absolute (the default)
    Poly4,   // <= 9e-5 relative, 4e-5 absolute
    Poly2,   // <= 1e-2 relative, 6.4e-3 absolute (measured in tests/stability_test.cpp)
};
// 1/sqrt(x) in normalizations.
enum class RsqrtMode : uint8_t {
    Exact,   // 1 / sqrt(x)
    Newton,  // hardware estimate + one Newton step, ~2e-7 relative
    Fast,    // hardware estimate alone (rsqrt14 on AVX-512: 6e-5, rsqrtps: 3.7e-4)
};

// --- scalar (double) overloads ---------------------------------------------------------------
inline double select(bool m, double a, double b) { return m ? a : b; }
inline double vmax(double a, double b) { return a > b ? a : b; }
inline double vmin(double a, double b) { return a < b ? a : b; }
inline double vsqrt(double a) { return std::sqrt(a); }
template <RsqrtMode>
inline double vrsqrt(double a) { return 1.0 / std::sqrt(a); }
template <PowMode>
inline double vpow(double x, double y) { return std::pow(x, y); }  // pow(0, 0) = 1, pow(0, y > 0) = 0
inline bool anyTrue(bool m) { return m; }

// --- VFloat overloads ------------------------------------------------------------------------
TESSERA_INLINE VFloat splat(float v) { return VFloat{} + v; }
TESSERA_INLINE VFloat select(VInt m, VFloat a, VFloat b) { return m ? a : b; }
TESSERA_INLINE VFloat vmax(VFloat a, VFloat b) { return a > b ? a : b; }
TESSERA_INLINE VFloat vmin(VFloat a, VFloat b) { return a < b ? a : b; }
TESSERA_INLINE bool anyTrue(VInt m) {
    VInt zero{};
    return std::memcmp(&m, &zero, sizeof m) != 0;
}

// GCC 12 warns that _mm512_undefined_ps() inside the AVX-512 intrinsics is uninitialized (GCC PR 105593).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
TESSERA_INLINE VFloat vsqrt(VFloat a) {
    VFloat r;
#if defined(__AVX512F__)
    _mm512_storeu_ps(reinterpret_cast<float*>(&r), _mm512_sqrt_ps(_mm512_loadu_ps(reinterpret_cast<const float*>(&a))));
#elif defined(__AVX__)
    _mm256_storeu_ps(reinterpret_cast<float*>(&r), _mm256_sqrt_ps(_mm256_loadu_ps(reinterpret_cast<const float*>(&a))));
#elif defined(__SSE2__)
    _mm_storeu_ps(reinterpret_cast<float*>(&r), _mm_sqrt_ps(_mm_loadu_ps(reinterpret_cast<const float*>(&a))));
#else
    for (int i = 0; i < kSimdLanes; ++i) r[i] = std::sqrt(a[i]);
#endif
    return r;
}

TESSERA_INLINE VFloat rsqrtEstimate(VFloat a) {
    VFloat r;
#if defined(__AVX512F__)
    _mm512_storeu_ps(reinterpret_cast<float*>(&r), _mm512_rsqrt14_ps(_mm512_loadu_ps(reinterpret_cast<const float*>(&a))));
#elif defined(__AVX__)
    _mm256_storeu_ps(reinterpret_cast<float*>(&r), _mm256_rsqrt_ps(_mm256_loadu_ps(reinterpret_cast<const float*>(&a))));
#elif defined(__SSE2__)
    _mm_storeu_ps(reinterpret_cast<float*>(&r), _mm_rsqrt_ps(_mm_loadu_ps(reinterpret_cast<const float*>(&a))));
#else
    for (int i = 0; i < kSimdLanes; ++i) r[i] = 1.0f / std::sqrt(a[i]);
#endif
    return r;
}

#pragma GCC diagnostic pop

// Callers guard a == 0 and a == inf themselves (the estimate's Newton step would give NaN there).
template <RsqrtMode M>
TESSERA_INLINE VFloat vrsqrt(VFloat a) {
    if constexpr (M == RsqrtMode::Exact) {
        return 1.0f / vsqrt(a);
    } else if constexpr (M == RsqrtMode::Newton) {
        const VFloat y = rsqrtEstimate(a);
        return y * (1.5f - 0.5f * ((a * y) * y));  // not (0.5 * a): below 2^-125 FTZ would flush it
    } else {
        return rsqrtEstimate(a);
    }
}

// log2(x) for x > 0 normal: x = 2^e * m with m in [sqrt(1/2), sqrt(2)), ln(m) = 2 atanh(t),
// t = (m - 1)/(m + 1), |t| < 0.172; the odd series is truncated after `terms` terms.
template <int kTerms>
TESSERA_INLINE VFloat log2Poly(VFloat x) {
    const VInt bits = (VInt)x;
    VInt e = ((bits >> 23) & 0xff) - 127;
    VFloat m = (VFloat)((bits & 0x007fffff) | 0x3f800000);
    const VInt big = m > 1.41421356f;
    m = big ? m * 0.5f : m;
    e -= big;  // big is -1 where true
    const VFloat t = (m - 1.0f) / (m + 1.0f), t2 = t * t;
    VFloat series = splat(0.0f);
    for (int k = kTerms - 1; k >= 1; --k) series = (series + 1.0f / float(2 * k + 1)) * t2;
    const VFloat lnM = 2.0f * t * (1.0f + series);
    return __builtin_convertvector(e, VFloat) + lnM * 1.44269504088896341f;
}

// 2^z: z = n + f with n = round(z), |f| <= 1/2, 2^f = e^(f ln 2) by its Taylor series up to degree
// kDegree. Results below 2^-126 are flushed to 0 (the render threads run with FTZ anyway).
template <int kDegree>
TESSERA_INLINE VFloat exp2Poly(VFloat z) {
    const VInt underflow = z < -126.0f;
    z = vmin(vmax(z, splat(-126.0f)), splat(127.0f));
    const VFloat n = (z + 12582912.0f) - 12582912.0f;  // round to nearest (1.5 * 2^23 trick)
    const VFloat u = (z - n) * 0.69314718055994531f;
    VFloat p = splat(1.0f);
    for (int k = kDegree; k >= 1; --k) p = 1.0f + p * u * (1.0f / float(k));
    const VFloat scale = (VFloat)((__builtin_convertvector(n, VInt) + 127) << 23);
    return underflow ? splat(0.0f) : p * scale;
}

template <PowMode M>
TESSERA_INLINE VFloat vpow(VFloat x, VFloat y) {
    const VFloat zeroBase = select(y == 0.0f, splat(1.0f), splat(0.0f));  // 0^0 = 1, 0^y = 0
    if constexpr (M == PowMode::Libm) {
        VFloat r;
        for (int i = 0; i < kSimdLanes; ++i) r[i] = std::pow(x[i], y[i]);
        return r;
    } else {
        constexpr int kLogTerms = M == PowMode::Poly6 ? 4 : M == PowMode::Poly4 ? 3 : 2;
        constexpr int kExpDegree = M == PowMode::Poly6 ? 6 : M == PowMode::Poly4 ? 4 : 2;
        const VInt positive = x > 0.0f;
        const VFloat safeX = select(positive, x, splat(1.0f));
        return select(positive, exp2Poly<kExpDegree>(y * log2Poly<kLogTerms>(safeX)), zeroBase);
    }
}

}  // namespace TESSERA_ISA_NAMESPACE
}  // namespace tessera
