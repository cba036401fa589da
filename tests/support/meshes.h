// Mesh generators for the coverage tests, in screen pixels on the 24.8 subpixel grid (exact through
// test::pixelCamera). All triangles are counter-clockwise in the image (front facing).
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "support/test_scene.h"

namespace tessera::test {

struct ScreenMesh {
    std::vector<std::array<int64_t, 2>> points;  // subpixels, y down
    std::vector<std::array<uint32_t, 3>> triangles;

    // Twice the signed area with y down; front faces (counter-clockwise in the image) are < 0.
    int64_t orient(uint32_t a, uint32_t b, uint32_t c) const {
        const auto &p = points[a], &q = points[b], &r = points[c];
        return (q[0] - p[0]) * (r[1] - p[1]) - (r[0] - p[0]) * (q[1] - p[1]);
    }
    uint32_t add(int64_t x, int64_t y) {
        points.push_back({x, y});
        return uint32_t(points.size() - 1);
    }
    // Adds a triangle, made front facing.
    void tri(uint32_t a, uint32_t b, uint32_t c) {
        if (orient(a, b, c) > 0) std::swap(b, c);
        triangles.push_back({a, b, c});
    }

    TriangleSoup soup(int width, int height) const {
        TriangleSoup s;
        for (const auto& p : points) s.positions.push_back(pixelPoint(p[0] / 256.0, p[1] / 256.0, width, height));
        for (const auto& t : triangles) s.indices.insert(s.indices.end(), t.begin(), t.end());
        return s;
    }
};

// Fan from an interior centre to `perSide` random points on each side of the rectangle
// [x0, x1] x [y0, y1] (subpixels).
inline ScreenMesh fanMesh(std::mt19937& rng, int64_t x0, int64_t y0, int64_t x1, int64_t y1, int64_t cx, int64_t cy,
                          int perSide) {
    ScreenMesh m;
    const uint32_t centre = m.add(cx, cy);
    std::vector<uint32_t> ring;
    auto side = [&](int64_t ax, int64_t ay, int64_t bx, int64_t by) {
        ring.push_back(m.add(ax, ay));
        std::vector<int64_t> ts;
        std::uniform_int_distribution<int64_t> d(1, 4095);
        for (int i = 0; i < perSide; ++i) ts.push_back(d(rng));
        std::sort(ts.begin(), ts.end());
        ts.erase(std::unique(ts.begin(), ts.end()), ts.end());
        for (int64_t t : ts) {
            // Points exactly on the side (it is axis aligned).
            const int64_t x = ax + (bx - ax) * t / 4096, y = ay + (by - ay) * t / 4096;
            if ((x != ax || y != ay) && (x != bx || y != by) &&
                !(x == m.points[ring.back()][0] && y == m.points[ring.back()][1]))
                ring.push_back(m.add(x, y));
        }
    };
    side(x0, y0, x1, y0);
    side(x1, y0, x1, y1);
    side(x1, y1, x0, y1);
    side(x0, y1, x0, y0);
    for (size_t i = 0; i < ring.size(); ++i) m.tri(centre, ring[i], ring[(i + 1) % ring.size()]);
    return m;
}

// A grid of nx x ny quads over [x0, x1] x [y0, y1], interior points jittered by up to `jitter`
// subpixels (small enough to keep every triangle positive), diagonals alternating.
inline ScreenMesh gridMesh(std::mt19937& rng, int64_t x0, int64_t y0, int64_t x1, int64_t y1, int nx, int ny,
                           int64_t jitter) {
    ScreenMesh m;
    std::uniform_int_distribution<int64_t> j(-jitter, jitter);
    for (int b = 0; b <= ny; ++b) {
        for (int a = 0; a <= nx; ++a) {
            int64_t x = x0 + (x1 - x0) * a / nx, y = y0 + (y1 - y0) * b / ny;
            if (a > 0 && a < nx) x += j(rng);
            if (b > 0 && b < ny) y += j(rng);
            m.add(x, y);
        }
    }
    auto at = [&](int a, int b) { return uint32_t(b * (nx + 1) + a); };
    for (int b = 0; b < ny; ++b) {
        for (int a = 0; a < nx; ++a) {
            if ((a + b) % 2) {
                m.tri(at(a, b), at(a + 1, b), at(a + 1, b + 1));
                m.tri(at(a, b), at(a + 1, b + 1), at(a, b + 1));
            } else {
                m.tri(at(a, b), at(a + 1, b), at(a, b + 1));
                m.tri(at(a + 1, b), at(a + 1, b + 1), at(a, b + 1));
            }
        }
    }
    return m;
}

// Random triangulation of the rectangle by point insertion (exact integer orientation tests):
// a point strictly inside a triangle splits it in three, a point on an edge splits the triangles on
// both sides. Points are biased towards existing edges, which makes many slivers.
inline ScreenMesh randomTriangulation(std::mt19937& rng, int64_t x0, int64_t y0, int64_t x1, int64_t y1, int points) {
    ScreenMesh m;
    const uint32_t a = m.add(x0, y0), b = m.add(x1, y0), c = m.add(x1, y1), d = m.add(x0, y1);
    m.tri(a, b, c);
    m.tri(a, c, d);
    std::uniform_real_distribution<double> u(0, 1);
    for (int i = 0; i < points; ++i) {
        int64_t px, py;
        if (i % 2 == 0) {
            px = x0 + int64_t(u(rng) * double(x1 - x0));
            py = y0 + int64_t(u(rng) * double(y1 - y0));
        } else {
            // Near (or on) an edge of a random triangle: a sliver maker.
            const auto& t = m.triangles[size_t(u(rng) * double(m.triangles.size())) % m.triangles.size()];
            const int e = int(u(rng) * 3) % 3;
            const auto &p = m.points[t[size_t(e)]], &q = m.points[t[size_t((e + 1) % 3)]],
                       &r = m.points[t[size_t((e + 2) % 3)]];
            const double s = u(rng), off = u(rng) < 0.3 ? 0.0 : std::pow(u(rng), 4) * 0.05;
            px = int64_t(std::llround(p[0] + s * double(q[0] - p[0]) + off * double(r[0] - p[0])));
            py = int64_t(std::llround(p[1] + s * double(q[1] - p[1]) + off * double(r[1] - p[1])));
        }
        const uint32_t v = uint32_t(m.points.size());
        m.points.push_back({px, py});
        bool inserted = false;
        for (size_t k = 0; k < m.triangles.size() && !inserted; ++k) {
            const auto t = m.triangles[k];
            const int64_t o[3] = {m.orient(t[0], t[1], v), m.orient(t[1], t[2], v), m.orient(t[2], t[0], v)};
            if (o[0] > 0 || o[1] > 0 || o[2] > 0) continue;  // outside (front faces are negative)
            const int zeros = (o[0] == 0) + (o[1] == 0) + (o[2] == 0);
            if (zeros >= 2) break;  // an existing vertex
            if (zeros == 0) {
                m.triangles[k] = {t[0], t[1], v};
                m.triangles.push_back({t[1], t[2], v});
                m.triangles.push_back({t[2], t[0], v});
            } else {
                const int e = o[0] == 0 ? 0 : (o[1] == 0 ? 1 : 2);
                const uint32_t p = t[size_t(e)], q = t[size_t((e + 1) % 3)], r = t[size_t((e + 2) % 3)];
                m.triangles[k] = {p, v, r};
                m.triangles.push_back({v, q, r});
                // The neighbour across edge p-q, if any, has it as q-p.
                for (size_t n = 0; n < m.triangles.size(); ++n) {
                    auto& s = m.triangles[n];
                    for (int f = 0; f < 3; ++f) {
                        if (s[size_t(f)] == q && s[size_t((f + 1) % 3)] == p) {
                            const uint32_t other = s[size_t((f + 2) % 3)];
                            s = {q, v, other};
                            m.triangles.push_back({v, p, other});
                            n = m.triangles.size();
                            break;
                        }
                    }
                }
            }
            inserted = true;
        }
        if (!inserted) m.points.pop_back();
    }
    return m;
}

}  // namespace tessera::test
