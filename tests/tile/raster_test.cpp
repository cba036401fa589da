// Raster stage (through the whole pipeline): watertightness, the top-left fill rule, bounds,
// degenerate and sliver triangles, perspective-correct interpolation.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "support/meshes.h"
#include "support/reference_raster.h"
#include "support/test_scene.h"

using namespace tessera;
using namespace tessera::test;

namespace {

// Every pixel centre strictly inside the rectangle (or on its top/left side) is covered exactly once,
// every other pixel not at all.
void requireExactRectangleCover(const std::vector<int>& counts, int width, int height, int64_t x0, int64_t y0,
                                int64_t x1, int64_t y1) {
    int wrong = 0, inside = 0;
    for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
            const int expected = rectangleCovers(x0 / 256.0, y0 / 256.0, x1 / 256.0, y1 / 256.0, x, y) ? 1 : 0;
            const int got = counts[size_t(y) * size_t(width) + size_t(x)];
            inside += expected;
            if (got != expected && ++wrong <= 10)
                FAIL_CHECK("pixel " << x << "," << y << " covered " << got << " times, expected " << expected);
        }
    }
    CHECK(wrong == 0);
    CHECK(inside > 0);
}

std::vector<int> countMesh(const ScreenMesh& m, int width, int height, CullMode cull, int threads = 1) {
    Renderer renderer(threads);
    return coverageCounts(renderer, pixelCamera(), m.soup(width, height), width, height, cull);
}

}  // namespace

TEST_CASE("fans cover every pixel of their union exactly once", "[raster][watertight]") {
    std::mt19937 rng(21);
    const int width = 100, height = 80;  // partial tiles
    struct Case {
        int64_t x0, y0, x1, y1, cx, cy;
        int perSide;
    };
    const Case cases[] = {
        {2 * 256 + 128, 3 * 256 + 128, 90 * 256 + 128, 70 * 256 + 128, 40 * 256 + 128, 30 * 256 + 128,
         6},  // corners and centre on pixel centres
        {5 * 256 + 37, 1 * 256 + 200, 97 * 256 + 3, 78 * 256 + 255, 60 * 256 + 11, 12 * 256 + 99,
         40},                                                 // random subpixels, slivers
        {0, 0, 100 * 256, 80 * 256, 50 * 256, 40 * 256, 25},  // the whole target, pixel corners
        {-30 * 256, -20 * 256, 130 * 256, 95 * 256, 1 * 256 + 128, 79 * 256 + 128,
         60},  // beyond the target, centre at a pixel centre
    };
    for (const Case& c : cases) {
        INFO("fan " << c.x0 << "," << c.y0 << " - " << c.x1 << "," << c.y1);
        const ScreenMesh m = fanMesh(rng, c.x0, c.y0, c.x1, c.y1, c.cx, c.cy, c.perSide);
        for (CullMode cull : {CullMode::Back, CullMode::None})
            requireExactRectangleCover(countMesh(m, width, height, cull), width, height, std::max<int64_t>(c.x0, 0),
                                       std::max<int64_t>(c.y0, 0), std::min<int64_t>(c.x1, width * 256),
                                       std::min<int64_t>(c.y1, height * 256));
    }
}

TEST_CASE("grids cover every pixel of their union exactly once", "[raster][watertight]") {
    std::mt19937 rng(22);
    const int width = 130, height = 70;
    struct Case {
        int64_t x0, y0, x1, y1;
        int nx, ny;
        int64_t jitter;
    };
    const Case cases[] = {
        {1 * 256 + 128, 2 * 256 + 128, 121 * 256 + 128, 66 * 256 + 128, 12, 8, 0},  // vertices on pixel centres
        {3 * 256 + 77, 1 * 256 + 5, 127 * 256 + 201, 69 * 256 + 90, 17, 9, 300},    // jittered
        {-512, -300, 131 * 256, 71 * 256, 40, 3, 100},                              // thin cells crossing the border
    };
    for (const Case& c : cases) {
        const ScreenMesh m = gridMesh(rng, c.x0, c.y0, c.x1, c.y1, c.nx, c.ny, c.jitter);
        requireExactRectangleCover(countMesh(m, width, height, CullMode::Back), width, height,
                                   std::max<int64_t>(c.x0, 0), std::max<int64_t>(c.y0, 0),
                                   std::min<int64_t>(c.x1, width * 256), std::min<int64_t>(c.y1, height * 256));
    }
}

