// Framebuffer stage, AOVs (tessera/framebuffer.h): each visible pixel's depth, normal, position and ids,
// from the tile's visibility after the opaque and alpha-tested passes: the visible triangle's surface at
// the pixel centre, in double. Inline, compiled with the shader's instruction set (render.h).
#pragma once
#include <algorithm>
#include <cmath>
#include <limits>
#include <span>

#include "tessera/camera.h"
#include "tessera/detail/raster.h"
#include "tessera/detail/shade.h"  // kBlendedOnly
#include "tessera/detail/vertex.h"
#include "tessera/framebuffer.h"

namespace tessera {

// A visible triangle as the AOVs read it. With C'_k = (x, y, w) of its clip-space corners and a pixel centre's
// NDC point p = (nx, ny, 1), e_k = dot(edge[k], p) with edge[k] = cross(C'_{k+1}, C'_{k+2}): the corners'
// barycentrics at the surface point seen through p are e_k / sum(e) and its w (the view depth) is
// det(C'_0, C'_1, C'_2) / sum(e). Exact in double whatever the rasterizer snapped or clipped.
struct AovTriangle {
    glm::dvec3 edge[3];
    double det;
    double clipZ[3], clipW[3];  // depth.ndc = sum(e_k z_k) / det
    glm::dvec3 world[3];        // corner positions
    glm::dvec3 normal[3];       // corner normals, reversed on a drawn back face (the face normal for a zero one)
    glm::dvec3 face;            // unit face normal on the drawn side
    uint32_t instance, primitive, material;
};

// Per-worker storage of the AOV stage, reused from tile to tile.
struct AovScratch {
    std::vector<AovTriangle> triangles;  // the tile's visible triangles
    std::vector<uint32_t> slotOf;        // per triangle of the tile's list: index into triangles, or kNoTriangle
};

inline namespace TESSERA_ISA_NAMESPACE {

inline void prepareAovTriangle(const FrameView& frame, const SetupTriangle& tri, const glm::dmat4& clipFromWorld,
                               AovTriangle& a) {
    const Draw& draw = frame.draws[tri.draw];
    const VertexOutput& vo = frame.vertices[tri.draw];
    const std::span<const glm::vec3> world = worldPositions(draw, vo);
    glm::dvec3 c[3];
    uint32_t corner[3];
    for (int k = 0; k < 3; ++k) {
        corner[k] = cornerIndex(draw.mesh, tri.primitive, k);
        a.world[k] = glm::dvec3(world[corner[k]]);
        const glm::dvec4 clip = clipFromWorld * glm::dvec4(a.world[k], 1.0);
        c[k] = {clip.x, clip.y, clip.w};
        a.clipZ[k] = clip.z;
        a.clipW[k] = clip.w;
    }
    for (int k = 0; k < 3; ++k) a.edge[k] = glm::cross(c[(k + 1) % 3], c[(k + 2) % 3]);
    a.det = glm::dot(c[0], a.edge[0]);
    const double side = (tri.flags & kBackFacing) ? -1.0 : 1.0;
    const glm::dvec3 n = glm::cross(a.world[1] - a.world[0], a.world[2] - a.world[0]);
    const double length = glm::length(n);
    a.face = length > 0 && std::isfinite(length) ? (vo.mirrored ? -side : side) * n / length : glm::dvec3(0, 0, side);
    for (int k = 0; k < 3; ++k) {
        const bool has = !vo.normal.empty() && vo.normal[corner[k]] != glm::vec3(0.0f);
        a.normal[k] = has ? side * glm::dvec3(vo.normal[corner[k]]) : a.face;
    }
    a.instance = draw.instance;
    a.primitive = tri.primitive;
    a.material = draw.materialId;
}

// Writes the enabled AOVs of the tile's pixels into aovs (row-major, grid.width wide), the surfaces being
// vis's (the opaque and alpha-tested passes'); a pixel only blended fragments reached (kBlendedOnly) is
// background, as BLEND surfaces write no AOVs. clipFromWorld: the frame's (camera.h).
inline void resolveAovTile(const FrameView& frame, const TileGrid& grid, const TileInfo& info,
                           std::span<const SetupTriangle* const> triangles, const glm::dmat4& clipFromWorld,
                           const TileVisibility& vis, AovScratch& scratch, AovBuffers& aovs) {
    const uint32_t on = aovs.enabled;
    scratch.triangles.clear();
    scratch.slotOf.assign(triangles.size(), kNoTriangle);
    const size_t pitch = size_t(grid.width);
    const double sx = 2.0 / grid.width, sy = 2.0 / grid.height;
    for (int y = info.y0; y < info.y1; ++y) {
        for (int x = info.x0; x < info.x1; ++x) {
            const size_t p = size_t(y) * pitch + size_t(x);
            // An empty tile's visibility may be another tile's (rasterizeTile skips a tile without triangles).
            const int t = tileOffset(x - info.x0, y - info.y0);
            const uint32_t id = info.empty ? kNoTriangle : vis.triangle[t];
            if (id == kNoTriangle || id == kBlendedOnly) {
                if (on & kAovDepth) aovs.depth[p] = kInfinity;
                if (on & kAovNdcDepth) aovs.ndcDepth[p] = 0.0f;
                if (on & kAovInstance) aovs.instance[p] = kAovNoId;
                if (on & kAovPrimitive) aovs.primitive[p] = kAovNoId;
                if (on & kAovMaterial) aovs.material[p] = kAovNoId;
                for (int k = 0; k < 3; ++k) {
                    if (on & kAovNormal) aovs.normal[p * 3 + size_t(k)] = 0.0f;
                    if (on & kAovPosition) aovs.position[p * 3 + size_t(k)] = 0.0f;
                }
                continue;
            }
            if (scratch.slotOf[id] == kNoTriangle) {
                scratch.slotOf[id] = uint32_t(scratch.triangles.size());
                prepareAovTriangle(frame, *triangles[id], clipFromWorld, scratch.triangles.emplace_back());
            }
            const AovTriangle& a = scratch.triangles[scratch.slotOf[id]];
            const glm::dvec3 ndc((x + 0.5) * sx - 1.0, 1.0 - (y + 0.5) * sy, 1.0);
            double e[3] = {glm::dot(a.edge[0], ndc), glm::dot(a.edge[1], ndc), glm::dot(a.edge[2], ndc)};
            const double sum = e[0] + e[1] + e[2];
            double w = a.det / sum, z = (e[0] * a.clipZ[0] + e[1] * a.clipZ[1] + e[2] * a.clipZ[2]) / a.det;
            if (!(w > 0 && w <= std::numeric_limits<float>::max() && std::isfinite(z))) {
                // A triangle seen edge-on (its plane through the eye): its centroid, the raster's depth.
                e[0] = e[1] = e[2] = 1.0;
                w = (a.clipW[0] + a.clipW[1] + a.clipW[2]) / 3;
                z = vis.depth[t];
            }
            // Clamped to the triangle (a pixel centre the snapped triangle covers may lie a hair outside it).
            const double b1 = std::clamp(e[1] / (e[0] + e[1] + e[2]), 0.0, 1.0);
            const double b2 = std::clamp(e[2] / (e[0] + e[1] + e[2]), 0.0, 1.0 - b1);
            if (on & kAovDepth) aovs.depth[p] = float(w);
            if (on & kAovNdcDepth) aovs.ndcDepth[p] = float(z);
            if (on & kAovInstance) aovs.instance[p] = a.instance;
            if (on & kAovPrimitive) aovs.primitive[p] = a.primitive;
            if (on & kAovMaterial) aovs.material[p] = a.material;
            if (on & kAovPosition) {
                const glm::dvec3 P = a.world[0] + b1 * (a.world[1] - a.world[0]) + b2 * (a.world[2] - a.world[0]);
                for (int k = 0; k < 3; ++k) aovs.position[p * 3 + size_t(k)] = float(P[k]);
            }
            if (on & kAovNormal) {
                // The shading normal (docs/scene-and-lighting.md, "AOVs"); the face normal where it (nearly) vanishes.
                glm::dvec3 n = a.normal[0] + b1 * (a.normal[1] - a.normal[0]) + b2 * (a.normal[2] - a.normal[0]);
                const double length = glm::length(n);
                n = length > 1e-9 ? n / length : a.face;
                for (int k = 0; k < 3; ++k) aovs.normal[p * 3 + size_t(k)] = float(n[k]);
            }
        }
    }
}

}  // namespace TESSERA_ISA_NAMESPACE
}  // namespace tessera
