// Bin stage: sorts setup triangles into the screen tiles they may cover.
// Triangles are set up and binned in fixed-size chunks, each with its own bins, so the front end
// runs in parallel; a tile reads the chunks in order, which keeps draw order independent of the
// thread count.
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "tessera/detail/setup.h"
#include "tessera/detail/isa.h"

namespace tessera {

inline constexpr int kTileSize = 64;  // pixels; the unit of parallel work
static_assert(kTileSize % 16 == 0, "tiles descend in 16x16 and 4x4 blocks");

struct TileGrid {
    int width = 0, height = 0;  // framebuffer size in pixels
    int tilesX = 0, tilesY = 0;
    int count() const { return tilesX * tilesY; }
};
TileGrid makeTileGrid(int width, int height);

// Source triangles per chunk, from the frame's triangle count alone (so bins never depend on the thread
// count): at least 8 chunks where chunks of 1024 allow it, so that a scene of a few thousand triangles
// is set up in parallel too, and at most 8192, so that the per-chunk bins of a million triangles stay small.
inline constexpr size_t kMinTrianglesPerChunk = 1024, kMaxTrianglesPerChunk = 8192;
inline size_t trianglesPerChunk(size_t frameTriangles) {
    size_t per = kMinTrianglesPerChunk;
    while (per < kMaxTrianglesPerChunk && per * 8 < frameTriangles) per *= 2;
    return per;
}
// A source triangle clips to at most kMaxClipVertices - 2 screen triangles: chunk indices fit 16 bits.
static_assert(kMaxTrianglesPerChunk * (kMaxClipVertices - 2) <= 65536);

// Setup output and bins of one chunk of source triangles.
struct Chunk {
    std::vector<SetupTriangle> triangles;
    std::vector<VertexDepths> clipped;  // of the triangles cut by clipping (SetupTriangle::clipped)
    // The bins, flat: tile t's are binned[binStart[t], binStart[t + 1]), indices into triangles in draw
    // order. (A vector per tile and chunk cost more in headers and slack than the indices themselves.)
    std::vector<uint16_t> binned;
    std::vector<uint32_t> binStart;  // tile count + 1 entries
    uint32_t skipped = 0;            // source triangles setup skipped (an index out of range, a non-finite vertex)
    std::span<const uint16_t> bin(int tile) const {
        return {binned.data() + binStart[size_t(tile)], binned.data() + binStart[size_t(tile) + 1]};
    }
    void clear(int tileCount);
};

// Bins chunk.triangles (at most kMaxTrianglesPerChunk source triangles' worth).
void binTriangles(const TileGrid& grid, Chunk& chunk);

// The per-frame data the tile stages read.
struct FrameView {
    std::span<const Draw> draws;
    std::span<const VertexOutput> vertices;                   // one per draw
    std::span<const std::vector<ProjectedVertex>> projected;  // one per draw
    std::span<const Chunk> chunks;         // each draw's, in draw order, trianglesPerChunk source triangles each
    std::span<const uint32_t> firstChunk;  // per draw: the index of its first chunk
    size_t trianglesPerChunk = kMaxTrianglesPerChunk;
    // The shadow pass's polygon offset (shadow.h): the raster stage lowers each triangle's reversed-Z depth
    // plane by this times its slope |dz/dx| + |dz/dy| per pixel. 0 in a frame.
    float depthSlopeBias = 0;
};

inline namespace TESSERA_ISA_NAMESPACE {

// 1/w and depth at the vertices of t, a triangle of frame's chunks.
inline VertexDepths vertexDepths(const FrameView& frame, const SetupTriangle& t) {
    std::span<const VertexDepths> clipped;
    if (t.flags & kClipped)
        clipped = frame.chunks[frame.firstChunk[t.draw] + t.primitive / frame.trianglesPerChunk].clipped;
    return vertexDepths(frame.draws[t.draw].mesh, frame.projected[t.draw], clipped, t);
}

}  // namespace TESSERA_ISA_NAMESPACE

}  // namespace tessera
