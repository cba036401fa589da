// Lane math for shaders written once over the lane type: `double` (the scalar double-precision
// reference) or VFloat (float lanes as wide as the translation unit's registers: 16 with AVX-512,
// 8 with AVX, 4 with SSE and NEON; a 16-fragment batch is shaded in 16 / kSimdLanes steps). Native width
// matters: GCC 12 scalarizes compares and selects of vectors wider than the target's registers.
// No -ffast-math: NaN and Inf keep IEEE semantics, and every guard below is written for them.
#pragma once
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <type_traits>

#if defined(__SSE2__)
#include <immintrin.h>
#elif defined(__ARM_NEON)
#include <arm_neon.h>
#endif

#include "tessera/detail/isa.h"
#include "tessera/precision.h"
#include "tessera/shader.h"  // kBatchLanes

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

// The instruction set's own vector type and intrinsic prefix, for what GCC's vector extensions do not
// express: TESSERA_NATIVE(max_ps) is _mm512_max_ps, _mm256_max_ps or _mm_max_ps. (VFloat and
// NativeFloat convert to each other by a cast, at no cost.)
#if defined(__AVX512F__)
using NativeFloat = __m512;
#define TESSERA_NATIVE(op) _mm512_##op
#elif defined(__AVX__)
using NativeFloat = __m256;
#define TESSERA_NATIVE(op) _mm256_##op
#elif defined(__SSE2__)
using NativeFloat = __m128;
#define TESSERA_NATIVE(op) _mm_##op
#endif

#define TESSERA_INLINE inline __attribute__((always_inline))

// --- scalar (double) overloads ---------------------------------------------------------------
inline double select(bool m, double a, double b) { return m ? a : b; }
inline double vmax(double a, double b) { return a > b ? a : b; }
inline double vmin(double a, double b) { return a < b ? a : b; }
inline double vsqrt(double a) { return std::sqrt(a); }
template <RsqrtMode>
inline double vrsqrt(double a) {
    return 1.0 / std::sqrt(a);
}
template <RsqrtMode>
inline double vrcp(double a) {
    return 1.0 / a;
}
template <PowMode>
inline double vpow(double x, double y) {
    return std::pow(x, y);
}  // pow(0, 0) = 1, pow(0, y > 0) = 0
inline bool anyTrue(bool m) { return m; }
inline bool allTrue(bool m) { return m; }
inline uint32_t greaterBits(double a, double b) { return a > b; }
inline uint32_t lessBits(double a, double b) { return a < b; }
inline uint32_t equalBits(double a, double b) { return a == b; }

// --- VFloat overloads ------------------------------------------------------------------------
TESSERA_INLINE VFloat splat(float v) { return VFloat{} + v; }
TESSERA_INLINE VFloat select(VInt m, VFloat a, VFloat b) { return m ? a : b; }
// a > b ? a : b and a < b ? a : b, as maxps/minps define them (NaN or equal lanes give b). GCC 12
// compiles the vector-extension form to a compare and a blend, twice the instructions and latency.
// (GCC 12 warns inside _mm512_max_ps as in vsqrt below, PR 105593.)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#if !defined(__clang__)  // a GCC-only warning
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
TESSERA_INLINE VFloat vmax(VFloat a, VFloat b) {
#if defined(__SSE2__)
    return (VFloat)TESSERA_NATIVE(max_ps)((NativeFloat)a, (NativeFloat)b);
#else
    return a > b ? a : b;
#endif
}
TESSERA_INLINE VFloat vmin(VFloat a, VFloat b) {
#if defined(__SSE2__)
    return (VFloat)TESSERA_NATIVE(min_ps)((NativeFloat)a, (NativeFloat)b);
#else
    return a < b ? a : b;
#endif
}
#pragma GCC diagnostic pop

// The mask type of lane type V: one bool for the scalar reference, a VInt compare result for VFloat.
template <class V>
using LaneMask = decltype(V{} > V{});

