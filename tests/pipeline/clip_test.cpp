// Clip stage: homogeneous clipping against near, far and guard band planes, and the coverage of
// clipped triangles compared with a double-precision reference rasterizer.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <tuple>
#include <limits>
#include <random>

#include "support/reference_raster.h"
#include "support/test_scene.h"
#include "tessera/detail/clip.h"

using namespace tessera;
using namespace tessera::test;

namespace {

double planeValue(const glm::dvec4& p, int plane, const ClipVolume& v) {
    switch (plane) {
        case 0:
            return p.w - p.z;
        case 1:
            return p.z;
        case 2:
            return p.x + v.guardX * p.w;
        case 3:
            return v.guardX * p.w - p.x;
        case 4:
            return p.y + v.guardY * p.w;
        default:
            return v.guardY * p.w - p.y;
    }
}

glm::dvec4 randomClip(std::mt19937& rng) {
    std::uniform_real_distribution<double> u(-1, 1), e(-2, 2);
    const double w = std::pow(10.0, e(rng)) * (u(rng) < -0.7 ? -1 : 1);
    return {u(rng) * 3 * std::abs(w), u(rng) * 3 * std::abs(w), (u(rng) * 0.8 + 0.5) * w, w};
}

// Coverage of one world-space triangle through the pipeline (CullMode::None).
std::vector<bool> pipelineCoverage(Renderer& renderer, const Camera& camera, const glm::vec3 (&p)[3], Framebuffer& fb) {
    Draw draw;
    draw.mesh.positions = p;
    draw.cull = CullMode::None;
    renderOne(renderer, camera, draw, IdShader{}, fb);
    std::vector<bool> c(size_t(fb.width) * size_t(fb.height));
    for (int y = 0; y < fb.height; ++y)
        for (int x = 0; x < fb.width; ++x) c[size_t(y) * fb.width + x] = covered(fb, x, y);
    return c;
}

struct Mismatches {
    int count = 0, inside = 0, ambiguous = 0;
};

Mismatches compareWithReference(Renderer& renderer, const Camera& camera, const glm::vec3 (&p)[3], Framebuffer& fb) {
    ReferenceRasterizer ref;
    ref.width = fb.width;
    ref.height = fb.height;
    ref.farPlane = !std::isinf(camera.zfar);
    const glm::dmat4 m = refClipFromWorld(camera, double(fb.width) / fb.height);
    glm::dvec4 clip[3];
    for (int k = 0; k < 3; ++k) clip[k] = m * glm::dvec4(glm::dvec3(p[k]), 1.0);
    const std::vector<RefCoverage> expected = ref.classify(clip);
    const std::vector<bool> got = pipelineCoverage(renderer, camera, p, fb);
    Mismatches r;
    for (size_t i = 0; i < got.size(); ++i) {
        if (expected[i] == RefCoverage::Ambiguous) {
            ++r.ambiguous;
            continue;
        }
        const bool in = expected[i] == RefCoverage::Inside;
        r.inside += in;
        if (in != got[i]) ++r.count;
    }
    return r;
}

}  // namespace

TEST_CASE("outcode flags each plane a vertex is outside of; NaN is outside everything", "[clip]") {
    ClipVolume v;
    v.guardX = 2;
    v.guardY = 3;
    v.farPlane = true;
    CHECK(outcode({0, 0, 0.5, 1}, v) == 0);
    CHECK(outcode({2, 3, 1, 1}, v) == 0);  // on the planes counts as inside
    CHECK(outcode({0, 0, 0, 1}, v) == 0);
    CHECK(outcode({0, 0, 1.5, 1}, v) == 1u);   // in front of the near plane
    CHECK(outcode({0, 0, -0.5, 1}, v) == 2u);  // beyond the far plane
    CHECK(outcode({-2.5, 0, 0.5, 1}, v) == 4u);
    CHECK(outcode({2.5, 0, 0.5, 1}, v) == 8u);
    CHECK(outcode({0, -3.5, 0.5, 1}, v) == 16u);
    CHECK(outcode({0, 3.5, 0.5, 1}, v) == 32u);
    CHECK(outcode({0, 0, 0.5, -1}, v) == (1u | 4u | 8u | 16u | 32u));  // behind the eye (z >= 0 keeps the far plane)
    CHECK(outcode({0, 0, -0.5, -1}, v) == 63u);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    CHECK(outcode({nan, 0, 0.5, 1}, v) == (4u | 8u));
    CHECK(outcode({0, 0, 0.5, nan}, v) == 61u);
    CHECK(outcode({nan, nan, nan, nan}, v) == 63u);
    v.farPlane = false;
    CHECK(outcode({0, 0, -0.5, 1}, v) == 0);
    CHECK(outcode({0, 0, 0.5, nan}, v) == 61u);
}

