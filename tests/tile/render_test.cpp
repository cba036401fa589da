// The whole pipeline: determinism across thread counts, depth resolution, culling and facing,
// robustness against non-finite and extreme vertices, renderer reuse.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iomanip>
#include <limits>
#include <random>

#include <glm/gtc/matrix_transform.hpp>

#include "support/reference_raster.h"
#include "support/test_scene.h"

using namespace tessera;
using namespace tessera::test;

namespace {

// Everything the fragment stage sees, packed into the colour: (primitive + draw, u, normal.x,
// position.z + backFacing).
struct BusyShader {
    using Scalar = float;
    static constexpr uint32_t kVaryings = kVaryPosition | kVaryNormal | kVaryUV;
    void shade(const Fragments<float>& f, ColorBatch& out) const {
        for (int lane = 0; lane < kBatchLanes; ++lane) {
            if (!(f.mask >> lane & 1)) continue;
            const SlotVaryings<float>& t = f.triangleOf(lane);
            out.rgba[0][lane] = float(t.primitive) + 100000.0f * float(t.draw);
            out.rgba[1][lane] = f.uv[0][lane] + f.duvdx[1][lane];
            out.rgba[2][lane] = f.normal[0][lane] + t.faceNormal[1];
            out.rgba[3][lane] = f.position[2][lane] + ((f.backFacing >> lane & 1) ? 1000.0f : 0.0f);
        }
    }
};

// Face normal and position: the facing test reads them.
struct FacingShader {
    using Scalar = float;
    static constexpr uint32_t kVaryings = kVaryPosition | kVaryNormal;
    void shade(const Fragments<float>& f, ColorBatch& out) const {
        for (int lane = 0; lane < kBatchLanes; ++lane) {
            if (!(f.mask >> lane & 1)) continue;
            // Sign of faceNormal . (eye - position), eye at the origin.
            const SlotVaryings<float>& t = f.triangleOf(lane);
            const float d = -(t.faceNormal[0] * f.position[0][lane] + t.faceNormal[1] * f.position[1][lane] +
                              t.faceNormal[2] * f.position[2][lane]);
            out.rgba[0][lane] = float(t.primitive + 1);
            out.rgba[1][lane] = d > 0 ? 1.0f : -1.0f;
            out.rgba[2][lane] = (f.backFacing >> lane & 1) ? 1.0f : 0.0f;
            out.rgba[3][lane] = 0.5f;
        }
    }
};

// The tile order of the frame r rendered: shares that cover every tile once, each share in descending
// tile number (order +1: the costs were the tile numbers) or ascending (-1: row order, no costs). The
// bins' counts per worker add up; a tile sits with another worker than the one that binned most of its
// triangles only where that one's share holds its part of the cost (the tile numbers, or 1 each).
void checkTileShares(Renderer& renderer, int order) {
    const RendererState& r = renderer.state();
    const size_t tiles = size_t(r.bins.grid.count()), threads = size_t(r.pool.threadCount());
    REQUIRE(r.schedule.order.size() == tiles);
    REQUIRE(r.schedule.firsts.size() == threads + 1);
    CHECK(r.schedule.firsts.front() == 0);
    CHECK(r.schedule.firsts.back() == int(tiles));
    auto cost = [&](int tile) { return order > 0 ? double(tile) : 1.0; };
    double total = 0;
    for (size_t t = 0; t < tiles; ++t) total += cost(int(t));
    std::vector<double> shareCost(threads, 0.0);
    std::vector<int> seen(tiles, 0);
    for (size_t w = 0; w < threads; ++w)
        for (int i = r.schedule.firsts[w]; i < r.schedule.firsts[w + 1]; ++i) {
            const int tile = r.schedule.order[size_t(i)];
            ++seen[size_t(tile)];
            shareCost[w] += cost(tile);
            if (i > r.schedule.firsts[w]) CHECK((tile - r.schedule.order[size_t(i) - 1]) * order < 0);
        }
    CHECK(std::count(seen.begin(), seen.end(), 1) == int(tiles));
    for (size_t w = 0; w < threads; ++w) {
        INFO("worker " << w);
        CHECK(shareCost[w] <= total / double(threads) + cost(int(tiles) - 1));  // within a tile of its part
        for (int i = r.schedule.firsts[w]; i < r.schedule.firsts[w + 1]; ++i) {
            const int tile = r.schedule.order[size_t(i)];
            size_t binned = 0;
            for (const Chunk& c : r.bins.chunks) binned += c.bin(tile).size();
            size_t preferred = 0;  // the (first) worker that binned most
            for (size_t v = 0; v < threads; ++v) {
                binned -= r.scratch[v]->binnedHere[size_t(tile)];
                if (r.scratch[v]->binnedHere[size_t(tile)] > r.scratch[preferred]->binnedHere[size_t(tile)])
                    preferred = v;
            }
            CHECK(binned == 0);
            if (preferred != w) CHECK(shareCost[preferred] > total / double(threads) - cost(tile) / 2);
        }
    }
}

struct BusyScene {
    std::vector<glm::vec3> positions, normals;
    std::vector<glm::vec2> uvs;
    std::vector<uint32_t> indices;
    std::vector<Draw> draws;

