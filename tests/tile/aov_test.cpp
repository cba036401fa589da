// Framebuffer stage, AOVs: depth, depth.ndc, normal, position and ids of the surface seen at each pixel
// centre, against a double-precision ray cast of the scene (support/scenes.h) and the camera.h conventions
// written out again (support/reference_raster.h).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <optional>
#include <vector>

#include "support/reference_raster.h"
#include "support/scenes.h"
#include "support/test_scene.h"
#include "tessera/framebuffer.h"
#include "tessera/phong.h"

using namespace tessera;
using namespace tessera::test;

namespace {

constexpr int kWidth = 96, kHeight = 64;
constexpr size_t kPlane = size_t(kWidth) * kHeight;  // normal and position: x, y, z planes

// A sphere in front of a floor that is double-sided and seen from below at the left (its back face), a
// second, single-sided sphere far back, under a point light.
Scene aovScene() {
    Scene scene;
    const uint32_t shiny = addMaterial(scene, phongMaterial({0.1f, 0.1f, 0.1f}, {0.8f, 0.2f, 0.2f}, {1, 1, 1}, 32));
    Material twoSided = phongMaterial({0.1f, 0.1f, 0.1f}, {0.2f, 0.8f, 0.2f}, {0, 0, 0}, 1);
    twoSided.doubleSided = true;
    const uint32_t floor = addMaterial(scene, twoSided);
    addGeometry(scene, uvSphereGeometry({0.3, 0.1, -4.0}, 1.0, 24, 12), shiny);
    // Tilted about Z: its left part above the eye (seen from below, its back), its right part below.
    addGeometry(scene, planeGeometry({0, -0.2, -5}, {3, 0.6, 0}, {0, 0, 2.5}), floor);
    addGeometry(scene, uvSphereGeometry({-1.5, 0.5, -12.0}, 2.0, 16, 8), shiny);
    for (uint32_t i = 0; i < scene.instances.size(); ++i) scene.instances[i].node = 10 + 3 * i;  // node indices
    scene.lights.push_back(pointLight({2, 3, 0}, {1, 1, 1}, {1, 1, 1}, {0.1f, 0.1f, 0.1f}, {1, 0, 0}));
    return scene;
}

Framebuffer renderAovs(const Scene& scene, const Camera& camera, uint32_t aovs,
                       ColorFormat format = ColorFormat::RGBA32F) {
    Framebuffer fb;
    REQUIRE(resizeFramebuffer(fb, kWidth, kHeight, format));
    resizeAovs(fb, aovs);
    renderPhong(testRenderer(), scene, sceneDraws(scene), camera, PhongOptions{}, fb);
    return fb;
}

// The hit at pixel (x, y) when rays a little off its centre hit the same triangle (else the pixel is too close
// to an edge for the rasterizer's snapped vertices to agree), or nullopt with `background` set when all miss.
std::optional<Hit> robustHit(const Scene& scene, const Camera& camera, int x, int y, bool& background) {
    const std::optional<Hit> centre = pixelHit(scene, camera, kWidth, kHeight, x, y);
    bool agree = true, allMiss = !centre;
    for (const glm::dvec2 d : {glm::dvec2(1, 1), glm::dvec2(-1, 1), glm::dvec2(1, -1), glm::dvec2(-1, -1)}) {
        const std::optional<Hit> h =
            castRay(scene, screenRay(camera, kWidth, kHeight, x + 0.5 + d.x / 64, y + 0.5 + d.y / 64));
        allMiss = allMiss && !h;
        agree = agree && centre && h && h->instance == centre->instance && h->triangle == centre->triangle;
    }
    background = allMiss;
    return agree ? centre : std::nullopt;
}

struct Counts {
    int compared = 0, background = 0, backFacing = 0;
};

Counts checkAgainstRayCast(const Scene& scene, const Camera& camera) {
    const Framebuffer fb = renderAovs(scene, camera, kAovAll);
    const AovBuffers& a = fb.aovs;
    const glm::dvec3 eye(camera.worldFromView[3]);
    const glm::dvec3 forward = -glm::normalize(glm::dvec3(camera.worldFromView[2]));
    const glm::dmat4 clip = refClipFromWorld(camera, double(kWidth) / kHeight);
    Counts n;
    for (int y = 0; y < kHeight; ++y) {
        for (int x = 0; x < kWidth; ++x) {
            const size_t p = size_t(y) * kWidth + size_t(x);
            INFO("pixel " << x << ", " << y);
            bool background = false;
            const std::optional<Hit> hit = robustHit(scene, camera, x, y, background);
            if (background) {
                ++n.background;
                CHECK(std::isinf(a.depth[p]));
                CHECK(a.depth[p] > 0);
                CHECK(a.ndcDepth[p] == 0.0f);
                CHECK(a.instance[p] == kAovNoId);
                CHECK(a.primitive[p] == kAovNoId);
                CHECK(a.material[p] == kAovNoId);
                for (size_t k = 0; k < 3; ++k) CHECK(a.normal[k * kPlane + p] == 0.0f);
                for (size_t k = 0; k < 3; ++k) CHECK(a.position[k * kPlane + p] == 0.0f);
                continue;
            }
            if (!hit) continue;
            ++n.compared;
            n.backFacing += hit->backFacing;
            const Instance& inst = scene.instances[hit->instance];
            CHECK(a.instance[p] == inst.node);
            CHECK(a.primitive[p] == hit->triangle);
            CHECK(a.material[p] == inst.material);
            const double depth = glm::dot(hit->P - eye, forward);
            CHECK(std::abs(a.depth[p] - depth) <= 1e-6 * depth);
            const glm::dvec4 c = clip * glm::dvec4(hit->P, 1.0);
            CHECK(std::abs(a.ndcDepth[p] - c.z / c.w) <= 1e-6 * (c.z / c.w));
            const glm::dvec3 unit = refNormalize(hit->normal);
            const glm::dvec3 normal = unit == glm::dvec3(0.0) ? hit->face : unit;
            const double scale = std::max(1.0, glm::length(hit->P));
            for (int k = 0; k < 3; ++k) {
                CHECK(std::abs(a.normal[size_t(k) * kPlane + p] - normal[k]) <= 1e-5);
                CHECK(std::abs(a.position[size_t(k) * kPlane + p] - hit->P[k]) <= 1e-5 * scale);
            }
        }
    }
    return n;
}

}  // namespace

