// The raster stage's tile kernel (raster.h), included by kernels_<isa>.cpp after defining
// TESSERA_ISA_NAMESPACE; compiled with that instruction set's flags.
#include <algorithm>

#include "kernels.h"
#include "tessera/simd.h"

namespace tessera {
namespace TESSERA_ISA_NAMESPACE {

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

struct TriangleInTile {
    TileEdge edges[3];
    Plane<float> depth;            // anchored at the tile's first pixel centre
    int loX, loY, hiX, hiY;        // the triangle's pixel bounds in the tile, inclusive
    uint32_t slot;
};

// Coverage, depth test and write of the 4x4 block at tile pixel (i, j), kSimdLanes pixels at a time.
// full: every pixel centre of the block is inside all three edges; clip: the block crosses the
// triangle's bounds (or the framebuffer's edge).
TESSERA_INLINE void rasterBlock(const TriangleInTile& t, int i, int j, bool full, bool clip, TileVisibility& vis) {
    const int first = tileOffset(i, j);
    const float z0 = t.depth(float(i), float(j));
    const VInt slot = VInt{} + int32_t(t.slot);
    for (int base = 0; base < kBatchLanes; base += kSimdLanes) {
        const VInt lane = laneIndex() + base;
        const VInt lx = lane & 3, ly = lane >> 2;
        VInt inside = VInt{} - 1;
        if (!full) {
            const TileEdge (&e)[3] = t.edges;
            inside = ((e[0].at(i, j) + e[0].a * lx + e[0].b * ly) | (e[1].at(i, j) + e[1].a * lx + e[1].b * ly) |
                      (e[2].at(i, j) + e[2].a * lx + e[2].b * ly)) >= 0;
        }
        if (clip) {
            const VInt x = lx + i, y = ly + j;
            inside &= (x >= t.loX) & (x <= t.hiX) & (y >= t.loY) & (y <= t.hiY);
        }
        // Clamped to the depth range like GL's window depth: a vertex clamped into the guard band
        // (setup.cpp) can make the plane extrapolate slightly beyond [0, 1].
        const VFloat z = vmin(vmax(z0 + t.depth.dx * __builtin_convertvector(lx, VFloat) +
                                       t.depth.dy * __builtin_convertvector(ly, VFloat),
                                   splat(0.0f)),
                              splat(1.0f));
        float* depth = vis.depth + first + base;
        uint32_t* slots = vis.triangle + first + base;
        const VFloat old = loadFloats(depth);
        // Reversed-Z: nearer is larger; on equal depth the earlier triangle stays.
        const VInt pass = inside & (z > old);
        storeFloats(depth, select(pass, z, old));
        storeInts(slots, pass ? slot : loadInts(slots));
    }
}

TESSERA_INLINE bool blockOutside(const TileEdge (&edges)[3], int i, int j, int size) {
    bool out = false;
    for (const TileEdge& e : edges) out |= e.maxOver(i, j, size) < 0;
    return out;
}
TESSERA_INLINE bool blockInside(const TileEdge (&edges)[3], int i, int j, int size) {
    bool in = true;
    for (const TileEdge& e : edges) in &= e.minOver(i, j, size) >= 0;
    return in;
}

}  // namespace

TileCoverage rasterTileKernel(const TileGrid& grid, int tileX, int tileY, std::span<const SetupTriangle* const> triangles,
                              TileVisibility& vis) {
    std::fill(std::begin(vis.depth), std::end(vis.depth), 0.0f);
    std::fill(std::begin(vis.triangle), std::end(vis.triangle), kNoTriangle);
    const int ox = tileX * kTileSize, oy = tileY * kTileSize;
    const int tileW = std::min(kTileSize, grid.width - ox), tileH = std::min(kTileSize, grid.height - oy);
    const int64_t cx = int64_t(ox) * kSubpixelScale + kSubpixelScale / 2;
    const int64_t cy = int64_t(oy) * kSubpixelScale + kSubpixelScale / 2;
    constexpr int64_t kSpan = int64_t(kTileSize - 1) * kSubpixelScale;

    constexpr size_t kPrefetchAhead = 8;  // setup triangles come from all over the frame's chunks: hide the misses
    for (size_t s = 0; s < triangles.size(); ++s) {
        if (s + kPrefetchAhead < triangles.size()) {
            __builtin_prefetch(triangles[s + kPrefetchAhead]);
            __builtin_prefetch(reinterpret_cast<const char*>(triangles[s + kPrefetchAhead]) + sizeof(SetupTriangle) - 1);
        }
        const SetupTriangle& st = *triangles[s];
        TriangleInTile t;
        t.slot = uint32_t(s);
        t.loX = std::max(int(st.minX) - ox, 0);
        t.hiX = std::min(int(st.maxX) - ox, tileW - 1);
        t.loY = std::max(int(st.minY) - oy, 0);
        t.hiY = std::min(int(st.maxY) - oy, tileH - 1);
        if (t.loX > t.hiX || t.loY > t.hiY) continue;
        bool rejected = false;
        for (int k = 0; k < 3; ++k) {
            const Edge e = edgeFunction(st, k);
            const int64_t value = e.a * cx + e.b * cy + e.c;
            const int64_t lo = value + (std::min<int64_t>(e.a, 0) + std::min<int64_t>(e.b, 0)) * kSpan;
            const int64_t hi = value + (std::max<int64_t>(e.a, 0) + std::max<int64_t>(e.b, 0)) * kSpan;
            rejected |= hi < 0;
            t.edges[k] = lo >= 0 ? TileEdge{0, 0, 0} : TileEdge{e.a, e.b, int32_t(value >> kSubpixelBits)};
        }
        if (rejected) continue;
        // In double, anchored at this tile's first pixel centre (vertex 0 may be 2^14 px away).
        const ScreenBarycentrics<double> b = screenBarycentrics<double>(st);
        const double depthAt[3] = {st.depth[0], st.depth[1], st.depth[2]};
        const Plane<double> depth = planeThrough(b, depthAt);
        t.depth = {float(depth(ox + 0.5 - b.x0, oy + 0.5 - b.y0)), float(depth.dx), float(depth.dy)};

        // 16x16 blocks, then 4x4 blocks; fully covered blocks skip the edge tests.
        for (int j16 = t.loY & ~15; j16 <= t.hiY; j16 += 16) {
            for (int i16 = t.loX & ~15; i16 <= t.hiX; i16 += 16) {
                if (blockOutside(t.edges, i16, j16, 16)) continue;
                const bool full16 = blockInside(t.edges, i16, j16, 16);
                for (int j = std::max(j16, t.loY & ~3); j < j16 + 16 && j <= t.hiY; j += 4) {
                    for (int i = std::max(i16, t.loX & ~3); i < i16 + 16 && i <= t.hiX; i += 4) {
                        if (!full16 && blockOutside(t.edges, i, j, 4)) continue;
                        const bool full4 = full16 || blockInside(t.edges, i, j, 4);
                        const bool clip = i < t.loX || j < t.loY || i + 3 > t.hiX || j + 3 > t.hiY;
                        rasterBlock(t, i, j, full4, clip, vis);
                    }
                }
            }
        }
    }

    // What is visible: pixel count and depth range.
    VInt count{};
    VFloat nearest = splat(0.0f), farthest = splat(1.0f);
    for (int p = 0; p < kTileSize * kTileSize; p += kSimdLanes) {
        const VInt visible = loadInts(vis.triangle + p) != int32_t(kNoTriangle);
        const VFloat d = loadFloats(vis.depth + p);
        count -= visible;
        nearest = vmax(nearest, select(visible, d, splat(0.0f)));
        farthest = vmin(farthest, select(visible, d, splat(1.0f)));
    }
    TileCoverage coverage{0, 0.0f, 1.0f};
    for (int i = 0; i < kSimdLanes; ++i) {
        coverage.visiblePixels += count[i];
        coverage.nearDepth = std::max(coverage.nearDepth, nearest[i]);
        coverage.farDepth = std::min(coverage.farDepth, farthest[i]);
    }
    if (coverage.visiblePixels == 0) coverage.farDepth = 0.0f;
    return coverage;
}

}  // namespace TESSERA_ISA_NAMESPACE
}  // namespace tessera