    explicit BusyScene(uint32_t seed) {
        std::mt19937 rng(seed);
        std::uniform_real_distribution<float> u(-1, 1);
        const int triangles = 20000;  // more than one setup chunk per draw
        for (int t = 0; t < triangles; ++t) {
            const glm::vec3 c(u(rng) * 12, u(rng) * 9, -12 + u(rng) * 10);
            const float size = t % 50 == 0 ? 20.0f : 0.3f + 2.0f * std::abs(u(rng));
            for (int k = 0; k < 3; ++k) {
                positions.push_back(c + size * glm::vec3(u(rng), u(rng), u(rng) * 0.5f));
                normals.push_back(glm::vec3(u(rng), u(rng), 1.0f));
                uvs.push_back(glm::vec2(u(rng), u(rng)));
            }
        }
        for (uint32_t i = 0; i < positions.size(); ++i) indices.push_back(i);
        // Three draws over parts of the same buffers, one mirrored, one culling back faces.
        const size_t split[4] = {0, 9000 * 3, 18000 * 3, indices.size()};
        for (int d = 0; d < 3; ++d) {
            Draw draw;
            draw.mesh = Mesh{.positions = positions,
                             .normals = normals,
                             .uvs = uvs,
                             .indices = std::span<const uint32_t>(indices).subspan(split[d], split[d + 1] - split[d])};
            draw.cull = d == 1 ? CullMode::Back : CullMode::None;
            draw.material = uint32_t(d);
            if (d == 2) draw.worldFromModel = glm::scale(glm::mat4(1.0f), glm::vec3(-1, 1, 1));
            draws.push_back(draw);
        }
    }
};

}  // namespace

TEST_CASE("1 and 2 threads give bit-identical images of a busy scene", "[render][threads]") {
    const BusyScene scene(101);
    const Camera camera = lookAt({1, 2, 6}, {0, 0, -10}, {0, 1, 0}, 1.1, 0.1, kInfinity);
    const int width = 333, height = 201;  // partial tiles
    Framebuffer one = makeTarget(width, height), two = makeTarget(width, height), again = makeTarget(width, height);
    Renderer r1(1), r2(2);
    render(r1, camera, scene.draws, BusyShader{}, one);
    render(r2, camera, scene.draws, BusyShader{}, two);
    CHECK(r1.stats().triangles == 20000);
    CHECK(r1.stats().setupTriangles == r2.stats().setupTriangles);
    CHECK(r1.stats().fragmentsShaded == r2.stats().fragmentsShaded);
    CHECK(sameBits(one.rgba32f, two.rgba32f));
    CHECK(sameBits(one.depth, two.depth));
    // The same renderer again, taking its tiles in reverse row order (as if the last had cost most:
    // TileSchedule::cost orders a frame's tiles by the previous frame's times), and a 3-thread one.
    for (size_t t = 0; t < r2.state().schedule.cost.size(); ++t) r2.state().schedule.cost[t] = float(t);
    render(r2, camera, scene.draws, BusyShader{}, again);
    checkTileShares(r2, +1);
    CHECK(sameBits(one.rgba32f, again.rgba32f));
    CHECK(sameBits(one.depth, again.depth));
    Renderer r3(3);
    render(r3, camera, scene.draws, BusyShader{}, again);
    CHECK(sameBits(one.rgba32f, again.rgba32f));
    CHECK(sameBits(one.depth, again.depth));
    // Costs measured on one tile layout say nothing of another with as many tiles (201 x 333: 4 x 6
    // tiles where 333 x 201 has 6 x 4): that frame takes its tiles in row order.
    for (size_t t = 0; t < r2.state().schedule.cost.size(); ++t) r2.state().schedule.cost[t] = float(t);
    Framebuffer turned = makeTarget(height, width);
    render(r2, camera, scene.draws, BusyShader{}, turned);
    checkTileShares(r2, -1);
    // The scene really is busy: most pixels covered, much overdraw.
    int coveredPixels = 0;
    for (float d : one.depth) coveredPixels += d > 0;
    CHECK(coveredPixels > width * height * 3 / 4);
    CHECK(r1.stats().setupTriangles > 10000);
    // Each visible pixel is shaded exactly once.
    CHECK(r1.stats().fragmentsShaded == uint64_t(coveredPixels));
}

