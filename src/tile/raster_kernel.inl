// The raster stage's tile kernel (raster.h), included by kernels.cpp, compiled once per instruction
// set with TESSERA_ISA_NAMESPACE naming it.
#include <algorithm>
#include <cstring>
#include <vector>

#include "simd/kernels.h"
#include "tessera/detail/simd.h"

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
    int32_t maxOver(int i, int j, int size) const { return at(i, j) + rise(size); }
    int32_t rise(int size) const {
        return (std::max(a, 0) + std::max(b, 0)) * (size - 1);
    }  // largest change over a size x size block
};

struct TriangleInTile {
    TileEdge edges[3];
    Plane<float> depth;      // anchored at the tile's first pixel centre
    int loX, loY, hiX, hiY;  // the triangle's pixel bounds in the tile, inclusive
    uint32_t slot;
    float nearest;  // no fragment of the triangle is nearer (larger) than this, rounding included
};

// The per-lane terms of a triangle's in-tile edges, computed once per triangle: a*lx + b*ly for the
// pixel lanes of a 4x4 block (step by step); four times that is the same at the first pixels of the 16
// blocks of a 16x16 region (lane 4 * by + bx for block (bx, by)).
constexpr int kSteps = 16 / kSimdLanes;
struct EdgeLanes {
    VInt pixel[3][kSteps];
};
TESSERA_INLINE EdgeLanes edgeLanes(const TileEdge (&edges)[3]) {
    EdgeLanes l;
    for (int k = 0; k < 3; ++k) {
        for (int s = 0; s < kSteps; ++s) {
            const VInt lane = laneIndex() + s * kSimdLanes;
            l.pixel[k][s] = edges[k].a * (lane & 3) + edges[k].b * (lane >> 2);
        }
    }
    return l;
}

// What a 16x16 region's blocks start from, computed once per region with the blocks side by side in
// lanes: each edge's value and the depth plane at each block's first pixel (block 4 * by + bx).
struct RegionBlocks {
    alignas(64) int32_t edge[3][16];
    alignas(64) float depth[16];
};
TESSERA_INLINE void regionBlocks(const TriangleInTile& t, const EdgeLanes& lanes, int i16, int j16, RegionBlocks& out) {
    for (int step = 0; step < kSteps; ++step) {
        const int base = step * kSimdLanes;
        for (int k = 0; k < 3; ++k)
            storeInts(reinterpret_cast<uint32_t*>(out.edge[k] + base),
                      t.edges[k].at(i16, j16) + 4 * lanes.pixel[k][step]);
        const VInt lane = laneIndex() + base;
        // (As t.depth(i, j) computes it, lane by lane: the same roundings.)
        const VFloat x = __builtin_convertvector(i16 + 4 * (lane & 3), VFloat),
                     y = __builtin_convertvector(j16 + 4 * (lane >> 2), VFloat);
        storeFloats(out.depth + base, t.depth.at0 + t.depth.dx * x + t.depth.dy * y);
    }
}

// Hierarchical Z: for each 4x4 block, 16x16 region and the tile, the farthest depth where all pixels
// are covered, else 0. A triangle whose nearest depth is below it cannot win any pixel there. Depths
// only ever grow, so a bound that is not updated stays valid.
constexpr int kRegionsPerTileRow = kTileSize / 16;
struct HierarchicalZ {
    float block[kBlocksPerTileRow * kBlocksPerTileRow];
    float region[kRegionsPerTileRow * kRegionsPerTileRow];
    float tile;
};

