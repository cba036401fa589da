// Texture sampling (tessera::sampleTexture) against an independent evaluation of the OpenGL rules
// that glTF samplers follow: the level of detail from the UV derivatives, nearest / linear
// filtering within a level, nearest / linear between levels, and the wrap modes REPEAT,
// CLAMP_TO_EDGE and MIRRORED_REPEAT on integer texel indices (OpenGL 4.6, sections 8.14 and 8.15).
// Then a receding checkerboard plane rendered through renderPhong.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>

#include "support/phong_reference.h"
#include "support/scenes.h"
#include "shading/phong_shader.h"

using namespace tessera;
using namespace tessera::test;

namespace {

// --- the independent sampler ---------------------------------------------------------------

int posMod(int a, int b) { return ((a % b) + b) % b; }

// OpenGL 4.6 table 8.20: the wrapped integer texel coordinate.
int refWrap(int i, int size, Wrap wrap) {
    switch (wrap) {
        case Wrap::Repeat:
            return posMod(i, size);
        case Wrap::ClampToEdge:
            return std::clamp(i, 0, size - 1);
        case Wrap::MirroredRepeat: {
            const int a = posMod(i, 2 * size) - size;
            const int mirror = a >= 0 ? a : -(1 + a);
            return (size - 1) - mirror;
        }
    }
    return 0;
}

glm::dvec4 refTexel(const Texture& t, int level, int i, int j) {
    const Texture::Level& l = t.levels[size_t(level)];
    return glm::dvec4(
        l.texels[size_t(refWrap(j, l.height, t.wrapT)) * size_t(l.width) + size_t(refWrap(i, l.width, t.wrapS))]);
}

glm::dvec4 refSampleLevel(const Texture& t, int level, double u, double v, Filter filter) {
    const Texture::Level& l = t.levels[size_t(level)];
    const double x = u * l.width, y = v * l.height;
    if (filter == Filter::Nearest) return refTexel(t, level, int(std::floor(x)), int(std::floor(y)));
    const double i0 = std::floor(x - 0.5), j0 = std::floor(y - 0.5);
    const double a = (x - 0.5) - i0, b = (y - 0.5) - j0;
    const int i = int(i0), j = int(j0);
    return (1 - a) * (1 - b) * refTexel(t, level, i, j) + a * (1 - b) * refTexel(t, level, i + 1, j) +
           (1 - a) * b * refTexel(t, level, i, j + 1) + a * b * refTexel(t, level, i + 1, j + 1);
}

double refLod(const Texture& t, double dudx, double dvdx, double dudy, double dvdy) {
    const double w = t.levels[0].width, h = t.levels[0].height;
    const double rho = std::max(std::hypot(dudx * w, dvdx * h), std::hypot(dudy * w, dvdy * h));
    return std::log2(rho);  // -inf for rho = 0
}

glm::dvec4 refSample(const Texture& t, double u, double v, double dudx, double dvdx, double dudy, double dvdy) {
    const double lambda = refLod(t, dudx, dvdx, dudy, dvdy);
    if (!(lambda > 0)) return refSampleLevel(t, 0, u, v, t.magFilter);
    if (!t.mipmaps) return refSampleLevel(t, 0, u, v, t.minFilter);
    const int q = int(t.levels.size()) - 1;
    const double l = std::min(lambda, double(q));
    if (t.mipFilter == Filter::Nearest) {
        const int d = l <= 0.5 ? 0 : int(std::ceil(l + 0.5)) - 1;
        return refSampleLevel(t, std::min(d, q), u, v, t.minFilter);
    }
    const int d1 = int(std::floor(l));
    if (d1 >= q) return refSampleLevel(t, q, u, v, t.minFilter);
    const double f = l - d1;
    return (1 - f) * refSampleLevel(t, d1, u, v, t.minFilter) + f * refSampleLevel(t, d1 + 1, u, v, t.minFilter);
}

// A 64x32 texture whose levels are constant, distinct colours: the level choice is visible directly.
Texture levelColourTexture() {
    Texture t;
    for (int w = 64, h = 32, i = 0;; w = std::max(1, w / 2), h = std::max(1, h / 2), ++i) {
        Texture::Level l;
        l.width = w;
        l.height = h;
        l.texels.assign(size_t(w * h), glm::vec4(float(i) / 8, 1 - float(i) / 8, float(i % 2), 1));
        t.levels.push_back(l);
        if (w == 1 && h == 1) break;
    }
    return t;
}

Texture randomTexture(int w, int h, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0, 1);
    Texture t;
    Texture::Level l;
    l.width = w;
    l.height = h;
    for (int i = 0; i < w * h; ++i) l.texels.push_back({u(rng), u(rng), u(rng), u(rng)});
    t.levels.push_back(l);
    return t;
}