TESSERA_INLINE VFloat loadFloats(const float* p) {
    VFloat v;
    std::memcpy(&v, p, sizeof v);
    return v;
}
TESSERA_INLINE VInt loadInts(const uint32_t* p) {
    VInt v;
    std::memcpy(&v, p, sizeof v);
    return v;
}
TESSERA_INLINE void storeFloats(float* p, VFloat v) { std::memcpy(p, &v, sizeof v); }
TESSERA_INLINE void storeInts(uint32_t* p, VInt v) { std::memcpy(p, &v, sizeof v); }

// p[index[i]] in every lane (a hardware gather with AVX2 and AVX-512). (GCC 12 warns inside the AVX-512
// intrinsic as in vsqrt below, PR 105593.)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#if !defined(__clang__)  // a GCC-only warning
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
TESSERA_INLINE VFloat gatherFloats(const float* p, VInt index) {
#if defined(__AVX512F__)
    return (VFloat)_mm512_i32gather_ps((__m512i)index, p, 4);
#elif defined(__AVX2__)
    return (VFloat)_mm256_i32gather_ps(p, (__m256i)index, 4);
#else
    VFloat r;
    for (int i = 0; i < kSimdLanes; ++i) r[i] = p[index[i]];
    return r;
#endif
}
// p[index[i]] into first and p[index[i] + 1] into second: one 8-byte gather per pair, half the elements of
// two 4-byte gathers.
TESSERA_INLINE void gatherFloatPairs(const float* p, VInt index, VFloat& first, VFloat& second) {
#if defined(__AVX512F__)
    const __m512i i = (__m512i)index;
    const __m512 low = _mm512_castpd_ps(_mm512_i32gather_pd(_mm512_castsi512_si256(i), p, 4));  // lanes 0-7
    const __m512 high = _mm512_castpd_ps(_mm512_i32gather_pd(_mm512_extracti64x4_epi64(i, 1), p, 4));  // 8-15
    const __m512i even = _mm512_setr_epi32(0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30);
    first = (VFloat)_mm512_permutex2var_ps(low, even, high);
    second = (VFloat)_mm512_permutex2var_ps(low, _mm512_add_epi32(even, _mm512_set1_epi32(1)), high);
#elif defined(__AVX2__)
    const __m256i i = (__m256i)index;
    const __m256 low = _mm256_castpd_ps(_mm256_i32gather_pd((const double*)p, _mm256_castsi256_si128(i), 4));
    const __m256 high = _mm256_castpd_ps(_mm256_i32gather_pd((const double*)p, _mm256_extracti128_si256(i, 1), 4));
    // Per 128-bit half: (low 0, low 2, high 0, high 2), then the halves' middle quarters exchanged.
    first = (VFloat)_mm256_permute4x64_pd(_mm256_castps_pd(_mm256_shuffle_ps(low, high, _MM_SHUFFLE(2, 0, 2, 0))),
                                          _MM_SHUFFLE(3, 1, 2, 0));
    second = (VFloat)_mm256_permute4x64_pd(_mm256_castps_pd(_mm256_shuffle_ps(low, high, _MM_SHUFFLE(3, 1, 3, 1))),
                                           _MM_SHUFFLE(3, 1, 2, 0));
#else
    for (int k = 0; k < kSimdLanes; ++k) first[k] = p[index[k]], second[k] = p[index[k] + 1];
#endif
}
#pragma GCC diagnostic pop

// {0, 1, ..., kSimdLanes - 1}
TESSERA_INLINE VInt laneIndex() {
    VInt v;
    for (int i = 0; i < kSimdLanes; ++i) v[i] = i;
    return v;
}