// Sets up triangle st (slot `slot` of the tile's list) for the tile whose first pixel is (ox, oy), of
// tileW x tileH pixels: its in-tile edges, depth plane and bounds, and prepared. False if it misses the tile.
TESSERA_INLINE bool triangleInTile(const TileGrid& grid, const FrameView& frame, const SetupTriangle& st, uint32_t slot,
                                   int ox, int oy, int tileW, int tileH, TriangleInTile& t, TileTriangle& out) {
    const int64_t cx = int64_t(ox) * kSubpixelScale + kSubpixelScale / 2;
    const int64_t cy = int64_t(oy) * kSubpixelScale + kSubpixelScale / 2;
    constexpr int64_t kSpan = int64_t(kTileSize - 1) * kSubpixelScale;
    t.slot = slot;
    const PixelBounds bounds = pixelBounds(st, grid.width, grid.height);
    t.loX = std::max(bounds.minX - ox, 0);
    t.hiX = std::min(bounds.maxX - ox, tileW - 1);
    t.loY = std::max(bounds.minY - oy, 0);
    t.hiY = std::min(bounds.maxY - oy, tileH - 1);
    if (t.loX > t.hiX || t.loY > t.hiY) return false;
    bool rejected = false;
    for (int k = 0; k < 3; ++k) {
        const Edge e = edgeFunction(st, k);
        const int64_t value = e.a * cx + e.b * cy + e.c;
        const int64_t lo = value + (std::min<int64_t>(e.a, 0) + std::min<int64_t>(e.b, 0)) * kSpan;
        const int64_t hi = value + (std::max<int64_t>(e.a, 0) + std::max<int64_t>(e.b, 0)) * kSpan;
        rejected |= hi < 0;
        t.edges[k] = lo >= 0 ? TileEdge{0, 0, 0} : TileEdge{e.a, e.b, int32_t(value >> kSubpixelBits)};
    }
    if (rejected) return false;
    // In double, anchored at this tile's first pixel centre (vertex 0 may be 2^14 px away).
    out.inverseArea = inverseDoubleArea(st);
    const ScreenBarycentrics<double> b = screenBarycentrics<double>(st, out.inverseArea);
    const VertexDepths& d = out.depths = vertexDepths(frame, st);
    const double depthAt[3] = {d.depth[0], d.depth[1], d.depth[2]};
    const Plane<double> depth = planeThrough(b, depthAt);
    t.depth = {float(depth(ox + 0.5 - b.x0, oy + 0.5 - b.y0)), float(depth.dx), float(depth.dy)};
    if (frame.depthSlopeBias != 0)  // (below the bound that `nearest` is, like the slack)
        t.depth.at0 -= frame.depthSlopeBias * (std::abs(t.depth.dx) + std::abs(t.depth.dy));
    // Inside the triangle the depth is a convex combination of the vertices'; the float plane adds
    // at most a few roundings of its largest term within the tile.
    const float slack =
        8.0f * 0x1p-24f * (std::abs(t.depth.at0) + (kTileSize - 1) * (std::abs(t.depth.dx) + std::abs(t.depth.dy)));
    t.nearest = std::min(std::max({d.depth[0], d.depth[1], d.depth[2]}), 1.0f) + slack;
    return true;
}

// Coverage and depth of step `step` (kSimdLanes pixels) of the 4x4 block at tile pixel (i, j), whose
// first pixel has edge values at0..at2 and depth z0 (RegionBlocks): the one place they are computed, so
// that rasterBlock and coverTriangleKernel agree to the bit.
TESSERA_INLINE VInt blockStep(const TriangleInTile& t, const EdgeLanes& lanes, int32_t at0, int32_t at1, int32_t at2,
                              float z0, int step, int i, int j, bool clip, int lastX, int lastY, VFloat& z) {
    const VInt lane = laneIndex() + step * kSimdLanes;
    const VInt lx = lane & 3, ly = lane >> 2;
    VInt inside = ((at0 + lanes.pixel[0][step]) | (at1 + lanes.pixel[1][step]) | (at2 + lanes.pixel[2][step])) >= 0;
    if (clip) inside &= (lx + i <= lastX) & (ly + j <= lastY);
    // Clamped to the depth range like GL's window depth: a vertex clamped into the guard band
    // (setup.cpp) can make the plane extrapolate slightly beyond [0, 1].
    z = vmin(
        vmax(z0 + t.depth.dx * __builtin_convertvector(lx, VFloat) + t.depth.dy * __builtin_convertvector(ly, VFloat),
             splat(0.0f)),
        splat(1.0f));
    return inside;
}

