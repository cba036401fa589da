// Setup stage: projects clipped triangles to the screen, snaps them to fixed point, culls, and
// stores what the tile stages need.
//
// Fixed point: vertex positions are 24.8 (kSubpixelBits = 8) in pixels from the top-left corner of
// the framebuffer, y down. Vertices are clipped to the guard band [-kGuardBand, size + kGuardBand],
// so |coordinate| < 2^14 px = 2^22 subpixels: edge functions are exact in int64 and the in-tile
// stepping of the raster kernel (src/tile/raster_kernel.inl) fits int32. Fill rule: top-left.
#pragma once
#include <algorithm>
#include <cstdint>
#include <span>
#include <vector>

#include "tessera/detail/clip.h"
#include "tessera/detail/vertex.h"
#include "tessera/detail/isa.h"

namespace tessera {

inline constexpr int kSubpixelBits = 8;
inline constexpr int kSubpixelScale = 1 << kSubpixelBits;
inline constexpr int kGuardBand = 4096;
static_assert(2 * kGuardBand + 8192 <= (1 << 14), "guard band + framebuffer must stay within 2^14 px");

enum TriangleFlags : uint8_t {
    kBackFacing = 1,  // clockwise as seen in the image
    kSwapped = 2,     // canonical winding exchanged the triangle's vertices 1 and 2
    kClipped = 4,     // a piece of the source triangle cut by clipping: fan triangle fanIndex(t) of the clipped polygon
};
inline constexpr int kFanShift = 3;  // flags bits 3..5: fan index 1..kMaxClipVertices - 2

// One screen-space triangle, in canonical winding: its edge functions are >= 0 inside.
// 36 bytes, as there is one per triangle in view: the barycentrics of the vertices in the source
// triangle, the pixel bounds and (unless clipped) 1/w and depth at the vertices are derived, not
// stored (sourceBarycentrics, pixelBounds, vertexDepths).
struct SetupTriangle {
    int32_t x[3], y[3];  // snapped vertices (24.8)
    uint32_t draw;       // index of the Draw
    uint32_t primitive;  // triangle index within the draw
    uint8_t flags;       // TriangleFlags, and the fan index of a clipped triangle
    uint16_t clipped;    // kClipped: index of its VertexDepths in the `clipped` of setupTriangles' output
};
static_assert(sizeof(SetupTriangle) == 36);
static_assert(kMaxClipVertices - 2 < (1 << (8 - kFanShift)), "the fan index must fit in flags");

// 1 / w_clip and z_clip / w_clip (reversed-Z) at the vertices of a setup triangle, in its canonical
// order. An unclipped triangle takes them from its source vertices' ProjectedVertex (vertexDepths);
// only a clipped one, whose vertices are new, has them stored.
struct VertexDepths {
    float invW[3];
    float depth[3];
};

struct SetupParams {
    int width = 0, height = 0;  // framebuffer size
    ClipVolume volume;          // derived from width and height by makeSetupParams
};
SetupParams makeSetupParams(int width, int height, bool farPlane);

// A vertex projected once for all the triangles that share it. 16 bytes: x fits 24 bits because
// |x| < 2^22 subpixels (guard band), which leaves 8 bits for the outcode.
struct ProjectedVertex {
    int32_t x : 24;        // snapped (24.8); meaningful when outcode == 0
    uint32_t outcode : 8;  // clip.h's outcode, or kNotFinite
    int32_t y;
    float invW, depth;  // 1 / w_clip, z_clip / w_clip
};
static_assert(sizeof(ProjectedVertex) == 16);
inline constexpr uint32_t kNotFinite = 1u << 7;  // a clip coordinate is NaN or infinite: the vertex is unusable

// Transforms vertices [begin, end) of draw to clip space (clipPosition) and projects them into out[begin, end).
void projectVertices(const Draw& draw, const VertexOutput& vertices, size_t begin, size_t end,
                     const SetupParams& params, ProjectedVertex* out);

// Appends the screen triangles of triangles [first, last) of a draw to out, and the VertexDepths of
// those cut by clipping to clipped (at most 65536: SetupTriangle::clipped); `projected` holds every
// vertex of the draw (projectVertices). Triangles with an out-of-range index or an unusable vertex are
// skipped; returns how many.
uint32_t setupTriangles(const Draw& draw, uint32_t drawIndex, const VertexOutput& vertices,
                        std::span<const ProjectedVertex> projected, size_t first, size_t last,
                        const SetupParams& params, std::vector<SetupTriangle>& out, std::vector<VertexDepths>& clipped);

// sourceBarycentrics of a clipped triangle: the same clip as setupTriangles' again (against vertices.volume),
// in IEEE arithmetic whatever the caller's FTZ/DAZ mode (the tile stages flush denormals, setup does not).
void clippedBarycentrics(const Draw& draw, const VertexOutput& vertices, const SetupTriangle& t, float (&bary)[3][2]);

// Edge function k of a setup triangle (edge opposite vertex k): E(p) = a*px + b*py + c in
// subpixel units, >= 0 inside, with the top-left bias folded into c (so a pixel is covered iff E >= 0).
struct Edge {
    int32_t a, b;
    int64_t c;
};

inline namespace TESSERA_ISA_NAMESPACE {

inline int fanIndex(const SetupTriangle& t) { return t.flags >> kFanShift; }

// The barycentrics (b1, b2) of each vertex of t in its source triangle: the corners, permuted by the
// winding, unless clipping cut t from it.
inline void sourceBarycentrics(const Draw& draw, const VertexOutput& vertices, const SetupTriangle& t,
                               float (&bary)[3][2]) {
    if (t.flags & kClipped) return clippedBarycentrics(draw, vertices, t, bary);
    const bool swapped = (t.flags & kSwapped) != 0;
    bary[0][0] = bary[0][1] = 0.0f;
    bary[1][0] = bary[2][1] = swapped ? 0.0f : 1.0f;
    bary[1][1] = bary[2][0] = swapped ? 1.0f : 0.0f;
}

// The VertexDepths of t: `projected` and `clipped` are those its draw and setupTriangles call used.
inline VertexDepths vertexDepths(const Mesh& mesh, std::span<const ProjectedVertex> projected,
                                 std::span<const VertexDepths> clipped, const SetupTriangle& t) {
    if (t.flags & kClipped) return clipped[t.clipped];
    const bool swapped = (t.flags & kSwapped) != 0;
    VertexDepths d;
    for (int k = 0; k < 3; ++k) {
        const ProjectedVertex& v =
            projected[cornerIndex(mesh, t.primitive, swapped && k > 0 ? 3 - k : k)];  // emit's order
        d.invW[k] = v.invW;
        d.depth[k] = v.depth;
    }
    return d;
}

// Pixel p is covered only if its centre (p + 0.5) lies within [lo, hi] (subpixels).
inline int firstPixel(int32_t lo) {
    return int((int64_t(lo) - kSubpixelScale / 2 + kSubpixelScale - 1) >> kSubpixelBits);
}
inline int lastPixel(int32_t hi) { return int((int64_t(hi) - kSubpixelScale / 2) >> kSubpixelBits); }

// Inclusive pixel bounds of a triangle: the pixel centres within its vertex box, clamped to a
// width x height target. Empty (min > max) when no centre is inside.
struct PixelBounds {
    int minX, minY, maxX, maxY;
};
inline PixelBounds pixelBounds(const int32_t (&x)[3], const int32_t (&y)[3], int width, int height) {
    return {std::max(firstPixel(std::min({x[0], x[1], x[2]})), 0),
            std::max(firstPixel(std::min({y[0], y[1], y[2]})), 0),
            std::min(lastPixel(std::max({x[0], x[1], x[2]})), width - 1),
            std::min(lastPixel(std::max({y[0], y[1], y[2]})), height - 1)};
}
inline PixelBounds pixelBounds(const SetupTriangle& t, int width, int height) {
    return pixelBounds(t.x, t.y, width, height);
}

inline Edge edgeFunction(const SetupTriangle& t, int k) {
    const int a = (k + 1) % 3, b = (k + 2) % 3;  // edge a -> b, opposite vertex k
    Edge e;
    e.a = t.y[a] - t.y[b];
    e.b = t.x[b] - t.x[a];
    e.c = -(int64_t(e.a) * t.x[a] + int64_t(e.b) * t.y[a]);
    // Top-left rule (y down, canonical winding): a left edge has a > 0, a top edge a == 0 and b > 0.
    // Other edges exclude pixel centres exactly on them.
    const bool topLeft = e.a > 0 || (e.a == 0 && e.b > 0);
    if (!topLeft) e.c -= 1;
    return e;
}

// A quantity that is affine in screen space: value(x, y) = at0 + dx*(x - x0) + dy*(y - y0),
// with (x0, y0) the triangle's vertex 0 in pixels.
template <class T>
struct Plane {
    T at0, dx, dy;
    T operator()(T ox, T oy) const { return at0 + dx * ox + dy * oy; }  // ox = x - x0, oy = y - y0
};

// The screen-space barycentrics s_k of a triangle as planes from vertex 0 (s_0 = 1 there).
template <class T>
struct ScreenBarycentrics {
    T x0, y0;  // vertex 0, pixels
    Plane<T> s[3];
};

template <class T>
ScreenBarycentrics<T> screenBarycentrics(const SetupTriangle& t, double inverseArea) {
    constexpr double kPixel = 1.0 / kSubpixelScale;
    ScreenBarycentrics<T> b;
    b.x0 = T(t.x[0] * kPixel);
    b.y0 = T(t.y[0] * kPixel);
    for (int k = 0; k < 3; ++k) {
        const int k1 = (k + 1) % 3, k2 = (k + 2) % 3;
        b.s[k].at0 = T(k == 0 ? 1 : 0);
        b.s[k].dx = T(double(t.y[k1] - t.y[k2]) * kPixel * inverseArea);
        b.s[k].dy = T(double(t.x[k2] - t.x[k1]) * kPixel * inverseArea);
    }
    return b;
}

// 1 / (2 * area) of t in px^-2 (the division screenBarycentrics needs).
inline double inverseDoubleArea(const SetupTriangle& t) {
    const int64_t area2 = int64_t(t.x[1] - t.x[0]) * (t.y[2] - t.y[0]) - int64_t(t.x[2] - t.x[0]) * (t.y[1] - t.y[0]);
    return double(kSubpixelScale) * kSubpixelScale / double(area2);
}

template <class T>
ScreenBarycentrics<T> screenBarycentrics(const SetupTriangle& t) {
    return screenBarycentrics<T>(t, inverseDoubleArea(t));
}

// The affine plane taking value[k] at vertex k.
template <class T>
Plane<T> planeThrough(const ScreenBarycentrics<T>& b, const T (&value)[3]) {
    Plane<T> p{};
    for (int k = 0; k < 3; ++k) {
        p.at0 += value[k] * b.s[k].at0;
        p.dx += value[k] * b.s[k].dx;
        p.dy += value[k] * b.s[k].dy;
    }
    return p;
}

// The planes that perspective-correct interpolation needs, in float (fast path) or double (reference):
// q1 = s1/w1, q2 = s2/w2 and q = sum(s_k/w_k) = 1/w for the screen-space barycentrics s_k,
// and the reversed-Z depth.
template <class T>
struct TrianglePlanes {
    T x0, y0;  // vertex 0, pixels
    Plane<T> q1, q2, q, depth;
};

template <class T>
TrianglePlanes<T> trianglePlanes(const ScreenBarycentrics<T>& b, const VertexDepths& d) {
    const T invW[3] = {T(d.invW[0]), T(d.invW[1]), T(d.invW[2])};
    const T only1[3] = {T(0), invW[1], T(0)}, only2[3] = {T(0), T(0), invW[2]};
    const T depth[3] = {T(d.depth[0]), T(d.depth[1]), T(d.depth[2])};
    return {b.x0, b.y0, planeThrough(b, only1), planeThrough(b, only2), planeThrough(b, invW), planeThrough(b, depth)};
}
template <class T>
TrianglePlanes<T> trianglePlanes(const SetupTriangle& t, const VertexDepths& d) {
    return trianglePlanes(screenBarycentrics<T>(t), d);
}

}  // namespace TESSERA_ISA_NAMESPACE

}  // namespace tessera
