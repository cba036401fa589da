// Setup stage: projection to 24.8 fixed point, canonical winding, culling, pixel bounds, the
// top-left edge functions and the interpolation planes.
#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <limits>
#include <random>

#include "support/reference_raster.h"
#include "support/test_scene.h"
#include "tessera/detail/setup.h"

using namespace tessera;

namespace {

// The fixtures' clip space: x and y are the model's, w is model z, and z_clip = depthScale * w + depthOffset.
glm::dmat4 clipMatrix(double depthScale = 0.5, double depthOffset = 0) {
    glm::dmat4 m(0.0);
    m[0][0] = 1;
    m[1][1] = 1;
    m[2][3] = 1;
    m[2][2] = depthScale;
    m[3][2] = depthOffset;
    return m;
}

// The model position of screen point (px, py) of a width x height target at clip w, under clipMatrix.
glm::vec3 modelAt(double px, double py, int width, int height, double w = 1.0) {
    return glm::vec3(float((px / width * 2 - 1) * w), float((1 - py / height * 2) * w), float(w));
}

struct SetupFixture {
    std::vector<glm::vec3> positions;
    VertexOutput vertices;
    Draw draw;

    explicit SetupFixture(std::vector<glm::vec3> model, CullMode cull = CullMode::None,
                          const glm::dmat4& clipFromModel = clipMatrix())
        : positions(std::move(model)) {
        vertices.clipFromModel = clipFromModel;
        draw.mesh.positions = positions;
        draw.cull = cull;
    }
    // What setup sees of vertex i.
    glm::dvec4 clip(size_t i) const { return glm::dvec4(clipPosition(vertices, positions[i])); }
    std::vector<ProjectedVertex> projected;
    std::vector<VertexDepths> clipped;
    std::vector<SetupTriangle> run(int width, int height, bool farPlane = false) {
        std::vector<SetupTriangle> out;
        const SetupParams params = makeSetupParams(width, height, farPlane);
        vertices.volume = params.volume;
        projected.assign(positions.size(), {});
        clipped.clear();
        projectVertices(draw, vertices, 0, projected.size(), params, projected.data());
        setupTriangles(draw, 0, vertices, projected, 0, triangleCount(draw.mesh), params, out, clipped);
        return out;
    }
    // 1/w and depth at the vertices of a triangle of the last run.
    VertexDepths depths(const SetupTriangle& t) const { return vertexDepths(draw.mesh, projected, clipped, t); }
    PixelBounds bounds(const SetupTriangle& t, int width, int height) const { return pixelBounds(t, width, height); }
    std::array<std::array<float, 2>, 3> bary(const SetupTriangle& t) const {
        float b[3][2];
        sourceBarycentrics(draw, vertices, t, b);
        return {{{b[0][0], b[0][1]}, {b[1][0], b[1][1]}, {b[2][0], b[2][1]}}};
    }
};

int64_t area2(const SetupTriangle& t) {
    return int64_t(t.x[1] - t.x[0]) * (t.y[2] - t.y[0]) - int64_t(t.x[2] - t.x[0]) * (t.y[1] - t.y[0]);
}

bool edgeCovers(const SetupTriangle& t, int px, int py) {
    const int64_t cx = int64_t(px) * kSubpixelScale + kSubpixelScale / 2,
                  cy = int64_t(py) * kSubpixelScale + kSubpixelScale / 2;
    for (int k = 0; k < 3; ++k) {
        const Edge e = edgeFunction(t, k);
        if (e.a * cx + e.b * cy + e.c < 0) return false;
    }
    return true;
}

}  // namespace