// Coverage, depth test and write of the 4x4 block at tile pixel (i, j), block b of its region, kSimdLanes
// pixels at a time.
// clip: the block crosses the framebuffer's edge, at tile pixel (lastX, lastY). (Pixels inside the
// edges are inside the triangle's bounds: only the framebuffer needs a test of its own.) No branch on
// whether the block is inside all edges: which blocks are varies too irregularly to predict, and the
// edge test costs less than a mispredicted branch. updateBound: the block's 16x16 region is inside the
// triangle (the same for all the region's blocks, so the branch predicts well), which is where the
// block's hierarchical-Z bound is worth its reduction over the lanes.
TESSERA_INLINE void rasterBlock(const TriangleInTile& t, const EdgeLanes& lanes, const RegionBlocks& region, int b,
                                int i, int j, bool clip, bool updateBound, int lastX, int lastY, TileVisibility& vis,
                                HierarchicalZ& hiZ) {
    const int block = (j >> 2) * kBlocksPerTileRow + (i >> 2);
    if (t.nearest < hiZ.block[block]) return;
    const int first = tileOffset(i, j);
    const float z0 = region.depth[b];
    const VInt slot = VInt{} + int32_t(t.slot);
    const int32_t at0 = region.edge[0][b], at1 = region.edge[1][b], at2 = region.edge[2][b];
    VFloat farthest = splat(1.0f);
    for (int step = 0; step < kSteps; ++step) {
        const int base = step * kSimdLanes;
        VFloat z;
        const VInt inside = blockStep(t, lanes, at0, at1, at2, z0, step, i, j, clip, lastX, lastY, z);
        float* depth = vis.depth + first + base;
        uint32_t* slots = vis.triangle + first + base;
        const VFloat old = loadFloats(depth);
        const VInt oldSlot = loadInts(slots);
        // Reversed-Z: nearer is larger; on equal depth the earlier triangle (lower slot) stays, whatever
        // the order triangles are rasterized in. (An empty pixel holds kNoTriangle, -1 as int32.)
        const VInt pass = inside & ((z > old) | ((z == old) & (slot < oldSlot)));
        const VFloat newDepth = select(pass, z, old);
        const VInt newSlot = pass ? slot : oldSlot;
        storeFloats(depth, newDepth);
        storeInts(slots, newSlot);
        farthest = vmin(farthest, newDepth);
    }
    // The block's farthest depth now: a bound that only grows (depths only grow), and 0 while a pixel
    // is empty (depth 0).
    if (updateBound) hiZ.block[block] = horizontalMin(farthest);
}

// 16-bit sort key of a triangle's nearest depth, ascending from near to far: clamped to [0, 1] (NaN to
// 0), where the float's bits are monotonic.
TESSERA_INLINE uint32_t nearFirstKey(float nearest) {
    const float clamped = nearest > 0.0f ? (nearest < 1.0f ? nearest : 1.0f) : 0.0f;
    uint32_t bits;
    std::memcpy(&bits, &clamped, sizeof bits);
    return (0x3f800000u - bits) >> 14;  // < 2^16
}

