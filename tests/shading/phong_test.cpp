// Phong shading ("One fragment" of docs/scene-and-lighting.md): the fast path against
// the double-precision reference path, and the reference path (and the fast path) against an
// independent evaluation of the contract (support/phong_reference.h) at the world point
// reconstructed from the pixel centre by ray casting in double.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <random>
#include <string>

#include "support/phong_reference.h"
#include "support/scenes.h"
#include "support/test_scene.h"
#include "shading/phong_shader.h"

using namespace tessera;
using namespace tessera::test;

namespace {

constexpr int kSize = 256;

Material shinyMaterial() {
    return phongMaterial({0.3f, 0.25f, 0.2f}, {0.8f, 0.6f, 0.4f}, {0.5f, 0.5f, 0.5f}, 32.0f, {0.02f, 0.0f, 0.01f});
}

Scene sphereScene() {
    Scene s;
    const uint32_t m = addMaterial(s, shinyMaterial());
    addGeometry(s, uvSphereGeometry({0, 0, 0}, 1.0, 64, 32), m);
    return s;
}
Camera sphereCamera() { return lookAt({0, 0, 3.2}, {0, 0, 0}, {0, 1, 0}, std::numbers::pi / 4, 0.1, 100); }

// A floor y = -1 seen at an angle.
Scene planeScene() {
    Scene s;
    const uint32_t m = addMaterial(s, shinyMaterial());
    addGeometry(s, planeGeometry({0, -1, -2}, {0, 0, 4}, {4, 0, 0}), m);
    return s;
}
Camera planeCamera() { return lookAt({0, 0.5, 2.5}, {0, -1, -1}, {0, 1, 0}, std::numbers::pi / 3, 0.1, 100); }

enum class Lights { Directional, Point, Spot, Mix1024 };

void addLights(Scene& s, Lights which, bool plane) {
    switch (which) {
        case Lights::Directional:
            s.lights.push_back(directionalLight({-1, -2, -1.5f}, {0.9f, 0.8f, 0.7f}, {1, 1, 1}, {0.1f, 0.1f, 0.1f}));
            break;
        case Lights::Point:
            s.lights.push_back(
                plane ? pointLight({0.3f, -0.2f, -0.5f}, {1.5f, 1.4f, 1.2f}, {1, 1, 1}, {0.05f, 0.05f, 0.05f},
                                   {1, 0.2f, 0.5f})
                      : pointLight({1.5f, 1.5f, 1.5f}, {6, 5, 4}, {4, 4, 4}, {0.1f, 0.1f, 0.1f}, {1, 0.1f, 0.5f}));
            break;
        case Lights::Spot:
            s.lights.push_back(plane ? spotLight({0, 0.5f, -1}, {0.2f, -1, -0.3f}, 0.3f, 0.6f, {4, 4, 4}, {1, 1, 1},
                                                 {0.02f, 0.02f, 0.02f}, {1, 0, 0.3f})
                                     : spotLight({0.5f, 1, 3}, {-0.5f, -1, -3}, 0.1f, 0.25f, {4, 4, 4}, {2, 2, 2},
                                                 {0.05f, 0.05f, 0.05f}, {1, 0, 0.1f}));
            break;
        case Lights::Mix1024: {
            std::mt19937 rng(1234);
            std::uniform_real_distribution<float> u(-1, 1), c(0.2f, 1.0f);
            const float k = 3.0f / 1024;
            for (int i = 0; i < 1024; ++i) {
                const glm::vec3 colour = k * glm::vec3(c(rng), c(rng), c(rng));
                const glm::vec3 pos = plane ? glm::vec3(3 * u(rng), -0.2f + 0.7f * u(rng), -2 + 3 * u(rng))
                                            : glm::vec3(2.5f * u(rng), 2.5f * u(rng), 1.5f + 1.5f * u(rng));
                switch (i % 8) {
                    case 0:
                        s.lights.push_back(directionalLight({u(rng), -1, u(rng)}, colour, colour, 0.1f * colour));
                        break;
                    case 1:
                    case 2:
                        s.lights.push_back(spotLight(pos,
                                                     (plane ? glm::vec3(0, -1, -2) : glm::vec3(0)) - pos +
                                                         0.3f * glm::vec3(u(rng), u(rng), u(rng)),
                                                     0.2f * c(rng), 0.3f + 0.5f * c(rng), 4.0f * colour, 4.0f * colour,
                                                     0.1f * colour, {1, 0.1f, 0.5f}, i % 3 == 0 ? 4.0f : 0.0f));
                        break;
                    default:
                        s.lights.push_back(pointLight(pos, 4.0f * colour, 4.0f * colour, 0.1f * colour, {1, 0.1f, 0.5f},
                                                      i % 3 == 0 ? 3.0f : 0.0f));
                }
            }
            break;
        }
    }
}

const char* lightsName(Lights l) {
    switch (l) {
        case Lights::Directional:
            return "directional";
        case Lights::Point:
            return "point";
        case Lights::Spot:
            return "spot";
        case Lights::Mix1024:
            return "1024 mixed lights";
    }
    return "?";
}

double meanRGB8(const Framebuffer& fb) {
    double sum = 0;
    for (size_t i = 0; i < fb.rgba8.size(); ++i)
        if (i % 4 != 3) sum += fb.rgba8[i];
    return sum / (double(fb.width) * fb.height * 3);
}

// The reference render against refShade at the ray-cast world point of sampled pixels: within one
// 8-bit unit. Returns the number of pixels checked.
int checkReferencePixels(const Scene& scene, const Camera& camera, const Framebuffer& ref, int step) {
    int checked = 0, worst = 0;
    std::string worstInfo;
    for (int y = step / 2; y < ref.height; y += step)
        for (int x = step / 2; x < ref.width; x += step) {
            if (!depthWritten(ref, x, y)) continue;
            const auto hit = pixelHit(scene, camera, ref.width, ref.height, x, y);
            if (!hit) continue;
            const glm::dvec3 want = expectedAt(scene, camera, *hit);
            const glm::ivec3 got = pixelRGB8(ref, x, y);
            for (int c = 0; c < 3; ++c) {
                const int diff = std::abs(got[c] - refUnorm8(want[c]));
                if (diff > worst) {
                    worst = diff;
                    worstInfo = "pixel (" + std::to_string(x) + ", " + std::to_string(y) + ") channel " +
                                std::to_string(c) + ": got " + std::to_string(got[c]) + ", expected " +
                                std::to_string(want[c] * 255);
                }
            }
            ++checked;
        }
    INFO(worstInfo);
    if (std::getenv("TESSERA_TEST_VERBOSE"))
        WARN("reference vs independent: worst " << worst << " over " << checked << " pixels " << worstInfo);
    CHECK(worst <= 1);
    return checked;
}

}  // namespace