TEST_CASE("setup snaps vertices to the nearest 24.8 position and stores 1/w and z/w", "[setup]") {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(0, 1), wd(0.5, 20);
    const int width = 200, height = 120;
    for (int i = 0; i < 500; ++i) {
        std::vector<glm::vec3> model;
        for (int k = 0; k < 3; ++k) model.push_back(modelAt(u(rng) * width, u(rng) * height, width, height, wd(rng)));
        SetupFixture fx(model, CullMode::None, clipMatrix(0.25 * u(rng), 0.2 * u(rng)));  // depth varies with w
        const auto out = fx.run(width, height);
        if (out.empty()) continue;  // degenerate after snapping or between pixel centres
        REQUIRE(out.size() == 1);
        const SetupTriangle& t = out[0];
        const VertexDepths d = fx.depths(t);
        CHECK(area2(t) > 0);  // canonical winding
        CHECK(t.primitive == 0);
        CHECK(t.draw == 0);
        CHECK_FALSE(t.flags & kClipped);
        // Each output vertex is the snap of one input vertex, with its 1/w, depth and corner barycentrics.
        const auto bary = fx.bary(t);
        for (int k = 0; k < 3; ++k) {
            bool found = false;
            for (int s = 0; s < 3; ++s) {
                const glm::dvec4 c = fx.clip(size_t(s));
                const double ex = (c.x / c.w * 0.5 + 0.5) * width * 256, ey = (0.5 - c.y / c.w * 0.5) * height * 256;
                if (std::abs(t.x[k] - ex) <= 0.5 + 1e-6 && std::abs(t.y[k] - ey) <= 0.5 + 1e-6 &&
                    d.invW[k] == Approx(1.0 / c.w).epsilon(1e-6) && d.depth[k] == Approx(c.z / c.w).epsilon(1e-6)) {
                    const float b1 = s == 1 ? 1.0f : 0.0f, b2 = s == 2 ? 1.0f : 0.0f;
                    found |= bary[size_t(k)][0] == b1 && bary[size_t(k)][1] == b2;
                }
            }
            CHECK(found);
        }
    }
}

TEST_CASE("edgeFunction implements the top-left rule exactly", "[setup][fill]") {
    std::mt19937 rng(5);
    const int width = 64, height = 64;
    int onEdge = 0;
    for (int i = 0; i < 3000; ++i) {
        // Vertices on a coarse grid (multiples of 1/2 or 1 pixel) so that many pixel centres lie
        // exactly on edges and vertices; plus fully random subpixel vertices.
        const int grid = i % 3 == 0 ? 128 : (i % 3 == 1 ? 256 : 1);
        std::uniform_int_distribution<int> d(-4, (width + 4) * 256 / grid);
        std::vector<glm::vec3> model;
        int64_t xs[3], ys[3];
        for (int k = 0; k < 3; ++k) {
            xs[k] = int64_t(d(rng)) * grid;
            ys[k] = int64_t(d(rng)) * grid;
            model.push_back(modelAt(xs[k] / 256.0, ys[k] / 256.0, width, height));
        }
        SetupFixture fx(model);
        const auto out = fx.run(width, height);
        const bool degenerate = (xs[1] - xs[0]) * (ys[2] - ys[0]) - (xs[2] - xs[0]) * (ys[1] - ys[0]) == 0;
        if (degenerate) {
            CHECK(out.empty());
            continue;
        }
        bool any = false;
        for (int py = 0; py < height; ++py)
            for (int px = 0; px < width; ++px) any |= test::topLeftCovers(xs, ys, px, py);
        // Setup rejects by pixel bounds only: a triangle covering no centre may still come out.
        REQUIRE(out.size() <= 1u);
        if (any) REQUIRE(out.size() == 1u);
        if (out.empty()) continue;
        const SetupTriangle& t = out[0];
        for (int k = 0; k < 3; ++k) {
            // Snapping is exact for vertices already on the grid.
            bool found = false;
            for (int s = 0; s < 3; ++s) found |= t.x[k] == xs[s] && t.y[k] == ys[s];
            REQUIRE(found);
        }
        int wrong = 0, outOfBounds = 0;
        const PixelBounds b = fx.bounds(t, width, height);
        for (int py = 0; py < height; ++py) {
            for (int px = 0; px < width; ++px) {
                const bool expected = test::topLeftCovers(xs, ys, px, py);
                wrong += edgeCovers(t, px, py) != expected;
                // A covered pixel lies inside the pixel bounds.
                outOfBounds += expected && (px < b.minX || px > b.maxX || py < b.minY || py > b.maxY);
                const int64_t cx = px * 256 + 128, cy = py * 256 + 128;
                for (int k = 0; k < 3; ++k) {
                    const Edge e = edgeFunction(t, k);
                    const int64_t value = e.a * cx + e.b * cy + e.c;
                    onEdge += value == 0 || value == -1;
                }
            }
        }
        INFO("triangle " << i << ": (" << xs[0] << "," << ys[0] << ") (" << xs[1] << "," << ys[1] << ") (" << xs[2]
                         << "," << ys[2] << ")");
        REQUIRE(wrong == 0);
        REQUIRE(outOfBounds == 0);
    }
    CHECK(onEdge > 1000);  // the grid cases really exercised pixel centres on edges
}

