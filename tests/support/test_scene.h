// Shared helpers of the rasterization-core tests: exact cameras, test shaders, per-triangle
// coverage counting, and small mesh generators. Everything here goes through the public API.
#pragma once
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <span>
#include <stdexcept>
#include <vector>

#include <glm/glm.hpp>

#include "tessera/camera.h"
#include "tessera/framebuffer.h"
#include "tessera/render.h"
#include "tessera/detail/setup.h"
#include "tessera/detail/shade.h"
#include "tessera/detail/vertex.h"

namespace tessera::test {

// Bit-for-bit equality of two images (or depth buffers), -0 and NaN payloads included.
inline bool sameBits(std::span<const float> a, std::span<const float> b) {
    return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) ==
                                                     0);  // (memcmp takes no null pointer)
}

// A camera at the origin looking down -Z with a 90 degree vertical field of view. A world point
// (X, Y, -height/2) lands exactly on screen pixel coordinates (width/2 + X, height/2 - Y), so
// vertices built with pixelPoint() sit on exact subpixel positions (24.8) when px, py are multiples
// of 1/256.
inline Camera pixelCamera(double znear = 0.5, double zfar = kInfinity) {
    Camera c;
    c.yfov = 2.0 * std::atan(1.0);
    c.znear = znear;
    c.zfar = zfar;
    return c;
}
inline glm::vec3 pixelPoint(double px, double py, int width, int height) {
    return glm::vec3(float(px - width / 2.0), float(height / 2.0 - py), float(-height / 2.0));
}
// The same screen point pushed to view depth `depth` (same pixel, different w).
inline glm::vec3 pixelPointAtDepth(double px, double py, int width, int height, double depth) {
    const double s = depth / (height / 2.0);
    return glm::vec3(float((px - width / 2.0) * s), float((height / 2.0 - py) * s), float(-depth));
}

// Writes (1 + primitive, 1 + draw, backFacing, 0.5) into an RGBA32F target: alpha 0.5 marks
// coverage, the background is (0, 0, 0, 1).
struct IdShader {
    using Scalar = float;
    static constexpr uint32_t kVaryings = 0;
    void shade(const Fragments<float>& f, ColorBatch& out) const {
        for (int lane = 0; lane < kBatchLanes; ++lane) {
            if (!(f.mask >> lane & 1)) continue;
            out.rgba[0][lane] = float(f.triangleOf(lane).primitive + 1);
            out.rgba[1][lane] = float(f.triangleOf(lane).draw + 1);
            out.rgba[2][lane] = (f.backFacing >> lane & 1) ? 1.0f : 0.0f;
            out.rgba[3][lane] = 0.5f;
        }
    }
};

// Writes the interpolated world position and u.
struct PositionShader {
    using Scalar = float;
    static constexpr uint32_t kVaryings = kVaryPosition | kVaryUV;
    void shade(const Fragments<float>& f, ColorBatch& out) const {
        for (int lane = 0; lane < kBatchLanes; ++lane) {
            for (int c = 0; c < 3; ++c) out.rgba[c][lane] = f.position[c][lane];
            out.rgba[3][lane] = f.uv[0][lane];
        }
    }
};

// The same through the double-precision reference path of the shade stage.
struct PositionShaderDouble {
    using Scalar = double;
    static constexpr uint32_t kVaryings = kVaryPosition | kVaryUV;
    void shade(const Fragments<double>& f, ColorBatch& out) const {
        for (int lane = 0; lane < kBatchLanes; ++lane) {
            for (int c = 0; c < 3; ++c) out.rgba[c][lane] = float(f.position[c][lane]);
            out.rgba[3][lane] = float(f.uv[0][lane]);
        }
    }
};

// Writes the interpolated (u, v), the interpolated normal's x, and 0.5.
struct UVShader {
    using Scalar = float;
    static constexpr uint32_t kVaryings = kVaryUV | kVaryNormal;
    void shade(const Fragments<float>& f, ColorBatch& out) const {
        for (int lane = 0; lane < kBatchLanes; ++lane) {
            out.rgba[0][lane] = f.uv[0][lane];
            out.rgba[1][lane] = f.uv[1][lane];
            out.rgba[2][lane] = f.normal[0][lane];
            out.rgba[3][lane] = 0.5f;
        }
    }
};

inline bool covered(const Framebuffer& fb, int x, int y) {
    return fb.rgba32f[(size_t(y) * size_t(fb.width) + size_t(x)) * 4 + 3] == 0.5f;
}
inline const float* pixel(const Framebuffer& fb, int x, int y) {
    return &fb.rgba32f[(size_t(y) * size_t(fb.width) + size_t(x)) * 4];
}

inline Framebuffer makeTarget(int width, int height) {
    Framebuffer fb;
    if (!resizeFramebuffer(fb, width, height, ColorFormat::RGBA32F)) throw std::invalid_argument("makeTarget: size");
    return fb;
}

template <class Shader>
void renderOne(Renderer& renderer, const Camera& camera, const Draw& draw, const Shader& shader, Framebuffer& fb) {
    render(renderer, camera, std::span<const Draw>(&draw, 1), shader, fb);
}

// A triangle list owned by the test.
struct TriangleSoup {
    std::vector<glm::vec3> positions;
    std::vector<uint32_t> indices;
    size_t triangleCount() const { return indices.size() / 3; }
    Mesh mesh() const { return Mesh{.positions = positions, .indices = indices}; }
};

// Per-pixel number of triangles of `soup` covering the pixel: each triangle is rendered alone (the
// visibility buffer keeps only the nearest fragment) and the coverage masks are summed.
inline std::vector<int> coverageCounts(Renderer& renderer, const Camera& camera, const TriangleSoup& soup, int width,
                                       int height, CullMode cull = CullMode::None) {
    std::vector<int> counts(size_t(width) * size_t(height), 0);
    Framebuffer fb = makeTarget(width, height);
    for (size_t t = 0; t < soup.triangleCount(); ++t) {
        Draw draw;
        draw.mesh =
            Mesh{.positions = soup.positions, .indices = std::span<const uint32_t>(soup.indices).subspan(3 * t, 3)};
        draw.cull = cull;
        renderOne(renderer, camera, draw, IdShader{}, fb);
        for (int y = 0; y < height; ++y)
            for (int x = 0; x < width; ++x) counts[size_t(y) * size_t(width) + size_t(x)] += covered(fb, x, y) ? 1 : 0;
    }
    return counts;
}

// Exact top-left coverage of an axis-aligned rectangle [x0, x1) x [y0, y1) in pixels (y down):
// a pixel centre on the left or top side is inside, on the right or bottom side outside.
inline bool rectangleCovers(double x0, double y0, double x1, double y1, int x, int y) {
    const double cx = x + 0.5, cy = y + 0.5;
    return cx >= x0 && cx < x1 && cy >= y0 && cy < y1;
}

// Random point on the subpixel grid in [lo, hi] pixels.
inline double randomSubpixel(std::mt19937& rng, double lo, double hi) {
    std::uniform_int_distribution<int64_t> d(int64_t(std::ceil(lo * kSubpixelScale)),
                                             int64_t(std::floor(hi * kSubpixelScale)));
    return double(d(rng)) / kSubpixelScale;
}

}  // namespace tessera::test