TEST_CASE("random triangulations of a square with slivers cover every pixel exactly once", "[raster][watertight]") {
    const int width = 72, height = 72;
    for (uint32_t seed : {1u, 2u, 3u}) {
        std::mt19937 rng(seed);
        const int64_t x0 = 256 * 3 + seed * 41, y0 = 256 * 2 + 128, x1 = 256 * 69 + 17 * seed, y1 = 256 * 70 + 128;
        const ScreenMesh m = randomTriangulation(rng, x0, y0, x1, y1, 150);
        INFO("seed " << seed << ", " << m.triangles.size() << " triangles");
        REQUIRE(m.triangles.size() > 200);
        // The generator made real slivers: some triangles have an altitude below one pixel.
        int slivers = 0;
        for (const auto& t : m.triangles) {
            const double a2 = std::abs(double(m.orient(t[0], t[1], t[2])));
            double longest = 0;
            for (int k = 0; k < 3; ++k) {
                const auto &p = m.points[t[size_t(k)]], &q = m.points[t[size_t((k + 1) % 3)]];
                longest = std::max(longest, std::hypot(double(q[0] - p[0]), double(q[1] - p[1])));
            }
            slivers += a2 / longest < 256;
        }
        CHECK(slivers > 20);
        requireExactRectangleCover(countMesh(m, width, height, CullMode::Back), width, height, x0, y0, x1, y1);
    }
}

TEST_CASE("pixel centres on edges and vertices follow the top-left rule", "[raster][fill]") {
    const int width = 150, height = 130;
    Renderer renderer(1);
    Framebuffer fb = makeTarget(width, height);
    SECTION("a square with corners on pixel centres, split along either diagonal") {
        // [2.5, 6.5]^2: centres 2.5 .. 5.5 on both axes are covered, 6.5 (right and bottom sides) is not.
        for (int diagonal = 0; diagonal < 2; ++diagonal) {
            ScreenMesh m;
            const uint32_t a = m.add(640, 640), b = m.add(1664, 640), c = m.add(1664, 1664), d = m.add(640, 1664);
            if (diagonal) {
                m.tri(a, b, c);
                m.tri(a, c, d);
            } else {
                m.tri(a, b, d);
                m.tri(b, c, d);
            }
            const std::vector<int> counts =
                coverageCounts(renderer, pixelCamera(), m.soup(width, height), width, height);
            for (int y = 0; y < 10; ++y)
                for (int x = 0; x < 10; ++x)
                    CHECK(counts[size_t(y) * width + x] == (x >= 2 && x <= 5 && y >= 2 && y <= 5 ? 1 : 0));
        }
    }
    SECTION("the two halves of the square, analytically") {
        // Lower-left half (2.5,2.5) (2.5,6.5) (6.5,6.5): left side in, bottom side and diagonal out.
        // Upper-right half: top side in, diagonal in (a left edge for it), right side out.
        ScreenMesh lower, upper;
        lower.tri(lower.add(640, 640), lower.add(640, 1664), lower.add(1664, 1664));
        upper.tri(upper.add(640, 640), upper.add(1664, 640), upper.add(1664, 1664));
        const std::vector<int> lo = coverageCounts(renderer, pixelCamera(), lower.soup(width, height), width, height);
        const std::vector<int> up = coverageCounts(renderer, pixelCamera(), upper.soup(width, height), width, height);
        int nlo = 0, nup = 0;
        for (int y = 0; y < height; ++y) {
            for (int x = 0; x < width; ++x) {
                const bool in = x >= 2 && x <= 5 && y >= 2 && y <= 5;
                CHECK(lo[size_t(y) * width + x] == (in && x < y ? 1 : 0));
                CHECK(up[size_t(y) * width + x] == (in && x >= y ? 1 : 0));
                nlo += lo[size_t(y) * width + x];
                nup += up[size_t(y) * width + x];
            }
        }
        CHECK(nlo == 6);
        CHECK(nup == 10);
    }
    SECTION("random grid-aligned triangles match the exact integer rule, at every size") {
        std::mt19937 rng(31);
        for (int i = 0; i < 400; ++i) {
            // Vertices on pixel centres, half pixels or pixel corners; sizes from 1 pixel to beyond the target.
            const int grid = 128 * (1 + i % 2);
            const double extent = i % 4 == 0 ? 400 : (i % 4 == 1 ? 150 : (i % 4 == 2 ? 40 : 6));
            const double ox = std::uniform_real_distribution<double>(-20, width)(rng),
                         oy = std::uniform_real_distribution<double>(-20, height)(rng);
            std::uniform_int_distribution<int64_t> d(0, int64_t(extent * 256 / grid));
            int64_t xs[3], ys[3];
            ScreenMesh m;
            for (int k = 0; k < 3; ++k) {
                xs[k] = int64_t(ox) * 256 - 64 * 256 + d(rng) * grid;
                ys[k] = int64_t(oy) * 256 - 64 * 256 + d(rng) * grid;
                m.add(xs[k], ys[k]);
            }
            if (m.orient(0, 1, 2) == 0) continue;
            m.tri(0, 1, 2);
            const TriangleSoup soup = m.soup(width, height);
            Draw draw;
            draw.mesh = soup.mesh();
            draw.cull = CullMode::None;
            renderOne(renderer, pixelCamera(), draw, IdShader{}, fb);
            int wrong = 0;
            for (int y = 0; y < height; ++y)
                for (int x = 0; x < width; ++x) wrong += covered(fb, x, y) != topLeftCovers(xs, ys, x, y);
            INFO("triangle " << i << ": (" << xs[0] << "," << ys[0] << ") (" << xs[1] << "," << ys[1] << ") (" << xs[2]
                             << "," << ys[2] << ")");
            REQUIRE(wrong == 0);
        }
    }
}