TEST_CASE("shareTiles gives each worker the tiles it binned, within its part of the cost, in cost order",
          "[render][threads]") {
    // 20 tiles in a row: worker 0 binned the left 10 (and worker 1 some triangles of tile i, 10 i per 100,
    // fewer further left), worker 1 all of the right 10.
    Renderer renderer(2);
    RendererState& r = renderer.state();
    r.bins.grid = makeTileGrid(20 * kTileSize, kTileSize);
    for (int w = 0; w < 2; ++w) r.scratch.push_back(std::make_unique<TileScratch>());
    for (auto& s : r.scratch) s->binnedHere.assign(20, 0);
    for (int t = 0; t < 10; ++t)
        r.scratch[0]->binnedHere[size_t(t)] = 100, r.scratch[1]->binnedHere[size_t(t)] = uint32_t(10 * t);
    for (int t = 10; t < 20; ++t) r.scratch[1]->binnedHere[size_t(t)] = 100;
    auto shareWithCosts = [&](float left, float right) {
        r.schedule.cost.assign(20, right);
        std::fill_n(r.schedule.cost.begin(), 10, left);
        r.schedule.order.resize(20);  // prepareFrame's cost order: costliest first, ties in row order
        for (int t = 0; t < 20; ++t) r.schedule.order[size_t(t)] = t;
        std::stable_sort(r.schedule.order.begin(), r.schedule.order.end(),
                         [&](int a, int b) { return r.schedule.cost[size_t(a)] > r.schedule.cost[size_t(b)]; });
        shareTiles(r);
        REQUIRE(r.schedule.firsts.size() == 3);
        return std::pair(std::vector<int>(r.schedule.order.begin(), r.schedule.order.begin() + r.schedule.firsts[1]),
                         std::vector<int>(r.schedule.order.begin() + r.schedule.firsts[1], r.schedule.order.end()));
    };
    auto range = [](int first, int end) {
        std::vector<int> v;
        for (int t = first; t < end; ++t) v.push_back(t);
        return v;
    };
    SECTION("equal costs: each worker its own half") {
        const auto [first, second] = shareWithCosts(1, 1);
        CHECK(first == range(0, 10));
        CHECK(second == range(10, 20));
    }
    SECTION("no costs yet: tiles count alike") {
        const auto [first, second] = shareWithCosts(0, 0);
        CHECK(first == range(0, 10));
        CHECK(second == range(10, 20));
    }
    SECTION("the left costs three times the right: worker 0 keeps its most one-sided tiles, up to half the cost") {
        // Half the cost is 20: tiles 0-6 (21; tile 6 went with 2 left, more than half its cost).
        const auto [first, second] = shareWithCosts(3, 1);
        CHECK(first == range(0, 7));
        std::vector<int> rest = range(7, 20);  // in cost order: 7-9 (3 each), then the right half
        CHECK(second == rest);
    }
    SECTION("one thread: every tile, in cost order") {
        Renderer oneThread(1);
        RendererState& one = oneThread.state();
        one.bins.grid = r.bins.grid;
        one.scratch.push_back(std::make_unique<TileScratch>());
        one.scratch[0]->binnedHere.assign(20, 1);
        one.schedule.cost.assign(20, 0.0f);
        one.schedule.order = range(0, 20);
        std::reverse(one.schedule.order.begin(), one.schedule.order.end());
        const std::vector<int> costOrder = one.schedule.order;
        shareTiles(one);
        CHECK(one.schedule.firsts == std::vector<int>{0, 20});
        CHECK(one.schedule.order == costOrder);
    }
}

TEST_CASE("the tile stage's timings add up: per-tile times within the stage's wall-clock", "[render][threads]") {
    // Tiles are timed with tileTicks(), and the stage's sums converted to ms against steady_clock over it:
    // each thread's tiles lie within the stage, so their sum is at most threads x its wall-clock.
    const BusyScene scene(7);
    const Camera camera = lookAt({1, 2, 6}, {0, 0, -10}, {0, 1, 0}, 1.1, 0.1, kInfinity);
    Framebuffer fb = makeTarget(333, 201);
    for (int threads : {1, 2}) {
        Renderer renderer(threads);
        render(renderer, camera, scene.draws, BusyShader{}, fb);
        render(renderer, camera, scene.draws, BusyShader{}, fb);  // (the second frame's figures)
        const RenderStats& stats = renderer.stats();
        INFO("threads " << threads << ": raster " << stats.rasterMs << " + shade " << stats.shadeMs << " ms, stage "
                        << stats.tilesMs << " ms");
        CHECK(stats.rasterMs > 0);
        CHECK(stats.shadeMs > 0);
        CHECK(stats.rasterMs + stats.shadeMs <= threads * stats.tilesMs * 1.001);
        // The schedule's per-tile costs are the same ticks, kept unconverted: only their ratios order tiles.
        size_t timed = 0;
        for (float cost : renderer.state().schedule.cost) {
            CHECK(cost >= 0);
            timed += cost > 0;
        }
        CHECK(timed == renderer.state().schedule.cost.size());  // every tile ran, and took time
    }
}

TEST_CASE("a target without depth output receives the same colours", "[render][framebuffer]") {
    const BusyScene scene(102);
    const Camera camera = lookAt({1, 2, 6}, {0, 0, -10}, {0, 1, 0}, 1.1, 0.1, kInfinity);
    const int width = 333, height = 201;  // partial tiles
    Renderer renderer(2);
    for (ColorFormat format : {ColorFormat::RGBA8, ColorFormat::RGBA32F}) {
        Framebuffer with, without;
        REQUIRE(resizeFramebuffer(with, width, height, format));
        REQUIRE(resizeFramebuffer(without, width, height, format, DepthOutput::Discard));
        render(renderer, camera, scene.draws, BusyShader{}, with);
        render(renderer, camera, scene.draws, BusyShader{}, without);
        CHECK(without.depth.empty());
        CHECK(with.rgba8 == without.rgba8);
        CHECK(sameBits(with.rgba32f, without.rgba32f));
        // Empty tiles too: the background everywhere.
        render(renderer, camera, std::span<const Draw>(), BusyShader{}, without);
        CHECK(without.depth.empty());
        for (int p = 0; p < width * height; ++p) {
            const float alpha =
                format == ColorFormat::RGBA8 ? without.rgba8[4 * p + 3] / 255.0f : without.rgba32f[4 * p + 3];
            const float red = format == ColorFormat::RGBA8 ? without.rgba8[4 * p] / 255.0f : without.rgba32f[4 * p];
            REQUIRE(alpha == 1.0f);
            REQUIRE(red == 0.0f);
        }
    }
}

