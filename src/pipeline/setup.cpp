#include "tessera/detail/setup.h"

#include "tessera/detail/scheduler.h"
#include "tessera/detail/simd.h"

#include <algorithm>
#include <cmath>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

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
};

// Round to nearest, ties to even (the default rounding mode): SSE2's conversion on x86-64, where
// std::llrint is a libm call at the baseline level; elsewhere llrint, one instruction on aarch64.
#if defined(__x86_64__)
int32_t roundToInt(double v) { return int32_t(_mm_cvtsd_si64(_mm_set_sd(v))); }
#else
int32_t roundToInt(double v) { return int32_t(std::llrint(v)); }
#endif

// Inlined: a call per vertex costs more than the projection itself.
TESSERA_INLINE ScreenVertex project(const glm::dvec4& position, const SetupParams& p) {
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
    return s;
}

// Emits fan triangle `fan` (vertices 0, fan, fan + 1) of polygon s; `clipped`: s was cut by clipping.
void emit(const ScreenVertex* s, int fan, bool clipped, const Draw& draw, uint32_t drawIndex, bool mirrored,
          size_t primitive, const SetupParams& p, std::vector<SetupTriangle>& out,
          std::vector<VertexDepths>& clippedDepths) {
    const ScreenVertex &v0 = s[0], &v1 = s[fan], &v2 = s[fan + 1];
    const int64_t area2 = int64_t(v1.x - v0.x) * (v2.y - v0.y) - int64_t(v2.x - v0.x) * (v1.y - v0.y);
    if (area2 == 0) return;
    // Front faces are counter-clockwise as seen in the image (area2 < 0 with y down); mirrored nodes flip it.
    const bool backFacing = (area2 > 0) != mirrored;
    if (backFacing && draw.cull == CullMode::Back) return;
    const ScreenVertex* v[3] = {&v0, &v1, &v2};
    const bool swapped = area2 < 0;
    if (swapped) std::swap(v[1], v[2]);  // canonical winding: edge functions >= 0 inside
    SetupTriangle t;
    for (int k = 0; k < 3; ++k) {
        t.x[k] = v[k]->x;
        t.y[k] = v[k]->y;
    }
    const PixelBounds b = pixelBounds(t, p.width, p.height);
    if (b.minX > b.maxX || b.minY > b.maxY) return;  // covers no pixel centre
    t.draw = drawIndex;
    t.primitive = uint32_t(primitive);
    t.flags = uint8_t((backFacing ? kBackFacing : 0) | (swapped ? kSwapped : 0) |
                      (clipped ? kClipped | fan << kFanShift : 0));
    t.clipped = 0;
    if (clipped) {  // an unclipped triangle's are those of its ProjectedVertex (vertexDepths)
        t.clipped = uint16_t(clippedDepths.size());
        VertexDepths& d = clippedDepths.emplace_back();
        for (int k = 0; k < 3; ++k) {
            d.invW[k] = v[k]->invW;
            d.depth[k] = v[k]->depth;
        }
    }
    out.push_back(t);
}

// The source triangle's corners in clip space with their barycentrics, as setup clips them.
void clipCorners(const Draw& draw, const VertexOutput& vertices, const uint32_t (&index)[3], ClipVertex (&corner)[3]) {
    static constexpr double kCornerBary[3][2] = {{0, 0}, {1, 0}, {0, 1}};
    for (int k = 0; k < 3; ++k)
        corner[k] = {glm::dvec4(clipPosition(vertices, draw.mesh.positions[index[k]])), kCornerBary[k][0],
                     kCornerBary[k][1]};
}

bool finite(const glm::vec4& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z) && std::isfinite(v.w);
}

}  // namespace

void projectVertices(const Draw& draw, const VertexOutput& vertices, size_t begin, size_t end,
                     const SetupParams& params, ProjectedVertex* out) {
    for (size_t i = begin; i < end; ++i) {
        const glm::vec4 clip = clipPosition(vertices, draw.mesh.positions[i]);
        if (!finite(clip)) {
            out[i] = {0, kNotFinite, 0, 0.0f, 0.0f};
            continue;
        }
        const uint32_t code = outcode(glm::dvec4(clip), params.volume);
        if (code != 0) {  // such triangles are clipped, and project their own vertices
            out[i] = {0, code, 0, 0.0f, 0.0f};
            continue;
        }
        const ScreenVertex s = project(glm::dvec4(clip), params);
        out[i] = {s.x, 0, s.y, s.invW, s.depth};
    }
}

uint32_t setupTriangles(const Draw& draw, uint32_t drawIndex, const VertexOutput& vertices,
                        std::span<const ProjectedVertex> projected, size_t first, size_t last,
                        const SetupParams& params, std::vector<SetupTriangle>& out,
                        std::vector<VertexDepths>& clipped) {
    uint32_t skipped = 0;
    for (size_t t = first; t < last; ++t) {
        uint32_t index[3], codes[3];
        bool usable = true;
        for (int k = 0; k < 3; ++k) {
            index[k] = cornerIndex(draw.mesh, t, k);
            usable = usable && index[k] < projected.size() && !(projected[index[k]].outcode & kNotFinite);
            if (!usable) break;  // out-of-range index or non-finite vertex: the triangle is skipped
            codes[k] = projected[index[k]].outcode;
        }
        skipped += !usable;
        if (!usable || (codes[0] & codes[1] & codes[2])) continue;
        ScreenVertex s[kMaxClipVertices];
        int count = 3;
        const bool cut = (codes[0] | codes[1] | codes[2]) != 0;
        if (!cut) {
            for (int k = 0; k < 3; ++k) {
                const ProjectedVertex& v = projected[index[k]];
                s[k] = {v.x, v.y, v.invW, v.depth};
            }
        } else {
            ClipVertex corner[3], polygon[kMaxClipVertices];
            clipCorners(draw, vertices, index, corner);
            count = clipTriangle(corner, params.volume, polygon);
            for (int k = 0; k < count; ++k) s[k] = project(polygon[k].position, params);
        }
        for (int k = 1; k + 1 < count; ++k)
            emit(s, k, cut, draw, drawIndex, vertices.mirrored, t, params, out, clipped);
    }
    return skipped;
}

void clippedBarycentrics(const Draw& draw, const VertexOutput& vertices, const SetupTriangle& t, float (&bary)[3][2]) {
    const DenormalsAreZero ieee(false);  // the tile stages flush denormals; setupTriangles' clip did not
    uint32_t index[3];
    for (int k = 0; k < 3; ++k) index[k] = cornerIndex(draw.mesh, t.primitive, k);
    ClipVertex corner[3], polygon[kMaxClipVertices];
    clipCorners(draw, vertices, index, corner);
    clipTriangle(corner, vertices.volume, polygon);
    int vertex[3] = {0, fanIndex(t), fanIndex(t) + 1};  // emit's fan triangle
    if (t.flags & kSwapped) std::swap(vertex[1], vertex[2]);
    for (int k = 0; k < 3; ++k) {
        bary[k][0] = float(polygon[vertex[k]].b1);
        bary[k][1] = float(polygon[vertex[k]].b2);
    }
}

}  // namespace tessera