TEST_CASE("nothing is drawn outside a triangle's bounding box and zero-area triangles draw nothing",
          "[raster][bounds]") {
    const int width = 140, height = 100;
    Renderer renderer(2);
    Framebuffer fb = makeTarget(width, height);
    std::mt19937 rng(41);
    std::uniform_real_distribution<double> ux(-30, width + 30), uy(-30, height + 30), small(-3, 3);
    for (int i = 0; i < 300; ++i) {
        double px[3], py[3];
        for (int k = 0; k < 3; ++k) {
            px[k] = i % 2 ? ux(rng) : (k == 0 ? ux(rng) : px[0] + small(rng));
            py[k] = i % 2 ? uy(rng) : (k == 0 ? uy(rng) : py[0] + small(rng));
        }
        TriangleSoup soup;
        for (int k = 0; k < 3; ++k) soup.positions.push_back(pixelPoint(px[k], py[k], width, height));
        soup.indices = {0, 1, 2};
        Draw draw;
        draw.mesh = soup.mesh();
        draw.cull = CullMode::None;
        renderOne(renderer, pixelCamera(), draw, IdShader{}, fb);
        // Snapping moves a vertex by at most half a subpixel per axis.
        const double slack = 0.5 / 256 + 1e-9;
        const double lx = std::min({px[0], px[1], px[2]}) - slack, hx = std::max({px[0], px[1], px[2]}) + slack;
        const double ly = std::min({py[0], py[1], py[2]}) - slack, hy = std::max({py[0], py[1], py[2]}) + slack;
        for (int y = 0; y < height; ++y)
            for (int x = 0; x < width; ++x)
                if (covered(fb, x, y)) {
                    REQUIRE(x + 0.5 >= lx);
                    REQUIRE(x + 0.5 <= hx);
                    REQUIRE(y + 0.5 >= ly);
                    REQUIRE(y + 0.5 <= hy);
                }
    }
    // Degenerate: collinear on exact grid positions, and repeated vertices.
    ScreenMesh m;
    m.add(10 * 256 + 128, 10 * 256 + 128);
    m.add(50 * 256 + 128, 30 * 256 + 128);
    m.add(90 * 256 + 128, 50 * 256 + 128);
    m.triangles = {{0, 1, 2}, {0, 0, 2}, {1, 1, 1}, {2, 1, 0}};
    const std::vector<int> counts = coverageCounts(renderer, pixelCamera(), m.soup(width, height), width, height);
    for (int c : counts) REQUIRE(c == 0);
}