TEST_CASE("a renderer reused across target sizes renders like a fresh one", "[render]") {
    const BusyScene scene(103);
    const Camera camera = lookAt({0, 0, 8}, {0, 0, -10}, {0, 1, 0}, 1.0, 0.1, 100.0);
    Renderer reused(2);
    Framebuffer big = makeTarget(300, 260), small = makeTarget(70, 20), fresh = makeTarget(70, 20);
    render(reused, camera, scene.draws, BusyShader{}, big);
    render(reused, camera, std::span<const Draw>(scene.draws).subspan(0, 1), BusyShader{}, small);
    Renderer other(2);
    render(other, camera, std::span<const Draw>(scene.draws).subspan(0, 1), BusyShader{}, fresh);
    CHECK(sameBits(small.rgba32f, fresh.rgba32f));
    CHECK(sameBits(small.depth, fresh.depth));
    // No draws at all: the background everywhere.
    render(reused, camera, std::span<const Draw>(), BusyShader{}, small);
    for (size_t i = 0; i < small.depth.size(); ++i) {
        REQUIRE(small.depth[i] == 0.0f);
        REQUIRE(small.rgba32f[4 * i + 3] == 1.0f);
    }
}

TEST_CASE("two parallel planes 1e-3 apart at distance 100 resolve correctly with znear = 1e-4",
          "[render][depth][slow]") {
    const int width = 128, height = 96;
    Renderer renderer(2);
    Framebuffer fb = makeTarget(width, height);
    for (double zfar : {1e6, double(kInfinity)}) {
        for (const auto& [tilt, size] :
             {std::pair{0.0, 160.0}, {0.5, 160.0}, {1.0, 1000.0}, {0.3, 1000.0}, {0.0, 1000.0}}) {
            const Camera camera = lookAt({0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 0.8, 1e-4, zfar);
            // Planes through (0, 0, -100) and (0, 0, -100.001) with normal tilted by `tilt` radians about y;
            // the big ones reach behind the camera and are clipped by the near plane and the guard band.
            const glm::dvec3 n(std::sin(tilt), 0, std::cos(tilt));
            const glm::dvec3 t1(n.z, 0, -n.x), t2(0, 1, 0);
            std::vector<glm::vec3> positions;
            for (double offset : {0.0, 1e-3}) {
                const glm::dvec3 c(0, 0, -100 - offset / n.z);  // 1e-3 apart along the normal
                for (const auto& [a, b] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}})
                    positions.push_back(glm::vec3(c + size * (double(a) * t1 + double(b) * t2)));
            }
            const std::vector<uint32_t> nearIdx = {0, 1, 2, 0, 2, 3}, farIdx = {4, 5, 6, 4, 6, 7};
            Draw nearDraw, farDraw;
            nearDraw.mesh = Mesh{.positions = positions, .indices = nearIdx};
            farDraw.mesh = Mesh{.positions = positions, .indices = farIdx};
            nearDraw.cull = farDraw.cull = CullMode::None;
            for (int order = 0; order < 2; ++order) {
                const std::vector<Draw> draws =
                    order == 0 ? std::vector<Draw>{nearDraw, farDraw} : std::vector<Draw>{farDraw, nearDraw};
                render(renderer, camera, draws, IdShader{}, fb);
                const float nearId = float(order == 0 ? 1 : 2);
                int wrong = 0;
                double maxDepthError = 0;
                const glm::dmat4 clip = refClipFromWorld(camera, double(width) / height);
                for (int y = 0; y < height; ++y) {
                    for (int x = 0; x < width; ++x) {
                        REQUIRE(covered(fb, x, y));
                        wrong += pixel(fb, x, y)[1] != nearId;
                        // The stored depth is the near plane's, from the ray through the pixel centre.
                        // The stored depth is the near plane's, from the ray through the pixel centre,
                        // within 1e-5 plus what snapping allows (vertices move <= sqrt(2)/512 px).
                        auto depthAt = [&](double sx, double sy) {
                            const double tn = std::tan(camera.yfov / 2);
                            const glm::dvec3 dir((sx / width * 2 - 1) * tn * width / height, (1 - sy / height * 2) * tn,
                                                 -1);
                            const double s = glm::dot(glm::dvec3(0, 0, -100), n) / glm::dot(dir, n);
                            const glm::dvec4 c = clip * glm::dvec4(s * dir, 1.0);
                            return c.z / c.w;
                        };
                        const double expected = depthAt(x + 0.5, y + 0.5);
                        const double gx = (depthAt(x + 0.51, y + 0.5) - depthAt(x + 0.49, y + 0.5)) / 0.02;
                        const double gy = (depthAt(x + 0.5, y + 0.51) - depthAt(x + 0.5, y + 0.49)) / 0.02;
                        const double snap = std::sqrt(gx * gx + gy * gy) * std::sqrt(2.0) / 512;
                        const float got = fb.depth[size_t(y) * width + x];
                        maxDepthError = std::max(maxDepthError, std::abs(got - expected) / expected);
                        INFO("tilt " << tilt << " size " << size << " zfar " << zfar << " order " << order << " pixel "
                                     << x << "," << y << " depth " << std::setprecision(10) << got << " expected "
                                     << expected << " snapping allows " << snap);
                        REQUIRE(std::abs(got - expected) <= 1e-5 * expected + snap);
                    }
                }
                INFO("zfar " << zfar << " tilt " << tilt << " size " << size << " order " << order
                             << ": depth error up to " << maxDepthError);
                CHECK(wrong == 0);
            }
        }
    }
}