TEST_CASE("AOVs at each pixel centre are the double-precision ray cast's surface", "[aov][framebuffer]") {
    const Scene scene = aovScene();
    SECTION("infinite far plane") {
        Camera camera = lookAt({0.2, 0.4, 1.0}, {0, 0, -5}, {0, 1, 0}, 0.9, 0.1, kInfinity);
        const Counts n = checkAgainstRayCast(scene, camera);
        CHECK(n.compared > kWidth * kHeight / 8);
        CHECK(n.background > 50);
        CHECK(n.backFacing > 50);
    }
    SECTION("finite far plane, a rolled camera") {
        Camera camera = lookAt({-0.5, 0.1, 2.0}, {0.3, 0, -6}, {0.3, 1, 0}, 0.8, 0.5, 30.0);
        const Counts n = checkAgainstRayCast(scene, camera);
        CHECK(n.compared > kWidth * kHeight / 8);
        CHECK(n.background > 50);
    }
}

TEST_CASE("AOVs of a floor seen at a grazing angle out to depth 400 keep their precision", "[aov][framebuffer]") {
    Scene scene;
    addGeometry(scene, planeGeometry({0, -1, -200}, {200, 0, 0}, {0, 0, -200}),
                addMaterial(scene, phongMaterial({0.2f, 0.2f, 0.2f}, {0.5f, 0.5f, 0.5f}, {0, 0, 0}, 1)));
    const Camera camera = lookAt({0.3, 0.0, 0.0}, {0.3, -0.05, -10}, {0, 1, 0}, 0.7, 0.05, kInfinity);
    const Counts n = checkAgainstRayCast(scene, camera);
    CHECK(n.compared > kWidth * kHeight / 3);
    CHECK(n.background > kWidth * 10);  // the sky
}

TEST_CASE("AOVs leave the colour and the depth buffer as they are without them", "[aov][framebuffer]") {
    const Scene scene = aovScene();
    const Camera camera = lookAt({0.2, 0.4, 1.0}, {0, 0, -5}, {0, 1, 0}, 0.9, 0.1, kInfinity);
    for (ColorFormat format : {ColorFormat::RGBA8, ColorFormat::RGBA32F}) {
        const Framebuffer plain = renderAovs(scene, camera, 0, format);
        const Framebuffer with = renderAovs(scene, camera, kAovAll, format);
        CHECK(plain.rgba8 == with.rgba8);
        CHECK(sameBits(plain.rgba32f, with.rgba32f));
        CHECK(sameBits(plain.depth, with.depth));
        CHECK(plain.aovs.depth.empty());
    }
}