TEST_CASE("Phong fast path matches the reference path within one 8-bit unit", "[phong][slow]") {
    for (Lights lights : {Lights::Directional, Lights::Point, Lights::Spot, Lights::Mix1024}) {
        for (bool plane : {false, true}) {
            const int size = kSize;
            Scene scene = plane ? planeScene() : sphereScene();
            addLights(scene, lights, plane);
            const Camera camera = plane ? planeCamera() : sphereCamera();
            const Framebuffer fast = renderImage(scene, camera, size, size, PhongOptions{}, ColorFormat::RGBA8);
            const Framebuffer ref = renderImage(scene, camera, size, size, referenceOptions(), ColorFormat::RGBA8);
            const Rgb8Difference d = rgb8Difference(fast, ref);
            INFO(lightsName(lights) << " on a " << (plane ? "plane" : "sphere") << ": max " << d.maxAbs
                                    << ", above 1: " << d.fractionAbove1 * 100 << " %, mean " << meanRGB8(ref));
            if (std::getenv("TESSERA_TEST_VERBOSE"))
                WARN(lightsName(lights) << " on a " << (plane ? "plane" : "sphere") << ": max " << d.maxAbs
                                        << ", above 1: " << d.fractionAbove1 * 100 << " %");
            CHECK(meanRGB8(ref) > 8);  // the scene is lit, not black
            CHECK(d.fractionAbove1 <= 0.001);
            CHECK(d.maxAbs <= 2);
            // The reference path against the independent evaluation; on the plane every pixel of a
            // 8x8 grid, on the sphere the tessellated mesh's own interpolated normals.
            const int step = plane ? 8 : 16, grid = (size / step) * (size / step);
            CHECK(checkReferencePixels(scene, camera, ref, step) > (plane ? grid / 2 : grid / 4));
        }
    }
}

