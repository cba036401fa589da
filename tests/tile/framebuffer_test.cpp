// Framebuffer stage: storage and the 8-bit encoding.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "support/scenes.h"
#include "support/test_scene.h"
#include "tessera/framebuffer.h"

using namespace tessera;

namespace {

float floatFromBits(uint32_t bits) {
    float f;
    std::memcpy(&f, &bits, sizeof f);
    return f;
}

// Exact check: the product of a float and 255 is exact in double (24 + 8 bits).
bool isNearest(float value, uint8_t encoded) {
    const double exact = double(value) * 255.0;
    return std::abs(double(encoded) - exact) <= 0.5;
}

}  // namespace

TEST_CASE("encodeUnorm8 clamps, maps NaN to 0 and rounds to nearest", "[framebuffer]") {
    CHECK(encodeUnorm8(0.0f) == 0);
    CHECK(encodeUnorm8(-0.0f) == 0);
    CHECK(encodeUnorm8(1.0f) == 255);
    CHECK(encodeUnorm8(-1.0f) == 0);
    CHECK(encodeUnorm8(2.0f) == 255);
    CHECK(encodeUnorm8(std::numeric_limits<float>::infinity()) == 255);
    CHECK(encodeUnorm8(-std::numeric_limits<float>::infinity()) == 0);
    CHECK(encodeUnorm8(std::numeric_limits<float>::quiet_NaN()) == 0);
    CHECK(encodeUnorm8(-std::numeric_limits<float>::quiet_NaN()) == 0);
    CHECK(encodeUnorm8(std::numeric_limits<float>::denorm_min()) == 0);
    CHECK(encodeUnorm8(std::nextafter(1.0f, 0.0f)) == 255);
    for (int k = 0; k < 256; ++k) {
        CHECK(encodeUnorm8(float(k) / 255.0f) == k);
        // Just below and above the decision point between k and k + 1.
        const float tie = float((k + 0.5) / 255.0);
        const float below = std::nextafter(float((k + 0.5) / 255.0 - 1e-6), 0.0f);
        if (k < 255) {
            CHECK(encodeUnorm8(below) == k);
            CHECK(isNearest(tie, encodeUnorm8(tie)));
        }
    }
}

TEST_CASE("encodeUnorm8 is round-to-nearest for every float near a decision point", "[framebuffer]") {
    // All floats within 4096 ulps of each k + 1/2 decision point, and a strided sweep of [0, 1].
    int failures = 0;
    for (int k = 0; k < 255; ++k) {
        const float centre = float((k + 0.5) / 255.0);
        uint32_t bits;
        std::memcpy(&bits, &centre, sizeof bits);
        for (uint32_t b = bits - 4096; b <= bits + 4096; ++b) {
            const float v = floatFromBits(b);
            if (!isNearest(v, encodeUnorm8(v)) && ++failures < 5)
                FAIL_CHECK("value " << v << " -> " << int(encodeUnorm8(v)));
        }
    }
    for (uint32_t b = 0; b <= 0x3f800000u; b += 997) {
        const float v = floatFromBits(b);
        if (!isNearest(v, encodeUnorm8(v)) && ++failures < 5)
            FAIL_CHECK("value " << v << " -> " << int(encodeUnorm8(v)));
    }
    CHECK(failures == 0);
}

