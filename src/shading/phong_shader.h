// The Phong fragment shader behind renderPhong (tessera/phong.h), written once over the lane type:
// VFloat (native-width float lanes) for the fast path, double for the reference. Lights that cannot reach a tile are
// culled per tile (beginTile); the specialized loop runs one loop per light type, so a scene without spotlights runs no
// cone code and directional lights run no attenuation, and specular/texture/emissive work is skipped where the material
// has none.
#pragma once
#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <span>
#include <type_traits>
#include <vector>

#include "tessera/phong.h"
#include "tessera/detail/render.h"
#include "tessera/detail/shadow.h"
#include "tessera/detail/simd.h"
#include "shading/shadow_rays.h"

namespace tessera {

// Lights of a frame, sorted by type (directional, point, spot), with per-light constants precomputed.
struct PhongLight {
    float position[3];
    float toLight[3];   // directional: -normalize(direction)
    float spotAxis[3];  // spot: normalize(direction)
    float ambient[3], diffuse[3], specular[3];
    float constant, linear, quadratic;
    float invRange;             // 1/range, 0 = unbounded
    float cosOuter, spotScale;  // spot: s = clamp((cd - cosOuter) * spotScale, 0, 1)
    float reach;                // distance beyond which the light adds < epsilon (inf = everywhere)
    LightType type;
    uint32_t source;  // index in the frame's lights (frameLights)
    // Shadows: diffuse and specular times visibility, from a map (fast path) or from rays (reference); null: none.
    const ShadowMap* shadowMap;
    const ShadowRays* shadowRays;
};

// Everything the Phong shader reads, prepared once per frame (compiled, phong.cpp).
struct PhongFrame {
    const Scene* scene = nullptr;
    std::vector<PhongLight> lights;          // sorted by type
    uint32_t firstPoint = 0, firstSpot = 0;  // type boundaries in lights
    glm::dvec3 eye{0.0};
    glm::dmat4 worldFromClip{1.0};  // for per-tile frusta
    int width = 0, height = 0;
    float cullEpsilon = 0;  // contribution bound for culling lights without range
    // Sum over tiles of visible pixels x tile lights. On a line of its own: every tile adds to it, from
    // either thread, and the fields above are read per tile.
    alignas(64) mutable std::atomic<uint64_t> fragmentLights{0};
};

// Lights whose reach sphere intersects the tile's world-space bounds, per type (compiled, phong.cpp).
// Unlit spot lights are those whose cone misses the tile: their spot factor is exactly 0 there, so
// only their ambient term att * La is evaluated (the contract's spot * (diffuse + specular) is 0).
struct PhongTileLights {
    std::vector<uint32_t> lights;  // indices into PhongFrame::lights: directional, point, spot, unlit spot
    uint32_t pointBegin = 0, spotBegin = 0, unlitBegin = 0;
};
// Off: every light, none unlit (the generic baseline and the light-loop benchmarks); Reach: lights out of
// reach dropped (the reference, which evaluates every cone); ReachAndCones: unlit spots separated too.
enum class TileCulling { Off, Reach, ReachAndCones };
void cullLightsForTile(const PhongFrame& frame, const TileInfo& tile, TileCulling culling, PhongTileLights& out);

// lights: the frame's (frameLights, scene.h), in world space.
void preparePhongFrame(const Scene& scene, std::span<const Light> lights, const Camera& camera, int width, int height,
                       float cullEpsilon, PhongFrame& out);

// Bilinear / trilinear texture lookup with glTF wrap modes; lod from the UV derivatives (texels).
template <class T>
glm::vec<4, T> sampleTexture(const Texture& texture, T u, T v, T dudx, T dvdx, T dudy, T dvdy);

inline namespace TESSERA_ISA_NAMESPACE {

template <class V>
struct Vec3 {
    V x, y, z;
};
template <class V>
inline V dot(const Vec3<V>& a, const Vec3<V>& b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}

// Lane-generic per-light terms, accumulated as sum(att*La), sum(att*spot*Ld*NdotL), sum(att*spot*Ls*pow).
template <class V>
struct LightSums {
    Vec3<V> ambient, diffuse, specular;
};

// The scalar a lane holds: double for the reference, float for VFloat.
template <class V>
using LaneScalar = std::conditional_t<std::is_same_v<V, double>, double, float>;

enum class LoopKind { Directional, Point, Spot, Generic };

// Shininess as an integer exponent for powInteger, or kNotInteger.
inline constexpr uint32_t kNotInteger = ~0u;

// x[k]^n by repeated squaring; x^0 = 1. Within n ulps (each squaring doubles the base's relative error):
// 1.1e-6 at n = 32, closer than Poly6, up to 1e-5 at n = 256 (tests/simd/simd_test.cpp).
// In place, for kCount values at once: their multiplications interleave. The product starts at the
// lowest set bit's power and no square follows the highest: x^32 is 5 multiplications, x^48 six.
template <int kCount, class V>
TESSERA_INLINE void powInteger(V (&x)[kCount], uint32_t n) {
    if (n == 0) {
        for (int k = 0; k < kCount; ++k) x[k] = broadcast<V>(1.0f);
        return;
    }
    for (; !(n & 1); n >>= 1)
        for (int k = 0; k < kCount; ++k) x[k] = x[k] * x[k];
    V result[kCount];
    for (int k = 0; k < kCount; ++k) result[k] = x[k];
    for (n >>= 1; n; n >>= 1) {
        for (int k = 0; k < kCount; ++k) {
            x[k] = x[k] * x[k];
            if (n & 1) result[k] = result[k] * x[k];
        }
    }
    for (int k = 0; k < kCount; ++k) x[k] = result[k];
}

// The exponent powInteger takes for shininess: integer shininess up to 256 (as most Phong materials
// have) costs a few multiplications instead of a log2 and an exp2.
inline uint32_t integerExponent(float shininess) {
    return shininess >= 0.0f && shininess <= 256.0f && shininess == float(uint32_t(shininess)) ? uint32_t(shininess)
                                                                                               : kNotInteger;
}

// What the light loop reads of a fragment: position, unit normal, unit direction to the eye, 2 N.V.
template <class V>
struct LightInputs {
    Vec3<V> pos, n, view;
    V twoNdotV;
};

// The shape of the queued light loop (addTileLights), chosen with bench/light_loop_bench.cpp (figures in
// docs/performance-log.md). The first pass takes lights kLightGroup at a time (four spot lights' vectors
// spill registers), the second takes the queued specular terms kSpecularGroup at a time. Queueing
// starts at kQueueFrom lights in a tile's list: from there on it gains, while with fewer lights the
// one-by-one loop with its early outs is faster.
template <LoopKind kKind>
inline constexpr int kLightGroup = kKind == LoopKind::Spot ? 2 : 4;
inline constexpr int kSpecularGroup = 4;
inline constexpr size_t kQueueFrom = 32;
// Only the default math queues: the other modes exist for the error-against-time report, and a
// queued copy of each of them made the sanitizer build of the kernels take 2x as long.
template <bool kSpecialized, PowMode P, RsqrtMode R>
inline constexpr bool kQueued = kSpecialized&& P == kDefaultPow&& R == kDefaultRsqrt;

// The material's specular exponent, prepared per fragment batch.
template <class V>
struct SpecularPower {
    V shininess;
    uint32_t exponent;  // for powInteger, or kNotInteger
    float rDotVFloor;   // pow(R.V, shininess) != 0 where R.V > rDotVFloor
};

// The specular work of one light, deferred by the first pass (addLights) to the second (addSpecular):
// pow's base and the weight pow's result is multiplied by.
template <class V>
struct DeferredSpecular {
    V rDotV;
    V weight;  // spot * att where lit, 0 elsewhere
    const PhongLight* light;
};

// The lights whose specular term some lane needs; flushed by addSpecular when full and at the end.
template <class V>
struct SpecularQueue {
    static constexpr int kCapacity = 32;  // 6 KiB of VFloat lanes with AVX-512: stays in L1
    DeferredSpecular<V> items[kCapacity];
    int count = 0;
};

// The second pass: the specular terms of kCount queued lights, pow's long chains side by side.
template <PowMode P, int kCount, class V>
TESSERA_INLINE void addSpecular(const DeferredSpecular<V>* item, const SpecularPower<V>& p, LightSums<V>& sum) {
    V power[kCount];
    for (int k = 0; k < kCount; ++k) power[k] = item[k].rDotV;
    if (p.exponent != kNotInteger) {
        powInteger(power, p.exponent);
    } else {
        for (int k = 0; k < kCount; ++k) power[k] = vpow<P>(power[k], p.shininess);
    }
    for (int k = 0; k < kCount; ++k) {
        const V weight = power[k] * item[k].weight;
        sum.specular.x += weight * item[k].light->specular[0];
        sum.specular.y += weight * item[k].light->specular[1];
        sum.specular.z += weight * item[k].light->specular[2];
    }
}

// Whether every lane's squared distance d^2 to the light is in (0, inf): no fragment at the light, none
// so far away that d^2 overflowed (the common case, tested without a vector of masks).
template <class V>
TESSERA_INLINE bool awayFromLight(V d2) {
    return (greaterBits(d2, broadcast<V>(0.0f)) & lessBits(d2, broadcast<V>(std::numeric_limits<float>::infinity()))) ==
           kAllLanes<V>;
}

// The distance to a point or spot light from d^2 = |d|^2: 0 at the light, FLT_MAX where d^2 overflowed.
// away: awayFromLight(d2), which the caller may need as well.
template <class V>
TESSERA_INLINE V lightDistance(V d2, V inv, bool away) {
    const V dist = d2 * inv;  // inv = rsqrt(d2)
    if (!away) [[unlikely]] {
        const auto atLight = d2 <= 0.0f, huge = d2 >= std::numeric_limits<float>::infinity();
        return select(huge, broadcast<V>(std::numeric_limits<float>::max()), select(atLight, broadcast<V>(0.0f), dist));
    }
    return dist;
}

// d^2 for attenuation: FLT_MAX where it overflowed, so that a zero coefficient times it is 0, not NaN
// (0 * inf), and the attenuation of a light with l or q > 0 goes to 0 there.
template <class V>
TESSERA_INLINE V finiteDistance2(V d2) {
    return vmin(d2, broadcast<V>(std::numeric_limits<float>::max()));
}

// The attenuation 1/(c + l d + q d^2) of a point or spot light, times its range window if it has a
// range. Finite: at most 1e30.
template <RsqrtMode R, class V>
TESSERA_INLINE V attenuation(const PhongLight& li, V dist, V d2) {
    V att = vrcp<R>(vmax(li.constant + li.linear * dist + li.quadratic * d2, broadcast<V>(1e-30f)));
    if (li.invRange > 0) {
        const V r = dist * li.invRange, r2 = r * r;
        const V window = vmin(vmax(1.0f - r2 * r2, broadcast<V>(0.0f)), broadcast<V>(1.0f));
        att = att * (window * window);
    }
    return att;
}

// The visibility of a shadow-casting light at the lanes' points (li.shadowMap, li.shadowRays); n: unit normals
// on the shaded side.
template <class V>
TESSERA_INLINE V lightVisibility(const PhongLight& li, const Vec3<V>& pos, const Vec3<V>& n) {
    if constexpr (std::is_same_v<V, double>) {
        if (!li.shadowRays) return 1.0;
        const glm::dvec3 position(li.position[0], li.position[1], li.position[2]);
        const glm::dvec3 toLight(li.toLight[0], li.toLight[1], li.toLight[2]);
        return rayVisibility(*li.shadowRays, {pos.x, pos.y, pos.z}, {n.x, n.y, n.z}, li.type, position, toLight);
    } else {
        if (!li.shadowMap) return splat(1.0f);
        return shadowVisibilityLanes(*li.shadowMap, pos.x, pos.y, pos.z, n.x, n.y, n.z);
    }
}

// The ambient terms att * La of the tile's unlit spot lights (PhongTileLights), as addLights computes them.
template <RsqrtMode R, class V>
TESSERA_INLINE void addUnlitLights(const PhongFrame& frame, const PhongTileLights& tile, const Vec3<V>& pos,
                                   Vec3<V>& ambient) {
    for (size_t i = tile.unlitBegin; i < tile.lights.size(); ++i) {
        const PhongLight& li = frame.lights[tile.lights[i]];
        const Vec3<V> d{li.position[0] - pos.x, li.position[1] - pos.y, li.position[2] - pos.z};
        const V d2 = dot(d, d);
        const bool away = awayFromLight(d2);
        const V dist = lightDistance(d2, vrsqrt<R>(d2), away);
        const V att = attenuation<R>(li, dist, away ? d2 : finiteDistance2(d2));
        ambient.x += att * li.ambient[0];
        ambient.y += att * li.ambient[1];
        ambient.z += att * li.ambient[2];
    }
}

// The first pass over kCount lights (the contract's loop body): ambient and diffuse sums, and the
// specular term where a lane needs it, queued for the second pass (kQueue) or added at once. Each
// statement runs for all kCount lights before the next, so that their independent dependency chains
// sit side by side in the instruction stream and the out-of-order core overlaps them. kSpecular
// false: the material has Ms = 0. Generic decides the light type at run time (a plain GLSL-style
// loop, the benchmark baseline).
template <LoopKind kKind, bool kSpecular, bool kQueue, PowMode P, RsqrtMode R, int kCount, class V>
TESSERA_INLINE void addLights(const PhongLight* const* light, const LightInputs<V>& in, const SpecularPower<V>& power,
                              LightSums<V>& sum, SpecularQueue<V>& queue) {
    const Vec3<V>&pos = in.pos, &n = in.n, &view = in.view;
    const V zero = broadcast<V>(0.0f), one = broadcast<V>(1.0f);
    const auto directional = [&](int k) {
        return kKind == LoopKind::Directional ||
               (kKind == LoopKind::Generic && light[k]->type == LightType::Directional);
    };
    const auto isSpot = [&](int k) {
        return kKind == LoopKind::Spot || (kKind == LoopKind::Generic && light[k]->type == LightType::Spot);
    };
    Vec3<V> l[kCount]{};  // (initialized for Generic, where the compiler cannot see that each light sets it)
    V att[kCount], spot[kCount];
    for (int k = 0; k < kCount; ++k) {
        att[k] = spot[k] = one;
        if (directional(k))
            l[k] = {broadcast<V>(light[k]->toLight[0]), broadcast<V>(light[k]->toLight[1]),
                    broadcast<V>(light[k]->toLight[2])};
    }
    if constexpr (kKind != LoopKind::Directional) {
        Vec3<V> d[kCount]{};
        V d2[kCount]{}, dist[kCount]{};
        for (int k = 0; k < kCount; ++k) {
            if (directional(k)) continue;
            d[k] = {light[k]->position[0] - pos.x, light[k]->position[1] - pos.y, light[k]->position[2] - pos.z};
            d2[k] = dot(d[k], d[k]);
        }
        for (int k = 0; k < kCount; ++k) {
            if (directional(k)) continue;
            const V inv = vrsqrt<R>(d2[k]);
            const bool away = awayFromLight(d2[k]);
            dist[k] = lightDistance(d2[k], inv, away);
            l[k] = {d[k].x * inv, d[k].y * inv, d[k].z * inv};
            if (!away) [[unlikely]] {
                const auto atLight = d2[k] <= 0.0f;                                 // d == 0: L = N
                const auto huge = d2[k] >= std::numeric_limits<float>::infinity();  // d^2 overflowed: L -> 0, att -> 0
                l[k] = {select(atLight, n.x, select(huge, zero, l[k].x)),
                        select(atLight, n.y, select(huge, zero, l[k].y)),
                        select(atLight, n.z, select(huge, zero, l[k].z))};
                d2[k] = finiteDistance2(d2[k]);
            }
        }
        for (int k = 0; k < kCount; ++k) {
            if (directional(k)) continue;
            const PhongLight& li = *light[k];
            att[k] = attenuation<R>(li, dist[k], d2[k]);
            if (isSpot(k)) {
                const V cd = -(l[k].x * li.spotAxis[0] + l[k].y * li.spotAxis[1] + l[k].z * li.spotAxis[2]);
                const V s = vmin(vmax((cd - li.cosOuter) * li.spotScale, zero), one);
                spot[k] = s * s;
            }
        }
    }
    for (int k = 0; k < kCount; ++k) {
        const PhongLight& li = *light[k];
        sum.ambient.x += att[k] * li.ambient[0];
        sum.ambient.y += att[k] * li.ambient[1];
        sum.ambient.z += att[k] * li.ambient[2];
        const V nDotL = dot(n, l[k]);
        LaneMask<V> lit = nDotL > 0.0f;
        if constexpr (kKind == LoopKind::Spot)
            lit = lit & (spot[k] > 0.0f);  // outside the cone both terms are exactly 0
        // Added at once, a light skips the rest where no lane is lit (in a spot light's cone, often);
        // queued, it runs without branches.
        if (!kQueue &&
            !(greaterBits(nDotL, zero) & (kKind == LoopKind::Spot ? greaterBits(spot[k], zero) : kAllLanes<V>)))
            continue;
        // att is finite (<= 1e30) and so is every factor: a product may overflow to inf, never be 0 * inf.
        V attSpot = spot[k] * att[k];
        if (li.shadowMap || li.shadowRays) [[unlikely]]
            attSpot = attSpot * lightVisibility(li, pos, n);  // (the ambient term is not shadowed)
        const V diffuseWeight = vmax(nDotL, zero) * attSpot;  // 0 outside the cone and where N.L <= 0
        sum.diffuse.x += diffuseWeight * li.diffuse[0];
        sum.diffuse.y += diffuseWeight * li.diffuse[1];
        sum.diffuse.z += diffuseWeight * li.diffuse[2];
        if constexpr (kSpecular) {
            // R.V with R = 2 (N.L) N - L, as 2 (N.L)(N.V) - L.V: N.V is the fragment's.
            const V rDotV = vmax(nDotL * in.twoNdotV - dot(l[k], view), zero);
            const DeferredSpecular<V> item{rDotV, select(lit, attSpot, zero), light[k]};
            if constexpr (kQueue) {
                // Queued where a lit lane has pow(R.V, shininess) != 0, i.e. R.V > 0 unless shininess is 0.
                queue.items[queue.count] = item;
                queue.count += anyTrue(lit & (rDotV > power.rDotVFloor));
            } else {
                addSpecular<P, 1>(&item, power, sum);
            }
        }
    }
}

// The light loop over a tile's list, one loop per light type (kSpecialized) or one generic loop.
// Always inlined into its caller, so that the fragment's vectors and the sums stay in registers.
template <bool kSpecialized, bool kSpecular, bool kQueue, PowMode P, RsqrtMode R, class V>
TESSERA_INLINE void addTileLights(const PhongFrame& frame, const PhongTileLights& tile, const LightInputs<V>& in,
                                  const SpecularPower<V>& power, LightSums<V>& sum) {
    const std::vector<PhongLight>& lights = frame.lights;
    const std::span<const uint32_t> list(tile.lights);
    // A local copy: the sums stay in registers (through `sum` they might alias the lights' floats).
    LightSums<V> s = sum;
    SpecularQueue<V> queue;
    const auto flush = [&]() __attribute__((always_inline)) {
        int i = 0;
        for (; i + kSpecularGroup <= queue.count; i += kSpecularGroup)
            addSpecular<P, kSpecularGroup>(queue.items + i, power, s);
        for (; i < queue.count; ++i) addSpecular<P, 1>(queue.items + i, power, s);
        queue.count = 0;
    };
    // The lights of [begin, end) of the list, kLightGroup at a time when queueing, else one by one.
    const auto loop = [&]<LoopKind kKind>(uint32_t begin, uint32_t end) __attribute__((always_inline)) {
        constexpr int kGroup = kLightGroup<kKind>;
        const auto add = [&]<int kCount>(uint32_t i) __attribute__((always_inline)) {
            if (kQueue && queue.count + kCount > queue.kCapacity) flush();
            const PhongLight* group[kCount];
            for (int k = 0; k < kCount; ++k) group[k] = &lights[list[i + k]];
            addLights<kKind, kSpecular, kQueue, P, R, kCount>(group, in, power, s, queue);
        };
        uint32_t i = begin;
        if constexpr (kQueue)
            for (; i + kGroup <= end; i += kGroup) add.template operator()<kGroup>(i);
        for (; i < end; ++i) add.template operator()<1>(i);
    };
    if constexpr (kSpecialized) {
        loop.template operator()<LoopKind::Directional>(0, tile.pointBegin);
        loop.template operator()<LoopKind::Point>(tile.pointBegin, tile.spotBegin);
        loop.template operator()<LoopKind::Spot>(tile.spotBegin, tile.unlitBegin);
        addUnlitLights<R>(frame, tile, in.pos, s.ambient);
    } else {
        loop.template operator()<LoopKind::Generic>(0, uint32_t(list.size()));
    }
    if (kQueue) flush();
    sum = s;
}

// The queued loop, out of line: inlined next to the one-by-one loop, its register needs made the
// shader spill (7 % more instructions per fragment on the spot-light demo).
template <PowMode P, RsqrtMode R, class V>
__attribute__((noinline)) LightSums<V> addTileLightsQueued(const PhongFrame& frame, const PhongTileLights& tile,
                                                           const LightInputs<V>& in, const SpecularPower<V>& power) {
    const V zero = broadcast<V>(0.0f);
    LightSums<V> sum{{zero, zero, zero}, {zero, zero, zero}, {zero, zero, zero}};
    addTileLights<true, true, true, P, R>(frame, tile, in, power, sum);
    return sum;
}

// -v in the lanes of m.
template <class V>
TESSERA_INLINE Vec3<V> negateWhere(LaneMask<V> m, const Vec3<V>& v) {
    return {select(m, -v.x, v.x), select(m, -v.y, v.y), select(m, -v.z, v.z)};
}

// Unit vector, or fallback() where v is (near) zero; a length beyond float range gives 0, as 1/sqrt(inf)
// does. fallback is only evaluated when a lane needs it.
template <RsqrtMode R, class V, class Fallback>
TESSERA_INLINE Vec3<V> normalizeOr(const Vec3<V>& v, Fallback&& fallback, float tiny) {
    const V len2 = dot(v, v);
    const V inf = broadcast<V>(std::numeric_limits<float>::infinity());
    if ((greaterBits(len2, broadcast<V>(tiny)) & lessBits(len2, inf)) == kAllLanes<V>) [[likely]] {
        const V inv = vrsqrt<R>(len2);
        return {v.x * inv, v.y * inv, v.z * inv};
    }
    const auto ok = len2 > tiny, finite = len2 < inf;
    const Vec3<V> f = fallback();
    const V inv = select(finite, vrsqrt<R>(select(ok & finite, len2, broadcast<V>(1.0f))), broadcast<V>(0.0f));
    return {select(ok, v.x * inv, f.x), select(ok, v.y * inv, f.y), select(ok, v.z * inv, f.z)};
}

// Threshold below which an interpolated normal counts as (near) zero: |n| < 1e-6.
inline constexpr float kTinyNormal2 = 1e-12f;

// A fragment's material terms that vary per lane (docs/scene-and-lighting.md, "Real-world assets"): the
// base colour's texel times COLOR_0 (it multiplies Ma and Md), E with its texel, the occlusion factor
// of the ambient term, Ms (with a specular-glossiness texel) and the shininess.
template <class V>
struct SurfaceLanes {
    Vec3<V> base, emissive;
    V occlusion;
    Vec3<V> specular;
    V shininess;
};

// The fragment's colour from its light sums (the contract's E + Ma T ao sum(att La) + Md T sum(att spot
// Ld N.L) + Ms sum(att spot Ls pow), T the base colour's texel x COLOR_0). Surface is Vec3<V> (T only:
// E, Ms constant, ao 1) or SurfaceLanes<V>. No NaN or Inf leaves here.
template <class V, class Surface>
TESSERA_INLINE Vec3<V> combinePhong(const Material& material, LightSums<V> sum, const Surface& surface) {
    auto combine = [&] {
        Vec3<V> c;
        if constexpr (std::is_same_v<Surface, SurfaceLanes<V>>) {
            const Vec3<V>& t = surface.base;
            const V ao = surface.occlusion;
            c.x = surface.emissive.x + (material.ambient.x * t.x) * (sum.ambient.x * ao) +
                  (material.diffuse.x * t.x) * sum.diffuse.x + surface.specular.x * sum.specular.x;
            c.y = surface.emissive.y + (material.ambient.y * t.y) * (sum.ambient.y * ao) +
                  (material.diffuse.y * t.y) * sum.diffuse.y + surface.specular.y * sum.specular.y;
            c.z = surface.emissive.z + (material.ambient.z * t.z) * (sum.ambient.z * ao) +
                  (material.diffuse.z * t.z) * sum.diffuse.z + surface.specular.z * sum.specular.z;
        } else {
            const Vec3<V>& texture = surface;
            c.x = material.emissive.x + (material.ambient.x * texture.x) * sum.ambient.x +
                  (material.diffuse.x * texture.x) * sum.diffuse.x + material.specular.x * sum.specular.x;
            c.y = material.emissive.y + (material.ambient.y * texture.y) * sum.ambient.y +
                  (material.diffuse.y * texture.y) * sum.diffuse.y + material.specular.y * sum.specular.y;
            c.z = material.emissive.z + (material.ambient.z * texture.z) * sum.ambient.z +
                  (material.diffuse.z * texture.z) * sum.diffuse.z + material.specular.z * sum.specular.z;
        }
        return c;
    };
    Vec3<V> c = combine();
    if (equalBits((c.x - c.x) + (c.y - c.y) + (c.z - c.z), broadcast<V>(0.0f)) != kAllLanes<V>) [[unlikely]] {
        // Not finite somewhere. A sum beyond float range (huge light colours times att up to 1e30)
        // saturates, so that a zero material coefficient gives 0 as in double precision, not
        // 0 * inf = NaN; then the colour saturates too (the contract's "saturate before the clamp"),
        // and NaN (none is expected; the last line of defence) becomes 0.
        const V big = broadcast<V>(std::numeric_limits<float>::max());
        auto saturate = [&](V& v) { v = select(v == v, vmin(vmax(v, -big), big), broadcast<V>(0.0f)); };
        auto saturate3 = [&](Vec3<V>& v) {
            saturate(v.x);
            saturate(v.y);
            saturate(v.z);
        };
        saturate3(sum.ambient);
        saturate3(sum.diffuse);
        saturate3(sum.specular);
        c = combine();
        saturate3(c);
    }
    return c;
}

// Shades lanes of type V (VFloat: all 16 lanes at once; double: one lane). Inputs per lane; faceNormal()
// gives the unit geometric normals (front side), called only where an interpolated normal is (near) zero.
// surface: the base colour's texel (Vec3<V>) or every per-lane material term (SurfaceLanes<V>).
template <bool kSpecialized, PowMode P, RsqrtMode R, class V, class FaceNormal, class Surface>
TESSERA_INLINE Vec3<V> shadePhong(const PhongFrame& frame, const Material& material, const PhongTileLights& tile,
                                  const Vec3<V>& pos, Vec3<V> n, FaceNormal&& faceNormal, LaneMask<V> flipNormal,
                                  const Surface& texture) {
    using S = LaneScalar<V>;
    const V zero = broadcast<V>(0.0f);  // (not sum{}: GCC zeroes that with a slow rep stos)
    LightSums<V> sum{{zero, zero, zero}, {zero, zero, zero}, {zero, zero, zero}};
    if (kSpecialized && tile.unlitBegin == 0) {
        // No light can light the tile (its lights, if any, are unlit spots): the diffuse and specular sums
        // are 0, and neither the normal nor the view vector is needed.
        addUnlitLights<R>(frame, tile, pos, sum.ambient);
        return combinePhong(material, sum, texture);
    }
    const Vec3<V> toEye{S(frame.eye.x) - pos.x, S(frame.eye.y) - pos.y, S(frame.eye.z) - pos.z};
    // A drawn back face of a double-sided material shades with the normal reversed.
    if (anyTrue(flipNormal)) n = negateWhere<V>(flipNormal, n);
    n = normalizeOr<R>(
        n,
        [&] {  // the geometric normal, on the drawn side, turned toward the viewer
            const Vec3<V> f = negateWhere<V>(flipNormal, faceNormal());
            return negateWhere<V>(dot(f, toEye) < 0.0f, f);
        },
        kTinyNormal2);
    const Vec3<V> view = normalizeOr<R>(
        toEye, [&] { return n; }, 0.0f);
    // Libm is the exact path (the reference's); the generic loop is the unspecialized baseline.
    SpecularPower<V> power{broadcast<V>(material.shininess),
                           kSpecialized && P != PowMode::Libm ? integerExponent(material.shininess) : kNotInteger,
                           material.shininess > 0.0f ? 0.0f : -1.0f};  // pow(0, 0) = 1: every lit lane needs it
    if constexpr (std::is_same_v<Surface, SurfaceLanes<V>>)
        if (material.shininessFromTexture) power = {texture.shininess, kNotInteger, 0.0f};  // shininess >= 1
    const LightInputs<V> in{pos, n, view, 2.0f * dot(n, view)};
    if (kSpecialized && material.specular == glm::vec3(0.0f)) {
        addTileLights<kSpecialized, false, false, P, R>(frame, tile, in, power, sum);
    } else if (kQueued<kSpecialized, P, R> && tile.lights.size() >= kQueueFrom) {
        if constexpr (kQueued<kSpecialized, P, R>) {
            // Copies go out of line and come back: were the address of `in` or `sum` taken (as the
            // call's argument or its return slot), they would live in memory on every path.
            const LightInputs<V> inCopy = in;
            const SpecularPower<V> powerCopy = power;
            const LightSums<V> queued = addTileLightsQueued<P, R>(frame, tile, inCopy, powerCopy);
            sum = queued;
        }
    } else {
        addTileLights<kSpecialized, true, false, P, R>(frame, tile, in, power, sum);
    }

    return combinePhong(material, sum, texture);
}
// A material texture's sample for lane `lane` of f: its UV set, through KHR_texture_transform (the
// derivatives too, by the transform's linear part).
template <class T>
glm::vec<4, T> sampleMaterialTexture(const Scene& scene, const TextureRef& ref, const Fragments<T>& f, int lane) {
    const bool set1 = ref.texCoord == 1;
    if (set1 && !(f.varyings & kVaryUV1)) return sampleTexture<T>(scene.textures[size_t(ref.index)], 0, 0, 0, 0, 0, 0);
    T u = set1 ? f.uv1[0][lane] : f.uv[0][lane], v = set1 ? f.uv1[1][lane] : f.uv[1][lane];
    T dudx = set1 ? f.duv1dx[0][lane] : f.duvdx[0][lane], dvdx = set1 ? f.duv1dx[1][lane] : f.duvdx[1][lane];
    T dudy = set1 ? f.duv1dy[0][lane] : f.duvdy[0][lane], dvdy = set1 ? f.duv1dy[1][lane] : f.duvdy[1][lane];
    if (ref.transformed) {
        const glm::mat3x2& m = ref.transform;
        const auto apply = [&](T& x, T& y, T w) {
            const T nx = T(m[0][0]) * x + T(m[1][0]) * y + w * T(m[2][0]);
            y = T(m[0][1]) * x + T(m[1][1]) * y + w * T(m[2][1]);
            x = nx;
        };
        apply(u, v, T(1));
        apply(dudx, dvdx, T(0));
        apply(dudy, dvdy, T(0));
    }
    return sampleTexture<T>(scene.textures[size_t(ref.index)], u, v, dudx, dvdx, dudy, dvdy);
}

// Lane `lane`'s base colour beyond Ma and Md: the texel times COLOR_0, and in alpha also baseColorFactor's
// (base.a, which MASK tests and BLEND blends by).
template <class T>
glm::vec<4, T> baseColorLane(const Scene& scene, const Material& m, const Fragments<T>& f, int lane) {
    glm::vec<4, T> base(T(1));
    if (m.baseColorTexture.index >= 0) base = sampleMaterialTexture(scene, m.baseColorTexture, f, lane);
    if (f.varyings & kVaryColor)
        for (int c = 0; c < 4; ++c) base[c] *= f.color[c][lane];
    base.w *= T(m.baseColor.w);
    return base;
}

// MASK's test: the lanes of f.mask whose alpha (base.a: factor x texel x COLOR_0) is at least the cutoff.
template <class T>
uint32_t alphaTestLanes(const Scene& scene, const Fragments<T>& f) {
    const Material& m = scene.materials[f.material];
    uint32_t keep = 0;
    for (uint32_t k = f.mask; k; k &= k - 1) {
        const int lane = __builtin_ctz(k);
        keep |= uint32_t(baseColorLane(scene, m, f, lane).w >= T(m.alphaCutoff)) << lane;
    }
    return keep;
}

// The per-lane material terms of lane `lane` (SurfaceLanes), and the base colour's alpha.
template <class T>
struct SurfaceSample {
    T base[4], emissive[3], occlusion, specular[3], shininess;
};
template <class T>
SurfaceSample<T> sampleSurface(const Scene& scene, const Material& m, const Fragments<T>& f, int lane) {
    SurfaceSample<T> s{{1, 1, 1, 1},
                       {m.emissive.x, m.emissive.y, m.emissive.z},
                       1,
                       {m.specular.x, m.specular.y, m.specular.z},
                       m.shininess};
    const glm::vec<4, T> base = baseColorLane(scene, m, f, lane);
    for (int c = 0; c < 4; ++c) s.base[c] = base[c];
    if (m.emissiveTexture.index >= 0) {
        const glm::vec<4, T> t = sampleMaterialTexture(scene, m.emissiveTexture, f, lane);
        for (int c = 0; c < 3; ++c) s.emissive[c] *= t[c];
    }
    if (m.occlusionTexture.index >= 0)
        s.occlusion =
            T(1) + T(m.occlusionStrength) * (sampleMaterialTexture(scene, m.occlusionTexture, f, lane).x - T(1));
    if (m.specularGlossinessTexture.index >= 0) {
        const glm::vec<4, T> t = sampleMaterialTexture(scene, m.specularGlossinessTexture, f, lane);
        if (m.specularFromTexture)
            for (int c = 0; c < 3; ++c) s.specular[c] *= t[c];
        if (m.shininessFromTexture) s.shininess = shininessForRoughness(T(1) - T(m.glossiness) * t.w);
    }
    return s;
}

// Whether a material reads anything per lane beyond the base colour's texel (SurfaceLanes).
inline bool hasSurfaceMaps(const Material& m) {
    return m.emissiveTexture.index >= 0 || m.occlusionTexture.index >= 0 || m.normalTexture.index >= 0 ||
           m.specularGlossinessTexture.index >= 0;
}

// Normals through the material's normal map (docs/scene-and-lighting.md, "Normal map"), for lanes of
// type V (VFloat, or one double lane), from the interpolated normal n, the lanes' tangents (T' and w s,
// Fragments::tangent) and normal-map texels: N0 = n / |n|, T = Gram-Schmidt of T' against N0,
// B = w s cross(N0, T), N = normalize(T m.x + B m.y + N0 m.z) with m = (2 texel - 1) (scale, scale, 1).
// Returned for the front side (shadePhong negates it on back faces, as it would N0, T and B). n itself
// where the map does not apply: a (near) zero n, a T that vanishes (T' = 0: no frame at this
// triangle, parallel to N0, or beyond float), or a mapped normal that comes out (near) zero.
template <class V>
TESSERA_INLINE Vec3<V> normalMappedLanes(const Vec3<V>& n, const Vec3<V>& t0, V w, const Vec3<V>& texel, float scale) {
    using S = LaneScalar<V>;
    const S big = std::numeric_limits<S>::max();
    const V len2 = dot(n, n);
    const auto usable = (len2 > kTinyNormal2) & (len2 < big);
    const V len = vsqrt(len2);
    const Vec3<V> n0{n.x / len, n.y / len, n.z / len};
    const V d = dot(n0, t0);
    const Vec3<V> t1{t0.x - n0.x * d, t0.y - n0.y * d, t0.z - n0.z * d};
    const V t2 = dot(t1, t1);
    const auto frame = (t2 > S(1e-12) * dot(t0, t0)) & (t2 < big);
    const V tl = vsqrt(t2);
    const Vec3<V> tangent{t1.x / tl, t1.y / tl, t1.z / tl};
    const Vec3<V> bitangent{w * (n0.y * tangent.z - n0.z * tangent.y), w * (n0.z * tangent.x - n0.x * tangent.z),
                            w * (n0.x * tangent.y - n0.y * tangent.x)};
    const V mx = (2.0f * texel.x - 1.0f) * scale, my = (2.0f * texel.y - 1.0f) * scale, mz = 2.0f * texel.z - 1.0f;
    const Vec3<V> mapped{tangent.x * mx + bitangent.x * my + n0.x * mz, tangent.y * mx + bitangent.y * my + n0.y * mz,
                         tangent.z * mx + bitangent.z * my + n0.z * mz};
    const V m2 = dot(mapped, mapped);
    const auto take = usable & frame & (m2 > kTinyNormal2) & (m2 < big);
    const V ml = vsqrt(m2);
    return {select(take, mapped.x / ml, n.x), select(take, mapped.y / ml, n.y), select(take, mapped.z / ml, n.z)};
}

// The shader functor. Scalar float: 16-lane SIMD; Scalar double: the reference, lane by lane. kTextured:
// some material reads a texture or COLOR_0 (the varyings they need are interpolated only then).
template <class ScalarT, bool kTextured, bool kSpecialized = true, PowMode P = kDefaultPow, RsqrtMode R = kDefaultRsqrt>
struct PhongShader {
    using Scalar = ScalarT;
    static constexpr uint32_t kVaryings =
        kVaryPosition | kVaryNormal | (kTextured ? kVaryUV | kVaryUV1 | kVaryColor | kVaryTangent : 0u);
    static constexpr bool kOpaque = true;  // the framebuffer's alpha is 1 (a BLEND material's rgba[3] is its coverage)
    using TileState = PhongTileLights;

    const PhongFrame* frame = nullptr;
    bool cullLights = true;

    // MASK materials are alpha-tested, BLEND ones blended (docs/scene-and-lighting.md, "alphaMode").
    DrawPass passOf(uint32_t material) const {
        const AlphaMode mode = frame->scene->materials[material].alphaMode;
        return mode == AlphaMode::Mask    ? DrawPass::AlphaTested
               : mode == AlphaMode::Blend ? DrawPass::Blended
                                          : DrawPass::Opaque;
    }
    uint32_t alphaTest(const Fragments<Scalar>& f) const { return alphaTestLanes(*frame->scene, f); }

    // The cone test is the specialized fast path's; the reference and the generic baseline evaluate every cone.
    static constexpr TileCulling kCulling =
        kSpecialized && std::is_same_v<Scalar, float> ? TileCulling::ReachAndCones : TileCulling::Reach;
    void beginTile(const TileInfo& tile, TileState& state) const {
        cullLightsForTile(*frame, tile, cullLights ? kCulling : TileCulling::Off, state);
    }

    void shade(const Fragments<Scalar>& f, const TileState& tile, ColorBatch& out) const {
        const Scene& scene = *frame->scene;
        const Material& material = scene.materials[f.material];
        const uint32_t flip = material.doubleSided ? f.backFacing : 0u;
        // What varies per lane: nothing (constant material), the base colour (texel, COLOR_0), or more.
        const bool perLane = kTextured && (material.baseColorTexture.index >= 0 || (f.varyings & kVaryColor) ||
                                           hasSurfaceMaps(material));
        const bool maps = kTextured && hasSurfaceMaps(material);
        const bool blend = material.alphaMode == AlphaMode::Blend;  // rgba[3] = base.a, the blend's coverage
        if constexpr (std::is_same_v<Scalar, double>) {
            for (int lane = 0; lane < kBatchLanes; ++lane) {
                if (!(f.mask >> lane & 1)) continue;
                const SurfaceSample<double> m =
                    perLane ? sampleSurface(scene, material, f, lane)
                            : SurfaceSample<double>{{1, 1, 1, material.baseColor.w}, {}, 1, {}, 0};
                const Vec3<double> base{m.base[0], m.base[1], m.base[2]};
                out.rgba[3][lane] = blend ? float(m.base[3]) : 1.0f;  // (store() below leaves it)
                if (material.unlit) {
                    store(out, lane, toFloat(material.baseColor.x * base.x), toFloat(material.baseColor.y * base.y),
                          toFloat(material.baseColor.z * base.z));
                    continue;
                }
                const auto faceNormal = [&] {
                    const auto& t = f.triangleOf(lane);
                    return Vec3<double>{t.faceNormal[0], t.faceNormal[1], t.faceNormal[2]};
                };
                const Vec3<double> pos{f.position[0][lane], f.position[1][lane], f.position[2][lane]};
                Vec3<double> n{f.normal[0][lane], f.normal[1][lane], f.normal[2][lane]};
                if (kTextured && material.normalTexture.index >= 0 && (f.varyings & kVaryTangent)) {
                    const glm::dvec4 t = sampleMaterialTexture(scene, material.normalTexture, f, lane);
                    n = normalMappedLanes<double>(n, {f.tangent[0][lane], f.tangent[1][lane], f.tangent[2][lane]},
                                                  f.tangent[3][lane], {t.x, t.y, t.z}, material.normalScale);
                }
                const bool flipped = (flip >> lane & 1) != 0;
                const Vec3<double> c =
                    maps ? shadePhong<kSpecialized, P, R>(
                               *frame, material, tile, pos, n, faceNormal, flipped,
                               SurfaceLanes<double>{base,
                                                    {m.emissive[0], m.emissive[1], m.emissive[2]},
                                                    m.occlusion,
                                                    {m.specular[0], m.specular[1], m.specular[2]},
                                                    m.shininess})
                         : shadePhong<kSpecialized, P, R>(*frame, material, tile, pos, n, faceNormal, flipped, base);
                store(out, lane, toFloat(c.x), toFloat(c.y), toFloat(c.z));
            }
        } else {
            // The batch in steps of kSimdLanes fragments; steps with no covered lane are skipped.
            constexpr uint32_t kStepMask = (1u << kSimdLanes) - 1;
            for (int base = 0; base < kBatchLanes; base += kSimdLanes) {
                const uint32_t stepMask = (f.mask >> base) & kStepMask;
                if (!stepMask) continue;
                const VFloat one = splat(1.0f);
                auto lanes = [&](const float(&v)[3][kBatchLanes]) {
                    return Vec3<VFloat>{loadFloats(v[0] + base), loadFloats(v[1] + base), loadFloats(v[2] + base)};
                };
                Vec3<VFloat> normal = lanes(f.normal);
                const bool normalMap = kTextured && material.normalTexture.index >= 0 && (f.varyings & kVaryTangent);
                Vec3<VFloat> normalTexel{splat(0.5f), splat(0.5f), splat(1.0f)};  // (lanes outside the mask)
                Vec3<VFloat> tex{one, one, one};
                VFloat alpha = splat(blend ? material.baseColor.w : 1.0f);
                SurfaceLanes<VFloat> surface{};
                if (perLane) {
                    surface = {tex,
                               {splat(material.emissive.x), splat(material.emissive.y), splat(material.emissive.z)},
                               one,
                               {splat(material.specular.x), splat(material.specular.y), splat(material.specular.z)},
                               splat(material.shininess)};
                    for (int i = 0; i < kSimdLanes; ++i) {
                        if (!(stepMask >> i & 1)) continue;
                        const SurfaceSample<float> m = sampleSurface(scene, material, f, base + i);
                        tex.x[i] = m.base[0], tex.y[i] = m.base[1], tex.z[i] = m.base[2];
                        surface.emissive.x[i] = m.emissive[0], surface.emissive.y[i] = m.emissive[1];
                        surface.emissive.z[i] = m.emissive[2];
                        surface.occlusion[i] = m.occlusion;
                        surface.specular.x[i] = m.specular[0], surface.specular.y[i] = m.specular[1];
                        surface.specular.z[i] = m.specular[2];
                        surface.shininess[i] = m.shininess;
                        if (blend) alpha[i] = m.base[3];
                        if (normalMap) {
                            const glm::vec4 t = sampleMaterialTexture(scene, material.normalTexture, f, base + i);
                            normalTexel.x[i] = t.x, normalTexel.y[i] = t.y, normalTexel.z[i] = t.z;
                        }
                    }
                    if (normalMap)
                        normal = normalMappedLanes(normal,
                                                   {loadFloats(f.tangent[0] + base), loadFloats(f.tangent[1] + base),
                                                    loadFloats(f.tangent[2] + base)},
                                                   loadFloats(f.tangent[3] + base), normalTexel, material.normalScale);
                    surface.base = tex;
                }
                if (material.unlit) {
                    storeFloats(out.rgba[0] + base, material.baseColor.x * tex.x);
                    storeFloats(out.rgba[1] + base, material.baseColor.y * tex.y);
                    storeFloats(out.rgba[2] + base, material.baseColor.z * tex.z);
                    storeFloats(out.rgba[3] + base, alpha);
                    continue;
                }
                const auto faceNormal = [&] {  // lanes outside the mask: any finite value
                    Vec3<VFloat> v{splat(0.0f), splat(0.0f), splat(1.0f)};
                    for (int i = 0; i < kSimdLanes; ++i) {
                        if (!(stepMask >> i & 1)) continue;
                        const auto& t = f.triangleOf(base + i);
                        v.x[i] = t.faceNormal[0];
                        v.y[i] = t.faceNormal[1];
                        v.z[i] = t.faceNormal[2];
                    }
                    return v;
                };
                const Vec3<VFloat> c =
                    maps ? shadePhong<kSpecialized, P, R>(*frame, material, tile, lanes(f.position), normal, faceNormal,
                                                          lanesOf(flip, base), surface)
                         : shadePhong<kSpecialized, P, R>(*frame, material, tile, lanes(f.position), normal, faceNormal,
                                                          lanesOf(flip, base), tex);
                storeFloats(out.rgba[0] + base, c.x);  // finite: shadePhong saturates
                storeFloats(out.rgba[1] + base, c.y);
                storeFloats(out.rgba[2] + base, c.z);
                storeFloats(out.rgba[3] + base, alpha);
            }
        }
    }

    // The reference's double result in float: beyond float range saturates to the largest float (the
    // contract's "saturate before the clamp"), NaN (none is expected; the last line of defence) is 0.
    static float toFloat(double v) {
        constexpr double kMax = std::numeric_limits<float>::max();
        return v == v ? float(std::clamp(v, -kMax, kMax)) : 0.0f;
    }
    static void store(ColorBatch& out, int lane, float r, float g, float b) {
        out.rgba[0][lane] = r;
        out.rgba[1][lane] = g;
        out.rgba[2][lane] = b;
    }
};

}  // namespace TESSERA_ISA_NAMESPACE
}  // namespace tessera