TEST_CASE("a draw of several chunks clipped by the near plane renders as the same triangles drawn one chunk per draw",
          "[render][clip]") {
    // A 40 x 40 quad floor (3200 triangles: chunks of 1024, bin.h) under a low camera: the cells at its
    // foot, in the draw's second chunk, cross the near plane. A clipped triangle finds its new vertices'
    // depths in its own chunk; split into four draws of 800, every chunk is a draw's first.
    constexpr int kCells = 40;
    std::vector<glm::vec3> positions;
    for (int j = 0; j <= kCells; ++j)
        for (int i = 0; i <= kCells; ++i)
            positions.push_back({-100.0f + 5.0f * float(i), 0.0f, -100.0f + 5.0f * float(j)});
    std::vector<uint32_t> indices;
    for (int j = 0; j < kCells; ++j)
        for (int i = 0; i < kCells; ++i) {
            const uint32_t v = uint32_t(j * (kCells + 1) + i);
            for (uint32_t k : {v, v + kCells + 1, v + 1, v + 1, v + kCells + 1, v + kCells + 2}) indices.push_back(k);
        }
    REQUIRE(trianglesPerChunk(indices.size() / 3) == 1024);
    Draw whole;
    whole.mesh = Mesh{.positions = positions, .indices = indices};
    whole.cull = CullMode::None;
    std::vector<Draw> parts(4, whole);
    const size_t quarter = indices.size() / 4;
    for (size_t k = 0; k < parts.size(); ++k)
        parts[k].mesh.indices = std::span<const uint32_t>(indices).subspan(k * quarter, quarter);
    const Camera camera = lookAt({0.3, 1.0, 1.7}, {0.0, 0.0, -10.0}, {0, 1, 0}, 1.2, 0.5, kInfinity);
    Renderer renderer(2);
    Framebuffer one = makeTarget(160, 120), split = makeTarget(160, 120);
    render(renderer, camera, std::span<const Draw>(&whole, 1), PositionShader{}, one);
    REQUIRE(renderer.state().bins.chunks.size() >= 4);
    CHECK(renderer.state().bins.chunks[0].clipped.empty());
    CHECK(!renderer.state().bins.chunks[1].clipped.empty());
    render(renderer, camera, parts, PositionShader{}, split);
    CHECK(sameBits(one.rgba32f, split.rgba32f));
    CHECK(sameBits(one.depth, split.depth));
}

TEST_CASE("a layer 1e-3 above a huge ground plane stays in front out to the horizon, znear = 1e-4", "[render][depth]") {
    // Both planes reach from behind the camera to 2e3 away: their setup triangles have vertices on the
    // near plane or the guard band (depth up to 1) while distant pixels have depths near 1e-7, and the
    // two surfaces differ there by about 1e-3 relative.
    const int width = 160, height = 120;
    Renderer renderer(2);
    Framebuffer fb = makeTarget(width, height);
    for (double zfar : {1e6, double(kInfinity)}) {
        const Camera camera = lookAt({0, 1, 0}, {0, 1 - 0.01, -1}, {0, 1, 0}, 0.9, 1e-4, zfar);
        std::vector<glm::vec3> positions;
        for (float y : {0.0f, 1e-3f})
            for (const auto& [x, z] :
                 {std::pair{-2000.0f, 50.0f}, {2000.0f, 50.0f}, {2000.0f, -2000.0f}, {-2000.0f, -2000.0f}})
                positions.push_back(glm::vec3(x, y, z));
        for (int rotation = 0; rotation < 3; ++rotation)
            for (int order = 0; order < 2; ++order) {
                // Every rotation of the corners: which vertex setup anchors its planes at changes.
                std::vector<uint32_t> groundIdx, layerIdx;
                const uint32_t quad[2][3] = {{0, 1, 2}, {0, 2, 3}};
                for (const auto& tri : quad)
                    for (int k = 0; k < 3; ++k) {
                        groundIdx.push_back(tri[(k + rotation) % 3]);
                        layerIdx.push_back(tri[(k + rotation) % 3] + 4);
                    }
                Draw ground, layer;
                ground.mesh = Mesh{.positions = positions, .indices = groundIdx};
                layer.mesh = Mesh{.positions = positions, .indices = layerIdx};
                ground.cull = layer.cull = CullMode::None;
                const std::vector<Draw> draws =
                    order == 0 ? std::vector<Draw>{ground, layer} : std::vector<Draw>{layer, ground};
                render(renderer, camera, draws, IdShader{}, fb);
                const float layerId = float(order == 0 ? 2 : 1);
                int wrong = 0, drawn = 0;
                for (int y = 0; y < height; ++y)
                    for (int x = 0; x < width; ++x) {
                        if (!covered(fb, x, y)) continue;
                        ++drawn;
                        wrong += pixel(fb, x, y)[1] != layerId;
                    }
                INFO("zfar " << zfar << " order " << order << " rotation " << rotation);
                CHECK(wrong == 0);
                CHECK(drawn > width * height / 3);
            }
    }
}