TEST_CASE("sliver triangles follow the exact rule and interpolate finite, bounded varyings", "[raster][sliver]") {
    const int width = 128, height = 64;
    Renderer renderer(1);
    Framebuffer fb = makeTarget(width, height);
    std::mt19937 rng(51);
    std::uniform_int_distribution<int64_t> ux(-20 * 256, (width + 20) * 256), uy(0, height * 256);
    std::uniform_int_distribution<int64_t> tiny(-3, 3);
    int drawn = 0;
    for (int i = 0; i < 1200; ++i) {
        // A long edge and a third vertex within a few subpixels of it.
        int64_t xs[3], ys[3];
        xs[0] = ux(rng);
        ys[0] = uy(rng);
        xs[1] = ux(rng);
        ys[1] = uy(rng);
        const int64_t t = std::uniform_int_distribution<int64_t>(1, 255)(rng);
        xs[2] = xs[0] + (xs[1] - xs[0]) * t / 256 + tiny(rng);
        ys[2] = ys[0] + (ys[1] - ys[0]) * t / 256 + tiny(rng);
        TriangleSoup soup;
        std::vector<glm::vec2> uvs;
        for (int k = 0; k < 3; ++k) {
            // Different depths: perspective-correct interpolation with very different 1/w.
            soup.positions.push_back(
                pixelPointAtDepth(xs[k] / 256.0, ys[k] / 256.0, width, height, 32.0 * (1 << (2 * k))));
            uvs.push_back(glm::vec2(float(k == 1), float(k == 2)));
        }
        soup.indices = {0, 1, 2};
        Draw draw;
        draw.mesh = soup.mesh();
        draw.mesh.uvs = uvs;
        draw.cull = CullMode::None;
        renderOne(renderer, pixelCamera(0.5), draw, UVShader{}, fb);
        int wrong = 0, bad = 0;
        for (int y = 0; y < height; ++y) {
            for (int x = 0; x < width; ++x) {
                const bool expected = topLeftCovers(xs, ys, x, y);
                wrong += covered(fb, x, y) != expected;
                if (!expected) continue;
                ++drawn;
                // Finite, inside the triangle's attribute range, depth within the vertices' range.
                const float* c = pixel(fb, x, y);
                const float depth = fb.depth[size_t(y) * width + x];
                const bool ok = std::isfinite(c[0]) && std::isfinite(c[1]) && std::isfinite(c[2]) && c[0] >= -1e-6f &&
                                c[1] >= -1e-6f && c[0] + c[1] <= 1.0f + 1e-5f && std::isfinite(depth) && depth > 0.0f &&
                                depth <= 0.5f / 32.0f * (1 + 1e-5f);  // znear / nearest w
                bad += !ok;
            }
        }
        INFO("sliver " << i << ": (" << xs[0] << "," << ys[0] << ") (" << xs[1] << "," << ys[1] << ") (" << xs[2] << ","
                       << ys[2] << ")");
        REQUIRE(wrong == 0);
        REQUIRE(bad == 0);
    }
    CHECK(drawn > 150);
}