namespace {

// The largest 8-bit difference between fb (sphereScene through sphereCamera) and the ideal unit sphere
// (ray-sphere intersection, exact normal) shaded by refShade with `lights`, on an 8-pixel grid away from
// the silhouette; checked counts the pixels compared.
int worstAgainstAnalyticSphere(const Scene& scene, const Camera& camera, const Framebuffer& fb,
                               const std::vector<Light>& lights, int& checked) {
    const glm::dvec3 eye(camera.worldFromView[3]);
    int worst = 0;
    checked = 0;
    for (int y = 4; y < kSize; y += 8)
        for (int x = 4; x < kSize; x += 8) {
            if (!depthWritten(fb, x, y)) continue;
            const Ray ray = pixelRay(camera, kSize, kSize, x, y);
            // |o + t d|^2 = 1
            const double b = glm::dot(ray.origin, ray.direction), c = glm::dot(ray.origin, ray.origin) - 1;
            const double disc = b * b - c;
            if (disc < 0.05) continue;  // near the silhouette the tessellation differs most
            const glm::dvec3 P = ray.origin + (-b - std::sqrt(disc)) * ray.direction;
            const glm::dvec3 want = refShade(P, glm::normalize(P), eye, refMaterial(scene.materials[0]), lights);
            const glm::ivec3 got = pixelRGB8(fb, x, y);
            for (int k = 0; k < 3; ++k) worst = std::max(worst, std::abs(got[k] - refUnorm8(want[k])));
            ++checked;
        }
    return worst;
}

}  // namespace

TEST_CASE("Phong reference path on a tessellated sphere is close to the analytic sphere", "[phong]") {
    // The contract shades the tessellated surface (interpolated corner normals); against the ideal
    // sphere the 64x32 tessellation leaves a few 8-bit units.
    Scene scene = sphereScene();
    addLights(scene, Lights::Point, false);
    addLights(scene, Lights::Directional, false);
    const Camera camera = sphereCamera();
    const Framebuffer ref = renderImage(scene, camera, kSize, kSize, referenceOptions(), ColorFormat::RGBA8);
    int checked = 0;
    const int worst = worstAgainstAnalyticSphere(scene, camera, ref, scene.lights, checked);
    INFO("worst " << worst);
    if (std::getenv("TESSERA_TEST_VERBOSE"))
        WARN("tessellated vs analytic sphere: worst " << worst << " over " << checked << " pixels");
    CHECK(checked > 300);
    CHECK(worst <= 4);
}

TEST_CASE("A sphere without lights under the camera rig matches the analytic sphere lit by the rig", "[phong]") {
    // The rig as the contract's table gives it, written out here: travel directions in view space, taken
    // to world space by the camera's rotation; grey ambient, diffuse and specular.
    const Scene scene = sphereScene();
    REQUIRE(scene.lights.empty());
    const Camera camera = sphereCamera();
    struct RigRow {
        glm::dvec3 direction;
        double ambient, diffuse, specular;
    };
    std::vector<Light> rig;
    for (const RigRow& r : {RigRow{{0.4, -0.5, -1.0}, 0.1, 1.0, 1.0}, RigRow{{-0.6, 0.2, -1.0}, 0.04, 0.4, 0.0}}) {
        Light l;
        l.type = LightType::Directional;
        l.direction = glm::vec3(glm::normalize(glm::dmat3(camera.worldFromView) * glm::normalize(r.direction)));
        l.ambient = glm::vec3(float(r.ambient));
        l.diffuse = glm::vec3(float(r.diffuse));
        l.specular = glm::vec3(float(r.specular));
        rig.push_back(l);
    }
    for (bool reference : {true, false}) {
        PhongOptions options;
        options.reference = reference;
        const Framebuffer fb = renderImage(scene, camera, kSize, kSize, options, ColorFormat::RGBA8);
        int checked = 0;
        const int worst = worstAgainstAnalyticSphere(scene, camera, fb, rig, checked);
        INFO((reference ? "reference" : "fast path") << ": worst " << worst << " over " << checked << " pixels");
        CHECK(checked > 300);
        CHECK(worst <= 4);  // the 64x32 tessellation against the ideal sphere, as with the scene's own lights
    }
}

