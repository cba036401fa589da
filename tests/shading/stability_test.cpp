// Numerical stability of the Phong shader (the contract's "Numerical rules that every path keeps"):
// degenerate normals, lights on the surface, extreme attenuation, range, shininess and cone
// parameters, far and near lights, many lights. Each case renders with the fast path and the
// reference path into RGBA32F and compares every pixel with the independent double-precision
// evaluation (support/phong_reference.h) at the ray-cast world point; every pixel must be finite.
// Then the shader itself (tessera::shadePhong) on exact lane inputs (the lane math of simd.h: simd_test.cpp).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <numbers>
#include <random>
#include <string>

#include "support/phong_reference.h"
#include "support/scenes.h"
#include "shading/phong_shader.h"
#include "tessera/detail/scheduler.h"
#include "tessera/detail/simd.h"

using namespace tessera;
using namespace tessera::test;

namespace {

// --- the per-pixel harness -------------------------------------------------------------------

// A pixel passes when its float value lies within [lo - tol, hi + tol], tol = abs + rel * max|lo|,|hi|,
// where [lo, hi] is the range of the double-precision evaluation over the ray-cast point and points
// moved by up to posEps within the surface and normals tilted by up to normalEps (what float
// interpolation of positions and normals can do: the bound then follows the conditioning of the
// equations at that pixel), and its 8-bit value within `unorm8` of the 8-bit values of [lo, hi].
struct Bound {
    double abs = 1e-6;
    double rel = 1e-5;
    int unorm8 = 1;
    double posEps = 1e-6;
    double normalEps = 1e-6;
};

constexpr int kSize = 64;
Camera flatCamera() { return lookAt({0, 0, 1}, {0, 0, 0}, {0, 1, 0}, std::numbers::pi / 2, 0.01, 10); }

// World point of pixel (x, y) of the flat camera on z = 0 (exact in float for a 64x64 image).
glm::vec3 flatPoint(int x, int y) {
    return glm::vec3(float((2.0 * x + 1) / kSize - 1), float(1 - (2.0 * y + 1) / kSize), 0.0f);
}

// The plane z = 0 covering the flat camera's image exactly, with optional per-corner normals
// (corners (-1,-1), (1,-1), (1,1), (-1,1); triangles (0,1,2), (0,2,3)).
Scene flatScene(const Material& m, std::vector<glm::vec3> normals = {}) {
    Scene s;
    Geometry g = planeGeometry({0, 0, 0}, {1, 0, 0}, {0, 1, 0});
    if (!normals.empty()) g.normals = std::move(normals);
    addGeometry(s, std::move(g), addMaterial(s, m));
    return s;
}

glm::dvec3 tangentOf(const glm::dvec3& n) {
    const glm::dvec3 a = std::abs(n.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
    return glm::normalize(glm::cross(n, a));
}

struct Interval {
    glm::dvec3 lo{std::numeric_limits<double>::infinity()}, hi{-std::numeric_limits<double>::infinity()};
    void add(const glm::dvec3& v) {
        lo = glm::min(lo, v);
        hi = glm::max(hi, v);
    }
};

Interval expectedInterval(const Scene& scene, const Camera& camera, const Hit& hit, const Bound& b) {
    const glm::dvec3 eye(camera.worldFromView[3]);
    const RefMaterial m = refMaterial(scene.materials[hit.material]);
    const glm::dvec3 N = refFragmentNormal(hit.normal, hit.face, hit.P, eye);
    Interval iv;
    iv.add(refShade(hit.P, N, eye, m, scene.lights));
    // The point rounded to float, as the fast path holds it (the equations are discontinuous at d = 0:
    // the ray-cast point can miss a light that the float point hits exactly).
    iv.add(refShade(glm::dvec3(glm::vec3(hit.P)), N, eye, m, scene.lights));
    const glm::dvec3 t1 = tangentOf(hit.face), t2 = glm::cross(hit.face, t1);
    if (b.posEps > 0)
        for (const glm::dvec3& t : {t1, -t1, t2, -t2}) iv.add(refShade(hit.P + b.posEps * t, N, eye, m, scene.lights));
    if (b.normalEps > 0) {
        const glm::dvec3 n1 = tangentOf(N), n2 = glm::cross(N, n1);
        for (const glm::dvec3& t : {n1, -n1, n2, -n2})
            iv.add(refShade(hit.P, glm::normalize(N + b.normalEps * t), eye, m, scene.lights));
    }
    return iv;
}

struct CaseStats {
    int checked = 0, failures = 0, nonFinite = 0;
    double maxValue = 0;
    std::string worst;
    double worstExcess = 0;
};

// Renders `scene` with `options` into RGBA32F and checks every pixel. skip(hit) leaves pixels out of
// the value comparison (never out of the finiteness check).
CaseStats runCase(const Scene& scene, const Camera& camera, const PhongOptions& options, const Bound& b,
                  const std::function<bool(const Hit&)>& skip = {}) {
    const Framebuffer fb = renderImage(scene, camera, kSize, kSize, options, ColorFormat::RGBA32F);
    CaseStats st;
    for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize; ++x) {
            const float* p = &fb.rgba32f[(size_t(y) * kSize + size_t(x)) * 4];
            for (int c = 0; c < 4; ++c) st.nonFinite += !std::isfinite(p[c]);
            if (!depthWritten(fb, x, y)) continue;
            const auto hit = pixelHit(scene, camera, kSize, kSize, x, y);
            if (!hit || (skip && skip(*hit))) continue;
            const Interval iv = expectedInterval(scene, camera, *hit, b);
            for (int c = 0; c < 3; ++c) {
                const double got = p[c], lo = iv.lo[c], hi = iv.hi[c];
                st.maxValue = std::max(st.maxValue, got);
                const double tol = b.abs + b.rel * std::max(std::abs(lo), std::abs(hi));
                const double outside = got < lo ? lo - got : got > hi ? got - hi : 0.0;
                const int g8 = refUnorm8(got);
                const bool bad8 = g8 < refUnorm8(lo) - b.unorm8 || g8 > refUnorm8(hi) + b.unorm8;
                const double excess = outside / tol;
                if (excess > 1 || bad8 || !std::isfinite(got)) ++st.failures;
                if (excess > st.worstExcess || ((bad8 || !std::isfinite(got)) && st.worstExcess < 1e300)) {
                    st.worstExcess = (bad8 || !std::isfinite(got)) ? 1e300 : excess;
                    char buf[300];
                    std::snprintf(buf, sizeof buf,
                                  "pixel (%d, %d) channel %d: got %.9g, expected [%.9g, %.9g] +- %.3g%s", x, y, c, got,
                                  lo, hi, tol, bad8 ? " (8-bit out of bound)" : "");
                    st.worst = buf;
                }
            }
            ++st.checked;
        }
    return st;
}

// Both paths, each with its bound. minChecked guards against a vacuous comparison.
void checkCase(const Scene& scene, const Bound& fast, const Bound& reference, int minChecked = kSize * kSize / 2,
               const std::function<bool(const Hit&)>& skip = {}) {
    const Camera camera = flatCamera();
    for (bool ref : {false, true}) {
        PhongOptions o;
        o.reference = ref;
        const CaseStats st = runCase(scene, camera, o, ref ? reference : fast, skip);
        INFO((ref ? "reference path" : "fast path")
             << ": " << st.checked << " pixels checked, " << st.failures << " failures, " << st.nonFinite
             << " non-finite; worst " << st.worst << "; max value " << st.maxValue);
        if (std::getenv("TESSERA_TEST_VERBOSE"))
            WARN((ref ? "reference" : "fast")
                 << ": " << st.checked << " checked, worst error / tolerance " << st.worstExcess << ": " << st.worst);
        CHECK(st.nonFinite == 0);
        CHECK(st.failures == 0);
        CHECK(st.checked >= minChecked);
    }
}

const Bound kFast{};                          // float shading
const Bound kRef{1e-7, 2e-6, 1, 2e-7, 2e-7};  // double shading of float data, float output

Material grey(float shininess = 8, glm::vec3 specular = glm::vec3(0.5f)) {
    return phongMaterial({0.5f, 0.5f, 0.5f}, {0.6f, 0.5f, 0.4f}, specular, shininess);
}

}  // namespace