TEST_CASE("varyings are perspective-correct at every pixel and exact at the vertices", "[raster][interpolation]") {
    const int width = 96, height = 64;
    Renderer renderer(1);
    Framebuffer fb = makeTarget(width, height);
    std::mt19937 rng(61);
    std::uniform_int_distribution<int> ux(-10, width + 10), uy(-10, height + 10), ud(0, 4);
    // Half the triangles reach thousands of pixels out (inside the guard band: no clipping).
    std::uniform_int_distribution<int> bigX(-4000, width + 4000), bigY(-4000, height + 4000);
    int vertexPixels = 0, pixels = 0;
    for (int i = 0; i < 200; ++i) {
        // Vertices on pixel centres at power-of-two depths (the projection stays exact).
        double px[3], py[3], w[3];
        for (int k = 0; k < 3; ++k) {
            const bool far = i % 2 == 1 && k > 0;
            px[k] = (far ? bigX(rng) : ux(rng)) + 0.5;
            py[k] = (far ? bigY(rng) : uy(rng)) + 0.5;
            w[k] = 32.0 * (1 << ud(rng));
        }
        TriangleSoup soup;
        std::vector<glm::vec2> uvs = {{0.125f, 0.75f}, {0.875f, 0.25f}, {0.5f, 0.0625f}};
        for (int k = 0; k < 3; ++k) soup.positions.push_back(pixelPointAtDepth(px[k], py[k], width, height, w[k]));
        soup.indices = {0, 1, 2};
        Draw draw;
        draw.mesh = soup.mesh();
        draw.mesh.uvs = uvs;
        draw.cull = CullMode::None;
        renderOne(renderer, pixelCamera(0.5), draw, UVShader{}, fb);
        const double area = (px[1] - px[0]) * (py[2] - py[0]) - (px[2] - px[0]) * (py[1] - py[0]);
        for (int y = 0; y < height; ++y) {
            for (int x = 0; x < width; ++x) {
                if (!covered(fb, x, y)) continue;
                const double cx = x + 0.5, cy = y + 0.5;
                // Screen-space barycentrics, then perspective correction with 1/w, in double.
                double s[3];
                for (int k = 0; k < 3; ++k) {
                    const int a = (k + 1) % 3, b = (k + 2) % 3;
                    s[k] = ((px[b] - px[a]) * (cy - py[a]) - (py[b] - py[a]) * (cx - px[a])) / area;
                }
                double sum = 0, uv[2] = {0, 0};
                for (int k = 0; k < 3; ++k) sum += s[k] / w[k];
                for (int k = 0; k < 3; ++k)
                    for (int c = 0; c < 2; ++c) uv[c] += s[k] / w[k] / sum * uvs[size_t(k)][c];
                const float* got = pixel(fb, x, y);
                INFO("triangle " << i << " pixel " << x << "," << y);
                REQUIRE(got[0] == Approx(uv[0]).margin(2e-6));
                REQUIRE(got[1] == Approx(uv[1]).margin(2e-6));
                ++pixels;
                for (int k = 0; k < 3; ++k) {
                    if (cx == px[k] && cy == py[k]) {
                        REQUIRE(got[0] == Approx(uvs[size_t(k)][0]).margin(1e-6));
                        INFO("errors " << got[0] - uvs[size_t(k)][0] << " " << got[1] - uvs[size_t(k)][1]);
                        REQUIRE(got[1] == Approx(uvs[size_t(k)][1]).margin(1e-6));
                        ++vertexPixels;
                    }
                }
            }
        }
    }
    CHECK(pixels > 10000);
    CHECK(vertexPixels > 20);
}

