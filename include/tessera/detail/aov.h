// Framebuffer stage, AOVs (tessera/framebuffer.h): each visible pixel's depth, normal, position and ids,
// from the tile's visibility after the opaque and alpha-tested passes: the visible triangle's surface at
// the pixel centre, its plane evaluated in double, what follows in float, per 4x4 block. Inline, compiled
// with the shader's instruction set (render.h).
#pragma once
#include <algorithm>
#include <cstring>
#include <iterator>
#include <cmath>
#include <limits>
#include <span>

#include "tessera/camera.h"
#include "tessera/detail/raster.h"
#include "tessera/detail/resolve.h"  // streamStore16
#include "tessera/detail/simd.h"
#include "tessera/detail/shade.h"  // kBlendedOnly
#include "tessera/detail/vertex.h"
#include "tessera/framebuffer.h"

namespace tessera {

// A visible triangle as the AOVs read it. With C'_k = (x, y, w) of its clip-space corners and a pixel centre's
// NDC point p = (nx, ny, 1), e_k = dot(cross(C'_{k+1}, C'_{k+2}), p): the corners' barycentrics at the
// surface point seen through p are e_k / sum(e), and its w (the view depth) is det(C'_0, C'_1, C'_2) / sum(e).
// That is the triangle's own plane, whatever the rasterizer snapped or clipped. Everything is divided by
// |det|, so that the float evaluation per pixel stays in range: then w = sign(det) / sum(e).
struct AovTriangle {
    double e[3][3];  // e_k at pixel centre (x, y), in pixels: e[k][0] + e[k][1] x + e[k][2] y
    float sign;      // of det; 0 when the plane holds the eye (seen edge-on): every pixel takes the centroid
    float clipZ[3], centroidW;
    glm::vec3 world[3], normal[3];  // normal: the corner normals, reversed on a drawn back face (the face
                                    // normal for a zero one)
    glm::vec3 face;                 // unit face normal on the drawn side
};

// The geometric AOVs; the ids need no AovTriangle.
inline constexpr uint32_t kAovGeometric = kAovDepth | kAovNdcDepth | kAovPosition | kAovNormal;

// Per-worker storage of the AOV stage, reused from tile to tile.
struct AovScratch {
    std::vector<AovTriangle> triangles;  // the tile's visible triangles
    std::vector<uint32_t> slotOf;        // per triangle of the tile's list: index into triangles, or kNoTriangle
};

inline namespace TESSERA_ISA_NAMESPACE {

// a for tri, as far as the AOVs `on` need it.
inline void prepareAovTriangle(const FrameView& frame, const TileGrid& grid, const SetupTriangle& tri,
                               const glm::dmat4& clipFromWorld, uint32_t on, AovTriangle& a) {
    const Draw& draw = frame.draws[tri.draw];
    const VertexOutput& vo = frame.vertices[tri.draw];
    const std::span<const glm::vec3> world = worldPositions(draw, vo);
    glm::dvec3 c[3], p[3];
    uint32_t corner[3];
    double w = 0;
    for (int k = 0; k < 3; ++k) {
        corner[k] = cornerIndex(draw.mesh, tri.primitive, k);
        p[k] = glm::dvec3(world[corner[k]]);
        const glm::dvec4 clip = clipFromWorld * glm::dvec4(p[k], 1.0);
        c[k] = {clip.x, clip.y, clip.w};
        a.clipZ[k] = float(clip.z);
        a.world[k] = world[corner[k]];
        w += clip.w / 3;
    }
    const glm::dvec3 edge[3] = {glm::cross(c[1], c[2]), glm::cross(c[2], c[0]), glm::cross(c[0], c[1])};
    const double det = glm::dot(c[0], edge[0]);
    const bool plane = det != 0 && std::isfinite(det);
    const double scale = plane ? 1.0 / std::abs(det) : 0.0;
    a.sign = plane ? (det > 0 ? 1.0f : -1.0f) : 0.0f;
    a.centroidW = float(std::max(w, 0.0));  // (a clipped triangle's corners may lie behind the eye)
    // nx = sx (x + 1/2) - 1, ny = 1 - sy (y + 1/2).
    const double sx = 2.0 / grid.width, sy = 2.0 / grid.height;
    for (int k = 0; k < 3; ++k) {
        const glm::dvec3 e = edge[k] * scale;
        a.e[k][0] = e.x * (0.5 * sx - 1.0) + e.y * (1.0 - 0.5 * sy) + e.z;
        a.e[k][1] = e.x * sx;
        a.e[k][2] = -e.y * sy;
    }
    if (!(on & kAovNormal)) return;
    const double side = (tri.flags & kBackFacing) ? -1.0 : 1.0;
    const glm::dvec3 n = glm::cross(p[1] - p[0], p[2] - p[0]);
    const double length = glm::length(n);
    a.face = glm::vec3(length > 0 && std::isfinite(length) ? (vo.mirrored ? -side : side) * n / length
                                                           : glm::dvec3(0, 0, side));
    for (int k = 0; k < 3; ++k) {
        const bool has = !vo.normal.empty() && vo.normal[corner[k]] != glm::vec3(0.0f);
        a.normal[k] = has ? float(side) * vo.normal[corner[k]] : a.face;
    }
}

// One 4x4 block's AOVs, lane by lane (TileVisibility's order), before they are written out.
struct AovBlock {
    alignas(64) float depth[kBatchLanes], ndc[kBatchLanes], position[3][kBatchLanes], normal[3][kBatchLanes];
    alignas(64) uint32_t instance[kBatchLanes], primitive[kBatchLanes], material[kBatchLanes];

    void clear(uint32_t on) {  // the background's values
        if (on & kAovDepth) std::fill_n(depth, kBatchLanes, kInfinity);
        if (on & kAovNdcDepth) std::fill_n(ndc, kBatchLanes, 0.0f);
        if (on & kAovPosition) std::fill_n(&position[0][0], 3 * kBatchLanes, 0.0f);
        if (on & kAovNormal) std::fill_n(&normal[0][0], 3 * kBatchLanes, 0.0f);
        if (on & kAovInstance) std::fill_n(instance, kBatchLanes, kAovNoId);
        if (on & kAovPrimitive) std::fill_n(primitive, kBatchLanes, kAovNoId);
        if (on & kAovMaterial) std::fill_n(material, kBatchLanes, kAovNoId);
    }

    void addIds(uint32_t lanes, uint32_t on, uint32_t instanceId, uint32_t primitiveId, uint32_t materialId) {
        for (int base = 0; base < kBatchLanes; base += kSimdLanes) {
            const VInt take = laneMaskOf<VFloat>(lanes, base);
            if (on & kAovInstance) storeLanes(instance + base, take, instanceId);
            if (on & kAovPrimitive) storeLanes(primitive + base, take, primitiveId);
            if (on & kAovMaterial) storeLanes(material + base, take, materialId);
        }
    }

    // The geometric AOVs (depth, depth.ndc, position, normal) of the lanes `lanes` of the block whose first
    // pixel is (x0, y0), all showing a; vis: the block's raster depths.
    void add(const AovTriangle& a, int x0, int y0, uint32_t lanes, uint32_t on, const float* vis) {
        // The plane in double, all 16 lanes at once (a loop the compiler vectorizes; lanes outside `lanes`
        // may divide by 0 and are never kept): in float, 1/w near a floor's horizon lost 1e-6 of the depth.
        alignas(64) float wLane[kBatchLanes], zLane[kBatchLanes], b1Lane[kBatchLanes], b2Lane[kBatchLanes];
        {
            double e0[3];
            for (int k = 0; k < 3; ++k) e0[k] = a.e[k][0] + a.e[k][1] * x0 + a.e[k][2] * y0;
            for (int i = 0; i < kBatchLanes; ++i) {
                const double ox = i % kBlockSize, oy = i / kBlockSize;
                double e[3];
                for (int k = 0; k < 3; ++k) e[k] = e0[k] + a.e[k][1] * ox + a.e[k][2] * oy;
                const double inverse = 1.0 / (e[0] + e[1] + e[2]);
                wLane[i] = float(a.sign * inverse);
                zLane[i] = float((e[0] * a.clipZ[0] + e[1] * a.clipZ[1] + e[2] * a.clipZ[2]) * a.sign);
                b1Lane[i] = float(e[1] * inverse);
                b2Lane[i] = float(e[2] * inverse);
            }
        }
        for (int base = 0; base < kBatchLanes; base += kSimdLanes) {
            if (!((lanes >> base) & ((1u << kSimdLanes) - 1))) continue;
            const VInt take = laneMaskOf<VFloat>(lanes, base);
            const VFloat w = loadFloats(wLane + base);
            // A pixel whose point the evaluation cannot place (an edge-on plane): the centroid.
            const VInt valid = (w > 0.0f) & (w <= std::numeric_limits<float>::max());
            if (on & kAovDepth) storeLanes(depth + base, take, select(valid, w, splat(a.centroidW)));
            if (on & kAovNdcDepth)
                storeLanes(ndc + base, take, select(valid, loadFloats(zLane + base), loadFloats(vis + base)));
            if (!(on & (kAovPosition | kAovNormal))) continue;
            // Clamped to the triangle (a pixel centre the snapped triangle covers may lie a hair outside it).
            const VFloat third = splat(1.0f / 3.0f), zero = splat(0.0f), one = splat(1.0f);
            const VFloat b1 = select(valid, vmin(vmax(loadFloats(b1Lane + base), zero), one), third);
            const VFloat b2 = select(valid, vmin(vmax(loadFloats(b2Lane + base), zero), one - b1), third);
            auto lerp = [&](const glm::vec3(&v)[3], int c) {
                return v[0][c] + b1 * (v[1][c] - v[0][c]) + b2 * (v[2][c] - v[0][c]);
            };
            if (on & kAovPosition)
                for (int c = 0; c < 3; ++c) storeLanes(position[c] + base, take, lerp(a.world, c));
            if (on & kAovNormal) {
                // The shading normal (docs/scene-and-lighting.md, "AOVs"); the face normal where it (nearly) vanishes.
                const VFloat n[3] = {lerp(a.normal, 0), lerp(a.normal, 1), lerp(a.normal, 2)};
                const VFloat length = vsqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
                const VInt unit = length > 1e-6f;
                const VFloat inverseLength = 1.0f / select(unit, length, one);
                for (int c = 0; c < 3; ++c)
                    storeLanes(normal[c] + base, take, select(unit, n[c] * inverseLength, splat(a.face[c])));
            }
        }
    }
};

// Writes the enabled AOVs of the tile's pixels into aovs (row-major, grid.width wide), the surfaces being
// vis's (the opaque and alpha-tested passes'); a pixel only blended fragments reached (kBlendedOnly) is
// background, as BLEND surfaces write no AOVs. clipFromWorld: the frame's (camera.h).
inline void resolveAovTile(const FrameView& frame, const TileGrid& grid, const TileInfo& info,
                           std::span<const SetupTriangle* const> triangles, const glm::dmat4& clipFromWorld,
                           const TileVisibility& vis, AovScratch& scratch, AovBuffers& aovs) {
    const uint32_t on = aovs.enabled;
    const size_t pitch = size_t(grid.width), plane = pitch * size_t(grid.height);  // (x, y, z planes)
    AovBlock block;
    // The enabled channels: where each one's values go, and where the block holds them.
    struct Channel {
        void* plane;
        const void* lanes;
    };
    Channel channels[11];
    int count = 0;
    auto channel = [&](uint32_t aov, auto& buffer, size_t offset, const void* lanes) {
        if (on & aov) channels[count++] = {buffer.data() + offset, lanes};
    };
    channel(kAovDepth, aovs.depth, 0, block.depth);
    channel(kAovNdcDepth, aovs.ndcDepth, 0, block.ndc);
    for (size_t k = 0; k < 3; ++k) {
        channel(kAovPosition, aovs.position, k * plane, block.position[k]);
        channel(kAovNormal, aovs.normal, k * plane, block.normal[k]);
    }
    channel(kAovInstance, aovs.instance, 0, block.instance);
    channel(kAovPrimitive, aovs.primitive, 0, block.primitive);
    channel(kAovMaterial, aovs.material, 0, block.material);
    // Each block row is gathered, then written a framebuffer row at a time with streaming stores when
    // rows are whole 64-byte lines (as resolveTile's colour): the AOVs are written once per frame, and
    // ordinary stores would first read every line (position and normal are 12 bytes a pixel each).
    const bool stream = pitch % 16 == 0;
    alignas(64) uint32_t rows[std::size(channels)][kBlockSize][kTileSize];
    scratch.triangles.clear();
    scratch.slotOf.assign(triangles.size(), kNoTriangle);
    for (int y0 = info.y0; y0 < info.y1; y0 += kBlockSize) {
        for (int x0 = info.x0; x0 < info.x1; x0 += kBlockSize) {
            const int index = ((y0 - info.y0) / kBlockSize) * kBlocksPerTileRow + (x0 - info.x0) / kBlockSize;
            const uint32_t* ids = vis.triangle + index * kBatchLanes;
            block.clear(on);
            // (An empty tile's visibility may be another tile's: rasterizeTile skips a tile without triangles.)
            uint32_t remaining =
                info.empty ? 0u : ~(lanesEqual(ids, kNoTriangle) | lanesEqual(ids, kBlendedOnly)) & ((1u << kBatchLanes) - 1);
            while (remaining) {
                const uint32_t id = ids[__builtin_ctz(remaining)], lanes = lanesEqual(ids, id);
                remaining &= ~lanes;
                const SetupTriangle& tri = *triangles[id];
                const Draw& draw = frame.draws[tri.draw];
                block.addIds(lanes, on, draw.instance, tri.primitive, draw.materialId);
                if (!(on & kAovGeometric)) continue;
                if (scratch.slotOf[id] == kNoTriangle) {
                    scratch.slotOf[id] = uint32_t(scratch.triangles.size());
                    prepareAovTriangle(frame, grid, tri, clipFromWorld, on, scratch.triangles.emplace_back());
                }
                block.add(scratch.triangles[scratch.slotOf[id]], x0, y0, lanes, on, vis.depth + index * kBatchLanes);
            }
            for (int c = 0; c < count; ++c)
                for (int r = 0; r < kBlockSize; ++r)
                    std::memcpy(&rows[c][r][x0 - info.x0], static_cast<const uint32_t*>(channels[c].lanes) + r * kBlockSize,
                                kBlockSize * sizeof(uint32_t));
        }
        const int height = std::min(kBlockSize, info.y1 - y0);
        const size_t n = size_t(info.x1 - info.x0);
        for (int c = 0; c < count; ++c)
            for (int r = 0; r < height; ++r) {
                uint32_t* dst = static_cast<uint32_t*>(channels[c].plane) + size_t(y0 + r) * pitch + size_t(info.x0);
                if (stream)
                    for (size_t p = 0; p < n; p += 4) streamStore16(dst + p, &rows[c][r][p]);
                else
                    std::memcpy(dst, rows[c][r], n * sizeof(uint32_t));
            }
    }
    if (stream) streamFence();
}

}  // namespace TESSERA_ISA_NAMESPACE
}  // namespace tessera