TEST_CASE("clipTriangle keeps the polygon inside the volume and its barycentrics consistent", "[clip]") {
    std::mt19937 rng(71);
    ClipVolume v;
    v.guardX = 1.5;
    v.guardY = 2.5;
    int clipped = 0, inside = 0, gone = 0;
    for (int i = 0; i < 20000; ++i) {
        v.farPlane = i % 2 == 0;
        ClipVertex in[3];
        for (int k = 0; k < 3; ++k) {
            in[k].position = randomClip(rng);
            in[k].b1 = k == 1;
            in[k].b2 = k == 2;
        }
        ClipVertex out[kMaxClipVertices];
        const int n = clipTriangle(in, v, out);
        REQUIRE((n == 0 || (n >= 3 && n <= kMaxClipVertices)));
        const uint32_t all = outcode(in[0].position, v) | outcode(in[1].position, v) | outcode(in[2].position, v);
        const uint32_t common = outcode(in[0].position, v) & outcode(in[1].position, v) & outcode(in[2].position, v);
        if (common) REQUIRE(n == 0);
        if (all == 0) {
            // Untouched.
            REQUIRE(n == 3);
            for (int k = 0; k < 3; ++k) {
                REQUIRE(out[k].position == in[k].position);
                REQUIRE(out[k].b1 == in[k].b1);
                REQUIRE(out[k].b2 == in[k].b2);
            }
            ++inside;
            continue;
        }
        gone += n == 0;
        clipped += n > 0;
        for (int k = 0; k < n; ++k) {
            const ClipVertex& c = out[k];
            const double scale =
                std::max({std::abs(in[0].position.w), std::abs(in[1].position.w), std::abs(in[2].position.w)}) * 4;
            for (int plane = 0; plane < 6; ++plane) {
                if (plane == 1 && !v.farPlane) continue;
                REQUIRE(planeValue(c.position, plane, v) >= -1e-12 * scale);
            }
            // The position is the source triangle at the vertex's barycentrics.
            REQUIRE(c.b1 >= -1e-12);
            REQUIRE(c.b2 >= -1e-12);
            REQUIRE(c.b1 + c.b2 <= 1 + 1e-12);
            const glm::dvec4 p = (1 - c.b1 - c.b2) * in[0].position + c.b1 * in[1].position + c.b2 * in[2].position;
            for (int a = 0; a < 4; ++a) REQUIRE(c.position[a] == Approx(p[a]).margin(1e-10 * scale));
        }
    }
    CHECK(clipped > 1000);
    CHECK(inside > 100);
    CHECK(gone > 100);
}

TEST_CASE("an edge shared by two triangles is clipped to bit-identical vertices", "[clip][watertight]") {
    std::mt19937 rng(73);
    ClipVolume v;
    v.guardX = 1.2;
    v.guardY = 1.7;
    v.farPlane = true;
    int shared = 0;
    for (int i = 0; i < 20000; ++i) {
        const glm::dvec4 a = randomClip(rng), b = randomClip(rng), c = randomClip(rng), d = randomClip(rng);
        // Triangles (a, b, c) and (b, a, d): the edge a-b in opposite directions.
        const ClipVertex t1[3] = {{a, 0, 0}, {b, 1, 0}, {c, 0, 1}};
        const ClipVertex t2[3] = {{b, 0, 0}, {a, 1, 0}, {d, 0, 1}};
        ClipVertex o1[kMaxClipVertices], o2[kMaxClipVertices];
        const int n1 = clipTriangle(t1, v, o1), n2 = clipTriangle(t2, v, o2);
        // Vertices of each output lying on the segment a-b (b2 == 0 for t1, b2 == 0 for t2).
        std::vector<glm::dvec4> e1, e2;
        for (int k = 0; k < n1; ++k)
            if (o1[k].b2 == 0) e1.push_back(o1[k].position);
        for (int k = 0; k < n2; ++k)
            if (o2[k].b2 == 0) e2.push_back(o2[k].position);
        if (e1.size() < 2 || e2.size() < 2) continue;  // the edge is not part of both polygons
        ++shared;
        std::sort(e1.begin(), e1.end(),
                  [](auto& p, auto& q) { return std::tie(p.x, p.y, p.z, p.w) < std::tie(q.x, q.y, q.z, q.w); });
        std::sort(e2.begin(), e2.end(),
                  [](auto& p, auto& q) { return std::tie(p.x, p.y, p.z, p.w) < std::tie(q.x, q.y, q.z, q.w); });
        REQUIRE(e1.size() == e2.size());
        for (size_t k = 0; k < e1.size(); ++k) REQUIRE(e1[k] == e2[k]);
    }
    CHECK(shared > 1000);
}

