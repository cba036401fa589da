#include "tessera/render.h"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <utility>

namespace tessera {
namespace {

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

// A chunk's vertices: the share of its draw's vertices that its share of the triangles is (triangles
// mostly use vertices near their own place in the buffers), so the chunk's worker transforms most of
// what it sets up. Vertex ranges of a draw's chunks follow each other and cover all its vertices.
Range chunkVertices(const Draw& draw, const Range& chunk) {
    const size_t vertices = draw.mesh.positions.size(), triangles = triangleCount(draw.mesh);
    return {chunk.draw, chunk.begin * vertices / triangles, chunk.end * vertices / triangles};
}

constexpr size_t kMaxVerticesPerJob = 8192;  // a chunk's vertex range is split further where it is longer

void fail(const std::string& what) { throw std::invalid_argument("tessera::render: " + what); }

}  // namespace

void checkDraws(std::span<const Draw> draws) {
    for (size_t d = 0; d < draws.size(); ++d) {
        const Mesh& m = draws[d].mesh;
        const std::string name = "draws[" + std::to_string(d) + "]: ";
        auto check = [&](size_t size, const char* what) {
            if (size != 0 && size < m.positions.size())
                fail(name + what + " has " + std::to_string(size) + " elements, fewer than its " +
                     std::to_string(m.positions.size()) + " positions");
        };
        check(m.normals.size(), "normals");
        check(m.uvs.size(), "uvs");
        check(m.uvs1.size(), "uvs1");
        check(m.colors.size(), "colors");
        check(m.tangents.size(), "tangents");
        if (m.tangentUVs < -1 || m.tangentUVs > 1)
            fail(name + "tangentUVs is " + std::to_string(m.tangentUVs) + ", not -1, 0 or 1");
    }
}

namespace {

// Each enabled AOV's buffer holds `pixels` values (x, y, z for normal and position).
bool aovsSized(const AovBuffers& a, size_t pixels) {
    const uint32_t on = a.enabled;
    auto ok = [&](uint32_t aov, size_t size, size_t per) { return !(on & aov) || size == pixels * per; };
    return ok(kAovDepth, a.depth.size(), 1) && ok(kAovNdcDepth, a.ndcDepth.size(), 1) &&
           ok(kAovNormal, a.normal.size(), 3) && ok(kAovPosition, a.position.size(), 3) &&
           ok(kAovInstance, a.instance.size(), 1) && ok(kAovPrimitive, a.primitive.size(), 1) &&
           ok(kAovMaterial, a.material.size(), 1);
}

// render()'s check of the target (render.h): its buffers match its size.
void checkTarget(const Framebuffer& target) {
    const size_t pixels = size_t(std::max(target.width, 0)) * size_t(std::max(target.height, 0));
    const size_t colour = target.format == ColorFormat::RGBA8 ? target.rgba8.size() : target.rgba32f.size();
    if (target.width < 1 || target.height < 1 || target.width > kMaxFramebufferSize ||
        target.height > kMaxFramebufferSize || colour != pixels * 4 ||
        (!target.depth.empty() && target.depth.size() != pixels) || !aovsSized(target.aovs, pixels))
        fail("the target is " + std::to_string(target.width) + "x" + std::to_string(target.height) +
             " with buffers of another size (size it with resizeFramebuffer)");
}

}  // namespace

void prepareFrame(RendererState& r, const Camera& camera, std::span<const Draw> draws, uint32_t varyings,
                  Framebuffer& target) {
    checkTarget(target);
    r.stats = RenderStats{};
    prepareBins(r, clipFromWorld(camera, double(target.width) / target.height), !std::isinf(camera.zfar), draws,
                varyings, target.width, target.height, r.stats);
}

void prepareBins(RendererState& r, const glm::dmat4& clipFromWorldMatrix, bool farPlane, std::span<const Draw> draws,
                 uint32_t varyings, int width, int height, RenderStats& stats) {
    using Clock = std::chrono::steady_clock;
    checkDraws(draws);
    r.bins.grid = makeTileGrid(width, height);
    const int threads = r.pool.threadCount();
    while (r.scratch.size() < size_t(threads)) r.scratch.push_back(std::make_unique<TileScratch>());

    // Each chunk's vertices, setup and bins, and the tiles most of its triangles land in, go to one worker
    // first (contiguous runs of chunks, by count), which then finds them in its cache: where the two CPUs
    // shared no cache, every line one wrote and the other read cost 100 ns or more. A worker with nothing
    // left takes the others' last items, so the stages stay balanced.
    size_t frameTriangles = 0;
    for (const Draw& d : draws) frameTriangles += triangleCount(d.mesh);
    r.bins.trianglesPerChunk = trianglesPerChunk(frameTriangles);
    const std::vector<Range> chunkJobs =
        split(draws, r.bins.trianglesPerChunk, [](const Draw& d) { return triangleCount(d.mesh); });
    const size_t chunkCount = chunkJobs.size();
    std::vector<size_t> chunkFirsts(size_t(threads) + 1);  // worker w's chunks: [chunkFirsts[w], chunkFirsts[w + 1])
    for (size_t w = 0; w <= size_t(threads); ++w) chunkFirsts[w] = w * chunkCount / size_t(threads);
    std::vector<Range> vertexJobs;
    std::vector<int> firstVertexJob(chunkCount + 1);  // per chunk
    for (size_t c = 0; c < chunkCount; ++c) {
        firstVertexJob[c] = int(vertexJobs.size());
        const Range v = chunkVertices(draws[chunkJobs[c].draw], chunkJobs[c]);
        for (size_t b = v.begin; b < v.end; b += kMaxVerticesPerJob)
            vertexJobs.push_back({v.draw, b, std::min(v.end, b + kMaxVerticesPerJob)});
    }
    firstVertexJob[chunkCount] = int(vertexJobs.size());
    std::vector<int> vertexFirsts(size_t(threads) + 1);
    for (size_t w = 0; w <= size_t(threads); ++w) vertexFirsts[w] = firstVertexJob[chunkFirsts[w]];

    auto start = Clock::now();
    const SetupParams params = makeSetupParams(width, height, farPlane);
    r.bins.vertices.resize(draws.size());
    r.bins.projected.resize(draws.size());
    for (size_t d = 0; d < draws.size(); ++d) {
        prepareVertexOutput(draws[d], (varyings & kVaryNormal) != 0, clipFromWorldMatrix, params.volume,
                            r.bins.vertices[d]);
        r.bins.projected[d].resize(draws[d].mesh.positions.size());
    }
    r.pool.parallelForPreferring(vertexFirsts, [&](int job, int) {
        const Range& v = vertexJobs[size_t(job)];
        runVertexStage(draws[v.draw], v.begin, v.end, r.bins.vertices[v.draw]);
        projectVertices(draws[v.draw], r.bins.vertices[v.draw], v.begin, v.end, params,
                        r.bins.projected[v.draw].data());
    });
    stats.vertexMs = since(start);

    start = Clock::now();
    if (r.bins.chunks.size() < chunkCount) r.bins.chunks.resize(chunkCount);
    r.bins.firstChunk.assign(draws.size(), 0);
    for (size_t c = chunkCount; c-- > 0;) r.bins.firstChunk[chunkJobs[c].draw] = uint32_t(c);
    const size_t tiles = size_t(r.bins.grid.count());
    if (r.schedule.cost.size() != tiles ||
        r.schedule.costColumns != r.bins.grid.tilesX) {  // a new tile layout: row order
        r.schedule.cost.assign(tiles, 0.0f);
        r.schedule.costColumns = r.bins.grid.tilesX;
    }
    r.schedule.order.resize(tiles);
    for (int w = 0; w < threads; ++w) r.scratch[size_t(w)]->binnedHere.assign(tiles, 0);
    // Item 0 orders the tiles, which needs only the previous frame's costs, while the others set up and
    // bin the chunks (sorting a 1080p frame's 510 tiles took 0.03 ms, an eighth of setup and bin).
    std::vector<int> setupFirsts(size_t(threads) + 1, 0);  // item c + 1 is chunk c
    for (size_t w = 1; w <= size_t(threads); ++w) setupFirsts[w] = int(chunkFirsts[w]) + 1;
    r.pool.parallelForPreferring(setupFirsts, [&](int job, int worker) {
        if (job == 0) {
            for (size_t t = 0; t < tiles; ++t) r.schedule.order[t] = int(t);
            std::sort(r.schedule.order.begin(), r.schedule.order.end(),
                      [&](int a, int b) {  // (ties in row order; std::sort does not allocate)
                          const float ca = r.schedule.cost[size_t(a)], cb = r.schedule.cost[size_t(b)];
                          return ca > cb || (ca == cb && a < b);
                      });
            return;
        }
        const Range& c = chunkJobs[size_t(job - 1)];
        Chunk& chunk = r.bins.chunks[size_t(job - 1)];
        chunk.clear(r.bins.grid.count());
        chunk.skipped = setupTriangles(draws[c.draw], c.draw, r.bins.vertices[c.draw], r.bins.projected[c.draw],
                                       c.begin, c.end, params, chunk.triangles, chunk.clipped);
        binTriangles(r.bins.grid, chunk);
        std::vector<uint32_t>& here = r.scratch[size_t(worker)]->binnedHere;
        for (size_t t = 0; t < tiles; ++t) here[t] += chunk.binStart[t + 1] - chunk.binStart[t];
    });
    for (size_t c = chunkCount; c < r.bins.chunks.size(); ++c) r.bins.chunks[c].clear(r.bins.grid.count());
    shareTiles(r);
    stats.setupBinMs = since(start);
    stats.triangles = frameTriangles;
    for (const Chunk& c : r.bins.chunks) {
        stats.setupTriangles += c.triangles.size();
        stats.skippedTriangles += c.skipped;
    }
}

// Each tile goes to the worker that binned most of its triangles, unless that worker already holds its
// part of the cost (1 / threads), then to the worker with the most room; the most one-sided tiles first.
void shareTiles(RendererState& r) {
    const size_t tiles = size_t(r.bins.grid.count()), threads = size_t(r.pool.threadCount());
    if (threads == 1) {
        r.schedule.firsts = {0, int(tiles)};
        return;
    }
    double measured = 0;
    for (float c : r.schedule.cost) measured += c;
    auto cost = [&](size_t t) { return measured > 0 ? double(r.schedule.cost[t]) : 1.0; };
    const double total = measured > 0 ? measured : double(tiles);
    // Per tile: its preferred worker, and how one-sided (0-63: the share of its triangles that worker binned).
    constexpr int kLevels = 64;
    r.schedule.owner.resize(tiles);
    std::vector<uint8_t> level(tiles);
    std::array<int, kLevels + 1> levelStart{};
    for (size_t t = 0; t < tiles; ++t) {
        uint32_t binned = 0, most = 0;
        int preferred = 0;
        for (size_t w = 0; w < threads; ++w) {
            const uint32_t here = r.scratch[w]->binnedHere[t];
            binned += here;
            if (here > most) most = here, preferred = int(w);
        }
        r.schedule.owner[t] = preferred;
        level[t] = uint8_t(binned > 0 ? (uint64_t(most) * (kLevels - 1) + binned / 2) / binned : 0);
        ++levelStart[size_t(kLevels - 1 - level[t]) + 1];
    }
    for (int l = 0; l < kLevels; ++l) levelStart[size_t(l) + 1] += levelStart[size_t(l)];
    r.schedule.shares.resize(tiles);  // the tiles, most one-sided first
    for (size_t t = 0; t < tiles; ++t) r.schedule.shares[size_t(levelStart[size_t(kLevels - 1 - level[t])]++)] = int(t);
    std::vector<double> room(threads, total / double(threads));
    for (int t : r.schedule.shares) {
        int& owner = r.schedule.owner[size_t(t)];
        if (room[size_t(owner)] < cost(size_t(t)) / 2)
            owner = int(std::max_element(room.begin(), room.end()) - room.begin());
        room[size_t(owner)] -= cost(size_t(t));
    }
    r.schedule.firsts.assign(threads + 1, 0);
    for (size_t t = 0; t < tiles; ++t) ++r.schedule.firsts[size_t(r.schedule.owner[t]) + 1];
    for (size_t w = 0; w < threads; ++w) r.schedule.firsts[w + 1] += r.schedule.firsts[w];
    std::vector<int> next(r.schedule.firsts.begin(), r.schedule.firsts.end() - 1);
    for (int t : r.schedule.order) r.schedule.shares[size_t(next[size_t(r.schedule.owner[size_t(t)])]++)] = t;
    r.schedule.order.swap(r.schedule.shares);
}

FrameView frameView(const FrameBins& bins, std::span<const Draw> draws) {
    return {draws, bins.vertices, bins.projected, bins.chunks, bins.firstChunk, bins.trianglesPerChunk};
}

TileInfo rasterizeTile(const FrameBins& r, const FrameView& frame, int tile, const uint8_t* drawPass,
                       TileScratch& scratch) {
    const int tileX = tile % r.grid.tilesX, tileY = tile / r.grid.tilesX;
    scratch.triangles.clear();
    scratch.deferred = false;
    for (const Chunk& chunk : r.chunks)
        for (uint16_t index : chunk.bin(tile)) scratch.triangles.push_back(&chunk.triangles[index]);
    TileInfo info{tileX * kTileSize,
                  tileY * kTileSize,
                  std::min((tileX + 1) * kTileSize, r.grid.width),
                  std::min((tileY + 1) * kTileSize, r.grid.height),
                  0.0f,
                  0.0f,
                  0,
                  true};
    if (scratch.triangles.empty()) return info;  // resolveTile writes the background
    if (scratch.prepared.size() < scratch.triangles.size()) scratch.prepared.resize(scratch.triangles.size());
    if (drawPass) {
        scratch.pass.resize(scratch.triangles.size());
        for (size_t s = 0; s < scratch.triangles.size(); ++s) {
            scratch.pass[s] = drawPass[scratch.triangles[s]->draw];
            scratch.deferred |= scratch.pass[s] != uint8_t(DrawPass::Opaque);
        }
    }
    const TileCoverage coverage =
        rasterTile(r.grid, frame, tileX, tileY, scratch.triangles, scratch.deferred ? scratch.pass.data() : nullptr,
                   scratch.prepared.data(), scratch.visibility);
    setCoverage(info, coverage);
    return info;
}

Renderer::Renderer(int threads) : state_(new RendererState(threads)) {}
Renderer::~Renderer() { delete state_; }
Renderer::Renderer(Renderer&& other) noexcept : state_(std::exchange(other.state_, nullptr)) {}
Renderer& Renderer::operator=(Renderer&& other) noexcept {
    std::swap(state_, other.state_);
    return *this;
}
int Renderer::threads() const { return state_->pool.threadCount(); }
const RenderStats& Renderer::stats() const { return state_->stats; }

}  // namespace tessera