// --- degenerate normals ------------------------------------------------------------------------

TEST_CASE("Stability: zero-length NORMAL entries take their triangle's face normal", "[stability]") {
    const glm::vec3 tiltA = glm::normalize(glm::vec3(0.4f, 0, 1)), tiltB = glm::normalize(glm::vec3(0, -0.5f, 1));
    Scene s = flatScene(grey(16), {glm::vec3(0), tiltA, glm::vec3(0), tiltB});
    s.lights.push_back(pointLight({0.2f, 0.3f, 0.8f}, {1, 1, 1}, {1, 1, 1}, {0.2f, 0.2f, 0.2f}, {1, 0, 0.5f}));
    checkCase(s, kFast, kRef);
}

TEST_CASE("Stability: denormal NORMAL entries keep their direction", "[stability]") {
    // Not zero-length: (1e-39, 0, 2e-39) is the direction (1, 0, 2) / sqrt(5). float cannot square
    // them (the squares underflow), the vertex stage must normalize them scale-invariantly.
    Scene s = flatScene(grey(16), {glm::vec3(1e-39f, 0, 2e-39f), glm::vec3(0, 0, 1e-45f),
                                   glm::vec3(-3e-40f, 3e-40f, 1e-39f), glm::vec3(0, 0, 1)});
    s.lights.push_back(pointLight({-0.2f, 0.3f, 0.8f}, {1, 1, 1}, {1, 1, 1}, {0.2f, 0.2f, 0.2f}, {1, 0, 0.5f}));
    checkCase(s, kFast, kRef);
}