// Bit i of the result is lane i of m (all-ones lanes are true).
TESSERA_INLINE uint32_t bitmask(VInt m) {
#if defined(__AVX512F__) && defined(__AVX512DQ__)
    return uint32_t(_mm512_movepi32_mask((__m512i)m));
#elif defined(__AVX__)
    return uint32_t(_mm256_movemask_ps((__m256)m));
#elif defined(__SSE2__)
    return uint32_t(_mm_movemask_ps((__m128)m));
#elif defined(__ARM_NEON)
    const int32x4_t shift = {0, 1, 2, 3};  // each lane's sign bit moved to bit i, then summed
    return vaddvq_u32(vshlq_u32(vshrq_n_u32((uint32x4_t)m, 31), shift));
#else
    uint32_t bits = 0;
    for (int i = 0; i < kSimdLanes; ++i) bits |= uint32_t(m[i] != 0) << i;
    return bits;
#endif
}
// For compare results (lanes 0 or all-ones): a mask test (kortest, movmsk), not a memory compare.
TESSERA_INLINE bool anyTrue(VInt m) { return bitmask(m) != 0; }
TESSERA_INLINE bool allTrue(VInt m) { return bitmask(m) == (uint32_t(1) << kSimdLanes) - 1; }

// The bits (bit i = lane i) of a > b, a < b, a == b (false for NaN), for branches that need no vector
// of the result: with AVX-512 the compare writes a mask register that is tested as it is, where GCC 12
// turns bitmask(a > b) into a vector of the mask and back (vpmovm2d, vpmovd2m).
template <class V>
inline constexpr uint32_t kAllLanes = std::is_same_v<V, double> ? 1u : (uint32_t(1) << kSimdLanes) - 1;
#if defined(__AVX512F__)
TESSERA_INLINE uint32_t greaterBits(VFloat a, VFloat b) { return _mm512_cmp_ps_mask((__m512)a, (__m512)b, _CMP_GT_OQ); }
TESSERA_INLINE uint32_t lessBits(VFloat a, VFloat b) { return _mm512_cmp_ps_mask((__m512)a, (__m512)b, _CMP_LT_OQ); }
TESSERA_INLINE uint32_t equalBits(VFloat a, VFloat b) { return _mm512_cmp_ps_mask((__m512)a, (__m512)b, _CMP_EQ_OQ); }
#else
TESSERA_INLINE uint32_t greaterBits(VFloat a, VFloat b) { return bitmask(a > b); }
TESSERA_INLINE uint32_t lessBits(VFloat a, VFloat b) { return bitmask(a < b); }
TESSERA_INLINE uint32_t equalBits(VFloat a, VFloat b) { return bitmask(a == b); }
#endif

// The smallest lane (for finite lanes; callers pass no NaN). GCC 12 warns inside _mm512_reduce_min_ps
// as in vsqrt below (PR 105593).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#if !defined(__clang__)  // a GCC-only warning
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
TESSERA_INLINE float horizontalMin(VFloat v) {
#if defined(__AVX512F__)
    return _mm512_reduce_min_ps((__m512)v);
#elif defined(__AVX__)
    __m128 m = _mm_min_ps(_mm256_castps256_ps128((__m256)v), _mm256_extractf128_ps((__m256)v, 1));
    m = _mm_min_ps(m, _mm_movehl_ps(m, m));
    return _mm_cvtss_f32(_mm_min_ss(m, _mm_shuffle_ps(m, m, 1)));
#elif defined(__SSE2__)
    __m128 m = _mm_min_ps((__m128)v, _mm_movehl_ps((__m128)v, (__m128)v));
    return _mm_cvtss_f32(_mm_min_ss(m, _mm_shuffle_ps(m, m, 1)));
#elif defined(__ARM_NEON)
    return vminvq_f32((float32x4_t)v);
#else
    float r = v[0];
    for (int i = 1; i < kSimdLanes; ++i) r = v[i] < r ? v[i] : r;
    return r;
#endif
}
#pragma GCC diagnostic pop

// Lane i is true where bit (first + i) of bits is set.
TESSERA_INLINE VInt lanesOf(uint32_t bits, int first) {
    const VInt bit = VInt{} + 1;
    return ((VInt{} + int32_t(bits >> first)) & (bit << laneIndex())) != 0;
}

