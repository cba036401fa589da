// Not API: the definition of render<Shader> (tessera/render.h), the tile loop that a caller's shader is
// inlined into, and the per-frame state it reads. The whole pipeline, in order:
//   vertex (vertex.h) -> clip (clip.h) -> setup (setup.h) -> bin (bin.h)     compiled, parallel front end
//   -> per tile: raster (raster.h) -> shade (shade.h) -> framebuffer        template on the shader
#pragma once
#include <array>
#include <bit>
#include <chrono>
#include <cstring>
#include <memory>
#include <span>
#include <vector>
#if defined(__x86_64__) || defined(__i386__)
#include <x86intrin.h>
#endif

#include "tessera/render.h"
#include "tessera/detail/scheduler.h"
#include "tessera/detail/shade.h"
#include "tessera/detail/simd.h"
#include "tessera/detail/isa.h"

namespace tessera {

// Per-thread scratch of the tile stages, allocated once.
struct TileScratch {
    TileVisibility visibility;
    ColorBatch colors[kTileSize * kTileSize / kBatchLanes];  // one per 4x4 block, block order
    std::vector<const SetupTriangle*> triangles;
    std::vector<TileTriangle> prepared;  // per triangle: what the raster stage hands the shade stage (grows only)
    ShadeScratch<float> shade;
    ShadeScratch<double> referenceShade;  // for shaders with Scalar = double
    uint64_t fragments = 0;
    uint64_t rasterTicks = 0, shadeTicks = 0;  // tileTicks(), summed over this frame's tiles
    std::vector<uint32_t> binnedHere;  // per tile: triangles this worker set up and binned there, this frame
};

// The tile stages time each tile (three reads a tile) with the CPU's time-stamp counter, which ticks at
// a fixed rate (the x86 TSC: constant_tsc). steady_clock's kvm-clock read took 100-150 ns a call on two
// threads of this VM, against 10-20 for rdtsc; render() turns ticks into ms against steady_clock over
// the whole tile stage. Where a thread moves to a CPU whose counter is behind, a tile counts 0.
inline uint64_t tileTicks() {
#if defined(__x86_64__) || defined(__i386__)
    return __rdtsc();
#else
    return uint64_t(std::chrono::steady_clock::now().time_since_epoch().count());
#endif
}
inline uint64_t ticksBetween(uint64_t from, uint64_t to) { return to > from ? to - from : 0; }

// The front end's output for one frame, which the tile stages read (llvmpipe's lp_scene): per draw the
// world-space and projected vertices, and the setup triangles with their bins, chunk by chunk.
struct FrameBins {
    TileGrid grid;
    std::vector<VertexOutput> vertices;                   // per draw
    std::vector<std::vector<ProjectedVertex>> projected;  // per draw, per vertex
    std::vector<Chunk> chunks;
    std::vector<uint32_t> firstChunk;                     // per draw
    size_t trianglesPerChunk = kMaxTrianglesPerChunk;     // this frame's (trianglesPerChunk(), bin.h)
};

// The order the tile stages take tiles in: each worker's share (firsts) the costliest first (as the
// previous frame of the same tile layout measured them, cost), so that the threads' last tiles, taken
// from the ends of the shares, are short and end together.
struct TileSchedule {
    std::vector<int> order;
    std::vector<int> firsts;         // worker w's share of order: [firsts[w], firsts[w + 1])
    std::vector<int> owner, shares;  // per tile, reused: the worker that binned most of its triangles; order's next order
    std::vector<float> cost;         // per tile: the previous frame's raster + shade time, ms
    int costColumns = 0;             // the tilesX cost was measured with (a new layout starts from row order)
};

// Everything a Renderer keeps from frame to frame (nothing is allocated per triangle or per fragment
// once capacities have grown).
struct RendererState {
    explicit RendererState(int threads) : pool(threads) {}
    ThreadPool pool;
    FrameBins bins;
    TileSchedule schedule;
    std::vector<std::unique_ptr<TileScratch>> scratch;  // per worker
    RenderStats stats;
};

// Front end: vertex, clip, setup and bin for all draws. `varyings` says which vertex outputs to keep.
void prepareFrame(RendererState& renderer, const Camera& camera, std::span<const Draw> draws, uint32_t varyings,
                  Framebuffer& target);

// Shares the tiles out among the workers, from schedule.order in cost order: each worker gets first the
// tiles where it binned most triangles (TileScratch::binnedHere), about its part of the previous frame's
// cost (schedule.cost; tiles count alike where there are no costs yet), in that order (order, firsts).
// Part of prepareFrame.
void shareTiles(RendererState& renderer);

// What the tile stages read of draws and of the front end's output (prepareFrame).
FrameView frameView(const FrameBins& bins, std::span<const Draw> draws);

// Collects the tile's triangles from the bins, resolves visibility, and reports what is visible.
TileInfo rasterizeTile(const FrameBins& bins, const FrameView& frame, int tile, TileScratch& scratch);


inline namespace TESSERA_ISA_NAMESPACE {

// Copies the rows of a packed 4x4 block (4 pixels per row) to the framebuffer at dst: with a constant
// size (inlined) when the block is whole, as most are.
template <class Pixel>
TESSERA_INLINE void copyBlockRows(Pixel* dst, size_t pitch, const Pixel* block, int rows, int columns) {
    if (columns == kBlockSize) {
        for (int r = 0; r < rows; ++r) std::memcpy(dst + r * pitch, block + r * kBlockSize, kBlockSize * sizeof(Pixel));
    } else {
        for (int r = 0; r < rows; ++r) std::memcpy(dst + r * pitch, block + r * kBlockSize, size_t(columns) * sizeof(Pixel));
    }
}

// 16 bytes to dst (16-byte aligned) with a streaming store, which writes around the caches: a
// framebuffer line whose 64 bytes are all streamed in a row is never read for ownership.
TESSERA_INLINE void streamStore16(void* dst, const void* src) {
#if defined(__SSE2__)
    _mm_stream_si128(static_cast<__m128i*>(dst), _mm_loadu_si128(static_cast<const __m128i*>(src)));  // (src: any alignment)
#else
    std::memcpy(dst, src, 16);
#endif
}
// Streaming stores are weakly ordered: this one makes them visible before whatever follows (the
// scheduler's handing back of the tile).
TESSERA_INLINE void streamFence() {
#if defined(__SSE2__)
    _mm_sfence();
#endif
}

// Writes a shaded tile into the framebuffer (background (0, 0, 0, 1) where nothing is visible).
// Inline: it runs per pixel, so it is compiled with the shader's instruction set. kOpaque: the shader
// writes alpha 1 everywhere (OpaqueShader), so 8-bit alpha is 255 without encoding it.
template <bool kOpaque = false>
inline void resolveTile(const TileGrid& grid, const TileInfo& info, const TileScratch& scratch, Framebuffer& target) {
    const TileVisibility& vis = scratch.visibility;
    static constexpr float kBackground[4] = {0, 0, 0, 1};
    static_assert(std::endian::native == std::endian::little, "RGBA8 pixels are packed as little-endian uint32");
    static constexpr uint32_t kBackground8 = 0xff000000u;  // (0, 0, 0, 255)
    const size_t pitch = size_t(grid.width);
    uint32_t* const rgba8 = reinterpret_cast<uint32_t*>(target.rgba8.data());
    float* const rgba32f = target.rgba32f.data();
    const bool keepDepth = !target.depth.empty();
    // An RGBA8 tile whose rows are whole 64-byte lines (16 pixels) is written with streaming stores, a row
    // at a time: the framebuffer is written once per frame and is larger than the caches, so ordinary
    // stores would first read each line, and evict what the next tiles need. Rows are whole lines when
    // the pitch is: the framebuffer starts on a line (CacheLineAllocator) and tiles on multiples of 16 pixels.
    constexpr size_t kLinePixels = 64 / sizeof(uint32_t);
    static_assert(kTileSize % kLinePixels == 0);
    const bool stream = target.format == ColorFormat::RGBA8 && pitch % kLinePixels == 0;
    if (info.empty) {
        static const auto kRow8 = [] { std::array<uint32_t, kTileSize> row; row.fill(kBackground8); return row; }();
        static const auto kRow32f = [] {
            std::array<float, 4 * kTileSize> row;
            for (size_t p = 0; p < row.size(); ++p) row[p] = kBackground[p % 4];
            return row;
        }();
        const size_t n = size_t(info.x1 - info.x0);
        for (int y = info.y0; y < info.y1; ++y) {
            const size_t first = size_t(y) * pitch + size_t(info.x0);
            if (keepDepth) std::fill_n(target.depth.data() + first, n, 0.0f);
            if (stream) {
                for (size_t p = 0; p < n; p += 4) streamStore16(rgba8 + first + p, kRow8.data() + p);
            } else if (target.format == ColorFormat::RGBA8) {
                std::memcpy(rgba8 + first, kRow8.data(), n * sizeof(uint32_t));
            } else {
                std::memcpy(rgba32f + first * 4, kRow32f.data(), n * 4 * sizeof(float));
            }
        }
        if (stream) streamFence();
        return;
    }
    // One 4x4 block at a time; a block row is 4 pixels contiguous in the framebuffer.
    alignas(64) uint32_t packedRow[kBlocksPerTileRow][kBatchLanes];  // a block row's pixels, when streaming
    for (int y0 = info.y0; y0 < info.y1; y0 += kBlockSize) {
        // The next block row's framebuffer lines, for writing: the stores would otherwise wait for each
        // line's read for ownership.
        if (target.format == ColorFormat::RGBA8 && !stream) {
            for (int y = y0 + kBlockSize; y < std::min(y0 + 2 * kBlockSize, info.y1); ++y) {
                const char* row = reinterpret_cast<const char*>(rgba8 + size_t(y) * pitch + size_t(info.x0));
                for (int b = 0; b < (info.x1 - info.x0) * 4; b += 64) __builtin_prefetch(row + b, 1);
            }
        }
        for (int x0 = info.x0; x0 < info.x1; x0 += kBlockSize) {
            const int block = ((y0 - info.y0) >> 2) * kBlocksPerTileRow + ((x0 - info.x0) >> 2);
            const int columns = std::min(kBlockSize, info.x1 - x0), rows = std::min(kBlockSize, info.y1 - y0);
            const size_t first = size_t(y0) * pitch + size_t(x0);
            const ColorBatch& c = scratch.colors[block];
            const uint32_t* ids = vis.triangle + block * kBatchLanes;
            if (keepDepth) copyBlockRows(target.depth.data() + first, pitch, vis.depth + block * kBatchLanes, rows, columns);  // 0 where nothing is visible
            if (target.format == ColorFormat::RGBA8) {
                alignas(64) uint32_t blockPixels[kBatchLanes];
                uint32_t* const packed = stream ? packedRow[(x0 - info.x0) >> 2] : blockPixels;
                for (int base = 0; base < kBatchLanes; base += kSimdLanes) {
                    const VInt visible = loadInts(ids + base) != int32_t(kNoTriangle);
                    VInt rgba = kOpaque ? VInt{} + int32_t(0xff000000u) : VInt{};
                    for (int k = 0; k < (kOpaque ? 3 : 4); ++k) rgba |= encodeUnorm8(loadFloats(c.rgba[k] + base)) << (8 * k);
                    // Empty lanes hold whatever the shader left there (encodeUnorm8 takes any float, NaN too).
                    storeInts(packed + base, visible ? rgba : VInt{} + int32_t(kBackground8));
                }
                if (!stream) copyBlockRows(rgba8 + first, pitch, packed, rows, columns);
            } else {
                for (int r = 0; r < rows; ++r) {
                    float* dst = rgba32f + (first + size_t(r) * pitch) * 4;
                    for (int p = 0; p < columns; ++p) {
                        const int lane = r * kBlockSize + p;
                        for (int k = 0; k < 4; ++k) dst[p * 4 + k] = ids[lane] != kNoTriangle ? c.rgba[k][lane] : kBackground[k];
                    }
                }
            }
        }
        if (stream) {  // each framebuffer row: its lines in order, each line's 4 block rows in a row
            const int rows = std::min(kBlockSize, info.y1 - y0), blocks = (info.x1 - info.x0) / kBlockSize;
            for (int r = 0; r < rows; ++r) {
                uint32_t* dst = rgba8 + size_t(y0 + r) * pitch + size_t(info.x0);
                for (int b = 0; b < blocks; ++b) streamStore16(dst + b * kBlockSize, packedRow[b] + r * kBlockSize);
            }
        }
    }
    if (stream) streamFence();
}

template <class Shader>
void render(Renderer& handle, const Camera& camera, std::span<const Draw> draws, const Shader& shader, Framebuffer& target) {
    using Clock = std::chrono::steady_clock;
    RendererState& renderer = handle.state();
    prepareFrame(renderer, camera, draws, Shader::kVaryings, target);
    const FrameView frame = frameView(renderer.bins, draws);
    // One tile state per worker, each on cache lines of its own: a worker's beginTile writes its state
    // while another worker's shader reads its own.
    struct alignas(64) WorkerState {
        typename TileStateOf<Shader>::type state;
    };
    std::vector<WorkerState> states(size_t(renderer.pool.threadCount()));
    const auto start = Clock::now();
    const uint64_t startTicks = tileTicks();
    renderer.pool.parallelForPreferring(renderer.schedule.firsts, [&](int item, int worker) {
        const int tile = renderer.schedule.order[size_t(item)];
        DenormalsAreZero ftz;
        TileScratch& scratch = *renderer.scratch[size_t(worker)];
        const uint64_t t0 = tileTicks();
        const TileInfo info = rasterizeTile(renderer.bins, frame, tile, scratch);
        const uint64_t t1 = tileTicks();
        if (!info.empty) {
            if constexpr (TileStateShader<Shader>) shader.beginTile(info, states[size_t(worker)].state);
            auto& shadeScratch = [&]() -> ShadeScratch<typename Shader::Scalar>& {
                if constexpr (std::is_same_v<typename Shader::Scalar, double>) return scratch.referenceShade;
                else return scratch.shade;
            }();
            scratch.fragments += shadeTile(frame, info, scratch.triangles, scratch.prepared.data(), scratch.visibility, shader,
                                           &states[size_t(worker)].state, shadeScratch, scratch.colors);
        }
        resolveTile<OpaqueShader<Shader>>(renderer.bins.grid, info, scratch, target);
        const uint64_t t2 = tileTicks();
        renderer.schedule.cost[size_t(tile)] = float(ticksBetween(t0, t2));  // in ms below
        scratch.rasterTicks += ticksBetween(t0, t1);
        scratch.shadeTicks += ticksBetween(t1, t2);
    });
    RenderStats& stats = renderer.stats;
    stats.tilesMs = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    const uint64_t stageTicks = ticksBetween(startTicks, tileTicks());
    const double msPerTick = stageTicks > 0 ? stats.tilesMs / double(stageTicks) : 0.0;
    for (float& cost : renderer.schedule.cost) cost = float(cost * msPerTick);  // every tile ran this frame
    for (auto& s : renderer.scratch) {
        stats.fragmentsShaded += s->fragments;
        stats.rasterMs += double(s->rasterTicks) * msPerTick;
        stats.shadeMs += double(s->shadeTicks) * msPerTick;
        s->fragments = 0;
        s->rasterTicks = s->shadeTicks = 0;
    }
}

}  // namespace TESSERA_ISA_NAMESPACE

}  // namespace tessera
