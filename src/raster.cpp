#include "tessera/raster.h"

#include <algorithm>
#include <cstring>

namespace tessera {
namespace {

// In-tile edge: covered iff m0 + a*i + b*j >= 0 for pixel (i, j) of the tile. With E the 64-bit edge
// value at the tile's first pixel centre, m0 = floor(E / 256) gives the same signs as E itself
// because one pixel step changes E by a multiple of 256. An edge that accepts the whole tile becomes
// a = b = m0 = 0; the others cross the tile, so |values| < 2^30 (setup.h's guard band bound).
struct TileEdge {
    int32_t a, b, m0;
    int32_t at(int i, int j) const { return m0 + a * i + b * j; }
    int32_t minOver(int i, int j, int size) const { return at(i, j) + (std::min(a, 0) + std::min(b, 0)) * (size - 1); }
    int32_t maxOver(int i, int j, int size) const { return at(i, j) + (std::max(a, 0) + std::max(b, 0)) * (size - 1); }
};

constexpr int kLaneX[kBatchLanes] = {0, 1, 2, 3, 0, 1, 2, 3, 0, 1, 2, 3, 0, 1, 2, 3};
constexpr int kLaneY[kBatchLanes] = {0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3};

struct BlockContext {
    TileEdge edges[3];
    Plane<float> depth;  // anchored at the tile's first pixel centre
    uint32_t slot;
};

// Depth test and write for 4x4 block at tile pixel (i, j); coverage mask given.
inline void depthTestBlock(const BlockContext& ctx, int i, int j, uint32_t coverage, TileVisibility& vis) {
    const int base = tileOffset(i, j);
    float* depth = vis.depth + base;
    uint32_t* slot = vis.triangle + base;
    const float z0 = ctx.depth(float(i), float(j));
    for (int lane = 0; lane < kBatchLanes; ++lane) {
        // Clamped to the depth range like GL's window depth: a vertex clamped into the guard band
        // (setup.cpp) can make the plane extrapolate slightly beyond [0, 1].
        const float z = std::clamp(z0 + ctx.depth.dx * float(kLaneX[lane]) + ctx.depth.dy * float(kLaneY[lane]), 0.0f, 1.0f);
        // Reversed-Z: nearer is larger; on equal depth the earlier triangle stays.
        const bool pass = ((coverage >> lane) & 1) && z > depth[lane];
        depth[lane] = pass ? z : depth[lane];
        slot[lane] = pass ? ctx.slot : slot[lane];
    }
}

inline uint32_t coverageMask(const BlockContext& ctx, int i, int j) {
    uint32_t mask = 0;
    for (int lane = 0; lane < kBatchLanes; ++lane) {
        const int x = i + kLaneX[lane], y = j + kLaneY[lane];
        const bool inside = (ctx.edges[0].at(x, y) | ctx.edges[1].at(x, y) | ctx.edges[2].at(x, y)) >= 0;
        mask |= uint32_t(inside) << lane;
    }
    return mask;
}

// Pixels of a 4x4 block at (i, j) that lie inside the rectangle [lo, hi] (tile pixels, inclusive).
inline uint32_t rectMask(int i, int j, int loX, int loY, int hiX, int hiY) {
    uint32_t mask = 0;
    for (int lane = 0; lane < kBatchLanes; ++lane) {
        const int x = i + kLaneX[lane], y = j + kLaneY[lane];
        mask |= uint32_t(x >= loX && x <= hiX && y >= loY && y <= hiY) << lane;
    }
    return mask;
}

}  // namespace

void rasterTile(const TileGrid& grid, int tileX, int tileY, std::span<const SetupTriangle* const> triangles,
                TileVisibility& vis, SlotPlanes* slotPlanes) {
    std::fill(std::begin(vis.depth), std::end(vis.depth), 0.0f);
    std::fill(std::begin(vis.triangle), std::end(vis.triangle), kNoTriangle);
    const int ox = tileX * kTileSize, oy = tileY * kTileSize;
    const int tileW = std::min(kTileSize, grid.width - ox), tileH = std::min(kTileSize, grid.height - oy);
    const int64_t cx = int64_t(ox) * kSubpixelScale + kSubpixelScale / 2;
    const int64_t cy = int64_t(oy) * kSubpixelScale + kSubpixelScale / 2;
    constexpr int64_t kSpan = int64_t(kTileSize - 1) * kSubpixelScale;

    for (size_t s = 0; s < triangles.size(); ++s) {
        const SetupTriangle& t = *triangles[s];
        BlockContext ctx;
        ctx.slot = uint32_t(s);
        bool rejected = false;
        for (int k = 0; k < 3; ++k) {
            const Edge e = edgeFunction(t, k);
            const int64_t value = e.a * cx + e.b * cy + e.c;
            const int64_t lo = value + (std::min<int64_t>(e.a, 0) + std::min<int64_t>(e.b, 0)) * kSpan;
            const int64_t hi = value + (std::max<int64_t>(e.a, 0) + std::max<int64_t>(e.b, 0)) * kSpan;
            if (hi < 0) rejected = true;
            ctx.edges[k] = lo >= 0 ? TileEdge{0, 0, 0} : TileEdge{e.a, e.b, int32_t(value >> kSubpixelBits)};
        }
        if (rejected) continue;
        // All planes in double, anchored at this tile's first pixel centre (vertex 0 may be 2^14 px away).
        const TrianglePlanes<double> planes = trianglePlanes<double>(t);
        const double ax = ox + 0.5 - planes.x0, ay = oy + 0.5 - planes.y0;
        auto anchor = [&](const Plane<double>& p, double (&out)[3]) {
            out[0] = p(ax, ay);
            out[1] = p.dx;
            out[2] = p.dy;
        };
        ctx.depth = {float(planes.depth(ax, ay)), float(planes.depth.dx), float(planes.depth.dy)};
        SlotPlanes& slot = slotPlanes[s];
        anchor(planes.q, slot.q);
        anchor(planes.q1, slot.q1);
        anchor(planes.q2, slot.q2);

        // The triangle's pixel bounds within the tile.
        const int loX = std::max(int(t.minX) - ox, 0), hiX = std::min(int(t.maxX) - ox, tileW - 1);
        const int loY = std::max(int(t.minY) - oy, 0), hiY = std::min(int(t.maxY) - oy, tileH - 1);
        if (loX > hiX || loY > hiY) continue;

        // 16x16 blocks, then 4x4 blocks; fully covered blocks skip the edge tests.
        for (int j16 = loY & ~15; j16 <= hiY; j16 += 16) {
            for (int i16 = loX & ~15; i16 <= hiX; i16 += 16) {
                bool full16 = true, out16 = false;
                for (const TileEdge& e : ctx.edges) {
                    out16 |= e.maxOver(i16, j16, 16) < 0;
                    full16 &= e.minOver(i16, j16, 16) >= 0;
                }
                if (out16) continue;
                for (int j = std::max(j16, loY & ~3); j < j16 + 16 && j <= hiY; j += 4) {
                    for (int i = std::max(i16, loX & ~3); i < i16 + 16 && i <= hiX; i += 4) {
                        uint32_t mask;
                        bool full4 = full16;
                        if (!full16) {
                            bool out4 = false;
                            full4 = true;
                            for (const TileEdge& e : ctx.edges) {
                                out4 |= e.maxOver(i, j, 4) < 0;
                                full4 &= e.minOver(i, j, 4) >= 0;
                            }
                            if (out4) continue;
                        }
                        mask = full4 ? 0xFFFFu : coverageMask(ctx, i, j);
                        // Clip to the framebuffer (partial edge tiles) and the triangle's bounds.
                        if (i < loX || j < loY || i + 3 > hiX || j + 3 > hiY) mask &= rectMask(i, j, loX, loY, hiX, hiY);
                        if (mask) depthTestBlock(ctx, i, j, mask, vis);
                    }
                }
            }
        }
    }
}

}  // namespace tessera