double maxAbs(const glm::dvec4& a, const glm::dvec4& b) {
    return std::max({std::abs(a.x - b.x), std::abs(a.y - b.y), std::abs(a.z - b.z), std::abs(a.w - b.w)});
}

}  // namespace

TEST_CASE("Texture level of detail from the UV derivatives: log2 of the longer texel-space footprint", "[texture]") {
    Texture t = levelColourTexture();
    REQUIRE(t.levels.size() == 7);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> uv(-2, 3), angle(0, 2 * std::numbers::pi);
    for (Filter mip : {Filter::Linear, Filter::Nearest}) {
        t.mipFilter = mip;
        for (double lambda : {-3.0, -0.25, 0.0, 0.25, 0.5, 0.75, 1.0, 1.5, 2.3, 3.7, 5.5, 6.0, 6.8, 9.0}) {
            for (int trial = 0; trial < 8; ++trial) {
                // The longer footprint, of texel length 2^lambda, in a random direction along x or y; the
                // other axis shorter by a random factor.
                const double a = angle(rng), len = std::exp2(lambda), shorter = len * 0.7 * (trial % 4) / 4;
                const double fx = trial < 4 ? len : shorter, fy = trial < 4 ? shorter : len;
                const double dudx = fx * std::cos(a) / 64, dvdx = fx * std::sin(a) / 32;
                const double dudy = -fy * std::sin(a) / 64, dvdy = fy * std::cos(a) / 32;
                const double u = uv(rng), v = uv(rng);
                REQUIRE(refLod(t, dudx, dvdx, dudy, dvdy) == Approx(lambda).margin(1e-9));
                const glm::dvec4 want = refSample(t, u, v, dudx, dvdx, dudy, dvdy);
                const glm::dvec4 got = sampleTexture<double>(t, u, v, dudx, dvdx, dudy, dvdy);
                INFO("mip " << (mip == Filter::Linear ? "linear" : "nearest") << ", lambda " << lambda
                            << ": got level colour r = " << got.x * 8 << ", expected " << want.x * 8);
                CHECK(maxAbs(got, want) <= 1e-9);
            }
        }
    }
    SECTION("without mipmaps, minification reads level 0") {
        t.mipmaps = false;
        CHECK(sampleTexture<double>(t, 0.3, 0.4, 1.0, 0, 0, 1.0).x == 0.0);
    }
    SECTION("zero derivatives magnify level 0") { CHECK(sampleTexture<double>(t, 0.3, 0.4, 0, 0, 0, 0).x == 0.0); }
}

