// Not API: the definition of render<Shader> (tessera/render.h), the tile loop that a caller's shader is
// inlined into, and the per-frame state it reads. The whole pipeline, in order:
//   vertex (vertex.h) -> clip (clip.h) -> setup (setup.h) -> bin (bin.h)     compiled, parallel front end
//   -> per tile: raster (raster.h) -> shade (shade.h) -> framebuffer        template on the shader
#pragma once
#include <algorithm>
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
#include "tessera/shadow.h"
#include "tessera/detail/aov.h"
#include "tessera/detail/scheduler.h"
#include "tessera/detail/resolve.h"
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
    std::vector<uint8_t> pass;           // per triangle: its DrawPass, when a draw of the frame is not Opaque
    bool deferred = false;               // the tile has alpha-tested or blended triangles
    alignas(64) float cover[kTileSize * kTileSize];  // coverTriangle's output, for those
    ShadeScratch<float> shade;
    ShadeScratch<double> referenceShade;  // for shaders with Scalar = double
    AovScratch aov;                       // for targets with AOVs
    uint64_t fragments = 0;
    uint64_t rasterTicks = 0, shadeTicks = 0;  // tileTicks(), summed over this frame's tiles
    std::vector<uint32_t> binnedHere;          // per tile: triangles this worker set up and binned there, this frame
};

// The tile stages time each tile (three reads a tile) with the CPU's time-stamp counter, which ticks at
// a fixed rate (the x86 TSC: constant_tsc; aarch64's virtual counter, cntvct_el0). A steady_clock read can cost 100 ns or more under a VM's
// kvm-clock, against 10-20 for rdtsc (docs/performance-log.md); render() turns ticks into ms against
// steady_clock over the whole tile stage. Where a thread moves to a CPU whose counter is behind, a tile counts 0.
inline uint64_t tileTicks() {
#if defined(__x86_64__) || defined(__i386__)
    return __rdtsc();
#elif defined(__aarch64__)
    uint64_t ticks;
    asm volatile("mrs %0, cntvct_el0" : "=r"(ticks));
    return ticks;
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
    std::vector<uint32_t> firstChunk;                  // per draw
    size_t trianglesPerChunk = kMaxTrianglesPerChunk;  // this frame's (trianglesPerChunk(), bin.h)
};

// The order the tile stages take tiles in: each worker's share (firsts) the costliest first (as the
// previous frame of the same tile layout measured them, cost), so that the threads' last tiles, taken
// from the ends of the shares, are short and end together.
struct TileSchedule {
    std::vector<int> order;
    std::vector<int> firsts;  // worker w's share of order: [firsts[w], firsts[w + 1])
    std::vector<int> owner,
        shares;               // per tile, reused: the worker that binned most of its triangles; order's next order
    std::vector<float> cost;  // per tile: the previous frame's raster + shade time, in ticks (only ratios matter)
    int costColumns = 0;      // the tilesX cost was measured with (a new layout starts from row order)
};

// Everything a Renderer keeps from frame to frame (nothing is allocated per triangle or per fragment
// once capacities have grown).
struct RendererState {
    explicit RendererState(int threads) : pool(threads) {}
    ThreadPool pool;
    FrameBins bins;
    TileSchedule schedule;
    TileSchedule depthSchedule;  // the shadow pass's (shadow.h), whose grid is a map's
    std::vector<std::unique_ptr<TileScratch>> scratch;  // per worker
    RenderStats stats;
    // renderPhong's shadow maps, per light of the frame, with what each was rendered from (phong.cpp).
    std::vector<ShadowMap> shadowMaps;
    std::vector<std::vector<uint64_t>> shadowKeys;
};

// Front end: vertex, clip, setup and bin for all draws. `varyings` says which vertex outputs to keep.
void prepareFrame(RendererState& renderer, const Camera& camera, std::span<const Draw> draws, uint32_t varyings,
                  Framebuffer& target);

// render()'s input checks of draws (render.h): every per-vertex span of a draw is empty or covers its
// positions, else std::invalid_argument naming the draw. Part of prepareBins.
void checkDraws(std::span<const Draw> draws);

// What prepareFrame does after its check of the target, for a view of any projection (clipFromWorld, camera.h's clip space)
// into a width x height grid; farPlane: clip at depth 0. Stage times and triangle counts go to stats. The
// shadow pass's front end (shadow.h).
void prepareBins(RendererState& renderer, const glm::dmat4& clipFromWorld, bool farPlane, std::span<const Draw> draws,
                 uint32_t varyings, int width, int height, RenderStats& stats);

// Shares the tiles out among the workers, from schedule.order in cost order: each worker gets first the
// tiles where it binned most triangles (TileScratch::binnedHere), about its part of the previous frame's
// cost (schedule.cost; tiles count alike where there are no costs yet), in that order (order, firsts).
// Part of prepareFrame.
void shareTiles(RendererState& renderer);

// What the tile stages read of draws and of the front end's output (prepareFrame).
FrameView frameView(const FrameBins& bins, std::span<const Draw> draws);