TEST_CASE("pixel bounds are the pixel centres within the snapped vertex box, clamped to the target", "[setup]") {
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> u(-40, 140);
    const int width = 100, height = 90;
    int checked = 0;
    for (int i = 0; i < 2000; ++i) {
        std::vector<glm::vec3> model;
        for (int k = 0; k < 3; ++k) model.push_back(modelAt(u(rng), u(rng), width, height));
        SetupFixture fx(model);
        for (const SetupTriangle& t : fx.run(width, height)) {
            const PixelBounds b = fx.bounds(t, width, height);
            const int32_t lox = std::min({t.x[0], t.x[1], t.x[2]}), hix = std::max({t.x[0], t.x[1], t.x[2]});
            const int32_t loy = std::min({t.y[0], t.y[1], t.y[2]}), hiy = std::max({t.y[0], t.y[1], t.y[2]});
            // Smallest pixel whose centre is >= lo, largest whose centre is <= hi.
            const int ex0 = std::max(0, int(std::ceil((lox - 128) / 256.0))),
                      ex1 = std::min(width - 1, int(std::floor((hix - 128) / 256.0)));
            const int ey0 = std::max(0, int(std::ceil((loy - 128) / 256.0))),
                      ey1 = std::min(height - 1, int(std::floor((hiy - 128) / 256.0)));
            REQUIRE(b.minX == ex0);
            REQUIRE(b.maxX == ex1);
            REQUIRE(b.minY == ey0);
            REQUIRE(b.maxY == ey1);
            REQUIRE(b.minX <= b.maxX);  // setup keeps only triangles with a pixel centre in the box
            REQUIRE(b.minY <= b.maxY);
            ++checked;
        }
    }
    CHECK(checked > 1000);
}

TEST_CASE("back faces are culled with CullMode::Back and flagged with CullMode::None; mirroring flips",
          "[setup][cull]") {
    const int width = 32, height = 32;
    // Counter-clockwise in the image (front) and the same triangle reversed (back).
    const glm::vec3 a = modelAt(4, 4, width, height), b = modelAt(4, 20, width, height),
                    c = modelAt(20, 20, width, height);
    for (bool mirrored : {false, true}) {
        for (CullMode cull : {CullMode::Back, CullMode::None}) {
            SetupFixture fx({a, b, c, a, c, b}, cull);
            fx.vertices.mirrored = mirrored;
            const auto out = fx.run(width, height);
            INFO("mirrored " << mirrored << " cull " << int(cull));
            if (cull == CullMode::Back) {
                REQUIRE(out.size() == 1);
                CHECK(out[0].primitive == (mirrored ? 1u : 0u));
                CHECK_FALSE(out[0].flags & kBackFacing);
            } else {
                REQUIRE(out.size() == 2);
                for (const SetupTriangle& t : out) {
                    const bool back = (t.primitive == 1) != mirrored;
                    CHECK(((t.flags & kBackFacing) != 0) == back);
                    CHECK(area2(t) > 0);
                    // Primitive 0 (a, b, c) is counter-clockwise in the image: canonical winding swaps it.
                    CHECK(((t.flags & kSwapped) != 0) == (t.primitive == 0));
                    const auto bary = fx.bary(t);
                    CHECK(bary[0] == std::array<float, 2>{0, 0});
                    CHECK(bary[1] == (t.primitive == 0 ? std::array<float, 2>{0, 1} : std::array<float, 2>{1, 0}));
                    CHECK(bary[2] == (t.primitive == 0 ? std::array<float, 2>{1, 0} : std::array<float, 2>{0, 1}));
                }
                // Both windings cover the same pixels.
                for (int py = 0; py < height; ++py)
                    for (int px = 0; px < width; ++px) CHECK(edgeCovers(out[0], px, py) == edgeCovers(out[1], px, py));
            }
        }
    }
}