namespace {

// Renders a planar quad and compares the interpolated world position and u at every pixel with a
// double-precision ray-plane intersection through the pixel centre: |error| <= relTol * distance,
// plus, when the vertices are not on the subpixel grid, what snapping allows: each vertex moves by
// at most sqrt(2)/512 px, which moves the interpolated surface by at most that much in the image
// (the snapped and exact triangles share barycentrics and 1/w), so the value may be that of a point
// up to sqrt(2)/512 px away: |J| * sqrt(2)/512 with J the screen Jacobian of the hit point.
struct PlaneResult {
    double maxRelative = 0;  // largest |error| / distance
    int tested = 0;
};

template <class Shader>
PlaneResult checkPlane(const Camera& camera, int width, int height, const glm::dvec3 corners[4], double uvScale,
                       bool verticesOnGrid, double relTol) {
    std::vector<glm::vec3> positions;
    std::vector<glm::vec2> uvs;
    const glm::dvec3 origin = corners[0], eu = corners[1] - corners[0], ev = corners[3] - corners[0];
    for (int k = 0; k < 4; ++k) {
        positions.push_back(glm::vec3(corners[k]));
        // u is an affine function of the position.
        const glm::dvec3 d = corners[k] - origin;
        uvs.push_back(glm::vec2(float(glm::dot(d, eu) / glm::dot(eu, eu) * uvScale + 0.25), 0.0f));
    }
    const std::vector<uint32_t> indices = {0, 1, 2, 0, 2, 3};
    Draw draw;
    draw.mesh = Mesh{.positions = positions, .uvs = uvs, .indices = indices};
    draw.cull = CullMode::None;
    Renderer renderer(2);
    Framebuffer fb = makeTarget(width, height);
    renderOne(renderer, camera, draw, Shader{}, fb);

    const glm::dvec3 eye = cameraPosition(camera);
    const glm::dvec3 normal = glm::normalize(glm::cross(eu, ev));
    const double t = std::tan(camera.yfov / 2), aspect = double(width) / height;
    // Ray-plane hit through (sx, sy) in pixels.
    auto rayHit = [&](double sx, double sy, glm::dvec3& p) {
        const glm::dvec3 dirView((sx / width * 2 - 1) * t * aspect, (1 - sy / height * 2) * t, -1);
        const glm::dvec3 dir = glm::dmat3(camera.worldFromView) * dirView;
        const double denom = glm::dot(dir, normal);
        if (denom == 0) return false;
        const double s = glm::dot(origin - eye, normal) / denom;
        if (!(s > 0)) return false;
        p = eye + s * dir;
        return true;
    };
    // The same, false if the hit misses the visible quad shrunk by `margin` (relative; < 0 grows).
    // The corners go counter-clockwise about `normal`.
    auto hit = [&](double sx, double sy, glm::dvec3& p, double margin) {
        if (!rayHit(sx, sy, p)) return false;
        const double viewDepth = -glm::dot(p - eye, glm::normalize(glm::dvec3(camera.worldFromView[2])));
        if (!(viewDepth > camera.znear * (1 + margin) && viewDepth < camera.zfar * (1 - margin))) return false;
        // Inside the convex quad: the distance to each side's line, relative to the side's length.
        for (int k = 0; k < 4; ++k) {
            const glm::dvec3 side = corners[(k + 1) % 4] - corners[k];
            const double distance = glm::dot(glm::cross(side, p - corners[k]), normal) / glm::dot(side, side);
            if (!(distance >= margin)) return false;
        }
        return true;
    };
    PlaneResult result;
    int failures = 0;
    for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
            glm::dvec3 ref(0.0), other(0.0);
            const bool inside = hit(x + 0.5, y + 0.5, ref, 0.0);
            // Skip pixels whose neighbourhood reaches the quad's outline: snapping may move it there.
            bool interior = inside, any = inside;
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    interior &= hit(x + 0.5 + 1.5 * dx, y + 0.5 + 1.5 * dy, other, 0.0);
                    any |= hit(x + 0.5 + 1.5 * dx, y + 0.5 + 1.5 * dy, other, -0.001);
                }
            const bool drawn = fb.depth[size_t(y) * size_t(width) + size_t(x)] > 0;  // (the colour holds u in alpha)
            if (!any) REQUIRE_FALSE(drawn);
            if (!interior) continue;
            REQUIRE(drawn);
            double allowance = 0;
            if (!verticesOnGrid) {
                glm::dvec3 px0(0.0), px1(0.0), py0(0.0), py1(0.0);
                constexpr double h = 1.0 / 64;
                REQUIRE(rayHit(x + 0.5 - h, y + 0.5, px0));
                REQUIRE(rayHit(x + 0.5 + h, y + 0.5, px1));
                REQUIRE(rayHit(x + 0.5, y + 0.5 - h, py0));
                REQUIRE(rayHit(x + 0.5, y + 0.5 + h, py1));
                const glm::dvec3 jx = (px1 - px0) / (2 * h), jy = (py1 - py0) / (2 * h);
                allowance = 1.01 * std::sqrt(glm::dot(jx, jx) + glm::dot(jy, jy)) * std::sqrt(2.0) / 512;
            }
            const float* c = pixel(fb, x, y);
            const double distance = glm::length(ref - eye);
            const double error = glm::length(glm::dvec3(c[0], c[1], c[2]) - ref);
            const double uRef = glm::dot(ref - origin, eu) / glm::dot(eu, eu) * uvScale + 0.25;
            // du = dot(dP, eu) / |eu|^2 * uvScale: the same bounds, scaled.
            const double uScale = uvScale / glm::length(eu);
            const double uError = std::abs(c[3] - uRef);
            result.maxRelative = std::max(result.maxRelative, error / distance);
            ++result.tested;
            const bool ok = error <= relTol * distance + allowance &&
                            uError <= relTol * std::max(std::abs(uRef), uScale * distance) + uScale * allowance;
            if (!ok && ++failures <= 5)
                FAIL_CHECK("pixel " << x << "," << y << " got (" << c[0] << ", " << c[1] << ", " << c[2]
                                    << ") expected (" << ref.x << ", " << ref.y << ", " << ref.z << "), error "
                                    << error / distance << " of the distance, snapping allows " << allowance / distance
                                    << "; u " << c[3] << " vs " << uRef);
        }
    }
    CHECK(failures == 0);
    return result;
}

}  // namespace

