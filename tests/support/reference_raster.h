// Independent reference rasterizers for the tests:
//  - refClipFromWorld: the camera.h conventions written out again (view = inverse pose, reversed-Z
//    perspective), in double;
//  - ReferenceRasterizer: clips a triangle against the near (and far) plane in homogeneous space in
//    double, projects it and classifies each pixel centre as inside / outside / ambiguous (within
//    `margin` pixels of an edge) with double-precision edge functions. No guard band, no fixed point;
//  - topLeftCovers: the top-left fill rule in exact integer arithmetic on 24.8 vertices.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "tessera/camera.h"

namespace tessera::test {

// Clip space of camera.h, computed independently of src/camera.cpp.
inline glm::dmat4 refClipFromWorld(const Camera& camera, double aspect) {
    glm::dmat4 pose = camera.worldFromView;
    for (int c = 0; c < 3; ++c) {
        const glm::dvec3 axis(pose[c]);
        pose[c] = glm::dvec4(axis / glm::length(axis), 0.0);
    }
    const glm::dmat4 view = glm::inverse(pose);
    const double f = 1.0 / std::tan(camera.yfov / 2);
    const double n = camera.znear, fa = camera.zfar;
    // Rows of the projection: x' = f/aspect * x, y' = f * y, w' = -z,
    // z' = n (infinite) or chosen so that z'/w' is 1 at w' = n and 0 at w' = far.
    glm::dmat4 proj(0.0);
    proj[0][0] = f / aspect;
    proj[1][1] = f;
    proj[2][3] = -1.0;
    if (std::isinf(fa)) {
        proj[3][2] = n;
    } else {
        // z'/w' = A + B/w' : A + B/n = 1, A + B/fa = 0  ->  B = n*fa/(fa-n), A = -n/(fa-n); z' = A*w' + B, w' = -z
        proj[2][2] = n / (fa - n);
        proj[3][2] = n * fa / (fa - n);
    }
    return proj * view;
}

enum class RefCoverage : uint8_t { Outside, Inside, Ambiguous };

struct ReferenceRasterizer {
    int width = 0, height = 0;
    bool farPlane = false;
    double margin = 1.0 / 256.0;  // pixels: closer than this to an edge = ambiguous

    // Screen polygon (pixels, y down) of a clip-space triangle after near/far clipping.
    std::vector<glm::dvec2> screenPolygon(const glm::dvec4 clip[3]) const {
        std::vector<glm::dvec4> poly(clip, clip + 3);
        auto clipAgainst = [&](auto distance) {
            std::vector<glm::dvec4> out;
            for (size_t k = 0; k < poly.size(); ++k) {
                const glm::dvec4& a = poly[k];
                const glm::dvec4& b = poly[(k + 1) % poly.size()];
                const double da = distance(a), db = distance(b);
                if (da >= 0) out.push_back(a);
                if ((da >= 0) != (db >= 0)) out.push_back(a + (da / (da - db)) * (b - a));
            }
            poly = out;
        };
        clipAgainst([](const glm::dvec4& p) { return p.w - p.z; });  // near: z/w <= 1
        if (farPlane) clipAgainst([](const glm::dvec4& p) { return p.z; });
        std::vector<glm::dvec2> screen;
        for (const glm::dvec4& p : poly) {
            if (!(p.w > 0)) return {};
            screen.push_back({(p.x / p.w * 0.5 + 0.5) * width, (0.5 - p.y / p.w * 0.5) * height});
        }
        return screen.size() >= 3 ? screen : std::vector<glm::dvec2>{};
    }

    // Classification of every pixel (row-major).
    std::vector<RefCoverage> classify(const glm::dvec4 clip[3]) const {
        std::vector<RefCoverage> result(size_t(width) * size_t(height), RefCoverage::Outside);
        const std::vector<glm::dvec2> poly = screenPolygon(clip);
        if (poly.empty()) return result;
        double area2 = 0;
        for (size_t k = 0; k < poly.size(); ++k) {
            const glm::dvec2 &a = poly[k], &b = poly[(k + 1) % poly.size()];
            area2 += a.x * b.y - a.y * b.x;
        }
        if (area2 == 0 || !std::isfinite(area2)) {
            // Degenerate: nothing is inside, but pixels near the segment are ambiguous.
            area2 = 1;
        }
        const double orient = area2 > 0 ? 1.0 : -1.0;
        for (int y = 0; y < height; ++y) {
            for (int x = 0; x < width; ++x) {
                const glm::dvec2 p(x + 0.5, y + 0.5);
                bool inside = true, near = false;
                for (size_t k = 0; k < poly.size(); ++k) {
                    const glm::dvec2 &a = poly[k], &b = poly[(k + 1) % poly.size()];
                    const glm::dvec2 e = b - a, d = p - a;
                    const double cross = orient * (e.x * d.y - e.y * d.x);
                    if (cross < 0) inside = false;
                    // Distance to the segment.
                    const double len2 = glm::dot(e, e);
                    const double t = len2 > 0 ? std::clamp(glm::dot(d, e) / len2, 0.0, 1.0) : 0.0;
                    const glm::dvec2 q = a + t * e;
                    if (glm::length(p - q) < margin) near = true;
                }
                result[size_t(y) * size_t(width) + size_t(x)] =
                    near ? RefCoverage::Ambiguous : (inside ? RefCoverage::Inside : RefCoverage::Outside);
            }
        }
        return result;
    }
};

// Top-left fill rule, exact: vertices in 24.8 fixed point (y down), pixel centre (px+0.5, py+0.5).
// A centre strictly inside is covered; one exactly on an edge is covered iff the edge is a left edge
// (the interior lies to its right, +x) or a top edge (horizontal, interior below, +y). Degenerate
// triangles cover nothing.
inline bool topLeftCovers(const int64_t (&x)[3], const int64_t (&y)[3], int px, int py) {
    const int64_t cx = int64_t(px) * 256 + 128, cy = int64_t(py) * 256 + 128;
    const int64_t area = (x[1] - x[0]) * (y[2] - y[0]) - (x[2] - x[0]) * (y[1] - y[0]);
    if (area == 0) return false;
    for (int k = 0; k < 3; ++k) {
        const int i = (k + 1) % 3, j = (k + 2) % 3;
        // Inward normal of edge i->j: perpendicular, pointing towards vertex k.
        int64_t nx = -(y[j] - y[i]), ny = x[j] - x[i];
        if (nx * (x[k] - x[i]) + ny * (y[k] - y[i]) < 0) {
            nx = -nx;
            ny = -ny;
        }
        const int64_t side = nx * (cx - x[i]) + ny * (cy - y[i]);
        if (side < 0) return false;
        if (side == 0) {
            const bool left = nx > 0, top = nx == 0 && ny > 0;
            if (!(left || top)) return false;
        }
    }
    return true;
}

}  // namespace tessera::test