TEST_CASE("resizeFramebuffer accepts [1, kMaxFramebufferSize] and rejects other sizes", "[framebuffer]") {
    Framebuffer fb;
    REQUIRE(resizeFramebuffer(fb, 3, 2, ColorFormat::RGBA8));
    CHECK(fb.width == 3);
    CHECK(fb.height == 2);
    CHECK(fb.rgba8.size() == 3 * 2 * 4);
    CHECK(fb.rgba32f.empty());
    CHECK(fb.depth.size() == 6);

    REQUIRE(resizeFramebuffer(fb, 5, 7, ColorFormat::RGBA32F));
    CHECK(fb.rgba32f.size() == 5 * 7 * 4);
    CHECK(fb.rgba8.empty());
    CHECK(fb.depth.size() == 35);

    // Without depth output the depth buffer is released; with it again, it is back.
    REQUIRE(resizeFramebuffer(fb, 5, 7, ColorFormat::RGBA8, DepthOutput::Discard));
    CHECK(fb.rgba8.size() == 5 * 7 * 4);
    CHECK(fb.depth.empty());
    CHECK(fb.depth.capacity() == 0);
    REQUIRE(resizeFramebuffer(fb, 5, 7, ColorFormat::RGBA8));
    CHECK(fb.depth.size() == 35);

    // Every buffer starts on a 64-byte cache line (malloc gives 16-byte offsets at these sizes).
    for (ColorFormat format : {ColorFormat::RGBA8, ColorFormat::RGBA32F}) {
        REQUIRE(resizeFramebuffer(fb, 1920, 1080, format));
        const void* colour =
            format == ColorFormat::RGBA8 ? static_cast<const void*>(fb.rgba8.data()) : fb.rgba32f.data();
        CHECK(reinterpret_cast<uintptr_t>(colour) % 64 == 0);
        CHECK(reinterpret_cast<uintptr_t>(fb.depth.data()) % 64 == 0);
    }

    REQUIRE(resizeFramebuffer(fb, 1, 1, ColorFormat::RGBA8));
    REQUIRE(resizeFramebuffer(fb, kMaxFramebufferSize, 1, ColorFormat::RGBA8));
    REQUIRE(resizeFramebuffer(fb, 1, kMaxFramebufferSize, ColorFormat::RGBA8));

    // Rejected sizes leave the framebuffer as it was.
    REQUIRE(resizeFramebuffer(fb, 4, 4, ColorFormat::RGBA8));
    const int bad[][2] = {{0, 4},
                          {4, 0},
                          {-1, 4},
                          {4, -1},
                          {kMaxFramebufferSize + 1, 4},
                          {4, kMaxFramebufferSize + 1},
                          {std::numeric_limits<int>::max(), 4},
                          {std::numeric_limits<int>::min(), std::numeric_limits<int>::min()}};
    for (const auto& size : bad) {
        INFO("size " << size[0] << " x " << size[1]);
        CHECK_FALSE(resizeFramebuffer(fb, size[0], size[1], ColorFormat::RGBA32F));
        CHECK(fb.width == 4);
        CHECK(fb.height == 4);
        CHECK(fb.format == ColorFormat::RGBA8);
        CHECK(fb.rgba8.size() == 64);
        CHECK(fb.depth.size() == 16);
    }
}

namespace {
struct ConstantShader {
    using Scalar = float;
    static constexpr uint32_t kVaryings = 0;
    void shade(const Fragments<float>&, ColorBatch& out) const {
        const float c[4] = {0.25f, 1.5f, -0.5f, std::numeric_limits<float>::quiet_NaN()};
        for (int k = 0; k < 4; ++k)
            for (int lane = 0; lane < kBatchLanes; ++lane) out.rgba[k][lane] = c[k];
    }
};
}  // namespace

TEST_CASE("an RGBA8 target receives the clamped, rounded shader colour and the background elsewhere",
          "[framebuffer][render]") {
    // Width 70: partial tiles on both axes, rows off the 64-byte lines (ordinary stores). Width 144: rows
    // of whole lines, written with streaming stores, with a 16-pixel partial tile and empty tiles.
    const int w = GENERATE(70, 144), h = 66;
    INFO("width " << w);
    Framebuffer fb;
    REQUIRE(resizeFramebuffer(fb, w, h, ColorFormat::RGBA8));
    // A rectangle [10, 50) x [20, 60) from two triangles on exact pixel positions.
    const glm::vec3 p[4] = {test::pixelPoint(10, 20, w, h), test::pixelPoint(50, 20, w, h),
                            test::pixelPoint(50, 60, w, h), test::pixelPoint(10, 60, w, h)};
    const glm::vec3 positions[6] = {p[0], p[3], p[2], p[0], p[2], p[1]};  // counter-clockwise in the image
    Draw draw;
    draw.mesh.positions = positions;
    Renderer renderer(1);
    test::renderOne(renderer, test::pixelCamera(), draw, ConstantShader{}, fb);
    int inside = 0;
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            const uint8_t* c = &fb.rgba8[(size_t(y) * w + x) * 4];
            const bool in = test::rectangleCovers(10, 20, 50, 60, x, y);
            inside += in;
            if (in) {
                REQUIRE(int(c[0]) == 64);  // 0.25 * 255 = 63.75
                REQUIRE(int(c[1]) == 255);
                REQUIRE(int(c[2]) == 0);
                REQUIRE(int(c[3]) == 0);  // NaN -> 0
                REQUIRE(fb.depth[size_t(y) * w + x] > 0.0f);
            } else {
                REQUIRE(int(c[0]) == 0);
                REQUIRE(int(c[1]) == 0);
                REQUIRE(int(c[2]) == 0);
                REQUIRE(int(c[3]) == 255);
                REQUIRE(fb.depth[size_t(y) * w + x] == 0.0f);
            }
        }
    }
    CHECK(inside == 40 * 40);
}