TEST_CASE("zero-area, pixel-free, non-finite and out-of-range triangles produce nothing", "[setup][robust]") {
    const int width = 32, height = 32;
    const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
    const glm::vec3 a = modelAt(4, 4, width, height), b = modelAt(4, 20, width, height),
                    c = modelAt(20, 20, width, height);
    const glm::vec3 mid = modelAt(12, 12, width, height);
    SECTION("collinear and repeated vertices") {
        SetupFixture fx({a, mid, c, a, a, b, b, b, b});
        CHECK(fx.run(width, height).empty());
    }
    SECTION("collinear after snapping") {
        SetupFixture fx({a, modelAt(12, 12 + 1.0 / 1024, width, height), c});
        CHECK(fx.run(width, height).empty());
    }
    SECTION("a triangle between pixel centres") {
        SetupFixture fx(
            {modelAt(4.6, 4.6, width, height), modelAt(4.6, 5.4, width, height), modelAt(5.4, 5.4, width, height)});
        CHECK(fx.run(width, height).empty());
    }
    SECTION("non-finite positions") {
        for (const glm::vec3 bad : {glm::vec3(nan, 0, 1), glm::vec3(0, inf, 1), glm::vec3(0, 0, nan),
                                    glm::vec3(0, 0, -inf), glm::vec3(-inf, inf, inf)}) {
            SetupFixture fx({a, b, bad, bad, a, c, a, b, c});
            const auto out = fx.run(width, height);
            REQUIRE(out.size() == 1);  // only the last, finite triangle
            CHECK(out[0].primitive == 2);
        }
    }
    SECTION("finite positions whose clip coordinates overflow float") {
        const float tiny = 1e-30f;
        SetupFixture fx({a * tiny, b * tiny, glm::vec3(1e10f, 0, 1), a * tiny, b * tiny, c * tiny}, CullMode::None,
                        clipMatrix() * 1e30);
        REQUIRE(std::isinf(fx.clip(2).x));
        const auto out = fx.run(width, height);
        REQUIRE(out.size() == 1);
        CHECK(out[0].primitive == 1);
    }
    SECTION("out-of-range indices") {
        SetupFixture fx({a, b, c});
        const std::vector<uint32_t> indices = {0, 1, 7, 0, 1, 2, 0xFFFFFFFFu, 0, 1};
        fx.draw.mesh.indices = indices;
        const auto out = fx.run(width, height);
        REQUIRE(out.size() == 1);
        CHECK(out[0].primitive == 1);
    }
    SECTION("entirely behind the camera, beyond the far plane, or outside the guard band") {
        SetupFixture fx({glm::vec3(0, 0, -1), glm::vec3(1, 0, -1), glm::vec3(0, 1, -1),  // w < 0
                         glm::vec3(1e6f, 0, 1), glm::vec3(2e6f, 0, 1), glm::vec3(1e6f, 1e6f, 1)});
        CHECK(fx.run(width, height, true).empty());
        SetupFixture far({glm::vec3(0, 0, 1), glm::vec3(1, 0, 1), glm::vec3(0, 1, 1)}, CullMode::None,
                         clipMatrix(-0.5));  // z < 0
        CHECK(far.run(width, height, true).empty());
        CHECK_FALSE(far.run(width, height, false).empty());
    }
}