// --- written once over the lane type V (double or VFloat) --------------------------------------
// The lanes a batch of scalar type S runs in: VFloat steps for float, one double at a time for double.
template <class S>
using Lanes = std::conditional_t<std::is_same_v<S, float>, VFloat, S>;
template <class S>
inline constexpr int kLanesPerStep = std::is_same_v<S, float> ? kSimdLanes : 1;

template <class V>
TESSERA_INLINE V broadcast(float f) {
    if constexpr (std::is_same_v<V, double>)
        return double(f);
    else
        return splat(f);
}

// Pixel offsets within the 4x4 block of the step starting at batch lane `base`.
template <class V>
TESSERA_INLINE V blockLaneX(int base) {
    if constexpr (std::is_same_v<V, double>)
        return double(base & 3);
    else
        return __builtin_convertvector((laneIndex() + base) & 3, VFloat);
}
template <class V>
TESSERA_INLINE V blockLaneY(int base) {
    if constexpr (std::is_same_v<V, double>)
        return double(base >> 2);
    else
        return __builtin_convertvector((laneIndex() + base) >> 2, VFloat);
}

// Lanes of the step starting at batch lane `base` whose bit is set in bits.
template <class V>
TESSERA_INLINE LaneMask<V> laneMaskOf(uint32_t bits, int base) {
    if constexpr (std::is_same_v<V, double>)
        return ((bits >> base) & 1) != 0;
    else
        return lanesOf(bits, base);
}

// Writes v to the lanes of dst selected by take.
inline void storeLanes(double* dst, bool take, double v) {
    if (take) *dst = v;
}
inline void storeLanes(uint32_t* dst, bool take, uint32_t v) {
    if (take) *dst = v;
}
TESSERA_INLINE void storeLanes(float* dst, VInt take, VFloat v) { storeFloats(dst, select(take, v, loadFloats(dst))); }
TESSERA_INLINE void storeLanes(uint32_t* dst, VInt take, uint32_t v) {
    storeInts(dst, take ? VInt{} + int32_t(v) : loadInts(dst));
}

// GCC 12 warns that _mm512_undefined_ps() inside the AVX-512 intrinsics is uninitialized (GCC PR 105593),
// down to exp2Poly.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#if !defined(__clang__)  // a GCC-only warning
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
TESSERA_INLINE VFloat vsqrt(VFloat a) {
#if defined(__SSE2__)
    return (VFloat)TESSERA_NATIVE(sqrt_ps)((NativeFloat)a);
#elif defined(__ARM_NEON)
    return (VFloat)vsqrtq_f32((float32x4_t)a);
#else
    VFloat r;
    for (int i = 0; i < kSimdLanes; ++i) r[i] = std::sqrt(a[i]);
    return r;
#endif
}

// The hardware estimates: rsqrt14 / rcp14 on AVX-512 (2^-14 relative), rsqrtps / rcpps on SSE and AVX
// (1.5 * 2^-12). NEON's are about 2^-8, so one step of its own Newton instructions follows (about 2^-16):
// frsqrts(a, y * y) = (3 - a y^2) / 2 and frecps(a, y) = 2 - a y are defined as 1.5 and 2 for 0 * inf,
// which keeps 1/sqrt(0) = 1/0 = inf and 1/sqrt(inf) = 1/inf = 0 as the x86 estimates give them.
TESSERA_INLINE VFloat rsqrtEstimate(VFloat a) {
#if defined(__AVX512F__)
    return (VFloat)_mm512_rsqrt14_ps((NativeFloat)a);
#elif defined(__SSE2__)
    return (VFloat)TESSERA_NATIVE(rsqrt_ps)((NativeFloat)a);
#elif defined(__ARM_NEON)
    const float32x4_t x = (float32x4_t)a, y = vrsqrteq_f32(x);
    return (VFloat)vmulq_f32(y, vrsqrtsq_f32(x, vmulq_f32(y, y)));
#else
    VFloat r;
    for (int i = 0; i < kSimdLanes; ++i) r[i] = 1.0f / std::sqrt(a[i]);
    return r;
#endif
}