TEST_CASE("Texture filtering within a level and the wrap modes", "[texture]") {
    Texture t = randomTexture(8, 4, 11);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> coord(-3.2, 3.2);
    int checked = 0;
    for (Wrap ws : {Wrap::Repeat, Wrap::ClampToEdge, Wrap::MirroredRepeat})
        for (Wrap wt : {Wrap::Repeat, Wrap::ClampToEdge, Wrap::MirroredRepeat})
            for (Filter f : {Filter::Nearest, Filter::Linear}) {
                t.wrapS = ws;
                t.wrapT = wt;
                t.magFilter = f;
                t.minFilter = f;
                t.mipmaps = false;
                double worst = 0;
                for (int i = 0; i < 400; ++i) {
                    double u = coord(rng), v = coord(rng);
                    if (i < 16) {  // exact texel edges and centres, and the texture's borders
                        u = (i % 4) * 0.125 + (i / 4) * 0.0625 - 1.0;
                        v = (i / 4) * 0.25 + 0.125 * (i % 2);
                    }
                    const double xs = u * 8, ys = v * 4;
                    if (f == Filter::Nearest &&
                        (std::abs(xs - std::round(xs)) < 1e-9 || std::abs(ys - std::round(ys)) < 1e-9))
                        continue;  // on a texel boundary both neighbours are right
                    // Magnification (zero derivatives) and minification without mipmaps (lod 1).
                    worst = std::max(worst,
                                     maxAbs(sampleTexture<double>(t, u, v, 0, 0, 0, 0), refSampleLevel(t, 0, u, v, f)));
                    worst = std::max(
                        worst, maxAbs(sampleTexture<double>(t, u, v, 2.0 / 8, 0, 0, 0), refSampleLevel(t, 0, u, v, f)));
                    // The float sampler agrees to float precision.
                    if (f == Filter::Linear)
                        worst = std::max(
                            worst, 1e-3 * maxAbs(glm::dvec4(sampleTexture<float>(t, float(u), float(v), 0, 0, 0, 0)),
                                                 refSampleLevel(t, 0, float(u), float(v), f)));
                    ++checked;
                }
                INFO("wrap " << int(ws) << "/" << int(wt) << " filter " << int(f));
                CHECK(worst <= 1e-9);
            }
    CHECK(checked > 6000);
}

TEST_CASE("Texture mirrored repeat and clamp reach the border texels exactly", "[texture]") {
    Texture t = randomTexture(4, 4, 3);
    t.magFilter = Filter::Linear;
    const glm::dvec4 corner(t.levels[0].texels[0]);
    t.wrapS = t.wrapT = Wrap::ClampToEdge;
    CHECK(maxAbs(sampleTexture<double>(t, -5.0, -0.01, 0, 0, 0, 0), corner) <= 1e-12);
    t.wrapS = t.wrapT = Wrap::MirroredRepeat;
    // Mirrored about u = 0: u = -0.05 reads like u = 0.05; at the texel centre 0.125 exactly texel 0.
    CHECK(maxAbs(sampleTexture<double>(t, -0.05, 0.125, 0, 0, 0, 0),
                 sampleTexture<double>(t, 0.05, 0.125, 0, 0, 0, 0)) <= 1e-12);
    CHECK(maxAbs(sampleTexture<double>(t, 0.125, 0.125, 0, 0, 0, 0), corner) <= 1e-12);
    CHECK(maxAbs(sampleTexture<double>(t, -0.125, -0.125, 0, 0, 0, 0), corner) <= 1e-12);
    CHECK(maxAbs(sampleTexture<double>(t, 2.125, 2.125, 0, 0, 0, 0), corner) <= 1e-12);
}

// --- a receding checkerboard ----------------------------------------------------------------

namespace {

// A floor y = 0 from z = 1 to z = -199, x in [-20, 20], UVs one repeat per world unit, with a 64x64
// checkerboard of 8-texel squares (1/8 unit); ambient light only, Ma = La = 1: the pixel is the texel.
Scene checkerFloor() {
    Scene s;
    s.textures.push_back(checkerTexture(64, 64, 8));
    Material m = phongMaterial({1, 1, 1}, {0, 0, 0}, {0, 0, 0}, 1);
    m.baseColorTexture.index = 0;
    addGeometry(s, planeGeometry({0, 0, -99}, {0, 0, 100}, {20, 0, 0}, {200, 40}), addMaterial(s, m));
    s.lights.push_back(directionalLight({0, -1, 0}, {0, 0, 0}, {0, 0, 0}, {1, 1, 1}));
    return s;
}
Camera floorCamera() { return lookAt({0.3, 1, 2}, {0.3, 0.55, -10}, {0, 1, 0}, std::numbers::pi / 3, 0.1, 1000); }
constexpr int kFloorW = 256, kFloorH = 192;

glm::dvec2 uvAt(const Scene& s, const Camera& c, double sx, double sy) {
    const auto hit = castRay(s, screenRay(c, kFloorW, kFloorH, sx, sy));
    return hit ? hit->uv : glm::dvec2(NAN);
}

}  // namespace

