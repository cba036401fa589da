#include "tessera/setup.h"

#include <algorithm>
#include <cmath>

#include <immintrin.h>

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

namespace {

struct ScreenVertex {
    int32_t x, y;
    float invW, depth;
    float b1, b2;
};

// Pixel p is covered only if its centre (p + 0.5) lies within [lo, hi] (subpixels).
int firstPixel(int32_t lo) { return int((int64_t(lo) - kSubpixelScale / 2 + kSubpixelScale - 1) >> kSubpixelBits); }
int lastPixel(int32_t hi) { return int((int64_t(hi) - kSubpixelScale / 2) >> kSubpixelBits); }

// Round to nearest (ties to even) with SSE2's conversion: std::llround is a libm call on baseline x86-64.
int32_t roundToInt(double v) { return int32_t(_mm_cvtsd_si64(_mm_set_sd(v))); }

ScreenVertex project(const glm::dvec4& position, double b1, double b2, const SetupParams& p) {
    const double invW = 1.0 / position.w;
    // Clipping puts every vertex inside the guard band up to rounding; a vertex cut from an edge
    // spanning 1e7 to 1e-7 in w can still land a little outside, so the fixed-point bound of
    // setup.h is enforced here (written so that NaN also lands in the band).
    auto band = [](double v, double lo, double hi) {
        v = v > lo ? v : lo;
        return v < hi ? v : hi;
    };
    const double sx = band((position.x * invW * 0.5 + 0.5) * p.width, -kGuardBand, p.width + kGuardBand);
    const double sy = band((0.5 - position.y * invW * 0.5) * p.height, -kGuardBand, p.height + kGuardBand);
    ScreenVertex s;
    s.x = roundToInt(sx * kSubpixelScale);
    s.y = roundToInt(sy * kSubpixelScale);
    s.invW = float(invW);
    s.depth = float(position.z * invW);
    s.b1 = float(b1);
    s.b2 = float(b2);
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

void projectVertices(const VertexOutput& vertices, size_t begin, size_t end, const SetupParams& params, ProjectedVertex* out) {
    for (size_t i = begin; i < end; ++i) {
        const glm::vec4& clip = vertices.clip[i];
        ProjectedVertex& v = out[i];
        if (!finite(clip)) {
            v = {0, 0, 0.0f, 0.0f, kNotFinite};
            continue;
        }
        v.outcode = outcode(glm::dvec4(clip), params.volume);
        if (v.outcode != 0) continue;  // such triangles are clipped, and project their own vertices
        const ScreenVertex s = project(glm::dvec4(clip), 0, 0, params);
        v.x = s.x;
        v.y = s.y;
        v.invW = s.invW;
        v.depth = s.depth;
    }
}

void setupTriangles(const Draw& draw, uint32_t drawIndex, const VertexOutput& vertices, std::span<const ProjectedVertex> projected,
                    size_t first, size_t last, const SetupParams& params, std::vector<SetupTriangle>& out) {
    static constexpr double kCornerBary[3][2] = {{0, 0}, {1, 0}, {0, 1}};
    for (size_t t = first; t < last; ++t) {
        uint32_t index[3], codes[3];
        bool usable = true;
        for (int k = 0; k < 3; ++k) {
            index[k] = cornerIndex(draw.mesh, t, k);
            usable = usable && index[k] < projected.size() && !(projected[index[k]].outcode & kNotFinite);
            if (!usable) break;  // out-of-range index or non-finite vertex: the triangle is skipped
            codes[k] = projected[index[k]].outcode;
        }
        if (!usable || (codes[0] & codes[1] & codes[2])) continue;
        ScreenVertex s[kMaxClipVertices];
        int count = 3;
        if ((codes[0] | codes[1] | codes[2]) == 0) {
            for (int k = 0; k < 3; ++k) {
                const ProjectedVertex& v = projected[index[k]];
                s[k] = {v.x, v.y, v.invW, v.depth, float(kCornerBary[k][0]), float(kCornerBary[k][1])};
            }
        } else {
            ClipVertex corner[3], polygon[kMaxClipVertices];
            for (int k = 0; k < 3; ++k) corner[k] = {glm::dvec4(vertices.clip[index[k]]), kCornerBary[k][0], kCornerBary[k][1]};
            count = clipTriangle(corner, params.volume, polygon);
            for (int k = 0; k < count; ++k) s[k] = project(polygon[k].position, polygon[k].b1, polygon[k].b2, params);
        }
        for (int k = 1; k + 1 < count; ++k) emit(s[0], s[k], s[k + 1], draw, drawIndex, vertices.mirrored, t, params, out);
    }
}

}  // namespace tessera
