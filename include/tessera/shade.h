// Shade stage: the interface between the rasterizer and a user's fragment shader.
//
// A fragment shader is a functor given as a template parameter and inlined into the tile loop:
//
//   struct MyShader {
//       using Scalar = float;                         // float: fast path; double: reference
//       static constexpr uint32_t kVaryings = kVaryNormal;   // what it reads, nothing else is interpolated
//       void shade(const Fragments<float>& f, ColorBatch& out) const;  // fill the lanes in f.mask
//   };
//
// Optionally it keeps per-tile state (for example the lights that can reach the tile):
//       struct TileState { ... };
//       void beginTile(const TileInfo& tile, TileState& state) const;
//       void shade(const Fragments<float>& f, const TileState& state, ColorBatch& out) const;
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <type_traits>

#include "tessera/raster.h"
#include "tessera/vertex.h"
#include "tessera/isa.h"

namespace tessera {

enum Varying : uint32_t {
    kVaryPosition = 1,  // world-space position
    kVaryNormal = 2,    // world-space normal (and the face normal)
    kVaryUV = 4,        // TEXCOORD_0 and its screen-space derivatives
};

// A batch of up to 16 fragments of one triangle: the pixels of one 4x4 block, structure of arrays.
template <class T>
struct Fragments {
    uint32_t mask = 0;          // bit i set: lane i is covered and visible
    int x0 = 0, y0 = 0;         // pixel of lane 0; lane i is pixel (x0 + i % 4, y0 + i / 4)
    uint32_t draw = 0;          // index of the Draw
    uint32_t material = 0;      // Draw::material
    uint32_t primitive = 0;     // triangle index within the draw
    bool backFacing = false;
    alignas(64) T position[3][kBatchLanes];  // kVaryPosition
    alignas(64) T normal[3][kBatchLanes];    // kVaryNormal: interpolated, not normalized
    alignas(64) T uv[2][kBatchLanes];        // kVaryUV
    alignas(64) T duvdx[2][kBatchLanes];     // kVaryUV: d(uv)/dx per pixel
    alignas(64) T duvdy[2][kBatchLanes];
    T faceNormal[3] = {};                    // kVaryNormal: unit geometric normal, front side
};

struct alignas(64) ColorBatch {
    float rgba[4][kBatchLanes];
};

// The pixel rectangle of a tile and the depth range of what is visible in it.
struct TileInfo {
    int x0, y0, x1, y1;            // pixels [x0, x1) x [y0, y1)
    float nearDepth, farDepth;     // reversed-Z: nearDepth >= farDepth; both 0 when nothing is visible
    int visiblePixels;             // pixels with a visible fragment
    bool empty;
};

// The per-frame data the shade stage reads.
struct FrameView {
    std::span<const Draw> draws;
    std::span<const VertexOutput> vertices;  // one per draw
};

inline namespace TESSERA_ISA_NAMESPACE {

// Interpolates the varyings in mask `varyings` for the lanes of `lanesMask` of block (bx, by).
// slot: the triangle's planes anchored at the tile's first pixel (tileX0, tileY0), for float; the
// double path recomputes them in double.
template <class T>
void interpolate(const FrameView& frame, const SetupTriangle& tri, const SlotPlanes& slot, int tileX0, int tileY0,
                 uint32_t varyings, int bx, int by, uint32_t lanesMask, Fragments<T>& f) {
    const Draw& draw = frame.draws[tri.draw];
    const VertexOutput& vo = frame.vertices[tri.draw];
    // The planes at the block's first pixel centre; lanes add at most 3 pixel steps in T. (Evaluating
    // in float from vertex 0, possibly thousands of pixels away in the guard band, cancelled large
    // terms: errors reached 2e-4 of the distance on a grazing floor.)
    Plane<T> pq, pq1, pq2;
    if constexpr (std::is_same_v<T, float>) {
        const double ox = bx - tileX0, oy = by - tileY0;
        auto at = [&](const double (&p)[3]) { return Plane<float>{float(p[0] + p[1] * ox + p[2] * oy), float(p[1]), float(p[2])}; };
        pq = at(slot.q);
        pq1 = at(slot.q1);
        pq2 = at(slot.q2);
    } else {
        const TrianglePlanes<double> planes = trianglePlanes<double>(tri);
        const double blockX = bx + 0.5 - planes.x0, blockY = by + 0.5 - planes.y0;
        pq = {T(planes.q(blockX, blockY)), T(planes.q.dx), T(planes.q.dy)};
        pq1 = {T(planes.q1(blockX, blockY)), T(planes.q1.dx), T(planes.q1.dy)};
        pq2 = {T(planes.q2(blockX, blockY)), T(planes.q2.dx), T(planes.q2.dy)};
    }
    f.mask = lanesMask;
    f.x0 = bx;
    f.y0 = by;
    f.draw = tri.draw;
    f.material = draw.material;
    f.primitive = tri.primitive;
    f.backFacing = (tri.flags & kBackFacing) != 0;

    uint32_t corner[3];
    for (int k = 0; k < 3; ++k) corner[k] = cornerIndex(draw.mesh, tri.primitive, k);

    // Perspective-correct barycentrics (b1, b2) of the source triangle, per lane.
    alignas(64) T b1[kBatchLanes], b2[kBatchLanes];
    alignas(64) T db1dx[kBatchLanes], db1dy[kBatchLanes], db2dx[kBatchLanes], db2dy[kBatchLanes];
    const bool wantDerivatives = (varyings & kVaryUV) != 0;
    for (int lane = 0; lane < kBatchLanes; ++lane) {
        const T ox = T(lane & 3), oy = T(lane >> 2);
        const T q = pq(ox, oy), q1 = pq1(ox, oy), q2 = pq2(ox, oy);
        const T w = T(1) / q;
        // Sub-triangle barycentrics, clamped so that edges never extrapolate.
        const T l1 = std::clamp(q1 * w, T(0), T(1)), l2 = std::clamp(q2 * w, T(0), T(1));
        const T l0 = std::max(T(1) - l1 - l2, T(0));
        b1[lane] = l0 * T(tri.bary[0][0]) + l1 * T(tri.bary[1][0]) + l2 * T(tri.bary[2][0]);
        b2[lane] = l0 * T(tri.bary[0][1]) + l1 * T(tri.bary[1][1]) + l2 * T(tri.bary[2][1]);
        if (wantDerivatives) {
            // d(lk)/dx = (dqk/dx - lk * dq/dx) / q
            const T dl1dx = (pq1.dx - l1 * pq.dx) * w, dl1dy = (pq1.dy - l1 * pq.dy) * w;
            const T dl2dx = (pq2.dx - l2 * pq.dx) * w, dl2dy = (pq2.dy - l2 * pq.dy) * w;
            const T dl0dx = -dl1dx - dl2dx, dl0dy = -dl1dy - dl2dy;
            db1dx[lane] = dl0dx * T(tri.bary[0][0]) + dl1dx * T(tri.bary[1][0]) + dl2dx * T(tri.bary[2][0]);
            db1dy[lane] = dl0dy * T(tri.bary[0][0]) + dl1dy * T(tri.bary[1][0]) + dl2dy * T(tri.bary[2][0]);
            db2dx[lane] = dl0dx * T(tri.bary[0][1]) + dl1dx * T(tri.bary[1][1]) + dl2dx * T(tri.bary[2][1]);
            db2dy[lane] = dl0dy * T(tri.bary[0][1]) + dl1dy * T(tri.bary[1][1]) + dl2dy * T(tri.bary[2][1]);
        }
    }
    auto lerp3 = [&](const T a[3], T (&dst)[kBatchLanes]) {
        const T d1 = a[1] - a[0], d2 = a[2] - a[0];
        for (int lane = 0; lane < kBatchLanes; ++lane) dst[lane] = a[0] + b1[lane] * d1 + b2[lane] * d2;
    };
    if (varyings & (kVaryPosition | kVaryNormal)) {
        T p[3][3];
        for (int k = 0; k < 3; ++k)
            for (int c = 0; c < 3; ++c) p[c][k] = T(vo.world[corner[k]][c]);
        if (varyings & kVaryPosition)
            for (int c = 0; c < 3; ++c) lerp3(p[c], f.position[c]);
        if (varyings & kVaryNormal) {
            // Geometric normal of the source triangle; its front side follows the winding rule.
            const T e1[3] = {p[0][1] - p[0][0], p[1][1] - p[1][0], p[2][1] - p[2][0]};
            const T e2[3] = {p[0][2] - p[0][0], p[1][2] - p[1][0], p[2][2] - p[2][0]};
            T n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
            const T scale = std::max({std::abs(n[0]), std::abs(n[1]), std::abs(n[2])});
            T len = T(0);
            if (scale > T(0) && std::isfinite(scale)) {
                for (T& c : n) c /= scale;
                len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
            }
            const T sign = vo.mirrored ? T(-1) : T(1);
            for (int c = 0; c < 3; ++c) f.faceNormal[c] = len > T(0) ? sign * n[c] / len : T(c == 2 ? 1 : 0);
            // Corner normals; a zero one (or a mesh without normals) takes the face normal.
            T nc[3][3];
            for (int k = 0; k < 3; ++k) {
                const bool has = !vo.normal.empty() && vo.normal[corner[k]] != glm::vec3(0.0f);
                for (int c = 0; c < 3; ++c) nc[c][k] = has ? T(vo.normal[corner[k]][c]) : f.faceNormal[c];
            }
            for (int c = 0; c < 3; ++c) lerp3(nc[c], f.normal[c]);
        }
    }
    if (varyings & kVaryUV) {
        const auto& uvs = draw.mesh.uvs;
        for (int c = 0; c < 2; ++c) {
            T a[3];
            for (int k = 0; k < 3; ++k) a[k] = uvs.empty() ? T(0) : T(uvs[corner[k]][c]);
            lerp3(a, f.uv[c]);
            const T d1 = a[1] - a[0], d2 = a[2] - a[0];
            for (int lane = 0; lane < kBatchLanes; ++lane) {
                f.duvdx[c][lane] = db1dx[lane] * d1 + db2dx[lane] * d2;
                f.duvdy[c][lane] = db1dy[lane] * d1 + db2dy[lane] * d2;
            }
        }
    }
}

template <class S>
concept TileStateShader = requires { typename S::TileState; };
template <class S>
struct TileStateOf {
    struct type {};
};
template <TileStateShader S>
struct TileStateOf<S> {
    using type = typename S::TileState;
};

// Shades the visible pixels of one tile into colors, one ColorBatch per 4x4 block in
// TileVisibility's block order. Returns the number of fragments shaded.
template <class Shader>
uint64_t shadeTile(const FrameView& frame, const TileInfo& info, std::span<const SetupTriangle* const> triangles,
                   const SlotPlanes* planes, const TileVisibility& vis, const Shader& shader, [[maybe_unused]] void* tileState,
                   ColorBatch* colors) {
    using T = typename Shader::Scalar;
    alignas(64) Fragments<T> fragments;
    alignas(64) ColorBatch out;
    uint64_t shaded = 0;
    const int blocksX = (info.x1 - info.x0 + kBlockSize - 1) / kBlockSize;
    const int blocksY = (info.y1 - info.y0 + kBlockSize - 1) / kBlockSize;
    for (int by = 0; by < blocksY; ++by) {
        for (int bx = 0; bx < blocksX; ++bx) {
            const int blockIndex = by * kBlocksPerTileRow + bx;
            const uint32_t* ids = vis.triangle + blockIndex * kBatchLanes;
            uint32_t remaining = 0;
            for (int lane = 0; lane < kBatchLanes; ++lane) remaining |= uint32_t(ids[lane] != kNoTriangle) << lane;
            // One batch per triangle visible in the block.
            while (remaining) {
                const uint32_t id = ids[__builtin_ctz(remaining)];
                uint32_t mask = 0;
                for (int lane = 0; lane < kBatchLanes; ++lane) mask |= uint32_t(ids[lane] == id) << lane;
                remaining &= ~mask;
                interpolate(frame, *triangles[id], planes[id], info.x0, info.y0, Shader::kVaryings,
                            info.x0 + bx * kBlockSize, info.y0 + by * kBlockSize, mask, fragments);
                if constexpr (TileStateShader<Shader>)
                    shader.shade(fragments, *static_cast<const typename Shader::TileState*>(tileState), out);
                else
                    shader.shade(fragments, out);
                ColorBatch& dst = colors[blockIndex];
                for (int c = 0; c < 4; ++c)
                    for (int lane = 0; lane < kBatchLanes; ++lane)
                        dst.rgba[c][lane] = (mask >> lane & 1) ? out.rgba[c][lane] : dst.rgba[c][lane];
                shaded += uint32_t(__builtin_popcount(mask));
            }
        }
    }
    return shaded;
}

}  // namespace TESSERA_ISA_NAMESPACE

}  // namespace tessera
