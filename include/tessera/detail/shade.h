// Shade stage: prepares the tile's visible triangles, interpolates the varyings a shader reads, and
// calls the shader (tessera/shader.h) once per 4x4 block and material.
#pragma once
#include <algorithm>
#include <concepts>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <type_traits>
#include <vector>

#include "tessera/detail/raster.h"
#include "tessera/shader.h"
#include "tessera/detail/simd.h"
#include "tessera/detail/vertex.h"
#include "tessera/detail/isa.h"

namespace tessera {

// The shade stage's per-tile storage, reused from tile to tile.
template <class T>
struct ShadeScratch {
    // Prepared for the tile's visible triangles only (at most one per pixel; a tile's list can be 20 times longer).
    std::vector<SlotVaryings<T>> slots;
    std::vector<uint32_t> slotOf;  // per slot of the tile's triangle list: index into slots, or kNoTriangle
};

inline namespace TESSERA_ISA_NAMESPACE {

// The object-space tangent T' and handedness w of a triangle (corner indices) from its positions and
// UV set: T' = (e1 dv2 - e2 dv1) / det, w = -sign(dot(cross(N0o, T'), (e2 du1 - e1 du2) / det)), det =
// du1 dv2 - du2 dv1 (the minus because glTF's v runs down the image, a normal map's +Y up). (0, 0, 0, 1)
// where |det| < 1e-20 or the mesh lacks the UV set: no normal map there.
inline glm::vec4 triangleTangent(const Mesh& mesh, const uint32_t (&corner)[3], bool uv1) {
    const std::span<const glm::vec2> uvs = uv1 ? mesh.uvs1 : mesh.uvs;
    if (uvs.empty()) return {0, 0, 0, 1};
    const glm::dvec3 p0(mesh.positions[corner[0]]), p1(mesh.positions[corner[1]]), p2(mesh.positions[corner[2]]);
    const glm::dvec2 t0(uvs[corner[0]]), t1(uvs[corner[1]]), t2(uvs[corner[2]]);
    const glm::dvec3 e1 = p1 - p0, e2 = p2 - p0;
    const glm::dvec2 d1 = t1 - t0, d2 = t2 - t0;
    const double det = d1.x * d2.y - d2.x * d1.y;
    if (!(std::abs(det) >= 1e-20)) return {0, 0, 0, 1};
    const glm::dvec3 tangent = (e1 * d2.y - e2 * d1.y) / det, bitangent = (e2 * d1.x - e1 * d2.x) / det;
    const glm::dvec3 face = glm::cross(e1, e2);
    const double w = glm::dot(glm::cross(face, tangent), bitangent) > 0 ? -1.0 : 1.0;
    constexpr double kMax = std::numeric_limits<float>::max();
    if (!(std::abs(tangent.x) <= kMax && std::abs(tangent.y) <= kMax && std::abs(tangent.z) <= kMax))
        return {0, 0, 0, 1};  // beyond float (or NaN): no normal map, rather than an overflowing conversion
    return {glm::vec3(tangent), float(w)};
}

template <class T>
void prepareSlot(const FrameView& frame, const SetupTriangle& tri, const TileTriangle& prepared, int tileX0, int tileY0,
                 uint32_t varyings, SlotVaryings<T>& s) {
    const Draw& draw = frame.draws[tri.draw];
    const VertexOutput& vo = frame.vertices[tri.draw];
    const TrianglePlanes<double> planes =
        trianglePlanes(screenBarycentrics<double>(tri, prepared.inverseArea), prepared.depths);
    const double ax = tileX0 + 0.5 - planes.x0, ay = tileY0 + 0.5 - planes.y0;
    auto anchor = [&](const Plane<double>& p, double(&out)[3]) {
        out[0] = p(ax, ay);
        out[1] = p.dx;
        out[2] = p.dy;
    };
    anchor(planes.q, s.q);
    anchor(planes.q1, s.q1);
    anchor(planes.q2, s.q2);
    s.draw = tri.draw;
    s.primitive = tri.primitive;
    s.material = draw.material;
    s.backFacing = (tri.flags & kBackFacing) != 0;

    uint32_t corner[3];
    for (int k = 0; k < 3; ++k) corner[k] = cornerIndex(draw.mesh, tri.primitive, k);
    float bary[3][2];
    sourceBarycentrics(draw, vo, tri, bary);
    // Source corner values a[k] to the screen triangle's {vertex 0, change to 1, change to 2}, in double.
    auto setup = [&](const double(&a)[3], T(&out)[3]) {
        double v[3];
        for (int j = 0; j < 3; ++j)
            v[j] = a[0] + double(bary[j][0]) * (a[1] - a[0]) + double(bary[j][1]) * (a[2] - a[0]);
        out[0] = T(v[0]);
        out[1] = T(v[1] - v[0]);
        out[2] = T(v[2] - v[0]);
    };
    if (varyings & (kVaryPosition | kVaryNormal)) {
        const std::span<const glm::vec3> world = worldPositions(draw, vo);
        double p[3][3];
        for (int c = 0; c < 3; ++c)
            for (int k = 0; k < 3; ++k) p[c][k] = world[corner[k]][c];
        if (varyings & kVaryPosition)
            for (int c = 0; c < 3; ++c) setup(p[c], s.position[c]);
        if (varyings & kVaryNormal) {
            // Geometric normal of the source triangle; its front side follows the winding rule. In double
            // the cross product of float edges neither overflows nor underflows.
            const glm::dvec3 e1(p[0][1] - p[0][0], p[1][1] - p[1][0], p[2][1] - p[2][0]);
            const glm::dvec3 e2(p[0][2] - p[0][0], p[1][2] - p[1][0], p[2][2] - p[2][0]);
            const glm::dvec3 n = glm::cross(e1, e2);
            const double len = glm::length(n);
            const double sign = vo.mirrored ? -1.0 : 1.0;
            const bool ok = len > 0 && std::isfinite(len);
            double face[3];
            for (int c = 0; c < 3; ++c) face[c] = ok ? sign * n[c] / len : double(c == 2);
            for (int c = 0; c < 3; ++c) s.faceNormal[c] = T(face[c]);
            // Corner normals; a zero one (or a mesh without normals) takes the face normal.
            double nc[3][3];
            for (int k = 0; k < 3; ++k) {
                const bool has = !vo.normal.empty() && vo.normal[corner[k]] != glm::vec3(0.0f);
                for (int c = 0; c < 3; ++c) nc[c][k] = has ? double(vo.normal[corner[k]][c]) : face[c];
            }
            for (int c = 0; c < 3; ++c) setup(nc[c], s.normal[c]);
        }
    }
    // A vertex attribute of the source corners, component by component.
    auto setupAttribute = [&](const auto& values, auto& out) {
        for (size_t c = 0; c < std::size(out); ++c) {
            double a[3];
            for (int k = 0; k < 3; ++k) a[k] = values.empty() ? 0.0 : double(values[corner[k]][int(c)]);
            setup(a, out[c]);
        }
    };
    s.varyings = varyings & ~(kVaryUV1 | kVaryColor | kVaryTangent);
    if (varyings & kVaryUV) setupAttribute(draw.mesh.uvs, s.uv);
    if ((varyings & kVaryUV1) && !draw.mesh.uvs1.empty()) {
        setupAttribute(draw.mesh.uvs1, s.uv1);
        s.varyings |= kVaryUV1;
    }
    if ((varyings & kVaryColor) && !draw.mesh.colors.empty()) {
        setupAttribute(draw.mesh.colors, s.color);
        s.varyings |= kVaryColor;
    }
    if ((varyings & kVaryTangent) && (!draw.mesh.tangents.empty() || draw.mesh.tangentUVs >= 0)) {
        const glm::dmat3 model(glm::dmat4(draw.worldFromModel));
        // T' beyond float saturates (and the normal map then leaves it out, normalMapped).
        const auto saturate = [](double v) {
            constexpr double kMax = std::numeric_limits<float>::max();
            return std::clamp(v, -kMax, kMax);
        };
        const double handedness = vo.mirrored ? -1.0 : 1.0;  // sign(det(model)): mirrored instances keep their bumps
        if (!draw.mesh.tangents.empty()) {                   // TANGENT: xyz through mat3(model), interpolated
            double t[4][3];
            for (int k = 0; k < 3; ++k) {
                const glm::vec4& v = draw.mesh.tangents[corner[k]];
                const glm::dvec3 w = model * glm::dvec3(v);
                for (int c = 0; c < 3; ++c) t[c][k] = saturate(w[c]);
                t[3][k] = double(v.w) * handedness;
            }
            for (int c = 0; c < 4; ++c) setup(t[c], s.tangent[c]);
        } else {  // the triangle's own, constant over it (docs/scene-and-lighting.md, "Normal map")
            const glm::vec4 frame = triangleTangent(draw.mesh, corner, draw.mesh.tangentUVs == 1);
            const glm::dvec3 w = model * glm::dvec3(frame);
            for (int c = 0; c < 4; ++c) {
                s.tangent[c][0] = T(c < 3 ? saturate(w[c]) : double(frame.w) * handedness);
                s.tangent[c][1] = s.tangent[c][2] = T(0);
            }
        }
        s.varyings |= kVaryTangent;
    }
}

// Interpolates the varyings of slot s into the lanes `take` of step [base, base + lanes of V) of
// block (bx, by) (pixels from the tile's first pixel). V is VFloat (T = float) or double. Masked
// stores even where the step is whole: which steps are whole (inside the triangle) varies too
// irregularly for a branch on it to pay.
template <class V, class T>
TESSERA_INLINE void interpolateStep(const SlotVaryings<T>& s, uint32_t index, const Plane<T>& pq, const Plane<T>& pq1,
                                    const Plane<T>& pq2, uint32_t varyings, int base, LaneMask<V> take,
                                    Fragments<T>& f) {
    auto put = [&](auto* dst, auto v) { storeLanes(dst, take, v); };
    const V ox = blockLaneX<V>(base), oy = blockLaneY<V>(base);
    const V q = pq.at0 + pq.dx * ox + pq.dy * oy;
    const V w = T(1) / q;
    // Screen-triangle barycentrics, clamped so that edges never extrapolate.
    const V l1 = vmin(vmax((pq1.at0 + pq1.dx * ox + pq1.dy * oy) * w, broadcast<V>(0.0f)), broadcast<V>(1.0f));
    const V l2 = vmin(vmax((pq2.at0 + pq2.dx * ox + pq2.dy * oy) * w, broadcast<V>(0.0f)), T(1) - l1);
    auto lerp = [&](const T(&a)[3]) { return a[0] + l1 * a[1] + l2 * a[2]; };
    if (varyings & kVaryPosition)
        for (int c = 0; c < 3; ++c) put(f.position[c] + base, lerp(s.position[c]));
    if (varyings & kVaryNormal)
        for (int c = 0; c < 3; ++c) put(f.normal[c] + base, lerp(s.normal[c]));
    if (varyings & (kVaryUV | kVaryUV1)) {
        // d(lk)/dx = (dqk/dx - lk * dq/dx) / q
        const V dl1dx = (pq1.dx - l1 * pq.dx) * w, dl1dy = (pq1.dy - l1 * pq.dy) * w;
        const V dl2dx = (pq2.dx - l2 * pq.dx) * w, dl2dy = (pq2.dy - l2 * pq.dy) * w;
        auto uvSet = [&](const T(&uv)[2][3], T(&out)[2][kBatchLanes], T(&dx)[2][kBatchLanes], T(&dy)[2][kBatchLanes]) {
            for (int c = 0; c < 2; ++c) {
                const T(&a)[3] = uv[c];
                put(out[c] + base, lerp(a));
                put(dx[c] + base, dl1dx * a[1] + dl2dx * a[2]);
                put(dy[c] + base, dl1dy * a[1] + dl2dy * a[2]);
            }
        };
        if (varyings & kVaryUV) uvSet(s.uv, f.uv, f.duvdx, f.duvdy);
        if ((varyings & kVaryUV1) && (s.varyings & kVaryUV1)) uvSet(s.uv1, f.uv1, f.duv1dx, f.duv1dy);
    }
    if ((varyings & kVaryColor) && (s.varyings & kVaryColor))
        for (int c = 0; c < 4; ++c) put(f.color[c] + base, lerp(s.color[c]));
    if ((varyings & kVaryTangent) && (s.varyings & kVaryTangent))
        for (int c = 0; c < 4; ++c) put(f.tangent[c] + base, lerp(s.tangent[c]));
    put(f.triangle + base, index);
}

// Adds the lanes `lanes` of block (bx, by) (pixels from the tile's first pixel), all of slot s (the
// tile's visible triangle `index`), to f.
template <class T>
void interpolate(const SlotVaryings<T>& s, uint32_t index, int bx, int by, uint32_t varyings, uint32_t lanes,
                 Fragments<T>& f) {
    using V = Lanes<T>;
    // The planes at the block's first pixel centre, from the tile's in double; lanes add at most 3
    // pixel steps in T. (Evaluating in float from vertex 0, possibly thousands of pixels away in the
    // guard band, cancelled large terms: errors reached 2e-4 of the distance on a grazing floor.)
    auto at = [&](const double(&p)[3]) { return Plane<T>{T(p[0] + p[1] * bx + p[2] * by), T(p[1]), T(p[2])}; };
    const Plane<T> pq = at(s.q), pq1 = at(s.q1), pq2 = at(s.q2);
    constexpr int kStep = kLanesPerStep<T>;
    for (int base = 0; base < kBatchLanes; base += kStep) {
        constexpr uint32_t kStepLanes = (1u << kStep) - 1;
        const uint32_t stepLanes = (lanes >> base) & kStepLanes;
        if (stepLanes) interpolateStep<V>(s, index, pq, pq1, pq2, varyings, base, laneMaskOf<V>(lanes, base), f);
    }
    f.mask |= lanes;
    f.material = s.material;
    f.varyings = s.varyings;
    f.backFacing = (f.backFacing & ~lanes) | (s.backFacing ? lanes : 0u);
}

// Bit i set where ids[i] == id.
inline uint32_t lanesEqual(const uint32_t* ids, uint32_t id) {
    uint32_t bits = 0;
    for (int base = 0; base < kBatchLanes; base += kSimdLanes)
        bits |= bitmask(loadInts(ids + base) == int32_t(id)) << base;
    return bits;
}

template <class S>
concept TileStateShader = requires {
    typename S::TileState;
};
// A shader that declares `static constexpr bool kOpaque = true` writes alpha 1 in every lane.
template <class S>
concept OpaqueShader = requires {
    requires S::kOpaque;
};
template <class S>
struct TileStateOf {
    struct type {};
};
template <TileStateShader S>
struct TileStateOf<S> {
    using type = typename S::TileState;
};

// Shades the visible pixels of one tile into colors, one ColorBatch per 4x4 block in
// TileVisibility's block order. The fragments of a block go to the shader together, whatever
// triangles they come from: one batch per material in the block. prepared: the raster stage's, per triangle.
// Returns the number of fragments shaded.
template <class Shader>
uint64_t shadeTile(const FrameView& frame, const TileInfo& info, std::span<const SetupTriangle* const> triangles,
                   const TileTriangle* prepared, const TileVisibility& vis, const Shader& shader,
                   [[maybe_unused]] void* tileState, ShadeScratch<typename Shader::Scalar>& scratch,
                   ColorBatch* colors) {
    using T = typename Shader::Scalar;
    scratch.slots.clear();
    scratch.slotOf.assign(triangles.size(), kNoTriangle);
    // (No prefetch of the index triples slots read: the raster stage has just read them, vertexDepths.)
    // Two batches: a block's last batch waits in `pending` until the next block's interpolation has
    // been issued, so that the interpolation's divisions overlap with the shader instead of delaying it.
    alignas(64) Fragments<T> batches[2]{};  // lanes outside the mask keep finite values of earlier batches
    alignas(64) ColorBatch out{};
    Fragments<T>* filling = &batches[0];
    Fragments<T>* pending = nullptr;
    ColorBatch* pendingColors = nullptr;
    bool pendingFirst = false;
    uint64_t shaded = 0;
    // The first batch of a block is shaded straight into its colours (lanes outside the mask are either
    // empty, so resolveTile ignores them, or overwritten by the block's later batches); later batches merge.
    auto flush = [&](Fragments<T>& fragments, ColorBatch& dst, bool first) {
        ColorBatch& target = first ? dst : out;
        fragments.triangles = scratch.slots.data();  // (slots grows during the tile)
        if constexpr (TileStateShader<Shader>)
            shader.shade(fragments, *static_cast<const typename Shader::TileState*>(tileState), target);
        else
            shader.shade(fragments, target);
        if (!first) {
            for (int base = 0; base < kBatchLanes; base += kSimdLanes) {
                const VInt take = lanesOf(fragments.mask, base);
                for (int c = 0; c < 4; ++c)
                    storeFloats(dst.rgba[c] + base,
                                select(take, loadFloats(out.rgba[c] + base), loadFloats(dst.rgba[c] + base)));
            }
        }
        shaded += uint32_t(__builtin_popcount(fragments.mask));
        fragments.mask = 0;
        fragments.backFacing = 0;
    };
    const int blocksX = (info.x1 - info.x0 + kBlockSize - 1) / kBlockSize;
    const int blocksY = (info.y1 - info.y0 + kBlockSize - 1) / kBlockSize;
    for (int by = 0; by < blocksY; ++by) {
        for (int bx = 0; bx < blocksX; ++bx) {
            const int blockIndex = by * kBlocksPerTileRow + bx;
            const uint32_t* ids = vis.triangle + blockIndex * kBatchLanes;
            uint32_t remaining = ~lanesEqual(ids, kNoTriangle) & ((1u << kBatchLanes) - 1);
            if (!remaining) continue;
            Fragments<T>& fragments = *filling;
            fragments.x0 = info.x0 + bx * kBlockSize;
            fragments.y0 = info.y0 + by * kBlockSize;
            bool firstBatch = true;
            while (remaining) {
                const uint32_t id = ids[__builtin_ctz(remaining)];
                const uint32_t lanes = lanesEqual(ids, id);
                remaining &= ~lanes;
                if (scratch.slotOf[id] == kNoTriangle) {
                    scratch.slotOf[id] = uint32_t(scratch.slots.size());
                    prepareSlot(frame, *triangles[id], prepared[id], info.x0, info.y0, Shader::kVaryings,
                                scratch.slots.emplace_back());
                }
                const uint32_t index = scratch.slotOf[id];
                const SlotVaryings<T>& slot = scratch.slots[index];
                if (fragments.mask && (slot.material != fragments.material || slot.varyings != fragments.varyings)) {
                    flush(fragments, colors[blockIndex], firstBatch);
                    firstBatch = false;
                }
                interpolate(slot, index, bx * kBlockSize, by * kBlockSize, Shader::kVaryings, lanes, fragments);
            }
            if (pending) flush(*pending, *pendingColors, pendingFirst);
            pending = filling;
            pendingColors = &colors[blockIndex];
            pendingFirst = firstBatch;
            filling = filling == &batches[0] ? &batches[1] : &batches[0];
        }
    }
    if (pending) flush(*pending, *pendingColors, pendingFirst);
    return shaded;
}

// A shader that routes draws to passes (shader.h: passOf, alphaTest).
template <class S>
concept PassShader = requires(const S& s, uint32_t material, const Fragments<typename S::Scalar>& f) {
    { s.passOf(material) } -> std::same_as<DrawPass>;
    { s.alphaTest(f) } -> std::same_as<uint32_t>;
};

// Marks a pixel that only blended fragments reached: resolveTile writes its colour, its depth stays 0.
inline constexpr uint32_t kBlendedOnly = kNoTriangle - 1;

// The triangles of the tile whose pass[s] is `which`, in list order, that reach it: for each, its
// coverage and depths (coverTriangle) in cover, then visit(s). prepared[s] is filled on the way.
template <class Visit>
void forPassTriangles(const FrameView& frame, const TileGrid& grid, const TileInfo& info,
                      std::span<const SetupTriangle* const> triangles, const uint8_t* pass, DrawPass which,
                      TileTriangle* prepared, float (&cover)[kTileSize * kTileSize], Visit&& visit) {
    const int tileX = info.x0 / kTileSize, tileY = info.y0 / kTileSize;
    for (size_t s = 0; s < triangles.size(); ++s)
        if (pass[s] == uint8_t(which) && coverTriangle(grid, frame, tileX, tileY, *triangles[s], prepared[s], cover))
            visit(s);
}

// Calls visit(block, bx, by, lanes) for each 4x4 block (bx, by) of the tile where pixels of `cover`
// (coverTriangle's, -1 = not covered) pass test(z, depth, slot) against vis; lanes: a 16-bit mask.
template <class Test, class Visit>
void forCoveredBlocks(const TileInfo& info, const float* cover, const TileVisibility& vis, Test&& test, Visit&& visit) {
    const int blocksX = (info.x1 - info.x0 + kBlockSize - 1) / kBlockSize;
    const int blocksY = (info.y1 - info.y0 + kBlockSize - 1) / kBlockSize;
    for (int by = 0; by < blocksY; ++by)
        for (int bx = 0; bx < blocksX; ++bx) {
            const int block = by * kBlocksPerTileRow + bx, first = block * kBatchLanes;
            uint32_t lanes = 0;
            for (int i = 0; i < kBatchLanes; ++i)
                lanes |= uint32_t(cover[first + i] >= 0.0f &&
                                  test(cover[first + i], vis.depth[first + i], vis.triangle[first + i]))
                         << i;
            if (lanes) visit(block, bx, by, lanes);
        }
}

// One triangle's fragments for the alpha-tested and blended passes, a block at a time: its slot is
// prepared on the first block (most triangles of a pass are hidden or miss), then each block's lanes
// interpolated into f.
template <class T>
struct TriangleBatches {
    const FrameView& frame;
    const TileInfo& info;
    const SetupTriangle& triangle;
    const TileTriangle& prepared;
    uint32_t varyings;
    Fragments<T>& f;
    SlotVaryings<T> slot{};
    bool ready = false;

    Fragments<T>& block(int bx, int by, uint32_t lanes) {
        if (!ready) prepareSlot(frame, triangle, prepared, info.x0, info.y0, varyings, slot);
        ready = true;
        f.mask = 0;
        f.backFacing = 0;
        f.x0 = info.x0 + bx * kBlockSize;
        f.y0 = info.y0 + by * kBlockSize;
        f.triangles = &slot;
        interpolate(slot, 0, bx * kBlockSize, by * kBlockSize, varyings, lanes, f);
        return f;
    }
};

// The tile's AlphaTested triangles (pass[s]), in list order: each fragment that passes the depth test
// (rasterTile's, the earlier triangle winning ties) and the shader's alphaTest enters vis.
template <PassShader Shader>
void alphaTestTile(const FrameView& frame, const TileGrid& grid, const TileInfo& info,
                   std::span<const SetupTriangle* const> triangles, const uint8_t* pass, TileTriangle* prepared,
                   float (&cover)[kTileSize * kTileSize], Fragments<typename Shader::Scalar>& f, TileVisibility& vis,
                   const Shader& shader) {
    forPassTriangles(frame, grid, info, triangles, pass, DrawPass::AlphaTested, prepared, cover, [&](size_t s) {
        TriangleBatches<typename Shader::Scalar> batches{frame, info, *triangles[s], prepared[s], Shader::kVaryings, f};
        const uint32_t id = uint32_t(s);
        forCoveredBlocks(
            info, cover, vis,
            [&](float z, float depth, uint32_t other) { return z > depth || (z == depth && id < other); },
            [&](int block, int bx, int by, uint32_t lanes) {
                const uint32_t keep = shader.alphaTest(batches.block(bx, by, lanes)) & lanes;
                for (uint32_t k = keep; k; k &= k - 1) {
                    const int p = block * kBatchLanes + __builtin_ctz(k);
                    vis.depth[p] = cover[p];
                    vis.triangle[p] = id;
                }
            });
    });
}

// Widens info to the pixels the tile's Blended triangles reach in front of vis (so that a shader's
// per-tile state, for example its light list, covers them); returns whether any does.
inline bool blendedReach(const FrameView& frame, const TileGrid& grid, TileInfo& info,
                         std::span<const SetupTriangle* const> triangles, const uint8_t* pass, TileTriangle* prepared,
                         float (&cover)[kTileSize * kTileSize], const TileVisibility& vis) {
    bool any = false;
    forPassTriangles(frame, grid, info, triangles, pass, DrawPass::Blended, prepared, cover, [&](size_t) {
        forCoveredBlocks(
            info, cover, vis, [](float z, float depth, uint32_t) { return z > depth; },
            [&](int block, int, int, uint32_t lanes) {
                for (uint32_t k = lanes; k; k &= k - 1) {
                    const float z = cover[block * kBatchLanes + __builtin_ctz(k)];
                    const bool first = !any && info.empty;
                    info.nearDepth = first ? z : std::max(info.nearDepth, z);
                    info.farDepth = first ? z : std::min(info.farDepth, z);
                    any = true;
                }
            });
    });
    if (any) info.empty = false;
    return any;
}

// The tile's Blended triangles, in list order, over the shaded colours: each fragment in front of vis
// (strictly: on equal depth the earlier, opaque surface stays) is shaded and blended into colors.
// Returns the number of fragments shaded.
template <class Shader>
uint64_t blendTile(const FrameView& frame, const TileGrid& grid, const TileInfo& info,
                   std::span<const SetupTriangle* const> triangles, const uint8_t* pass, TileTriangle* prepared,
                   float (&cover)[kTileSize * kTileSize], Fragments<typename Shader::Scalar>& f, TileVisibility& vis,
                   const Shader& shader, [[maybe_unused]] void* tileState, ColorBatch* colors) {
    uint64_t shaded = 0;
    alignas(64) ColorBatch out;
    forPassTriangles(frame, grid, info, triangles, pass, DrawPass::Blended, prepared, cover, [&](size_t s) {
        TriangleBatches<typename Shader::Scalar> batches{frame, info, *triangles[s], prepared[s], Shader::kVaryings, f};
        forCoveredBlocks(
            info, cover, vis, [](float z, float depth, uint32_t) { return z > depth; },
            [&](int block, int bx, int by, uint32_t lanes) {
                const Fragments<typename Shader::Scalar>& fragments = batches.block(bx, by, lanes);
                if constexpr (TileStateShader<Shader>)
                    shader.shade(fragments, *static_cast<const typename Shader::TileState*>(tileState), out);
                else
                    shader.shade(fragments, out);
                ColorBatch& dst = colors[block];
                uint32_t* ids = vis.triangle + block * kBatchLanes;
                for (uint32_t k = lanes; k; k &= k - 1) {
                    const int i = __builtin_ctz(k);
                    const float a = std::clamp(out.rgba[3][i], 0.0f, 1.0f);
                    const bool covered = ids[i] != kNoTriangle;
                    for (int c = 0; c < 3; ++c) {
                        const float under = covered ? dst.rgba[c][i] : 0.0f;  // the background is black
                        dst.rgba[c][i] = std::clamp(out.rgba[c][i], 0.0f, 1.0f) * a + under * (1.0f - a);
                    }
                    dst.rgba[3][i] = 1.0f;
                    if (!covered) ids[i] = kBlendedOnly;
                }
                shaded += uint32_t(__builtin_popcount(lanes));
            });
    });
    return shaded;
}

}  // namespace TESSERA_ISA_NAMESPACE

}  // namespace tessera