TEST_CASE("the RGBA8 resolve of the Phong kernels rounds like encodeUnorm8, decision points included",
          "[framebuffer][isa]") {
    // One pixel-sized emissive quad per pixel and no lights: the shaded colour is exactly the emissive
    // value, so the bytes show the lane encoder of the instruction set in use (TESSERA_ISA).
    std::vector<float> values;
    for (int k = 0; k < 255; ++k) {
        const float centre = float((k + 0.5) / 255.0);
        uint32_t bits;
        std::memcpy(&bits, &centre, sizeof bits);
        for (uint32_t b = bits - 2; b <= bits + 2; ++b) values.push_back(floatFromBits(b));
    }
    for (float v : {0.0f, 1.0f, -0.5f, 2.0f, 1e30f, -1e-30f}) values.push_back(v);
    for (uint32_t b = 0; values.size() < 64 * 32 * 3; b += 0x3f800000u / 4000) values.push_back(floatFromBits(b));
    const int w = 64, h = 32;
    Scene scene;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const size_t i = (size_t(y) * w + size_t(x)) * 3;
            const uint32_t m =
                test::addMaterial(scene, test::phongMaterial(glm::vec3(0.0f), glm::vec3(0.0f), glm::vec3(0.0f), 1.0f,
                                                             {values[i], values[i + 1], values[i + 2]}));
            test::addGeometry(
                scene,
                test::planeGeometry(glm::dvec3(test::pixelPoint(x + 0.5, y + 0.5, w, h)), {0.5, 0, 0}, {0, 0.5, 0}), m);
        }
    const Framebuffer fb = test::renderImage(scene, test::pixelCamera(), w, h, PhongOptions{}, ColorFormat::RGBA8);
    INFO("instruction set " << phongIsaName());
    int wrong = 0;
    for (int p = 0; p < w * h; ++p)
        for (int c = 0; c < 3; ++c) {
            const float v = values[size_t(p) * 3 + size_t(c)];
            if (fb.rgba8[size_t(p) * 4 + size_t(c)] != encodeUnorm8(v) && ++wrong < 5)
                FAIL_CHECK("value " << v << " -> " << int(fb.rgba8[size_t(p) * 4 + size_t(c)]));
        }
    CHECK(wrong == 0);
}

TEST_CASE("encodeSrgb8 follows IEC 61966-2-1: every code's linear value encodes back to it", "[framebuffer]") {
    // Decoding, from the standard: c / 12.92 up to 0.04045, ((c + 0.055) / 1.055)^2.4 above.
    for (int k = 0; k < 256; ++k) {
        const double c = k / 255.0;
        const double linear = c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
        INFO(k);
        CHECK(int(tessera::encodeSrgb8(float(linear))) == k);
    }
    CHECK(tessera::encodeSrgb8(0.5f) == 188);  // 1.055 * 0.5^(1/2.4) - 0.055 = 0.7354 -> 187.5 -> 188
    CHECK(tessera::encodeSrgb8(-1.0f) == 0);
    CHECK(tessera::encodeSrgb8(2.0f) == 255);
    CHECK(tessera::encodeSrgb8(std::numeric_limits<float>::quiet_NaN()) == 0);
    CHECK(tessera::encodeSrgb8(std::numeric_limits<float>::infinity()) == 255);
}