TESSERA_INLINE VFloat rcpEstimate(VFloat a) {
#if defined(__AVX512F__)
    return (VFloat)_mm512_rcp14_ps((NativeFloat)a);
#elif defined(__SSE2__)
    return (VFloat)TESSERA_NATIVE(rcp_ps)((NativeFloat)a);
#elif defined(__ARM_NEON)
    const float32x4_t x = (float32x4_t)a, y = vrecpeq_f32(x);
    return (VFloat)vmulq_f32(y, vrecpsq_f32(x, y));
#else
    VFloat r;
    for (int i = 0; i < kSimdLanes; ++i) r[i] = 1.0f / a[i];
    return r;
#endif
}

// 1/x for x in (0, inf]: inf gives (nearly) 0 in every mode (the Newton step alone would give NaN there).
template <RsqrtMode M>
TESSERA_INLINE VFloat vrcp(VFloat a) {
    if constexpr (M == RsqrtMode::Exact) {
        return 1.0f / a;
    } else {
        const VFloat x = vmin(a, splat(std::numeric_limits<float>::max())), y = rcpEstimate(x);
        if constexpr (M == RsqrtMode::Newton)
            return y + y * (1.0f - x * y);
        else
            return y;
    }
}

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

// log2(x) for x > 0 normal (x = 0 gives about -127, finite): x = 2^e * m, m in [sqrt(1/2), sqrt(2)), ln(m) = 2
// atanh(t), t = (m - 1)/(m + 1), |t| < 0.172; the odd series is truncated after `terms` terms and evaluated by Horner
// in t^2, with 2 / ln(2) folded into its coefficients. The split needs no compare: offset by the bits of sqrt(1/2), the
// exponent field is e and the rest, offset back, is m's bits.
// Like exp2Poly below, every instruction set computes it with the same operations in the same order, so that levels
// which fuse the same multiply-adds (AVX2 and AVX-512) get the same bits.
template <int kTerms>
TESSERA_INLINE VFloat log2Poly(VFloat x) {
    constexpr int32_t kSqrtHalfBits = 0x3f3504f3;  // sqrt(1/2) rounded down: m < sqrt(2) stays below the series' bound
    const VInt offset = (VInt)x - kSqrtHalfBits;
    const VInt e = offset >> 23;  // arithmetic: x < sqrt(1/2) gives e < 0
    const VFloat m = (VFloat)((offset & 0x007fffff) + kSqrtHalfBits);
    // An IEEE divide: an estimate refined by a Newton step gives different bits on each instruction set.
    const VFloat t = (m - 1.0f) / (m + 1.0f), t2 = t * t;
    constexpr double kTwoOverLn2 = 2.88539008177792681;
    VFloat series = splat(float(kTwoOverLn2 / (2 * kTerms - 1)));
    for (int k = kTerms - 2; k >= 0; --k) series = series * t2 + float(kTwoOverLn2 / (2 * k + 1));
    return __builtin_convertvector(e, VFloat) + t * series;
}