// Collects the tile's triangles from the bins, resolves visibility, and reports what is visible.
// drawPass (per draw, DrawPass; null: all Opaque): the triangles of other passes are left out and
// flagged in scratch.pass.
TileInfo rasterizeTile(const FrameBins& bins, const FrameView& frame, int tile, const uint8_t* drawPass,
                       TileScratch& scratch);

inline namespace TESSERA_ISA_NAMESPACE {

template <class Shader>
void render(Renderer& handle, const Camera& camera, std::span<const Draw> draws, const Shader& shader,
            Framebuffer& target) {
    using Clock = std::chrono::steady_clock;
    RendererState& renderer = handle.state();
    const uint32_t aovVaryings = target.aovs.enabled & kAovNormal ? kVaryNormal : 0u;  // (the world-space normals)
    prepareFrame(renderer, camera, draws, Shader::kVaryings | aovVaryings, target);
    const FrameView frame = frameView(renderer.bins, draws);
    const glm::dmat4 aovClipFromWorld = clipFromWorld(camera, double(target.width) / target.height);
    // One tile state per worker, each on cache lines of its own: a worker's beginTile writes its state
    // while another worker's shader reads its own.
    struct alignas(64) WorkerState {
        typename TileStateOf<Shader>::type state;
    };
    std::vector<WorkerState> states(size_t(renderer.pool.threadCount()));
    // Per draw, its DrawPass; empty when every draw is Opaque.
    std::vector<uint8_t> drawPass;
    if constexpr (PassShader<Shader>) {
        for (const Draw& d : draws) drawPass.push_back(uint8_t(shader.passOf(d.material)));
        if (std::all_of(drawPass.begin(), drawPass.end(), [](uint8_t p) { return p == uint8_t(DrawPass::Opaque); }))
            drawPass.clear();
    }
    // One fragment batch per worker for the alpha-tested and blended passes.
    std::vector<std::unique_ptr<Fragments<typename Shader::Scalar>>> passFragments(states.size());
    if (!drawPass.empty())
        for (auto& f : passFragments) f = std::make_unique<Fragments<typename Shader::Scalar>>();
    const auto start = Clock::now();
    const uint64_t startTicks = tileTicks();
    renderer.pool.parallelForPreferring(renderer.schedule.firsts, [&](int item, int worker) {
        const int tile = renderer.schedule.order[size_t(item)];
        DenormalsAreZero ftz;
        TileScratch& scratch = *renderer.scratch[size_t(worker)];
        const uint64_t t0 = tileTicks();
        TileInfo info =
            rasterizeTile(renderer.bins, frame, tile, drawPass.empty() ? nullptr : drawPass.data(), scratch);
        bool blended = false;
        if constexpr (PassShader<Shader>) {
            if (scratch.deferred) {
                auto& f = *passFragments[size_t(worker)];
                alphaTestTile(frame, renderer.bins.grid, info, scratch.triangles, scratch.pass.data(),
                              scratch.prepared.data(), scratch.cover, f, scratch.visibility, shader);
                setCoverage(info, tileCoverage(scratch.visibility));
                blended = blendedReach(frame, renderer.bins.grid, info, scratch.triangles, scratch.pass.data(),
                                       scratch.prepared.data(), scratch.cover, scratch.visibility);
            }
        }
        const uint64_t t1 = tileTicks();
        if (!info.empty) {
            if constexpr (TileStateShader<Shader>) shader.beginTile(info, states[size_t(worker)].state);
            auto& shadeScratch = [&]() -> ShadeScratch<typename Shader::Scalar>& {
                if constexpr (std::is_same_v<typename Shader::Scalar, double>)
                    return scratch.referenceShade;
                else
                    return scratch.shade;
            }();
            scratch.fragments += shadeTile(frame, info, scratch.triangles, scratch.prepared.data(), scratch.visibility,
                                           shader, &states[size_t(worker)].state, shadeScratch, scratch.colors);
            if (blended)
                scratch.fragments +=
                    blendTile(frame, renderer.bins.grid, info, scratch.triangles, scratch.pass.data(),
                              scratch.prepared.data(), scratch.cover, *passFragments[size_t(worker)],
                              scratch.visibility, shader, &states[size_t(worker)].state, scratch.colors);
        }
        resolveTile<OpaqueShader<Shader>>(renderer.bins.grid, info, scratch.visibility, scratch.colors, target);
        if (target.aovs.enabled)
            resolveAovTile(frame, renderer.bins.grid, info, scratch.triangles, aovClipFromWorld, scratch.visibility,
                           scratch.aov, target.aovs);
        const uint64_t t2 = tileTicks();
        renderer.schedule.cost[size_t(tile)] = float(ticksBetween(t0, t2));
        scratch.rasterTicks += ticksBetween(t0, t1);
        scratch.shadeTicks += ticksBetween(t1, t2);
    });
    RenderStats& stats = renderer.stats;
    stats.tilesMs = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    const uint64_t stageTicks = ticksBetween(startTicks, tileTicks());
    const double msPerTick = stageTicks > 0 ? stats.tilesMs / double(stageTicks) : 0.0;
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