TEST_CASE("a plane at a grazing angle interpolates position and UV perspective-correctly", "[raster][interpolation]") {
    SECTION("a floor on exact subpixel vertices, seen down to 1/128 rad: 1e-4 of the distance") {
        // pixelCamera: (X, Y, -D) lands on pixel (64 + 64 X / D, 64 - 64 Y / D): exact for these.
        const int size = 128;
        const Camera cam = pixelCamera(0.5);
        for (double slope : {0.0, 1.0 / 32}) {
            // The plane Y = -1 + slope * X from D = 1 to D = 1024, X = +-2D.
            auto at = [&](double x, double d) { return glm::dvec3(x, -1 + slope * x, -d); };
            const glm::dvec3 floor[4] = {at(-2, 1), at(2, 1), at(2048, 1024), at(-2048, 1024)};
            const PlaneResult f = checkPlane<PositionShader>(cam, size, size, floor, 8.0, true, 1e-4);
            const PlaneResult d = checkPlane<PositionShaderDouble>(cam, size, size, floor, 8.0, true, 1e-6);
            INFO("exact floor, slope " << slope << ": max error " << f.maxRelative << " (float), " << d.maxRelative
                                       << " (double) of the distance");
            CHECK(f.tested > 5000);
        }
    }
    const int width = 160, height = 120;
    SECTION("a floor from behind the camera to the far distance (near-plane clipped)") {
        const Camera cam = lookAt({0, 1, 0}, {0, 0.9, -10}, {0, 1, 0}, 1.0, 0.05, kInfinity);
        const glm::dvec3 floor[4] = {{-200, 0, 5}, {200, 0, 5}, {200, 0, -300}, {-200, 0, -300}};
        const PlaneResult r = checkPlane<PositionShader>(cam, width, height, floor, 4.0, false, 1e-4);
        checkPlane<PositionShaderDouble>(cam, width, height, floor, 4.0, false, 1e-6);
        CHECK(r.tested > 4000);
    }
    SECTION("a wall seen 85 degrees off its normal, not near-clipped") {
        const Camera cam = lookAt({0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 0.9, 0.1, 1e6);
        const double s = std::tan(85.0 * 3.14159265358979 / 180);
        // The plane x = -0.6 + z / s, seen from the origin.
        const glm::dvec3 wall[4] = {
            {-0.6 - 2 / s, -3, -2}, {-0.6 - 2 / s, 3, -2}, {-0.6 - 400 / s, 3, -400}, {-0.6 - 400 / s, -3, -400}};
        const PlaneResult r = checkPlane<PositionShader>(cam, width, height, wall, 1.0, false, 1e-4);
        checkPlane<PositionShaderDouble>(cam, width, height, wall, 1.0, false, 1e-6);
        CHECK(r.tested > 1000);
    }
    SECTION("a tilted ground plane under a rolled camera, partly beyond the far plane") {
        Camera cam = lookAt({3, 2, 7}, {-5, 0.2, -30}, {0.3, 1, 0}, 1.2, 0.01, 60.0);
        const glm::dvec3 ground[4] = {{-100, -0.5, 40}, {100, 0.5, 40}, {100, 0.5, -200}, {-100, -0.5, -200}};
        const PlaneResult r = checkPlane<PositionShader>(cam, width, height, ground, 10.0, false, 1e-4);
        checkPlane<PositionShaderDouble>(cam, width, height, ground, 10.0, false, 1e-6);
        CHECK(r.tested > 4000);
    }
}