// --- single-light values on a plane facing the camera, read from an RGBA32F framebuffer ----------

namespace {

// A plane z = 0 covering exactly the whole image of a camera at (0, 0, 1) looking down -Z with a
// 90 degree field of view: vertices land exactly on the image corners, and the world point of a pixel
// centre is exact up to float rounding.
constexpr int kFlat = 128;
Camera flatCamera() { return lookAt({0, 0, 1}, {0, 0, 0}, {0, 1, 0}, std::numbers::pi / 2, 0.01, 10); }
Scene flatScene(const Material& m) {
    Scene s;
    addGeometry(s, planeGeometry({0, 0, 0}, {1, 0, 0}, {0, 1, 0}), addMaterial(s, m));
    return s;
}

struct Tolerance {
    double abs, rel;
};

// Every pixel of fb against `expected(P)` evaluated at the ray-cast world point.
template <class F>
void checkFlatImage(const Scene& scene, const Framebuffer& fb, Tolerance tol, F&& expected, int* zeroPixels = nullptr) {
    const Camera camera = flatCamera();
    double worst = 0;
    std::string worstInfo;
    int checked = 0;
    for (int y = 0; y < fb.height; ++y)
        for (int x = 0; x < fb.width; ++x) {
            REQUIRE(depthWritten(fb, x, y));
            const auto hit = pixelHit(scene, camera, fb.width, fb.height, x, y);
            REQUIRE(hit);
            const glm::dvec3 want = expected(hit->P);
            const glm::dvec3 got = pixelRGB32F(fb, x, y);
            for (int c = 0; c < 3; ++c) {
                REQUIRE(std::isfinite(got[c]));
                const double excess = std::abs(got[c] - want[c]) / (tol.abs + tol.rel * std::abs(want[c]));
                if (excess > worst) {
                    worst = excess;
                    char buf[200];
                    std::snprintf(buf, sizeof buf, "pixel (%d, %d) c%d: got %.9g, expected %.9g", x, y, c, got[c],
                                  want[c]);
                    worstInfo = buf;
                }
                if (zeroPixels && c == 0 && want[c] == 0 && got[c] == 0) ++*zeroPixels;
            }
            ++checked;
        }
    INFO(worstInfo << " (error / tolerance = " << worst << ")");
    if (std::getenv("TESSERA_TEST_VERBOSE")) WARN("error / tolerance " << worst << ": " << worstInfo);
    CHECK(worst <= 1.0);
    CHECK(checked == fb.width * fb.height);
}

const Tolerance kRefTol{1e-7, 2e-6};   // reference: float storage and float scene data
const Tolerance kFastTol{2e-6, 2e-5};  // fast path: float arithmetic

}  // namespace

TEST_CASE("Point light attenuation 1/(c + l d + q d^2) at each pixel's world point", "[phong]") {
    // Ma = La = 1, Md = Ms = 0: the pixel is the attenuation alone.
    const Scene scene = [] {
        Scene s = flatScene(phongMaterial({1, 1, 1}, {0, 0, 0}, {0, 0, 0}, 1));
        s.lights.push_back(pointLight({0.3f, -0.2f, 0.5f}, {0, 0, 0}, {0, 0, 0}, {1, 0.5f, 0.25f}, {0.5f, 0.7f, 1.3f}));
        return s;
    }();
    const Light& L = scene.lights[0];
    auto want = [&](const glm::dvec3& P) {
        const double d = glm::length(glm::dvec3(L.position) - P);
        const double att = 1.0 / (double(L.constant) + double(L.linear) * d + double(L.quadratic) * d * d);
        return att * glm::dvec3(L.ambient);
    };
    SECTION("reference") {
        checkFlatImage(scene, renderImage(scene, flatCamera(), kFlat, kFlat, referenceOptions(), ColorFormat::RGBA32F),
                       kRefTol, want);
    }
    SECTION("fast") {
        checkFlatImage(scene, renderImage(scene, flatCamera(), kFlat, kFlat, PhongOptions{}, ColorFormat::RGBA32F),
                       kFastTol, want);
    }
}