TEST_CASE("BLEND surfaces write no AOVs; MASK surfaces that pass the test do", "[aov][framebuffer]") {
    const Scene opaque = aovScene();
    const Camera camera = lookAt({0.2, 0.4, 1.0}, {0, 0, -5}, {0, 1, 0}, 0.9, 0.1, kInfinity);
    const Framebuffer under = renderAovs(opaque, camera, kAovAll);
    Scene scene = opaque;
    Material glass = phongMaterial({0.1f, 0.1f, 0.1f}, {0.2f, 0.2f, 0.9f}, {0, 0, 0}, 1);
    glass.alphaMode = AlphaMode::Blend;
    glass.baseColor.a = 0.5f;
    // In front of everything, wider than the view: every pixel sees it.
    addGeometry(scene, planeGeometry({0, 0, -1}, {5, 0, 0}, {0, 5, 0}), addMaterial(scene, glass));
    const Framebuffer blended = renderAovs(scene, camera, kAovAll);
    CHECK(blended.rgba32f != under.rgba32f);  // the glass is drawn
    CHECK(sameBits(blended.aovs.depth, under.aovs.depth));
    CHECK(sameBits(blended.aovs.ndcDepth, under.aovs.ndcDepth));
    CHECK(sameBits(blended.aovs.normal, under.aovs.normal));
    CHECK(sameBits(blended.aovs.position, under.aovs.position));
    CHECK(blended.aovs.instance == under.aovs.instance);
    CHECK(blended.aovs.primitive == under.aovs.primitive);
    CHECK(blended.aovs.material == under.aovs.material);

    Scene masked = opaque;
    Material cut = glass;
    cut.alphaMode = AlphaMode::Mask;
    cut.alphaCutoff = 0.25f;  // alpha 0.5 passes
    const uint32_t kept = addGeometry(masked, planeGeometry({0, 0, -1}, {5, 0, 0}, {0, 5, 0}), addMaterial(masked, cut));
    masked.instances[kept].node = 99;
    cut.alphaCutoff = 0.75f;  // fails: hides nothing
    addGeometry(masked, planeGeometry({0, 0, -0.5}, {5, 0, 0}, {0, 5, 0}), addMaterial(masked, cut));
    const Framebuffer mask = renderAovs(masked, camera, kAovInstance);
    for (size_t p = 0; p < mask.aovs.instance.size(); ++p) CHECK(mask.aovs.instance[p] == 99);
}

TEST_CASE("sceneDraws gives the node index and glTF's default material its AOV id", "[aov][framebuffer]") {
    Scene scene = aovScene();
    scene.defaultMaterial = 1;
    const std::vector<Draw> draws = sceneDraws(scene);
    REQUIRE(draws.size() == 3);
    CHECK(draws[0].instance == 10);
    CHECK(draws[0].materialId == 0);
    CHECK(draws[1].instance == 13);
    CHECK(draws[1].materialId == kAovDefaultMaterial);
    CHECK(draws[1].material == 1);  // the shader still reads the material itself
}

TEST_CASE("resizeAovs sizes the enabled AOVs, releases the others, and follows resizeFramebuffer", "[aov][framebuffer]") {
    Framebuffer fb;
    REQUIRE(resizeFramebuffer(fb, 5, 3, ColorFormat::RGBA8));
    resizeAovs(fb, kAovNormal | kAovMaterial);
    CHECK(fb.aovs.normal.size() == 45);
    CHECK(fb.aovs.material.size() == 15);
    CHECK(fb.aovs.depth.empty());
    REQUIRE(resizeFramebuffer(fb, 7, 2, ColorFormat::RGBA8));
    CHECK(fb.aovs.normal.size() == 42);
    CHECK(fb.aovs.material.size() == 14);
    resizeAovs(fb, 0);
    CHECK(fb.aovs.normal.capacity() == 0);
    CHECK(aovNamed("depth.ndc") == kAovNdcDepth);
    CHECK(aovNamed("Z") == 0);
    CHECK(std::string(aovName(kAovPrimitive)) == "primitive");
}