TEST_CASE("Stability: normals that interpolate to zero across a triangle (opposite corner normals)", "[stability]") {
    // Corners 0 and 2 carry n, corners 1 and 3 carry -n: the interpolated normal is n (1 - 2 b1) in
    // triangle (0,1,2) and vanishes on the line x - y = 1, where 32 pixel centres of the 64x64 image lie
    // exactly (there: the geometric normal, turned toward the viewer). Pixels where the double
    // interpolated length is in (1e-9, 1e-4) are left out: float rounding alone decides their sign.
    const glm::vec3 n = glm::normalize(glm::vec3(0.6f, 0, 0.8f));
    Scene s = flatScene(grey(16), {n, -n, n, -n});
    s.lights.push_back(pointLight({0.3f, -0.4f, 0.7f}, {1, 1, 1}, {1, 1, 1}, {0.1f, 0.1f, 0.1f}, {1, 0, 0.5f}));
    s.lights.push_back(directionalLight({-0.3f, 0.2f, -1}, {0.5f, 0.5f, 0.5f}, {0.5f, 0.5f, 0.5f}));
    int onLine = 0;
    auto skip = [&](const Hit& h) {
        const double len = glm::length(h.normal);
        onLine += len <= 1e-9;
        return len > 1e-9 && len < 1e-4;
    };
    checkCase(s, kFast, kRef, kSize * kSize / 2, skip);
    CHECK(onLine >= 2 * 16);  // both paths, both triangles: the zero line was really exercised
}

// --- a light on the surface --------------------------------------------------------------------

TEST_CASE("Stability: a light exactly on a surface point, attenuation [0, 0, 1]", "[stability]") {
    // d = 0 at pixel (40, 27): att = 1 / max(0, 1e-30) = 1e30, L = N; elsewhere N.L = 0 exactly and
    // the ambient term 1/d^2 saturates near the light.
    Scene s = flatScene(grey(8));
    s.lights.push_back(pointLight(flatPoint(40, 27), {1, 1, 1}, {1, 1, 1}, {0.1f, 0.1f, 0.1f}, {0, 0, 1}));
    checkCase(s, kFast, kRef);
}

TEST_CASE("Stability: a light exactly on a surface point, attenuation [1, 0, 0]", "[stability]") {
    Scene s = flatScene(grey(8));
    s.lights.push_back(pointLight(flatPoint(40, 27), {1, 1, 1}, {1, 1, 1}, {0.1f, 0.1f, 0.1f}, {1, 0, 0}));
    checkCase(s, kFast, kRef);
}

TEST_CASE("Stability: N.L exactly 0 adds neither diffuse nor specular, even with shininess 0", "[stability]") {
    // A directional light and a point light both in the plane of the surface.
    Scene s = flatScene(grey(0, glm::vec3(1)));
    s.lights.push_back(directionalLight({1, 0, 0}, {1, 1, 1}, {1, 1, 1}, {0.1f, 0.1f, 0.1f}));
    s.lights.push_back(pointLight({3, 0.5f, 0}, {1, 1, 1}, {1, 1, 1}, {0.5f, 0.5f, 0.5f}, {1, 0, 0}));
    checkCase(s, Bound{1e-7, 1e-6, 1, 0, 0}, Bound{1e-7, 1e-6, 1, 0, 0});
    // The value is exactly the ambient sum: 0.5 * (0.1 + 0.5).
    const Framebuffer fb = renderImage(s, flatCamera(), kSize, kSize, PhongOptions{}, ColorFormat::RGBA32F);
    for (int i = 0; i < kSize * kSize; i += 97) CHECK(fb.rgba32f[size_t(i) * 4] == Approx(0.3).epsilon(1e-6));
}

// --- attenuation and range -------------------------------------------------------------------

TEST_CASE("Stability: attenuation coefficients 1e-12", "[stability]") {
    // att up to 1e12 / d: every pixel saturates; the float values stay finite and accurate.
    for (glm::vec3 att :
         {glm::vec3(1e-12f, 0, 0), glm::vec3(0, 1e-12f, 0), glm::vec3(0, 0, 1e-12f), glm::vec3(1e-12f)}) {
        Scene s = flatScene(grey(8));
        s.lights.push_back(pointLight({0.1f, 0.2f, 0.5f}, {1, 1, 1}, {1, 1, 1}, {0.1f, 0.1f, 0.1f}, att));
        INFO("attenuation " << att.x << " " << att.y << " " << att.z);
        checkCase(s, kFast, kRef);
    }
}