// The region's 16 4x4 blocks that lie outside an edge, bit 4 * by + bx for block (bx, by) (kSimdLanes
// at a time): where the edge's largest value over the block is negative.
TESSERA_INLINE uint32_t blocksOutside(const TileEdge (&edges)[3], const RegionBlocks& region) {
    uint32_t bits = 0;
    for (int step = 0; step < kSteps; ++step) {
        VInt outside{};
        for (int k = 0; k < 3; ++k)
            outside |= loadInts(reinterpret_cast<const uint32_t*>(region.edge[k]) + step * kSimdLanes) +
                           edges[k].rise(kBlockSize) <
                       0;
        bits |= bitmask(outside) << (step * kSimdLanes);
    }
    return bits;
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

// What is visible in vis: pixel count and depth range.
TileCoverage tileCoverageKernel(const TileVisibility& vis) {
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

TileCoverage rasterTileKernel(const TileGrid& grid, const FrameView& frame, int tileX, int tileY,
                              std::span<const SetupTriangle* const> triangles, const uint8_t* skip,
                              TileTriangle* prepared, TileVisibility& vis) {
    std::fill(std::begin(vis.depth), std::end(vis.depth), 0.0f);
    std::fill(std::begin(vis.triangle), std::end(vis.triangle), kNoTriangle);
    const int ox = tileX * kTileSize, oy = tileY * kTileSize;
    const int tileW = std::min(kTileSize, grid.width - ox), tileH = std::min(kTileSize, grid.height - oy);

    // Set up the triangles that reach the tile, then rasterize them nearest first (a stable sort
    // on their nearest depth) so that hierarchical Z rejects what lies behind: the cost of a stack drawn
    // back to front no longer grows with its depth. The result does not depend on the order (slot tie rule).
    thread_local std::vector<TriangleInTile> live;
    thread_local std::vector<uint32_t> keys, order, swap;
    live.clear();
    constexpr size_t kPrefetchAhead = 8;  // setup triangles come from all over the frame's chunks: hide the misses
    for (size_t s = 0; s < triangles.size(); ++s) {
        if (s + kPrefetchAhead < triangles.size()) {
            __builtin_prefetch(triangles[s + kPrefetchAhead]);
            __builtin_prefetch(reinterpret_cast<const char*>(triangles[s + kPrefetchAhead]) + sizeof(SetupTriangle) -
                               1);
        }
        if (skip && skip[s]) continue;
        TriangleInTile t;
        if (triangleInTile(grid, frame, *triangles[s], uint32_t(s), ox, oy, tileW, tileH, t, prepared[s]))
            live.push_back(t);
    }
    keys.resize(live.size());
    order.resize(live.size());
    swap.resize(live.size());
    constexpr size_t kInsertionSortMax = 64;  // below this, insertion beats the radix sort's two 257-entry histograms
    if (live.size() <= kInsertionSortMax) {
        for (uint32_t k = 0; k < live.size(); ++k) {
            keys[k] = nearFirstKey(live[k].nearest);
            uint32_t at = k;
            for (; at > 0 && keys[order[at - 1]] > keys[k]; --at)
                order[at] = order[at - 1];  // stable: equal keys stay behind
            order[at] = k;
        }
    } else {
        uint32_t count[2][257] = {};
        for (size_t k = 0; k < live.size(); ++k) {
            keys[k] = nearFirstKey(live[k].nearest);
            ++count[0][(keys[k] & 0xff) + 1];
            ++count[1][(keys[k] >> 8) + 1];
        }
        for (int d = 0; d < 2; ++d)
            for (int k = 0; k < 256; ++k) count[d][k + 1] += count[d][k];
        for (uint32_t k = 0; k < live.size(); ++k) swap[count[0][keys[k] & 0xff]++] = k;
        for (uint32_t k : swap) order[count[1][keys[k] >> 8]++] = k;
    }

    HierarchicalZ hiZ{};
    for (uint32_t index : order) {
        const TriangleInTile& t = live[index];
        if (t.nearest < hiZ.tile) continue;
        const EdgeLanes lanes = edgeLanes(t.edges);
        bool regionsChanged = false;
        // 16x16 regions, then their 4x4 blocks that are not outside an edge.
        for (int j16 = t.loY & ~15; j16 <= t.hiY; j16 += 16) {
            for (int i16 = t.loX & ~15; i16 <= t.hiX; i16 += 16) {
                const int region = (j16 >> 4) * kRegionsPerTileRow + (i16 >> 4);
                if (t.nearest < hiZ.region[region] || blockOutside(t.edges, i16, j16, 16)) continue;
                const bool full16 = blockInside(t.edges, i16, j16, 16);
                // The region's blocks within the triangle's bounds, less those outside an edge.
                uint32_t columns = 0, rows = 0;
                for (int k = 0; k < 4; ++k) {
                    columns |= uint32_t(i16 + 4 * k + 3 >= t.loX && i16 + 4 * k <= t.hiX) << k;
                    rows |= uint32_t(j16 + 4 * k + 3 >= t.loY && j16 + 4 * k <= t.hiY) << (4 * k);
                }
                uint32_t todo = rows * columns;  // bit 4 * by + bx: columns repeated in every row in bounds
                RegionBlocks blocks;
                regionBlocks(t, lanes, i16, j16, blocks);
                if (!full16) todo &= ~blocksOutside(t.edges, blocks);
                for (; todo; todo &= todo - 1) {
                    const int b = __builtin_ctz(todo), i = i16 + 4 * (b & 3), j = j16 + 4 * (b >> 2);
                    const bool clip = i + 3 >= tileW || j + 3 >= tileH;
                    rasterBlock(t, lanes, blocks, b, i, j, clip, full16, tileW - 1, tileH - 1, vis, hiZ);
                }
                if (full16) {  // the region's blocks may all be bounded now
                    float far = 1.0f;
                    for (int b = 0; b < 16; ++b)
                        far = std::min(far, hiZ.block[((j16 >> 2) + b / 4) * kBlocksPerTileRow + (i16 >> 2) + b % 4]);
                    hiZ.region[region] = far;
                    regionsChanged = true;
                }
            }
        }
        if (regionsChanged) hiZ.tile = *std::min_element(std::begin(hiZ.region), std::end(hiZ.region));
    }

    return tileCoverageKernel(vis);
}

// The pixels of tile (tileX, tileY) that triangle tri covers, with their depths, exactly as
// rasterTileKernel computes them (blockStep), block order: depth[p] = -1 where it does not cover.
// prepared receives its TileTriangle. Returns false (and writes nothing) if it misses the tile.
bool coverTriangleKernel(const TileGrid& grid, const FrameView& frame, int tileX, int tileY, const SetupTriangle& tri,
                         TileTriangle& prepared, float* depth) {
    const int ox = tileX * kTileSize, oy = tileY * kTileSize;
    const int tileW = std::min(kTileSize, grid.width - ox), tileH = std::min(kTileSize, grid.height - oy);
    TriangleInTile t;
    if (!triangleInTile(grid, frame, tri, 0, ox, oy, tileW, tileH, t, prepared)) return false;
    std::fill(depth, depth + kTileSize * kTileSize, -1.0f);
    const EdgeLanes lanes = edgeLanes(t.edges);
    for (int j16 = t.loY & ~15; j16 <= t.hiY; j16 += 16) {
        for (int i16 = t.loX & ~15; i16 <= t.hiX; i16 += 16) {
            if (blockOutside(t.edges, i16, j16, 16)) continue;
            RegionBlocks blocks;
            regionBlocks(t, lanes, i16, j16, blocks);
            for (int b = 0; b < 16; ++b) {
                const int i = i16 + 4 * (b & 3), j = j16 + 4 * (b >> 2);
                if (i > t.hiX || j > t.hiY || i + 3 < t.loX || j + 3 < t.loY) continue;
                const bool clip = i + 3 >= tileW || j + 3 >= tileH;
                float* out = depth + tileOffset(i, j);
                for (int step = 0; step < kSteps; ++step) {
                    VFloat z;
                    const VInt inside = blockStep(t, lanes, blocks.edge[0][b], blocks.edge[1][b], blocks.edge[2][b],
                                                  blocks.depth[b], step, i, j, clip, tileW - 1, tileH - 1, z);
                    storeFloats(out + step * kSimdLanes, select(inside, z, splat(-1.0f)));
                }
            }
        }
    }
    return true;
}

}  // namespace TESSERA_ISA_NAMESPACE
}  // namespace tessera