// 2^z: z = n + f with n = round(z), |f| <= 1/2, 2^f = e^(f ln 2) by its Taylor series up to degree
// kDegree with ln(2)^k / k! as coefficients, in Estrin's scheme (powers of f^2: a shorter dependency
// chain than Horner's, which bounds the light loop below AVX-512). Results below 2^-126 are denormal or
// 0 (0 under the render threads' flush-to-zero). The same operations on every instruction set, for the
// same bits (log2Poly above); bench/light_loop_bench.cpp shows the cost per fragment-light
// (docs/performance-log.md has the figures).
template <int kDegree>
TESSERA_INLINE VFloat exp2Poly(VFloat z) {
    constexpr auto coefficient = [](int k) {
        double c = 1;
        for (int i = 1; i <= k; ++i) c *= 0.69314718055994531 / i;
        return float(c);
    };
    // Clamped to [-127, 127]: n = -127 makes the scale's exponent field 0, so the result is 0.
    z = vmin(vmax(z, splat(-127.0f)), splat(127.0f));
#if defined(__AVX512F__)
    const VFloat n = (VFloat)_mm512_roundscale_ps((NativeFloat)z, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
#elif defined(__SSE4_1__)
    const VFloat n = (VFloat)TESSERA_NATIVE(round_ps)((NativeFloat)z, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
#elif defined(__ARM_NEON)
    const VFloat n = (VFloat)vrndnq_f32((float32x4_t)z);
#else
    const VFloat n = (z + 12582912.0f) - 12582912.0f;  // round to nearest even (1.5 * 2^23 trick), as the above
#endif
    const VFloat f = z - n, f2 = f * f;
    // p = sum c_k f^k as sum over pairs (c_2j + c_2j+1 f) f^2j, the highest pair first.
    VFloat p = kDegree % 2 ? coefficient(kDegree - 1) + f * coefficient(kDegree) : splat(coefficient(kDegree));
    for (int k = (kDegree % 2 ? kDegree - 3 : kDegree - 2); k >= 0; k -= 2)
        p = (coefficient(k) + f * coefficient(k + 1)) + f2 * p;
    const VFloat scale = (VFloat)((__builtin_convertvector(n, VInt) + 127) << 23);
    return p * scale;
}

#pragma GCC diagnostic pop

// encodeUnorm8 (framebuffer.h) on lanes: clamp to [0, 1] (NaN -> 0), then floor(c * 255 + 1/2) of the
// exact product (ties up). AVX-512 rounds the FMA y = c * 255 + 1/2 toward -inf, which keeps the exact
// value's floor (that integer is a float <= the exact value). With FMA only, y is rounded to nearest;
// its floor k is the answer or one above it (when y rounded up onto the integer k), and the sign of
// c * 255 + (1/2 - k), again one rounding of an exact value, tells which (NEON always has FMA). Without
// FMA, lane by lane in double.
TESSERA_INLINE VInt encodeUnorm8(VFloat value) {
    const VFloat c = vmin(vmax(value, splat(0.0f)), splat(1.0f));
#if defined(__AVX512F__)
    const VFloat y = (VFloat)_mm512_fmadd_round_ps((__m512)c, _mm512_set1_ps(255.0f), _mm512_set1_ps(0.5f),
                                                   _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
    return __builtin_convertvector(y, VInt);  // y >= 1/2: truncation is floor
#elif (defined(__FMA__) && defined(__AVX__)) || defined(__ARM_NEON)
    const auto fma = [](VFloat a, VFloat b, VFloat d) {  // a * b + d, rounded once
#if defined(__ARM_NEON)
        return (VFloat)vfmaq_f32((float32x4_t)d, (float32x4_t)a, (float32x4_t)b);
#else
        return (VFloat)TESSERA_NATIVE(fmadd_ps)((NativeFloat)a, (NativeFloat)b, (NativeFloat)d);
#endif
    };
    const VInt k = __builtin_convertvector(fma(c, splat(255.0f), splat(0.5f)), VInt);  // y >= 1/2: truncation is floor
    const VInt over = fma(c, splat(255.0f), 0.5f - __builtin_convertvector(k, VFloat)) < 0.0f;
    return k + over;  // over is -1 where true
#else
    VInt r;
    for (int i = 0; i < kSimdLanes; ++i) r[i] = int32_t(double(c[i]) * 255.0 + 0.5);
    return r;
#endif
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
        // log2Poly(0) is finite (about -127), so x = 0 runs through unguarded and is replaced at the end.
        return select(x > 0.0f, exp2Poly<kExpDegree>(y * log2Poly<kLogTerms>(x)), zeroBase);
    }
}

}  // namespace TESSERA_ISA_NAMESPACE
}  // namespace tessera