TEST_CASE("on equal depth the triangle drawn first stays, within a draw and across draws", "[render][depth]") {
    const int width = 100, height = 70;  // two tiles wide
    Renderer renderer(2);
    Framebuffer fb = makeTarget(width, height);
    // The same big triangle twice, then a smaller one inside it at the same depth (same plane).
    const glm::vec3 a = pixelPoint(1, 1, width, height), b = pixelPoint(1, 69, width, height),
                    c = pixelPoint(99, 69, width, height);
    const glm::vec3 inner[3] = {pixelPoint(10, 30, width, height), pixelPoint(10, 60, width, height),
                                pixelPoint(60, 60, width, height)};
    const std::vector<glm::vec3> positions = {a, b, c, a, b, c, inner[0], inner[1], inner[2]};
    for (int split = 0; split < 2; ++split) {
        std::vector<Draw> draws;
        if (split == 0) {
            Draw d;
            d.mesh.positions = positions;
            draws.push_back(d);
        } else {
            for (int t = 0; t < 3; ++t) {
                Draw d;
                d.mesh.positions = std::span<const glm::vec3>(positions).subspan(size_t(3 * t), 3);
                draws.push_back(d);
            }
        }
        render(renderer, pixelCamera(), draws, IdShader{}, fb);
        int drawn = 0;
        for (int y = 0; y < height; ++y)
            for (int x = 0; x < width; ++x) {
                if (!covered(fb, x, y)) continue;
                ++drawn;
                // Draw 0 / primitive 0 everywhere: neither the duplicate nor the coplanar inner one wins.
                REQUIRE(pixel(fb, x, y)[0] == 1.0f);
                REQUIRE(pixel(fb, x, y)[1] == 1.0f);
            }
        CHECK(drawn > 3000);
    }
}

TEST_CASE("overlapping quads resolve to the nearest, first drawn on ties, in any draw order", "[render][depth]") {
    // Pixel-aligned rectangles at distinct depths (and one exact duplicate) in shuffled draw orders:
    // the rasterizer sorts and skips occluded blocks (hierarchical Z), the answer must not change.
    const int width = 150, height = 100;  // partial tiles
    Renderer renderer(2);
    Framebuffer fb = makeTarget(width, height);
    std::mt19937 rng(29);
    struct Quad {
        int x0, y0, x1, y1;
        double distance;
    };
    std::vector<Quad> quads;
    for (int k = 0; k < 40; ++k) {
        std::uniform_int_distribution<int> ux(-20, width + 20), uy(-20, height + 20);
        int x0 = ux(rng), x1 = ux(rng), y0 = uy(rng), y1 = uy(rng);
        if (x0 > x1) std::swap(x0, x1);
        if (y0 > y1) std::swap(y0, y1);
        // Pairs 1e-4 apart: closer than the rasterizer's sort key resolves, so their order is the draw order.
        quads.push_back({x0, y0, std::max(x1, x0 + 1), std::max(y1, y0 + 1),
                         10.0 * (1.0 + 0.02 * (k / 2)) * (1.0 + 1e-4 * (k % 2))});
    }
    quads.push_back(quads[5]);  // the same quad twice: the one drawn first stays
    for (int round = 0; round < 4; ++round) {
        std::vector<Quad> order = quads;
        if (round == 1) std::reverse(order.begin(), order.end());
        if (round >= 2) std::shuffle(order.begin(), order.end(), rng);
        std::vector<glm::vec3> positions;
        for (const Quad& q : order) {
            const glm::vec3 a = pixelPointAtDepth(q.x0, q.y0, width, height, q.distance),
                            b = pixelPointAtDepth(q.x0, q.y1, width, height, q.distance);
            const glm::vec3 c = pixelPointAtDepth(q.x1, q.y1, width, height, q.distance),
                            d = pixelPointAtDepth(q.x1, q.y0, width, height, q.distance);
            for (const glm::vec3& p : {a, b, c, a, c, d}) positions.push_back(p);
        }
        Draw draw;
        draw.mesh.positions = positions;
        draw.cull = CullMode::None;
        renderOne(renderer, pixelCamera(), draw, IdShader{}, fb);
        int wrong = 0;
        for (int y = 0; y < height; ++y)
            for (int x = 0; x < width; ++x) {
                int expected = -1;  // index in `order` of the nearest covering quad, the first of equals
                for (int k = 0; k < int(order.size()); ++k)
                    if (rectangleCovers(order[size_t(k)].x0, order[size_t(k)].y0, order[size_t(k)].x1,
                                        order[size_t(k)].y1, x, y) &&
                        (expected < 0 || order[size_t(k)].distance < order[size_t(expected)].distance))
                        expected = k;
                const int got = covered(fb, x, y) ? int(pixel(fb, x, y)[0] - 1) / 2 : -1;
                wrong += got != expected;
            }
        INFO("round " << round);
        CHECK(wrong == 0);
    }
}