TEST_CASE("Stability: attenuation coefficients 1e12", "[stability]") {
    // att down to 1e-12 / d^2: every pixel is 0 in 8 bits, the float values keep their relative accuracy.
    for (glm::vec3 att : {glm::vec3(1e12f, 0, 0), glm::vec3(0, 1e12f, 0), glm::vec3(0, 0, 1e12f), glm::vec3(1e12f)}) {
        Scene s = flatScene(grey(8));
        s.lights.push_back(pointLight({0.1f, 0.2f, 0.5f}, {1, 1, 1}, {1, 1, 1}, {0.1f, 0.1f, 0.1f}, att));
        INFO("attenuation " << att.x << " " << att.y << " " << att.z);
        checkCase(s, Bound{1e-30, 2e-5, 1, 1e-6, 1e-6}, Bound{1e-30, 2e-6, 1, 2e-7, 2e-7});
    }
}

TEST_CASE("Stability: range 1e-6 (only the point right under the light is lit)", "[stability]") {
    Scene s = flatScene(grey(8));
    const glm::vec3 under = flatPoint(20, 30);
    s.lights.push_back(
        pointLight(under + glm::vec3(0, 0, 5e-7f), {1, 1, 1}, {1, 1, 1}, {0.3f, 0.3f, 0.3f}, {1, 0, 1}, 1e-6f));
    checkCase(s, Bound{1e-30, 2e-5, 1, 1e-6, 1e-6}, Bound{1e-30, 2e-6, 1, 2e-7, 2e-7});
    // Everything else is exactly 0.
    const Framebuffer fb = renderImage(s, flatCamera(), kSize, kSize, PhongOptions{}, ColorFormat::RGBA32F);
    int nonzero = 0;
    for (int i = 0; i < kSize * kSize; ++i) nonzero += fb.rgba32f[size_t(i) * 4] != 0.0f;
    CHECK(nonzero <= 1);
}

TEST_CASE("Stability: range 1e12 (the window is 1)", "[stability]") {
    Scene s = flatScene(grey(8));
    s.lights.push_back(pointLight({0.1f, 0.2f, 0.5f}, {1, 1, 1}, {1, 1, 1}, {0.1f, 0.1f, 0.1f}, {1, 0, 1}, 1e12f));
    s.lights.push_back(spotLight({-0.1f, 0.2f, 0.5f}, {0, 0, -1}, 0.2f, 0.5f, {1, 1, 1}, {1, 1, 1}, {0.1f, 0.1f, 0.1f},
                                 {1, 0, 1}, 1e12f));
    checkCase(s, kFast, kRef);
}

// --- shininess ---------------------------------------------------------------------------------

namespace {
// A grazing directional light: R.V < 0 over part of the image (there max(0, R.V) = 0 and 0^0 = 1),
// and a point light whose highlight is in view.
Scene shininessScene(float shininess) {
    Scene s = flatScene(phongMaterial({0.1f, 0.1f, 0.1f}, {0.2f, 0.2f, 0.2f}, {0.7f, 0.7f, 0.7f}, shininess));
    s.lights.push_back(directionalLight({1, 0, -0.2f}, {0.5f, 0.5f, 0.5f}, {0.5f, 0.5f, 0.5f}));
    s.lights.push_back(pointLight({0.05f, -0.1f, 1.0f}, {0.5f, 0.5f, 0.5f}, {1, 1, 1}, {0, 0, 0}, {1, 0, 0}));
    return s;
}
}  // namespace

TEST_CASE("Stability: shininess 0 (x^0 = 1, also for x = 0)", "[stability]") {
    checkCase(shininessScene(0), kFast, kRef);
    // Where R.V <= 0 the directional light's specular is still Ms * Ls = 0.35.
    const Framebuffer fb =
        renderImage(shininessScene(0), flatCamera(), kSize, kSize, PhongOptions{}, ColorFormat::RGBA32F);
    const Scene s = shininessScene(0);
    const auto hit = pixelHit(s, flatCamera(), kSize, kSize, kSize - 1, kSize / 2);
    REQUIRE(hit);
    const glm::dvec3 L = -glm::normalize(glm::dvec3(s.lights[0].direction)), N(0, 0, 1);
    REQUIRE(glm::dot(2 * glm::dot(N, L) * N - L, glm::normalize(glm::dvec3(0, 0, 1) - hit->P)) < 0);
    CHECK(pixelRGB32F(fb, kSize - 1, kSize / 2).x == Approx(expectedAt(s, flatCamera(), *hit).x).epsilon(1e-5));
}

TEST_CASE("Stability: shininess 1e-3", "[stability]") { checkCase(shininessScene(1e-3f), kFast, kRef); }

TEST_CASE("Stability: shininess 1", "[stability]") { checkCase(shininessScene(1), kFast, kRef); }

TEST_CASE("Stability: shininess 1e4", "[stability]") {
    // pow(x, 1e4) amplifies the float rounding of R.V (a few 1e-8 near the peak, where a normal tilt
    // changes R.V only to second order) 1e4 times: relative 1e4 * 2.5e-7 for the fast path. The 8-bit
    // result stays within one unit.
    checkCase(shininessScene(1e4f), Bound{1e-6, 1e4 * 2.5e-7, 1, 1e-6, 1e-6}, kRef);
}