TEST_CASE("screen coordinates stay inside the guard band for huge and tiny-w triangles", "[setup][clip][robust]") {
    std::mt19937 rng(13);
    std::uniform_real_distribution<double> u(-1, 1), e(-8, 8);
    const int width = 640, height = 480;
    size_t produced = 0;
    for (int i = 0; i < 3000; ++i) {
        std::vector<glm::vec3> model;
        for (int k = 0; k < 3; ++k) {
            const double w = std::pow(10.0, e(rng));  // 1e-8 .. 1e8
            const double s = std::pow(10.0, e(rng));
            model.push_back(glm::vec3(float(u(rng) * s * w), float(u(rng) * s * w), float(u(rng) < -0.8 ? -w : w)));
        }
        SetupFixture fx(model, CullMode::None, clipMatrix(0, 0.1));  // z_clip = 0.1
        for (const SetupTriangle& t : fx.run(width, height, false)) {
            const VertexDepths d = fx.depths(t);
            const auto bary = fx.bary(t);
            ++produced;
            for (int k = 0; k < 3; ++k) {
                REQUIRE(t.x[k] >= -kGuardBand * kSubpixelScale - 1);
                REQUIRE(t.x[k] <= (width + kGuardBand) * kSubpixelScale + 1);
                REQUIRE(t.y[k] >= -kGuardBand * kSubpixelScale - 1);
                REQUIRE(t.y[k] <= (height + kGuardBand) * kSubpixelScale + 1);
                REQUIRE(std::isfinite(d.invW[k]));
                REQUIRE(d.invW[k] > 0);
                REQUIRE(std::isfinite(d.depth[k]));
                REQUIRE(d.depth[k] <= 1.0f + 1e-6f);
                REQUIRE(bary[size_t(k)][0] >= -1e-6f);
                REQUIRE(bary[size_t(k)][1] >= -1e-6f);
                REQUIRE(bary[size_t(k)][0] + bary[size_t(k)][1] <= 1.0f + 1e-6f);
            }
            REQUIRE(area2(t) > 0);
            const PixelBounds b = fx.bounds(t, width, height);
            REQUIRE(b.minX >= 0);
            REQUIRE(b.maxX < width);
            REQUIRE(b.minY >= 0);
            REQUIRE(b.maxY < height);
        }
    }
    CHECK(produced > 100);
}

TEST_CASE("clipped triangles lie on their source triangle at their sourceBarycentrics", "[setup][clip]") {
    std::mt19937 rng(19);
    std::uniform_real_distribution<double> u(-1, 1), wd(-1, 4);
    const int width = 200, height = 150;
    int clipped = 0, swapped = 0, laterFan = 0, unclipped = 0;
    for (int i = 0; i < 2000; ++i) {
        std::vector<glm::vec3> model;
        for (int k = 0; k < 3; ++k) {
            const double w = wd(rng), spread = i % 4 == 0 ? 60 : 3;  // beyond the guard band (x/w = 42) sometimes
            model.push_back(glm::vec3(float(u(rng) * spread * w), float(u(rng) * spread * w), float(w)));
        }
        SetupFixture fx(model, CullMode::None, clipMatrix(0.5, 0.5));  // near plane at w = 1
        for (const SetupTriangle& t : fx.run(width, height)) {
            const VertexDepths d = fx.depths(t);
            const auto bary = fx.bary(t);
            if (!(t.flags & kClipped)) {
                ++unclipped;
                continue;
            }
            ++clipped;
            swapped += (t.flags & kSwapped) != 0;
            laterFan += fanIndex(t) > 1;
            for (int k = 0; k < 3; ++k) {
                const glm::dvec4 c0 = fx.clip(0), c1 = fx.clip(1), c2 = fx.clip(2);
                const glm::dvec4 p =
                    c0 + double(bary[size_t(k)][0]) * (c1 - c0) + double(bary[size_t(k)][1]) * (c2 - c0);
                const double sx = (p.x / p.w * 0.5 + 0.5) * width, sy = (0.5 - p.y / p.w * 0.5) * height;
                INFO("triangle " << i << " vertex " << k << ": (" << sx << ", " << sy << ") w " << p.w);
                REQUIRE(p.w >= 1 - 1e-6);  // inside the near plane
                REQUIRE(std::abs(t.x[k] / 256.0 - sx) <= 0.02 + 1e-6 * std::abs(sx));
                REQUIRE(std::abs(t.y[k] / 256.0 - sy) <= 0.02 + 1e-6 * std::abs(sy));
                REQUIRE(d.invW[k] == Approx(1.0 / p.w).epsilon(1e-5));
                REQUIRE(d.depth[k] == Approx(p.z / p.w).epsilon(1e-5));
            }
        }
    }
    CHECK(clipped > 500);
    CHECK(unclipped > 100);
    CHECK(swapped > 100);
    CHECK(swapped < clipped);
    CHECK(laterFan > 100);
}