TEST_CASE("back-face culling follows CullMode, and backFacing and the face normal follow the winding",
          "[render][cull]") {
    const int width = 64, height = 64;
    Renderer renderer(1);
    Framebuffer fb = makeTarget(width, height);
    // Left: counter-clockwise in the image (front). Right: clockwise (back).
    const glm::vec3 front[3] = {pixelPoint(4, 4, width, height), pixelPoint(4, 28, width, height),
                                pixelPoint(28, 28, width, height)};
    const glm::vec3 back[3] = {pixelPoint(36, 4, width, height), pixelPoint(60, 28, width, height),
                               pixelPoint(36, 28, width, height)};
    std::vector<glm::vec3> positions(front, front + 3);
    positions.insert(positions.end(), back, back + 3);
    for (bool mirrored : {false, true}) {
        for (CullMode cull : {CullMode::Back, CullMode::None}) {
            Draw draw;
            draw.mesh.positions = positions;
            draw.cull = cull;
            // Mirroring in z keeps the image the same but flips the winding in model space.
            if (mirrored)
                draw.worldFromModel =
                    glm::translate(glm::scale(glm::mat4(1.0f), glm::vec3(1, 1, -1)), glm::vec3(0, 0, float(height)));
            renderOne(renderer, pixelCamera(), draw, FacingShader{}, fb);
            INFO("mirrored " << mirrored << " cull " << int(cull));
            const int frontX = 10, frontY = 22, backX = 40, backY = 24;  // centres well inside
            // The front triangle of the image is the front face unless the model is mirrored.
            const bool leftFront = !mirrored;
            for (auto [x, y, isLeft] : {std::tuple{frontX, frontY, true}, std::tuple{backX, backY, false}}) {
                const bool isFront = isLeft == leftFront;
                if (cull == CullMode::Back && !isFront) {
                    CHECK_FALSE(covered(fb, x, y));
                    continue;
                }
                REQUIRE(covered(fb, x, y));
                CHECK(pixel(fb, x, y)[0] == (isLeft ? 1.0f : 2.0f));
                CHECK(pixel(fb, x, y)[2] == (isFront ? 0.0f : 1.0f));
                // The face normal's front side faces the viewer exactly for front faces.
                CHECK(pixel(fb, x, y)[1] == (isFront ? 1.0f : -1.0f));
            }
        }
    }
}

TEST_CASE("NaN and Inf vertex positions skip their triangles without touching the others", "[render][robust]") {
    const int width = 64, height = 48;
    Renderer renderer(2);
    const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
    std::vector<glm::vec3> positions = {pixelPoint(2, 2, width, height),
                                        pixelPoint(2, 40, width, height),
                                        pixelPoint(40, 40, width, height),
                                        glm::vec3(nan, 0, -10),
                                        glm::vec3(0, inf, -10),
                                        glm::vec3(-inf, inf, nan),
                                        glm::vec3(nan, nan, nan),
                                        glm::vec3(0, 0, -inf)};
    const std::vector<uint32_t> indices = {3, 1, 2, 0, 4, 2, 0, 1, 5, 6, 1, 2, 0, 7, 2, 0, 1, 2, 3, 4, 5};
    Draw draw;
    draw.mesh = Mesh{.positions = positions, .indices = indices};
    draw.cull = CullMode::None;
    Framebuffer fb = makeTarget(width, height);
    renderOne(renderer, pixelCamera(), draw, UVShader{}, fb);
    int drawn = 0;
    for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
            // Only the finite triangle (2, 2) (2, 40) (40, 40) (corners on pixel corners).
            const bool expected = x + 0.5 >= 2 && y + 0.5 < 40 && (x + 0.5) - 2 < (y + 0.5) - 2;
            REQUIRE(covered(fb, x, y) == expected);
            for (int c = 0; c < 4; ++c) REQUIRE(std::isfinite(pixel(fb, x, y)[c]));
            drawn += expected;
        }
    }
    CHECK(drawn > 500);
}