// --- spot cones ----------------------------------------------------------------------------------

TEST_CASE("Stability: spot cone with inner = outer (scale 1/0.001)", "[stability]") {
    Scene s = flatScene(grey(8));
    s.lights.push_back(
        spotLight({0.1f, 0, 0.5f}, {0, 0, -1}, 0.6f, 0.6f, {1, 1, 1}, {1, 1, 1}, {0.1f, 0.1f, 0.1f}, {1, 0, 0}));
    // inner > outer: cos(inner) - cos(outer) < 0, the same 0.001 floor.
    s.lights.push_back(
        spotLight({-0.3f, 0.2f, 0.5f}, {0, 0.2f, -1}, 0.5f, 0.3f, {1, 1, 1}, {1, 1, 1}, {0, 0, 0}, {1, 0, 0}));
    checkCase(s, kFast, kRef);
}

TEST_CASE("Stability: spot cone with outer = 0 (only ambient)", "[stability]") {
    Scene s = flatScene(grey(8));
    s.lights.push_back(
        spotLight({0.1f, 0, 0.5f}, {0, 0, -1}, 0, 0, {1, 1, 1}, {1, 1, 1}, {0.1f, 0.1f, 0.1f}, {1, 0, 0}));
    checkCase(s, kFast, kRef);
}

TEST_CASE("Stability: spot cone with outer = pi/2 (a hemisphere)", "[stability]") {
    Scene s = flatScene(grey(8));
    s.lights.push_back(spotLight({0.1f, 0, 0.3f}, {1, 0, -0.3f}, 0, float(std::numbers::pi / 2), {1, 1, 1}, {1, 1, 1},
                                 {0.1f, 0.1f, 0.1f}, {1, 0, 0}));
    checkCase(s, kFast, kRef);
}

// --- far and near lights -------------------------------------------------------------------------

TEST_CASE("Stability: a light 1e6 away", "[stability]") {
    Scene s = flatScene(grey(8));
    // With quadratic 1e-12 the light is of order 1 at the surface; with the default [1, 0, 1] about 1e-12.
    s.lights.push_back(pointLight({6e5f, 0, 8e5f}, {1, 1, 1}, {1, 1, 1}, {0.1f, 0.1f, 0.1f}, {0, 0, 1e-12f}));
    checkCase(s, kFast, kRef);
    Scene dim = flatScene(grey(8));
    dim.lights.push_back(pointLight({0, 6e5f, 8e5f}, {1, 1, 1}, {1, 1, 1}, {0.1f, 0.1f, 0.1f}, {1, 0, 1}));
    checkCase(dim, Bound{1e-30, 2e-5, 1, 1e-6, 1e-6}, Bound{1e-30, 2e-6, 1, 2e-7, 2e-7});
}

TEST_CASE("Stability: a light 1e20 away, where d^2 overflows float", "[stability]") {
    // The contract's attenuation there is 1e-20 to 1e-40 (d = 1e20): next to nothing, whichever of l and q
    // is 0; the fast path once made it 1e30 where l or q was 0 (0 * inf = NaN, then max(NaN, 1e-30)).
    for (const glm::vec3 attenuation : {glm::vec3(1, 0, 1), glm::vec3(1, 1, 0), glm::vec3(0, 0, 1)}) {
        INFO("attenuation " << attenuation.x << ", " << attenuation.y << ", " << attenuation.z);
        Scene s = flatScene(grey(8));
        s.lights.push_back(pointLight({0, 6e19f, 8e19f}, {1, 1, 1}, {1, 1, 1}, {0.1f, 0.1f, 0.1f}, attenuation));
        // Float cannot hold d^2 there: the fast path drops the light (what it adds, at most ~1e-19, is lost).
        checkCase(s, Bound{1e-19, 2e-5, 1, 1e-6, 1e-6}, Bound{1e-30, 2e-6, 1, 2e-7, 2e-7});
    }
}

TEST_CASE("Stability: a light 1e-6 from the surface", "[stability]") {
    Scene s = flatScene(grey(8));
    s.lights.push_back(
        pointLight(flatPoint(33, 20) + glm::vec3(0, 0, 1e-6f), {1, 1, 1}, {1, 1, 1}, {0.1f, 0.1f, 0.1f}, {1, 0, 1}));
    checkCase(s, kFast, kRef);
}

// --- many lights ---------------------------------------------------------------------------------