TEST_CASE("Range window clamp(1 - (d/range)^4, 0, 1)^2: nothing at all beyond the range", "[phong]") {
    const Scene scene = [] {
        Scene s = flatScene(phongMaterial({1, 1, 1}, {0, 0, 0}, {0, 0, 0}, 1));
        s.lights.push_back(pointLight({0.1f, 0.2f, 0.3f}, {0, 0, 0}, {0, 0, 0}, {1, 1, 1}, {1, 0, 0}, 0.8f));
        return s;
    }();
    const Light& L = scene.lights[0];
    auto want = [&](const glm::dvec3& P) {
        const double d = glm::length(glm::dvec3(L.position) - P), r = d / double(L.range);
        const double w = std::clamp(1.0 - r * r * r * r, 0.0, 1.0);
        return glm::dvec3(w * w);
    };
    for (bool reference : {true, false}) {
        PhongOptions o;
        o.reference = reference;
        o.cullLights = true;  // per-tile culling by range must not change anything
        int zeros = 0;
        checkFlatImage(scene, renderImage(scene, flatCamera(), kFlat, kFlat, o, ColorFormat::RGBA32F),
                       reference ? kRefTol : kFastTol, want, &zeros);
        CHECK(zeros > kFlat * kFlat / 4);  // a good part of the image is beyond the range, and exactly 0
    }
}

TEST_CASE("Spot cone: s = clamp((cd - cos outer) / (cos inner - cos outer), 0, 1), spot = s^2", "[phong]") {
    // Ld = Md = 1, attenuation [1, 0, 0]: the pixel is spot * max(0, N.L).
    const Scene scene = [] {
        Scene s = flatScene(phongMaterial({0, 0, 0}, {1, 1, 1}, {0, 0, 0}, 1));
        s.lights.push_back(
            spotLight({0.1f, 0.0f, 0.6f}, {0.2f, 0.1f, -1}, 0.3f, 0.6f, {1, 1, 1}, {0, 0, 0}, {0, 0, 0}, {1, 0, 0}));
        return s;
    }();
    const Light& L = scene.lights[0];
    auto want = [&](const glm::dvec3& P) {
        const glm::dvec3 toLight = glm::normalize(glm::dvec3(L.position) - P);
        const double cd = glm::dot(-toLight, glm::normalize(glm::dvec3(L.direction)));
        const double s = std::clamp((cd - std::cos(double(L.outerConeAngle))) /
                                        (std::cos(double(L.innerConeAngle)) - std::cos(double(L.outerConeAngle))),
                                    0.0, 1.0);
        return glm::dvec3(s * s * std::max(0.0, toLight.z));
    };
    for (bool reference : {true, false}) {
        PhongOptions o;
        o.reference = reference;
        int zeros = 0;
        // The fast path's cone edge is steep (1/(cos inner - cos outer) = 7.9): a little more slack.
        checkFlatImage(scene, renderImage(scene, flatCamera(), kFlat, kFlat, o, ColorFormat::RGBA32F),
                       reference ? kRefTol : Tolerance{1e-5, 2e-5}, want, &zeros);
        CHECK(zeros > 1000);  // outside the cone: exactly 0
    }
}

