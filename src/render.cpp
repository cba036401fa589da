#include "tessera/render.h"

#include <algorithm>

namespace tessera {
namespace {

constexpr size_t kVerticesPerJob = 1024;  // small enough to split a draw of a few thousand vertices between threads

double since(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

struct Range {
    uint32_t draw;
    size_t begin, end;
};

std::vector<Range> split(std::span<const Draw> draws, size_t per, size_t (*count)(const Draw&)) {
    std::vector<Range> ranges;
    for (uint32_t d = 0; d < draws.size(); ++d)
        for (size_t b = 0, n = count(draws[d]); b < n; b += per) ranges.push_back({d, b, std::min(n, b + per)});
    return ranges;
}

}  // namespace

void prepareFrame(Renderer& r, const Camera& camera, std::span<const Draw> draws, uint32_t varyings, Framebuffer& target) {
    using Clock = std::chrono::steady_clock;
    r.stats = RenderStats{};
    r.grid = makeTileGrid(target.width, target.height);
    while (r.scratch.size() < size_t(r.pool.threadCount())) r.scratch.push_back(std::make_unique<TileScratch>());

    auto start = Clock::now();
    const glm::dmat4 clipFromWorldMatrix = clipFromWorld(camera, double(target.width) / target.height);
    const SetupParams params = makeSetupParams(target.width, target.height, !std::isinf(camera.zfar));
    r.vertices.resize(draws.size());
    r.projected.resize(draws.size());
    for (size_t d = 0; d < draws.size(); ++d) {
        prepareVertexOutput(draws[d], (varyings & kVaryNormal) != 0, clipFromWorldMatrix, params.volume, r.vertices[d]);
        r.projected[d].resize(draws[d].mesh.positions.size());
    }
    const std::vector<Range> vertexJobs = split(draws, kVerticesPerJob, [](const Draw& d) { return d.mesh.positions.size(); });
    r.pool.parallelFor(int(vertexJobs.size()), [&](int job, int) {
        const Range& v = vertexJobs[size_t(job)];
        runVertexStage(draws[v.draw], v.begin, v.end, r.vertices[v.draw]);
        projectVertices(draws[v.draw], r.vertices[v.draw], v.begin, v.end, params, r.projected[v.draw].data());
    });
    r.stats.vertexMs = since(start);

    start = Clock::now();
    size_t frameTriangles = 0;
    for (const Draw& d : draws) frameTriangles += triangleCount(d.mesh);
    r.trianglesPerChunk = trianglesPerChunk(frameTriangles);
    const std::vector<Range> chunkJobs = split(draws, r.trianglesPerChunk, [](const Draw& d) { return triangleCount(d.mesh); });
    if (r.chunks.size() < chunkJobs.size()) r.chunks.resize(chunkJobs.size());
    r.firstChunk.assign(draws.size(), 0);
    for (size_t c = chunkJobs.size(); c-- > 0;) r.firstChunk[chunkJobs[c].draw] = uint32_t(c);
    const size_t tiles = size_t(r.grid.count());
    if (r.tileCost.size() != tiles || r.tileCostColumns != r.grid.tilesX) {  // a new tile layout: row order
        r.tileCost.assign(tiles, 0.0f);
        r.tileCostColumns = r.grid.tilesX;
    }
    r.tileOrder.resize(tiles);
    // Job 0 orders the tiles, which needs only the previous frame's costs, while the other jobs set up
    // and bin the chunks (sorting a 1080p frame's 510 tiles took 0.03 ms, an eighth of setup and bin).
    r.pool.parallelFor(int(chunkJobs.size()) + 1, [&](int job, int) {
        if (job == 0) {
            for (size_t t = 0; t < tiles; ++t) r.tileOrder[t] = int(t);
            std::sort(r.tileOrder.begin(), r.tileOrder.end(), [&](int a, int b) {  // (ties in row order; std::sort does not allocate)
                const float ca = r.tileCost[size_t(a)], cb = r.tileCost[size_t(b)];
                return ca > cb || (ca == cb && a < b);
            });
            return;
        }
        const Range& c = chunkJobs[size_t(job - 1)];
        Chunk& chunk = r.chunks[size_t(job - 1)];
        chunk.clear(r.grid.count());
        setupTriangles(draws[c.draw], c.draw, r.vertices[c.draw], r.projected[c.draw], c.begin, c.end, params, chunk.triangles,
                       chunk.clipped);
        binTriangles(r.grid, chunk);
    });
    for (size_t c = chunkJobs.size(); c < r.chunks.size(); ++c) r.chunks[c].clear(r.grid.count());
    r.stats.setupBinMs = since(start);
    r.stats.triangles = frameTriangles;
    for (const Chunk& c : r.chunks) r.stats.setupTriangles += c.triangles.size();
}

FrameView frameView(const Renderer& r, std::span<const Draw> draws) {
    return {draws, r.vertices, r.projected, r.chunks, r.firstChunk, r.trianglesPerChunk};
}

TileInfo rasterizeTile(Renderer& r, const FrameView& frame, int tile, TileScratch& scratch) {
    const int tileX = tile % r.grid.tilesX, tileY = tile / r.grid.tilesX;
    scratch.triangles.clear();
    for (const Chunk& chunk : r.chunks)
        for (uint16_t index : chunk.bin(tile)) scratch.triangles.push_back(&chunk.triangles[index]);
    TileInfo info{tileX * kTileSize, tileY * kTileSize, std::min((tileX + 1) * kTileSize, r.grid.width),
                  std::min((tileY + 1) * kTileSize, r.grid.height), 0.0f, 0.0f, 0, true};
    if (scratch.triangles.empty()) return info;  // resolveTile writes the background
    if (scratch.prepared.size() < scratch.triangles.size()) scratch.prepared.resize(scratch.triangles.size());
    const TileCoverage coverage = rasterTile(r.grid, frame, tileX, tileY, scratch.triangles, scratch.prepared.data(), scratch.visibility);
    info.visiblePixels = coverage.visiblePixels;
    info.nearDepth = coverage.nearDepth;
    info.farDepth = coverage.farDepth;
    info.empty = coverage.visiblePixels == 0;
    return info;
}

}  // namespace tessera