TEST_CASE("Stability: 1024 lights summing far beyond 1 saturate, never NaN", "[stability][slow]") {
    Scene s = flatScene(grey(8));
    std::mt19937 rng(9);
    std::uniform_real_distribution<float> u(-1, 1);
    for (int i = 0; i < 1024; ++i) {
        const glm::vec3 pos(u(rng), u(rng), 0.2f + 0.5f * (u(rng) + 1));
        if (i % 4 == 0)
            s.lights.push_back(directionalLight({u(rng), u(rng), -1}, {2, 2, 2}, {2, 2, 2}, {0.5f, 0.5f, 0.5f}));
        else if (i % 4 == 1)
            s.lights.push_back(
                spotLight(pos, {0, 0, -1}, 0.3f, 0.8f, {50, 50, 50}, {50, 50, 50}, {1, 1, 1}, {1, 0, 1}));
        else
            s.lights.push_back(pointLight(pos, {1e6f, 1e6f, 1e6f}, {1e6f, 1e6f, 1e6f}, {1e3f, 1e3f, 1e3f}, {1, 0, 1}));
    }
    checkCase(s, Bound{1e-6, 1e-4, 1, 0, 0}, Bound{1e-6, 2e-6, 1, 0, 0});
    const Framebuffer fb = renderImage(s, flatCamera(), kSize, kSize, PhongOptions{}, ColorFormat::RGBA8);
    for (size_t i = 0; i < fb.rgba8.size(); ++i) REQUIRE(fb.rgba8[i] == 255);
}

TEST_CASE("Stability: 1024 lights summing far below 1/255 stay accurate", "[stability][slow]") {
    Scene s = flatScene(grey(8));
    std::mt19937 rng(10);
    std::uniform_real_distribution<float> u(-1, 1), c(0.5f, 1.5f);
    for (int i = 0; i < 1024; ++i) {
        const glm::vec3 pos(u(rng), u(rng), 0.2f + 0.5f * (u(rng) + 1));
        const glm::vec3 k = 1e-6f * glm::vec3(c(rng), c(rng), c(rng));
        if (i % 4 == 0)
            s.lights.push_back(directionalLight({u(rng), u(rng), -1}, k, k, 0.1f * k));
        else if (i % 4 == 1)
            s.lights.push_back(spotLight(pos, {u(rng), u(rng), -1}, 0.3f, 0.8f, k, k, 0.1f * k, {1, 0, 1}));
        else
            s.lights.push_back(pointLight(pos, k, k, 0.1f * k, {1, 0.5f, 1}));
    }
    // Float accumulation of 1024 terms: relative 1e-4 at most.
    checkCase(s, Bound{1e-30, 1e-4, 0, 0, 0}, Bound{1e-30, 2e-6, 0, 0, 0});
}

TEST_CASE("Stability: light colours beyond float range saturate instead of turning into NaN", "[stability]") {
    // Ld = 1e38 with att = 1e12: the diffuse sum overflows float; with Md = 0 the contract's value is
    // the (saturated) ambient term, so 0 * inf must not reach the pixel as NaN (or as black).
    Scene s = flatScene(phongMaterial({1, 1, 1}, {0, 0, 0}, {0, 0, 0}, 8));
    s.lights.push_back(
        pointLight({0.1f, 0.2f, 0.5f}, {1e38f, 1e38f, 1e38f}, {0, 0, 0}, {0.5f, 0.5f, 0.5f}, {1e-12f, 0, 0}));
    for (bool ref : {false, true}) {
        PhongOptions o;
        o.reference = ref;
        const Framebuffer f32 = renderImage(s, flatCamera(), kSize, kSize, o, ColorFormat::RGBA32F);
        const Framebuffer f8 = renderImage(s, flatCamera(), kSize, kSize, o, ColorFormat::RGBA8);
        int bad = 0, nonFinite = 0;
        for (int i = 0; i < kSize * kSize; ++i) {
            for (int c = 0; c < 4; ++c) nonFinite += !std::isfinite(f32.rgba32f[size_t(i) * 4 + size_t(c)]);
            for (int c = 0; c < 3; ++c) bad += f8.rgba8[size_t(i) * 4 + size_t(c)] != 255;
        }
        INFO((ref ? "reference" : "fast") << " path; first pixel " << f32.rgba32f[0]);
        CHECK(nonFinite == 0);
        CHECK(bad == 0);
        // The float value is the ambient term 0.5e12 (the diffuse term is multiplied by Md = 0).
        CHECK(f32.rgba32f[0] == Approx(0.5e12).epsilon(1e-5));
    }
    // Beyond float range for real (Ma = 1, La = 1e38, att = 1e12): the pixel saturates, and the float
    // framebuffer holds the largest finite value rather than inf.
    Scene t = flatScene(phongMaterial({1, 1, 1}, {1, 1, 1}, {1, 1, 1}, 8));
    t.lights.push_back(pointLight({0.1f, 0.2f, 0.5f}, {1e38f, 1e38f, 1e38f}, {1e38f, 1e38f, 1e38f},
                                  {1e38f, 1e38f, 1e38f}, {1e-12f, 0, 0}));
    for (bool ref : {false, true}) {
        PhongOptions o;
        o.reference = ref;
        const Framebuffer f32 = renderImage(t, flatCamera(), kSize, kSize, o, ColorFormat::RGBA32F);
        const Framebuffer f8 = renderImage(t, flatCamera(), kSize, kSize, o, ColorFormat::RGBA8);
        int bad = 0, nonFinite = 0;
        for (int i = 0; i < kSize * kSize; ++i) {
            for (int c = 0; c < 4; ++c) nonFinite += !std::isfinite(f32.rgba32f[size_t(i) * 4 + size_t(c)]);
            for (int c = 0; c < 3; ++c) bad += f8.rgba8[size_t(i) * 4 + size_t(c)] != 255;
        }
        INFO((ref ? "reference" : "fast") << " path");
        CHECK(nonFinite == 0);
        CHECK(bad == 0);
    }
}