TEST_CASE(
    "Spot cones culled per tile: where a cone misses a tile only its ambient term is evaluated, with the same bits",
    "[phong][culling]") {
    // A narrow spot on the floor, so that most tiles lie outside its cone: alone (no light lights those
    // tiles, and the shader skips the normal and the view vector too) and beside a point light (the
    // tile's unlit section of its light list).
    for (bool withPoint : {false, true}) {
        INFO((withPoint ? "spot and point light" : "spot light alone"));
        Scene scene = planeScene();
        const float outer = 0.15f;
        scene.lights.push_back(spotLight({0, 0.5f, -1}, {0.2f, -1, -0.3f}, 0.05f, outer, {4, 4, 4}, {1, 1, 1},
                                         {0.2f, 0.1f, 0.05f}, {1, 0, 0.3f}));
        if (withPoint)
            scene.lights.push_back(pointLight({0.3f, -0.2f, -0.5f}, {1.5f, 1.4f, 1.2f}, {1, 1, 1},
                                              {0.05f, 0.05f, 0.05f}, {1, 0.2f, 0.5f}));
        const Camera camera = planeCamera();
        PhongOptions everyLight;
        everyLight.cullLights = false;
        const Framebuffer culled = renderImage(scene, camera, kSize, kSize, PhongOptions{}, ColorFormat::RGBA32F);
        const Framebuffer all = renderImage(scene, camera, kSize, kSize, everyLight, ColorFormat::RGBA32F);
        CHECK(sameBits(culled.rgba32f, all.rgba32f));

        // No pixel of a tile the cone test passes over is inside the cone, by ray casting in double.
        const Light& spot = scene.lights[0];
        PhongFrame frame;
        preparePhongFrame(scene, scene.lights, camera, kSize, kSize, 0.0f, frame);
        int unlitTiles = 0, checked = 0;
        for (int y0 = 0; y0 < kSize; y0 += kTileSize) {
            for (int x0 = 0; x0 < kSize; x0 += kTileSize) {
                TileInfo tile{x0, y0, x0 + kTileSize, y0 + kTileSize, 0.0f, 1.0f, 0, false};
                for (int y = y0; y < tile.y1; ++y)
                    for (int x = x0; x < tile.x1; ++x) {
                        const float depth = culled.depth[size_t(y) * kSize + size_t(x)];
                        if (depth <= 0.0f) continue;
                        tile.nearDepth = std::max(tile.nearDepth, depth);
                        tile.farDepth = std::min(tile.farDepth, depth);
                        ++tile.visiblePixels;
                    }
                if (tile.visiblePixels == 0) continue;
                PhongTileLights lights;
                cullLightsForTile(frame, tile, TileCulling::ReachAndCones, lights);
                if (lights.unlitBegin == lights.lights.size()) continue;
                ++unlitTiles;
                for (int y = y0; y < tile.y1; ++y)
                    for (int x = x0; x < tile.x1; ++x) {
                        const auto hit = pixelHit(scene, camera, kSize, kSize, x, y);
                        if (!hit || !depthWritten(culled, x, y)) continue;
                        const double cd = glm::dot(glm::normalize(hit->P - glm::dvec3(spot.position)),
                                                   glm::normalize(glm::dvec3(spot.direction)));
                        INFO("pixel (" << x << ", " << y << ")");
                        CHECK(cd < std::cos(double(outer)));
                        ++checked;
                    }
            }
        }
        CHECK(unlitTiles >= 8);  // of 16
        CHECK(checked > 0);
    }
}

TEST_CASE("Directional diffuse and specular terms with the view vector from the camera", "[phong]") {
    // Md = 0.5, Ms = 0.25, shininess 20, Ld = 1, Ls = 2, La = 0.1, Ma = 0.4.
    const Scene scene = [] {
        Scene s = flatScene(phongMaterial({0.4f, 0.4f, 0.4f}, {0.5f, 0.5f, 0.5f}, {0.25f, 0.25f, 0.25f}, 20));
        s.lights.push_back(directionalLight({0.3f, -0.2f, -1}, {1, 1, 1}, {2, 2, 2}, {0.1f, 0.1f, 0.1f}));
        return s;
    }();
    const Light& L = scene.lights[0];
    const glm::dvec3 eye(0, 0, 1);
    auto want = [&](const glm::dvec3& P) {
        const glm::dvec3 l = -glm::normalize(glm::dvec3(L.direction)), n(0, 0, 1), v = glm::normalize(eye - P);
        const double ndl = glm::dot(n, l);
        const glm::dvec3 r = 2 * ndl * n - l;
        const double spec = std::pow(std::max(0.0, glm::dot(r, v)), 20.0);
        return glm::dvec3(0.4 * 0.1f + 0.5 * ndl + 0.25 * 2 * spec);
    };
    SECTION("reference") {
        checkFlatImage(scene, renderImage(scene, flatCamera(), kFlat, kFlat, referenceOptions(), ColorFormat::RGBA32F),
                       kRefTol, want);
    }
    SECTION("fast") {
        checkFlatImage(scene, renderImage(scene, flatCamera(), kFlat, kFlat, PhongOptions{}, ColorFormat::RGBA32F),
                       kFastTol, want);
    }
    SECTION("the independent evaluation agrees with the hand-written one") {
        checkFlatImage(scene, renderImage(scene, flatCamera(), kFlat, kFlat, referenceOptions(), ColorFormat::RGBA32F),
                       kRefTol, [&](const glm::dvec3& P) {
                           return refShade(P, {0, 0, 1}, eye, refMaterial(scene.materials[0]), scene.lights);
                       });
    }
}

