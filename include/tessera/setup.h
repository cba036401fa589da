// Setup stage: projects clipped triangles to the screen, snaps them to fixed point, culls, and
// stores what the tile stages need.
//
// Fixed point: vertex positions are 24.8 (kSubpixelBits = 8) in pixels from the top-left corner of
// the framebuffer, y down. Vertices are clipped to the guard band [-kGuardBand, size + kGuardBand],
// so |coordinate| < 2^14 px = 2^22 subpixels: edge functions are exact in int64 and the in-tile
// stepping of raster.cpp fits int32. Fill rule: top-left.
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "tessera/clip.h"
#include "tessera/vertex.h"
#include "tessera/isa.h"

namespace tessera {

inline constexpr int kSubpixelBits = 8;
inline constexpr int kSubpixelScale = 1 << kSubpixelBits;
inline constexpr int kGuardBand = 4096;
static_assert(2 * kGuardBand + 8192 <= (1 << 14), "guard band + framebuffer must stay within 2^14 px");

enum TriangleFlags : uint8_t {
    kBackFacing = 1,  // clockwise as seen in the image
};

// One screen-space triangle, in canonical winding: its edge functions are >= 0 inside.
struct SetupTriangle {
    int32_t x[3], y[3];    // snapped vertices (24.8)
    float invW[3];         // 1 / w_clip per vertex
    float depth[3];        // z_clip / w_clip per vertex (reversed-Z)
    float bary[3][2];      // (b1, b2) of each vertex in the source triangle: clipping and re-ordering
    uint32_t draw;         // index of the Draw
    uint32_t primitive;    // triangle index within the draw
    int16_t minX, minY, maxX, maxY;  // inclusive pixel bounds, inside the framebuffer
    uint8_t flags;
};

struct SetupParams {
    int width = 0, height = 0;  // framebuffer size
    ClipVolume volume;          // derived from width and height by makeSetupParams
};
SetupParams makeSetupParams(int width, int height, bool farPlane);

// A vertex projected once for all the triangles that share it.
struct ProjectedVertex {
    int32_t x, y;         // snapped (24.8); meaningful when outcode == 0
    float invW, depth;    // 1 / w_clip, z_clip / w_clip
    uint32_t outcode;     // clip.h's outcode, or kNotFinite
};
inline constexpr uint32_t kNotFinite = 1u << 31;  // a clip coordinate is NaN or infinite: the vertex is unusable

// Projects vertices [begin, end) of vertices.clip into out[begin, end).
void projectVertices(const VertexOutput& vertices, size_t begin, size_t end, const SetupParams& params, ProjectedVertex* out);

// Appends the screen triangles of triangles [first, last) of a draw to out; `projected` holds every
// vertex of the draw (projectVertices). Triangles with an out-of-range index or an unusable vertex are skipped.
void setupTriangles(const Draw& draw, uint32_t drawIndex, const VertexOutput& vertices, std::span<const ProjectedVertex> projected,
                    size_t first, size_t last, const SetupParams& params, std::vector<SetupTriangle>& out);

// Edge function k of a setup triangle (edge opposite vertex k): E(p) = a*px + b*py + c in
// subpixel units, >= 0 inside, with the top-left bias folded into c (so a pixel is covered iff E >= 0).
struct Edge {
    int32_t a, b;
    int64_t c;
};

inline namespace TESSERA_ISA_NAMESPACE {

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
ScreenBarycentrics<T> screenBarycentrics(const SetupTriangle& t) {
    constexpr double kPixel = 1.0 / kSubpixelScale;
    const int64_t area2 = int64_t(t.x[1] - t.x[0]) * (t.y[2] - t.y[0]) - int64_t(t.x[2] - t.x[0]) * (t.y[1] - t.y[0]);
    const double inverseArea = double(kSubpixelScale) * kSubpixelScale / double(area2);  // 1 / (2*area) in px^-2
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
TrianglePlanes<T> trianglePlanes(const SetupTriangle& t) {
    const ScreenBarycentrics<T> b = screenBarycentrics<T>(t);
    const T invW[3] = {T(t.invW[0]), T(t.invW[1]), T(t.invW[2])};
    const T only1[3] = {T(0), invW[1], T(0)}, only2[3] = {T(0), T(0), invW[2]};
    const T depth[3] = {T(t.depth[0]), T(t.depth[1]), T(t.depth[2])};
    return {b.x0, b.y0, planeThrough(b, only1), planeThrough(b, only2), planeThrough(b, invW), planeThrough(b, depth)};
}

}  // namespace TESSERA_ISA_NAMESPACE

}  // namespace tessera