TEST_CASE("triangles crossing the near plane or behind the camera match the reference coverage", "[clip][reference]") {
    const int width = 96, height = 72;
    Renderer renderer(1);
    Framebuffer fb = makeTarget(width, height);
    std::mt19937 rng(81);
    std::uniform_real_distribution<double> u(-1, 1);
    for (double zfar : {double(kInfinity), 30.0}) {
        const Camera camera = lookAt({0.5, 1, 2}, {0, 0, -5}, {0, 1, 0}, 1.0, 0.1, zfar);
        const glm::dmat4 worldFromView = camera.worldFromView;
        int mismatches = 0, inside = 0, ambiguous = 0;
        for (int i = 0; i < 300; ++i) {
            glm::vec3 p[3];
            for (int k = 0; k < 3; ++k) {
                // View-space points from 2 units behind to 40 in front, at most ~2x the view width aside.
                const double z = -40 * (u(rng) * 0.5 + 0.5) + 2 * (i % 3 == 0 ? 1 : 0) * std::abs(u(rng)) + 1.5;
                const glm::dvec3 view(u(rng) * (std::abs(z) + 1), u(rng) * (std::abs(z) + 1),
                                      k == 0 ? std::abs(z) * 0.2 : z);
                p[k] = glm::vec3(worldFromView * glm::dvec4(view, 1.0));
            }
            const Mismatches r = compareWithReference(renderer, camera, p, fb);
            mismatches += r.count;
            inside += r.inside;
            ambiguous += r.ambiguous;
        }
        INFO("zfar " << zfar << ": " << inside << " inside pixels, " << ambiguous << " ambiguous");
        CHECK(mismatches == 0);
        CHECK(inside > 50000);
    }
}

TEST_CASE("triangles with vertices at 1e5 to 1e7 and tiny w match the reference coverage",
          "[clip][reference][robust]") {
    const int width = 80, height = 64;
    Renderer renderer(1);
    Framebuffer fb = makeTarget(width, height);
    std::mt19937 rng(83);
    std::uniform_real_distribution<double> u(-1, 1), e(5, 7);
    Camera camera = lookAt({0, 0, 0}, {0.1, -0.2, -1}, {0, 1, 0}, 1.2, 1e-3, kInfinity);
    int mismatches = 0, inside = 0;
    for (int i = 0; i < 400; ++i) {
        glm::vec3 p[3];
        for (int k = 0; k < 3; ++k) {
            const double r = std::pow(10.0, e(rng));
            glm::dvec3 d(u(rng), u(rng), u(rng));
            if (k == 0) d.z = -std::abs(d.z) - 0.3;  // one vertex roughly in front
            if (i % 4 == 1 && k == 1) {
                // w ~ 1e-7 or below: in the camera plane, far to the side.
                p[k] = glm::vec3(
                    glm::dvec3(camera.worldFromView * glm::dvec4(u(rng) * r, u(rng) * r, -1e-7 * std::abs(u(rng)), 1)));
                continue;
            }
            p[k] = glm::vec3(glm::normalize(d) * r);
        }
        const Mismatches m = compareWithReference(renderer, camera, p, fb);
        if (m.count)
            WARN("triangle " << i << ": " << m.count << " mismatches; (" << p[0].x << "," << p[0].y << "," << p[0].z
                             << ") (" << p[1].x << "," << p[1].y << "," << p[1].z << ") (" << p[2].x << "," << p[2].y
                             << "," << p[2].z << ")");
        mismatches += m.count;
        inside += m.inside;
    }
    CHECK(mismatches == 0);
    CHECK(inside > 20000);
}