TEST_CASE("Emissive is added once, unlit, and the 8-bit pixel clamps E + color to [0, 1]", "[phong]") {
    Scene s = flatScene(phongMaterial({0, 0, 0}, {1, 1, 1}, {0, 0, 0}, 1, {0.25f, 0.0f, 2.0f}));
    s.lights.push_back(directionalLight({0, 0, -1}, {0.5f, 0.5f, 0.5f}, {0, 0, 0}));
    s.lights.push_back(directionalLight({0, 0, -1}, {0.125f, 0.125f, 0.125f}, {0, 0, 0}));
    for (bool reference : {true, false}) {
        PhongOptions o;
        o.reference = reference;
        const Framebuffer f = renderImage(s, flatCamera(), 64, 64, o, ColorFormat::RGBA8);
        const Framebuffer g = renderImage(s, flatCamera(), 64, 64, o, ColorFormat::RGBA32F);
        for (int y = 0; y < 64; y += 7)
            for (int x = 0; x < 64; x += 7) {
                CHECK(pixelRGB8(f, x, y) == glm::ivec3(refUnorm8(0.875), refUnorm8(0.625), 255));
                const glm::dvec3 c = pixelRGB32F(g, x, y);
                CHECK(c.x == Approx(0.875).epsilon(1e-6));
                CHECK(c.z == Approx(2.625).epsilon(1e-6));  // RGBA32F is unclamped
            }
    }
}

TEST_CASE("A scene without lights is lit by the camera rig, a key and a fill light fixed to the camera", "[phong]") {
    // A plane facing the camera, N = the view direction's opposite, seen once down -Z and once down +X:
    // the rig turns with the camera, so both show the same colour. With no specular, by the "One
    // fragment" rule: sum over the rig of Ma La + Md Ld max(0, N.L), L = -normalize(direction in view space).
    const double keyNdotL = 1.0 / std::sqrt(0.4 * 0.4 + 0.5 * 0.5 + 1.0),
                 fillNdotL = 1.0 / std::sqrt(0.6 * 0.6 + 0.2 * 0.2 + 1.0);
    const double ma = 0.5, md = 0.3;
    const double expected = ma * 0.1 + md * 1.0 * keyNdotL + ma * 0.04 + md * 0.4 * fillNdotL;
    struct View {
        Camera camera;
        glm::dvec3 centre, u, v;
    };
    const View views[] = {
        {lookAt({0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 0.8, 0.1, kInfinity), {0, 0, -5}, {2, 0, 0}, {0, 2, 0}},
        {lookAt({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 0.8, 0.1, kInfinity), {5, 0, 0}, {0, 0, 2}, {0, 2, 0}},
    };
    for (const View& view : views) {
        Scene scene;
        const uint32_t m =
            test::addMaterial(scene, test::phongMaterial(glm::vec3(ma), glm::vec3(md), glm::vec3(0.0f), 1.0f));
        test::addGeometry(scene, test::planeGeometry(view.centre, view.u, view.v), m);
        for (const bool reference : {false, true}) {
            PhongOptions options;
            options.reference = reference;
            const Framebuffer lit = test::renderImage(scene, view.camera, 32, 32, options, ColorFormat::RGBA32F);
            INFO("looking along " << view.centre.x << ", " << view.centre.y << ", " << view.centre.z
                                  << (reference ? ", reference" : ", fast path"));
            for (int c = 0; c < 3; ++c) CHECK(test::pixelRGB32F(lit, 16, 16)[c] == Approx(expected).epsilon(1e-5));
            options.lights = LightSource::Scene;  // the scene's lights only: none, so black
            const Framebuffer unlit = test::renderImage(scene, view.camera, 32, 32, options, ColorFormat::RGBA32F);
            CHECK(test::pixelRGB32F(unlit, 16, 16) == glm::dvec3(0.0));
        }
    }
}