TEST_CASE("vertices at 1e7 and w near 1e-7 neither crash nor overflow", "[render][robust][clip]") {
    const int width = 100, height = 75;
    Renderer renderer(2);
    Framebuffer fb = makeTarget(width, height);
    std::mt19937 rng(107);
    std::uniform_real_distribution<float> u(-1, 1);
    std::vector<glm::vec3> positions;
    for (int i = 0; i < 3000; ++i) {
        const float scale = i % 3 == 0 ? 1e7f : (i % 3 == 1 ? 1e5f : 1e-7f);
        glm::vec3 p(u(rng) * scale, u(rng) * scale, u(rng) * scale);
        if (i % 7 == 0) p.z = -1e-7f * std::abs(u(rng));  // w ~ 1e-7
        if (i % 11 == 0) p = glm::vec3(u(rng) * 1e30f, u(rng) * 1e30f, -std::abs(u(rng)) * 1e30f);
        positions.push_back(p);
    }
    for (double znear : {1e-9, 1e-4}) {
        for (double zfar : {double(kInfinity), 1e8}) {
            Draw draw;
            draw.mesh.positions = positions;
            draw.cull = CullMode::None;
            const Camera camera = pixelCamera(znear, zfar);
            render(renderer, camera, std::span<const Draw>(&draw, 1), PositionShader{}, fb);
            int drawn = 0;
            for (size_t i = 0; i < fb.depth.size(); ++i) {
                REQUIRE(std::isfinite(fb.depth[i]));
                REQUIRE(fb.depth[i] >= 0.0f);
                REQUIRE(fb.depth[i] <= 1.0f);
                drawn += fb.depth[i] > 0;
                for (int c = 0; c < 4; ++c) REQUIRE(std::isfinite(fb.rgba32f[4 * i + size_t(c)]));
            }
            CHECK(drawn > 0);
            CHECK(renderer.stats().triangles == 1000);
        }
    }
}

TEST_CASE("a framebuffer of one pixel and one of the largest width render", "[render][framebuffer]") {
    Renderer renderer(2);
    for (auto [w, h] : {std::pair{1, 1}, {kMaxFramebufferSize, 2}, {3, kMaxFramebufferSize}}) {
        Framebuffer fb = makeTarget(w, h);
        // A triangle over the whole target (and far beyond).
        const glm::vec3 p[3] = {pixelPoint(-10, -10, w, h), pixelPoint(-10, 3 * h + 10, w, h),
                                pixelPoint(3 * w + 10, -10, w, h)};
        Draw draw;
        draw.mesh.positions = p;
        draw.cull = CullMode::None;
        renderOne(renderer, pixelCamera(0.5), draw, IdShader{}, fb);
        int n = 0;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) n += covered(fb, x, y);
        CHECK(n == w * h);
    }
}

TEST_CASE("render checks its input first: short attribute spans and unsized targets are refused, naming them",
          "[render]") {
    const std::vector<glm::vec3> positions = {{0, 0, -2}, {1, 0, -2}, {0, 1, -2}, {1, 1, -2}};
    const std::vector<uint32_t> indices = {0, 1, 2, 1, 3, 2};
    const std::vector<glm::vec3> threeNormals(3, glm::vec3(0, 0, 1));
    const std::vector<glm::vec2> threeUVs(3, glm::vec2(0));
    const std::vector<glm::vec4> threeFours(3, glm::vec4(1));
    Framebuffer fb = makeTarget(16, 16);
    Renderer renderer(1);
    auto errorOf = [&](const Draw& bad) -> std::string {
        const Draw draws[] = {Draw{Mesh{.positions = positions, .indices = indices}}, bad};
        try {
            render(renderer, pixelCamera(), std::span<const Draw>(draws), BusyShader{}, fb);
        } catch (const std::invalid_argument& e) {
            return e.what();
        }
        return "";
    };
    Draw draw;
    draw.mesh = Mesh{.positions = positions, .indices = indices};
    CHECK(errorOf(draw).empty());
    struct Case {
        const char* what;
        Mesh mesh;
    };
    const Case cases[] = {
        {"normals has 3 elements", Mesh{.positions = positions, .normals = threeNormals, .indices = indices}},
        {"uvs has 3 elements", Mesh{.positions = positions, .uvs = threeUVs, .indices = indices}},
        {"uvs1 has 3 elements", Mesh{.positions = positions, .indices = indices, .uvs1 = threeUVs}},
        {"colors has 3 elements", Mesh{.positions = positions, .indices = indices, .colors = threeFours}},
        {"tangents has 3 elements", Mesh{.positions = positions, .indices = indices, .tangents = threeFours}},
        {"tangentUVs is 2", Mesh{.positions = positions, .indices = indices, .tangentUVs = 2}},
    };
    for (const Case& c : cases) {
        draw.mesh = c.mesh;
        const std::string message = errorOf(draw);
        INFO(message);
        CHECK_THAT(message, Catch::Contains("draws[1]") && Catch::Contains(c.what));
    }
    Framebuffer unsized;
    const Draw one[] = {Draw{Mesh{.positions = positions, .indices = indices}}};
    CHECK_THROWS_AS(render(renderer, pixelCamera(), std::span<const Draw>(one), BusyShader{}, unsized),
                    std::invalid_argument);
}

TEST_CASE("render skips triangles with an index beyond positions, and counts them", "[render]") {
    const std::vector<glm::vec3> positions = {pixelPoint(2, 2, 16, 16), pixelPoint(14, 2, 16, 16),
                                              pixelPoint(2, 14, 16, 16)};
    const std::vector<uint32_t> indices = {0, 2, 1, 0, 7, 1, 3, 2, 1};  // the last two reach past positions
    const Draw draws[] = {Draw{Mesh{.positions = positions, .indices = indices}, glm::mat4(1.0f), CullMode::None}};
    Framebuffer fb = makeTarget(16, 16);
    Renderer renderer(1);
    render(renderer, pixelCamera(), std::span<const Draw>(draws), BusyShader{}, fb);
    CHECK(renderer.stats().skippedTriangles == 2);
    CHECK(renderer.stats().setupTriangles == 1);
}