TEST_CASE("trianglePlanes interpolate 1/w, the barycentric numerators and depth affinely in screen space",
          "[setup][interpolation]") {
    std::mt19937 rng(17);
    std::uniform_real_distribution<double> u(0, 1), wd(0.2, 50);
    const int width = 128, height = 128;
    int tested = 0;
    for (int i = 0; i < 300; ++i) {
        std::vector<glm::vec3> model;
        for (int k = 0; k < 3; ++k) model.push_back(modelAt(u(rng) * width, u(rng) * height, width, height, wd(rng)));
        SetupFixture fx(model, CullMode::None, clipMatrix(0.1 * u(rng), 0.2 * u(rng)));  // depth varies with w
        const auto out = fx.run(width, height);
        if (out.empty() || area2(out[0]) < 256 * 256 * 4) continue;
        const SetupTriangle& t = out[0];
        const VertexDepths d = fx.depths(t);
        const TrianglePlanes<double> p = trianglePlanes<double>(t, d);
        const TrianglePlanes<float> pf = trianglePlanes<float>(t, d);
        CHECK(p.x0 == t.x[0] / 256.0);
        CHECK(p.y0 == t.y[0] / 256.0);
        for (int k = 0; k < 3; ++k) {
            const double ox = t.x[k] / 256.0 - p.x0, oy = t.y[k] / 256.0 - p.y0;
            const double scale = std::max({double(d.invW[0]), double(d.invW[1]), double(d.invW[2])});
            CHECK(p.q(ox, oy) == Approx(d.invW[k]).margin(1e-9 * scale));
            CHECK(p.q1(ox, oy) == Approx(k == 1 ? d.invW[1] : 0.0).margin(1e-9 * scale));
            CHECK(p.q2(ox, oy) == Approx(k == 2 ? d.invW[2] : 0.0).margin(1e-9 * scale));
            CHECK(p.depth(ox, oy) == Approx(d.depth[k]).margin(1e-9));
            // Float: within a few roundings of the magnitudes that enter the sums, with the
            // screen barycentric planes s_k = E_k / (2 area) written out again here.
            double boundQ = 0, boundDepth = 0;
            const double inverseArea = 65536.0 / double(area2(t));
            for (int m = 0; m < 3; ++m) {
                const int m1 = (m + 1) % 3, m2 = (m + 2) % 3;
                const double sdx = (t.y[m1] - t.y[m2]) / 256.0 * inverseArea,
                             sdy = (t.x[m2] - t.x[m1]) / 256.0 * inverseArea;
                const double mag = (m == 0 ? 1.0 : 0.0) + std::abs(sdx * ox) + std::abs(sdy * oy);
                boundQ += std::abs(d.invW[m]) * mag;
                boundDepth += std::abs(d.depth[m]) * mag;
            }
            CHECK(pf.q(float(ox), float(oy)) == Approx(d.invW[k]).margin(8 * 0x1p-24 * boundQ));
            CHECK(pf.depth(float(ox), float(oy)) == Approx(d.depth[k]).margin(8 * 0x1p-24 * boundDepth));
        }
        // Affine: the value at the centroid is the mean.
        const double cx = (t.x[0] + t.x[1] + t.x[2]) / 768.0 - p.x0, cy = (t.y[0] + t.y[1] + t.y[2]) / 768.0 - p.y0;
        CHECK(p.q(cx, cy) == Approx((double(d.invW[0]) + d.invW[1] + d.invW[2]) / 3));
        ++tested;
    }
    CHECK(tested > 100);
}

TEST_CASE("makeSetupParams derives the guard band from the target size", "[setup][clip]") {
    const SetupParams p = makeSetupParams(800, 600, true);
    CHECK(p.width == 800);
    CHECK(p.height == 600);
    CHECK(p.volume.farPlane);
    // x/w = guardX maps to pixel width + kGuardBand.
    CHECK((p.volume.guardX * 0.5 + 0.5) * 800 == Approx(800 + kGuardBand));
    CHECK((0.5 + p.volume.guardY * 0.5) * 600 == Approx(600 + kGuardBand));
    CHECK_FALSE(makeSetupParams(8, 8, false).volume.farPlane);
}