TEST_CASE("a mesh clipped by the near plane stays watertight", "[clip][watertight]") {
    const int width = 90, height = 70;
    Renderer renderer(2);
    std::mt19937 rng(91);
    std::uniform_real_distribution<double> j(-0.35, 0.35);
    // A jittered grid on a slanted plane passing through the camera's near plane: many triangles have
    // one or two vertices behind the camera, and the near plane cuts through their shared edges.
    for (int variant = 0; variant < 2; ++variant) {
        const Camera camera = variant == 0 ? lookAt({0, 1, 0}, {0, 0.2, -4}, {0, 1, 0}, 1.2, 0.25, kInfinity)
                                           : lookAt({0.3, 0.2, 0.1}, {-1, -0.3, -3}, {0.2, 1, 0}, 1.4, 0.5, 40.0);
        const int n = 12;
        TriangleSoup soup;
        auto plane = [&](double a, double b) {
            // The plane y = 0.3 z + 0.2 x - 0.2 over a in [-8, 8], b (z) in [-14, 6].
            const double x = a, z = b;
            return glm::vec3(float(x), float(0.3 * z + 0.2 * x - 0.2), float(z));
        };
        for (int r = 0; r <= n; ++r)
            for (int c = 0; c <= n; ++c) {
                const double a = -8 + 16.0 * c / n + (c > 0 && c < n ? j(rng) : 0);
                const double b = -14 + 20.0 * r / n + (r > 0 && r < n ? j(rng) : 0);
                soup.positions.push_back(plane(a, b));
            }
        for (int r = 0; r < n; ++r)
            for (int c = 0; c < n; ++c) {
                const uint32_t i00 = uint32_t(r * (n + 1) + c), i01 = i00 + 1, i10 = i00 + uint32_t(n + 1),
                               i11 = i10 + 1;
                soup.indices.insert(soup.indices.end(), {i00, i01, i11, i00, i11, i10});
            }
        const std::vector<int> counts = coverageCounts(renderer, camera, soup, width, height);
        // The union is the quad over the plane's corners: two triangles in the reference.
        ReferenceRasterizer ref;
        ref.width = width;
        ref.height = height;
        ref.farPlane = !std::isinf(camera.zfar);
        ref.margin = 2.0 / 256;  // the outline vertices are float-rounded world points
        const glm::dmat4 m = refClipFromWorld(camera, double(width) / height);
        const glm::vec3 corner[4] = {plane(-8, -14), plane(8, -14), plane(8, 6), plane(-8, 6)};
        glm::dvec4 cc[4];
        for (int k = 0; k < 4; ++k) cc[k] = m * glm::dvec4(glm::dvec3(corner[k]), 1.0);
        const glm::dvec4 t1[3] = {cc[0], cc[1], cc[2]}, t2[3] = {cc[0], cc[2], cc[3]};
        const std::vector<RefCoverage> r1 = ref.classify(t1), r2 = ref.classify(t2);
        int wrong = 0, inside = 0;
        for (int y = 0; y < height; ++y) {
            for (int x = 0; x < width; ++x) {
                const size_t i = size_t(y) * width + x;
                const int got = counts[i];
                REQUIRE(got <= 1);  // never twice
                // Inside the union (either half, away from the outline): exactly once.
                const bool outline = (r1[i] == RefCoverage::Ambiguous && r2[i] != RefCoverage::Inside) ||
                                     (r2[i] == RefCoverage::Ambiguous && r1[i] != RefCoverage::Inside);
                if (outline) continue;
                const int expected = (r1[i] != RefCoverage::Outside || r2[i] != RefCoverage::Outside) ? 1 : 0;
                inside += expected;
                if (got != expected && ++wrong < 10)
                    FAIL_CHECK("pixel " << x << "," << y << ": " << got << " vs " << expected);
            }
        }
        CHECK(wrong == 0);
        CHECK(inside > width * height / 4);
        // The near plane really cut the mesh.
        int crossing = 0;
        for (size_t t = 0; t < soup.triangleCount(); ++t) {
            int behind = 0;
            for (int k = 0; k < 3; ++k) {
                const glm::dvec4 c = m * glm::dvec4(glm::dvec3(soup.positions[soup.indices[3 * t + size_t(k)]]), 1.0);
                behind += c.w < camera.znear;
            }
            crossing += behind == 1 || behind == 2;
        }
        CHECK(crossing >= 10);
    }
}
