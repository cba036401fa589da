// The whole pipeline, in order:
//   vertex (vertex.h) -> clip (clip.h) -> setup (setup.h) -> bin (bin.h)     compiled, parallel front end
//   -> per tile: raster (raster.h) -> shade (shade.h) -> framebuffer        template on the shader
#pragma once
#include <chrono>
#include <memory>
#include <span>
#include <vector>

#include "tessera/camera.h"
#include "tessera/framebuffer.h"
#include "tessera/scheduler.h"
#include "tessera/shade.h"
#include "tessera/isa.h"

namespace tessera {

struct RenderStats {
    uint64_t triangles = 0;        // source triangles submitted
    uint64_t setupTriangles = 0;   // screen triangles after culling and clipping
    uint64_t fragmentsShaded = 0;  // shader lanes run (each visible pixel once)
    double vertexMs = 0;           // wall-clock per front-end stage
    double setupBinMs = 0;         // clip + setup + bin
    double tilesMs = 0;            // raster + shade + framebuffer, wall-clock
    double rasterMs = 0;           // summed over threads
    double shadeMs = 0;            // summed over threads
};

// Per-thread scratch of the tile stages, allocated once.
struct TileScratch {
    TileVisibility visibility;
    alignas(64) float color[kTileSize * kTileSize][4];
    std::vector<const SetupTriangle*> triangles;
    uint64_t fragments = 0;
    double rasterMs = 0, shadeMs = 0;
};

// Worker threads and per-frame storage reused from frame to frame (nothing is allocated per
// triangle or per fragment once capacities have grown).
struct Renderer {
    explicit Renderer(int threads = 0) : pool(threads) {}
    ThreadPool pool;
    std::vector<VertexOutput> vertices;
    std::vector<Chunk> chunks;
    TileGrid grid;
    std::vector<std::unique_ptr<TileScratch>> scratch;
    RenderStats stats;
};

// Front end: vertex, clip, setup and bin for all draws. `varyings` says which vertex outputs to keep.
void prepareFrame(Renderer& renderer, const Camera& camera, std::span<const Draw> draws, uint32_t varyings,
                  Framebuffer& target);

// Collects the tile's triangles from the bins, resolves visibility, and reports what is visible.
TileInfo rasterizeTile(Renderer& renderer, int tile, TileScratch& scratch);

// Writes a shaded tile into the framebuffer (background (0, 0, 0, 1) where nothing is visible).
void resolveTile(const TileGrid& grid, const TileInfo& info, const TileScratch& scratch, Framebuffer& target);

inline namespace TESSERA_ISA_NAMESPACE {

// Renders draws seen by camera into target (already sized by resizeFramebuffer), with shader.
template <class Shader>
void render(Renderer& renderer, const Camera& camera, std::span<const Draw> draws, const Shader& shader,
            Framebuffer& target) {
    using Clock = std::chrono::steady_clock;
    prepareFrame(renderer, camera, draws, Shader::kVaryings, target);
    const FrameView frame{draws, renderer.vertices};
    using State = typename TileStateOf<Shader>::type;
    std::vector<State> states(size_t(renderer.pool.threadCount()));
    const auto start = Clock::now();
    renderer.pool.parallelFor(renderer.grid.count(), [&](int tile, int worker) {
        DenormalsAreZero ftz;
        TileScratch& scratch = *renderer.scratch[size_t(worker)];
        const auto t0 = Clock::now();
        const TileInfo info = rasterizeTile(renderer, tile, scratch);
        const auto t1 = Clock::now();
        if (!info.empty) {
            if constexpr (TileStateShader<Shader>) shader.beginTile(info, states[size_t(worker)]);
            scratch.fragments += shadeTile(frame, info, scratch.triangles, scratch.visibility, shader,
                                           &states[size_t(worker)], scratch.color);
        }
        resolveTile(renderer.grid, info, scratch, target);
        const auto t2 = Clock::now();
        scratch.rasterMs += std::chrono::duration<double, std::milli>(t1 - t0).count();
        scratch.shadeMs += std::chrono::duration<double, std::milli>(t2 - t1).count();
    });
    RenderStats& stats = renderer.stats;
    stats.tilesMs = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    for (auto& s : renderer.scratch) {
        stats.fragmentsShaded += s->fragments;
        stats.rasterMs += s->rasterMs;
        stats.shadeMs += s->shadeMs;
        s->fragments = 0;
        s->rasterMs = s->shadeMs = 0;
    }
}

}  // namespace TESSERA_ISA_NAMESPACE

}  // namespace tessera