TEST_CASE("A receding textured plane: mip levels average the far checkerboard to grey", "[texture]") {
    const Scene scene = checkerFloor();
    const Camera camera = floorCamera();
    const Framebuffer ref = renderImage(scene, camera, kFloorW, kFloorH, referenceOptions(), ColorFormat::RGBA32F);
    const Framebuffer ref8 = renderImage(scene, camera, kFloorW, kFloorH, referenceOptions(), ColorFormat::RGBA8);
    const Framebuffer fast8 = renderImage(scene, camera, kFloorW, kFloorH, PhongOptions{}, ColorFormat::RGBA8);

    // Find the horizon row: the first covered row from the top.
    int horizon = -1;
    for (int y = 0; y < kFloorH && horizon < 0; ++y)
        if (depthWritten(ref, kFloorW / 2, y)) horizon = y;
    REQUIRE(horizon > 10);
    REQUIRE(horizon < kFloorH / 2);

    SECTION("near rows show the checkerboard, far rows are grey") {
        int dark = 0, bright = 0;
        for (int y = kFloorH - 20; y < kFloorH; ++y)
            for (int x = 0; x < kFloorW; ++x) {
                const double v = pixelRGB32F(ref, x, y).x;
                dark += v < 0.05;
                bright += v > 0.95;
            }
        CHECK(dark > 1000);
        CHECK(bright > 1000);
        for (int y = horizon; y < horizon + 8; ++y)
            for (int x = 0; x < kFloorW; ++x) {
                if (!depthWritten(ref, x, y)) continue;
                INFO("pixel (" << x << ", " << y << ")");
                CHECK(std::abs(pixelRGB32F(ref, x, y).x - 0.5) <= 0.05);
            }
    }

    SECTION("the reference render matches the independent trilinear evaluation") {
        const Texture& t = scene.textures[0];
        double worst = 0;
        std::string worstInfo;
        int checked = 0;
        for (int y = horizon + 1; y < kFloorH; y += 3)
            for (int x = 1; x < kFloorW; x += 5) {
                const double sx = x + 0.5, sy = y + 0.5, h = 1e-3;
                const glm::dvec2 uv = uvAt(scene, camera, sx, sy);
                const glm::dvec2 dx = (uvAt(scene, camera, sx + h, sy) - uvAt(scene, camera, sx - h, sy)) / (2 * h);
                const glm::dvec2 dy = (uvAt(scene, camera, sx, sy + h) - uvAt(scene, camera, sx, sy - h)) / (2 * h);
                if (!std::isfinite(dx.x + dx.y + dy.x + dy.y)) continue;
                const double want = refSample(t, uv.x, uv.y, dx.x, dx.y, dy.x, dy.y).x;
                const double got = pixelRGB32F(ref, x, y).x;
                if (std::abs(got - want) > worst) {
                    worst = std::abs(got - want);
                    char buf[160];
                    std::snprintf(buf, sizeof buf, "pixel (%d, %d): got %.6f, expected %.6f, lod %.3f", x, y, got, want,
                                  refLod(t, dx.x, dx.y, dy.x, dy.y));
                    worstInfo = buf;
                }
                ++checked;
            }
        INFO(worstInfo);
        CHECK(checked > 1500);
        // Snapping the vertices to 1/256 pixel moves the UVs by a fraction of a texel; on the
        // checkerboard's bilinear ramps that is a few thousandths.
        CHECK(worst <= 4.0 / 255);
    }

    SECTION("the fast path matches the reference within one 8-bit unit") {
        const Rgb8Difference d = rgb8Difference(fast8, ref8);
        INFO("max " << d.maxAbs << ", above 1: " << d.fractionAbove1 * 100 << " %");
        CHECK(d.fractionAbove1 <= 0.001);
        CHECK(d.maxAbs <= 2);
    }
}