// --- the shader on exact lane inputs -------------------------------------------------------------

namespace {

struct Lane {
    glm::dvec3 P, N, face;
};

// tessera::shadePhong on up to 16 lanes, with the fast path's types and default math (VFloat, Poly6,
// Newton reciprocals) and with the reference's (double, libm pow), under FTZ/DAZ like the render threads.
struct LaneResult {
    std::vector<glm::dvec3> fast, reference;
};
LaneResult shadeLanes(const Scene& scene, const std::vector<Lane>& lanes, const Camera& camera = flatCamera()) {
    REQUIRE(lanes.size() <= size_t(kBatchLanes));
    PhongFrame frame;
    preparePhongFrame(scene, scene.lights, camera, kSize, kSize, 0.0f, frame);
    PhongTileLights tile;
    TileInfo info{};
    info.x1 = kSize;
    info.y1 = kSize;
    info.nearDepth = 1.0f;
    cullLightsForTile(frame, info, TileCulling::Off, tile);
    const Material& m = scene.materials[0];
    DenormalsAreZero ftz;
    const Vec3<VFloat> one{splat(1.0f), splat(1.0f), splat(1.0f)};
    std::vector<glm::dvec3> fast(static_cast<size_t>(kBatchLanes));
    for (size_t base = 0; base < size_t(kBatchLanes); base += size_t(kSimdLanes)) {  // native-width steps
        Vec3<VFloat> p{}, n{}, f{};
        for (size_t k = 0; k < size_t(kSimdLanes); ++k) {
            const Lane& l = lanes[std::min(base + k, lanes.size() - 1)];
            p.x[k] = float(l.P.x), p.y[k] = float(l.P.y), p.z[k] = float(l.P.z);
            n.x[k] = float(l.N.x), n.y[k] = float(l.N.y), n.z[k] = float(l.N.z);
            f.x[k] = float(l.face.x), f.y[k] = float(l.face.y), f.z[k] = float(l.face.z);
        }
        const Vec3<VFloat> c = shadePhong<true, kDefaultPow, kDefaultRsqrt>(
            frame, m, tile, p, n, [&] { return f; }, VInt{}, one);
        for (size_t k = 0; k < size_t(kSimdLanes); ++k) fast[base + k] = {c.x[k], c.y[k], c.z[k]};
    }
    LaneResult r;
    for (size_t i = 0; i < lanes.size(); ++i) {
        r.fast.push_back(fast[i]);
        const Lane& l = lanes[i];
        const Vec3<double> d = shadePhong<true, PowMode::Libm, RsqrtMode::Exact>(
            frame, m, tile, Vec3<double>{l.P.x, l.P.y, l.P.z}, Vec3<double>{l.N.x, l.N.y, l.N.z},
            [&] {
                return Vec3<double>{l.face.x, l.face.y, l.face.z};
            },
            false, Vec3<double>{1, 1, 1});
        r.reference.push_back({d.x, d.y, d.z});
    }
    return r;
}

void checkLanes(const LaneResult& r, const std::vector<glm::dvec3>& want, double rel) {
    for (size_t i = 0; i < want.size(); ++i)
        for (int c = 0; c < 3; ++c) {
            INFO("lane " << i << " channel " << c << ": fast " << r.fast[i][c] << ", reference " << r.reference[i][c]
                         << ", expected " << want[i][c]);
            CHECK(std::isfinite(r.fast[i][c]));
            CHECK(std::isfinite(r.reference[i][c]));
            CHECK(std::abs(r.fast[i][c] - want[i][c]) <= rel * std::abs(want[i][c]) + 1e-30);
            // The reference path evaluates in double from PhongLight's float constants (cos outer,
            // 1/(cos inner - cos outer), the normalized axis, 1/range) and floors c + l d + q d^2 at the
            // float 1e-30f: about 1e-6 relative inside a cone, 3.2e-9 where the floor applies.
            CHECK(std::abs(r.reference[i][c] - want[i][c]) <= 2e-6 * std::abs(want[i][c]) + 1e-30);
        }
}

}  // namespace

