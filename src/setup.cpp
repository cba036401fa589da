#include "tessera/setup.h"

#include <algorithm>
#include <cmath>

namespace tessera {

SetupParams makeSetupParams(int width, int height, bool farPlane) {
    SetupParams p;
    p.width = width;
    p.height = height;
    p.volume.guardX = 1.0 + 2.0 * kGuardBand / width;
    p.volume.guardY = 1.0 + 2.0 * kGuardBand / height;
    p.volume.farPlane = farPlane;
    return p;
}

Edge edgeFunction(const SetupTriangle& t, int k) {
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

namespace {

struct ScreenVertex {
    int32_t x, y;
    float invW, depth;
    float b1, b2;
};

// Pixel p is covered only if its centre (p + 0.5) lies within [lo, hi] (subpixels).
int firstPixel(int32_t lo) { return int((int64_t(lo) - kSubpixelScale / 2 + kSubpixelScale - 1) >> kSubpixelBits); }
int lastPixel(int32_t hi) { return int((int64_t(hi) - kSubpixelScale / 2) >> kSubpixelBits); }

ScreenVertex project(const ClipVertex& v, const SetupParams& p) {
    const double invW = 1.0 / v.position.w;
    // Clipping puts every vertex inside the guard band up to rounding; a vertex cut from an edge
    // spanning 1e7 to 1e-7 in w can still land a little outside, so the fixed-point bound of
    // setup.h is enforced here (fmax/fmin also map NaN into the band).
    const double sx = std::fmin(std::fmax((v.position.x * invW * 0.5 + 0.5) * p.width, -kGuardBand), p.width + kGuardBand);
    const double sy = std::fmin(std::fmax((0.5 - v.position.y * invW * 0.5) * p.height, -kGuardBand), p.height + kGuardBand);
    ScreenVertex s;
    s.x = int32_t(std::llround(sx * kSubpixelScale));
    s.y = int32_t(std::llround(sy * kSubpixelScale));
    s.invW = float(invW);
    s.depth = float(v.position.z * invW);
    s.b1 = float(v.b1);
    s.b2 = float(v.b2);
    return s;
}

void emit(const ScreenVertex& v0, const ScreenVertex& v1, const ScreenVertex& v2, const Draw& draw, uint32_t drawIndex,
          bool mirrored, size_t primitive, const SetupParams& p, std::vector<SetupTriangle>& out) {
    const int64_t area2 = int64_t(v1.x - v0.x) * (v2.y - v0.y) - int64_t(v2.x - v0.x) * (v1.y - v0.y);
    if (area2 == 0) return;
    // Front faces are counter-clockwise as seen in the image (area2 < 0 with y down); mirrored nodes flip it.
    const bool backFacing = (area2 > 0) != mirrored;
    if (backFacing && draw.cull == CullMode::Back) return;
    const ScreenVertex* v[3] = {&v0, &v1, &v2};
    if (area2 < 0) std::swap(v[1], v[2]);  // canonical winding: edge functions >= 0 inside
    SetupTriangle t;
    for (int k = 0; k < 3; ++k) {
        t.x[k] = v[k]->x;
        t.y[k] = v[k]->y;
        t.invW[k] = v[k]->invW;
        t.depth[k] = v[k]->depth;
        t.bary[k][0] = v[k]->b1;
        t.bary[k][1] = v[k]->b2;
    }
    const int minX = std::max(firstPixel(std::min({t.x[0], t.x[1], t.x[2]})), 0);
    const int minY = std::max(firstPixel(std::min({t.y[0], t.y[1], t.y[2]})), 0);
    const int maxX = std::min(lastPixel(std::max({t.x[0], t.x[1], t.x[2]})), p.width - 1);
    const int maxY = std::min(lastPixel(std::max({t.y[0], t.y[1], t.y[2]})), p.height - 1);
    if (minX > maxX || minY > maxY) return;  // covers no pixel centre
    t.minX = int16_t(minX);
    t.minY = int16_t(minY);
    t.maxX = int16_t(maxX);
    t.maxY = int16_t(maxY);
    t.draw = drawIndex;
    t.primitive = uint32_t(primitive);
    t.flags = backFacing ? kBackFacing : 0;
    out.push_back(t);
}

bool finite(const glm::vec4& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z) && std::isfinite(v.w);
}

}  // namespace

void setupTriangles(const Draw& draw, uint32_t drawIndex, const VertexOutput& vertices, size_t first, size_t last,
                    const SetupParams& params, std::vector<SetupTriangle>& out) {
    static constexpr double kCornerBary[3][2] = {{0, 0}, {1, 0}, {0, 1}};
    for (size_t t = first; t < last; ++t) {
        ClipVertex corner[3];
        uint32_t codes[3];
        bool usable = true;
        for (int k = 0; k < 3; ++k) {
            const uint32_t index = cornerIndex(draw.mesh, t, k);
            if (index >= vertices.clip.size() || !finite(vertices.clip[index])) {
                usable = false;  // out-of-range index or non-finite vertex: the triangle is skipped
                break;
            }
            corner[k].position = glm::dvec4(vertices.clip[index]);
            corner[k].b1 = kCornerBary[k][0];
            corner[k].b2 = kCornerBary[k][1];
            codes[k] = outcode(corner[k].position, params.volume);
        }
        if (!usable || (codes[0] & codes[1] & codes[2])) continue;
        ScreenVertex s[kMaxClipVertices];
        int count = 3;
        if ((codes[0] | codes[1] | codes[2]) == 0) {
            for (int k = 0; k < 3; ++k) s[k] = project(corner[k], params);
        } else {
            ClipVertex polygon[kMaxClipVertices];
            count = clipTriangle(corner, params.volume, polygon);
            for (int k = 0; k < count; ++k) s[k] = project(polygon[k], params);
        }
        for (int k = 1; k + 1 < count; ++k) emit(s[0], s[k], s[k + 1], draw, drawIndex, vertices.mirrored, t, params, out);
    }
}

}  // namespace tessera