TEST_CASE("Stability (lanes): a light exactly at P: L = N, att = 1/max(c, 1e-30)", "[stability]") {
    const glm::vec3 at(0.25f, -0.125f, 0.0f);
    for (glm::vec3 att : {glm::vec3(0, 0, 1), glm::vec3(1, 0, 0), glm::vec3(0, 0, 0), glm::vec3(0, 1e12f, 1e12f)}) {
        Scene s = flatScene(grey(8));
        s.lights.push_back(pointLight(at, {1, 1, 1}, {1, 1, 1}, {0.1f, 0.1f, 0.1f}, att));
        s.lights.push_back(spotLight(at, {0, 0, -1}, 0.1f, 0.5f, {1, 1, 1}, {1, 1, 1}, {0.1f, 0.1f, 0.1f}, att));
        const Camera camera = flatCamera();
        const glm::dvec3 eye(camera.worldFromView[3]), P(at);
        const std::vector<Lane> lanes{{P, {0, 0, 1}, {0, 0, 1}},
                                      {P, glm::normalize(glm::dvec3(0.3, 0.1, 1)), {0, 0, 1}}};
        std::vector<glm::dvec3> want;
        for (const Lane& l : lanes) want.push_back(refShade(l.P, l.N, eye, refMaterial(s.materials[0]), s.lights));
        INFO("attenuation " << att.x << " " << att.y << " " << att.z << ", expected " << want[0].x);
        checkLanes(shadeLanes(s, lanes), want, 1e-5);
    }
}

TEST_CASE("Stability (lanes): a light 1e-6 above P and one 1e6 away", "[stability]") {
    const glm::vec3 at(0.25f, -0.125f, 0.0f);
    Scene s = flatScene(grey(8));
    s.lights.push_back(pointLight(at + glm::vec3(0, 0, 1e-6f), {1, 1, 1}, {1, 1, 1}, {0.1f, 0.1f, 0.1f}, {1, 0, 1}));
    s.lights.push_back(pointLight({6e5f, 0, 8e5f}, {1, 1, 1}, {1, 1, 1}, {0.1f, 0.1f, 0.1f}, {0, 0, 1e-12f}));
    const glm::dvec3 eye(flatCamera().worldFromView[3]), P(at);
    // Under the near light, and 1e-6 beside it (N.L = cos 45 degrees), and 2e-6 beside it.
    const std::vector<Lane> lanes{{P, {0, 0, 1}, {0, 0, 1}},
                                  {glm::dvec3(glm::vec3(at + glm::vec3(1e-6f, 0, 0))), {0, 0, 1}, {0, 0, 1}},
                                  {glm::dvec3(glm::vec3(at + glm::vec3(0, 2e-6f, 0))), {0, 0, 1}, {0, 0, 1}}};
    std::vector<glm::dvec3> want;
    for (const Lane& l : lanes) want.push_back(refShade(l.P, l.N, eye, refMaterial(s.materials[0]), s.lights));
    checkLanes(shadeLanes(s, lanes), want, 1e-5);
}

TEST_CASE("Stability (lanes): zero and denormal interpolated normals take the face normal, turned to the viewer",
          "[stability]") {
    Scene s = flatScene(grey(8));
    s.lights.push_back(pointLight({0.2f, 0.1f, 0.6f}, {1, 1, 1}, {1, 1, 1}, {0.1f, 0.1f, 0.1f}, {1, 0, 1}));
    const Camera camera = flatCamera();
    const glm::dvec3 eye(camera.worldFromView[3]), P(0.1, -0.2, 0);
    const std::vector<Lane> lanes{
        {P, {0, 0, 0}, {0, 0, 1}},          // zero
        {P, {1e-40, 0, 1e-40}, {0, 0, 1}},  // denormal: (near) zero
        {P, {0, 0, 0}, {0, 0, -1}},         // the face normal points away from the eye: flipped
        {P, {3e-7, 0, 0}, {0, 0, 1}},       // below 1e-6: near zero
        {P, {0, 0, 2e-6}, {0, 0, 1}},       // above: its own direction
        {P, {2e-6, 0, 0}, {0, 0, 1}},
    };
    std::vector<glm::dvec3> want;
    for (const Lane& l : lanes)
        want.push_back(
            refShade(l.P, refFragmentNormal(l.N, l.face, l.P, eye), eye, refMaterial(s.materials[0]), s.lights));
    checkLanes(shadeLanes(s, lanes), want, 2e-5);
}

TEST_CASE("Stability (lanes): N.L exactly 0 and shininess 0 add no specular", "[stability]") {
    Scene s = flatScene(grey(0, glm::vec3(1)));
    s.lights.push_back(directionalLight({1, 0, 0}, {1, 1, 1}, {1, 1, 1}, {0.25f, 0.25f, 0.25f}));
    const std::vector<Lane> lanes{{{0, 0, 0}, {0, 0, 1}, {0, 0, 1}}, {{0.5, 0.5, 0}, {0, 0, 1}, {0, 0, 1}}};
    checkLanes(shadeLanes(s, lanes), {glm::dvec3(0.125), glm::dvec3(0.125)}, 1e-6);
}
