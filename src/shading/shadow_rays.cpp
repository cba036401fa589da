#include "shading/shadow_rays.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numeric>

#include "shading/phong_shader.h"  // alphaTestLanes: MASK casts where alpha >= alphaCutoff

namespace tessera {
namespace {

constexpr int kLeafTriangles = 4;
// The casters are the vertex stage's float triangles, so a shaded point's own surface is known only to float
// precision: the neighbours of a subdivided plane are not coplanar to within a few ulps of the coordinates. A
// ray starts 32 such ulps (2^-18 of the largest coordinate) off the surface, along its normal, and ignores
// what it meets that close.
constexpr double kSelfHit = 1.0 / (1 << 18);

struct Builder {
    ShadowRays& out;
    std::vector<glm::dvec3> centres;
    std::vector<uint32_t> order;

    // Median split on the longest axis of the centres' box; returns the node's index.
    uint32_t build(uint32_t begin, uint32_t end) {
        const uint32_t index = uint32_t(out.nodes.size());
        out.nodes.push_back({});
        glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-lo), clo = lo, chi = hi;
        for (uint32_t i = begin; i < end; ++i) {
            const ShadowRays::Triangle& t = out.triangles[order[i]];
            for (const glm::dvec3& p : {t.p0, t.p0 + t.e1, t.p0 + t.e2}) {
                lo = glm::min(lo, p);
                hi = glm::max(hi, p);
            }
            clo = glm::min(clo, centres[order[i]]);
            chi = glm::max(chi, centres[order[i]]);
        }
        out.nodes[index].lo = lo;
        out.nodes[index].hi = hi;
        if (end - begin <= kLeafTriangles) {
            out.nodes[index].first = begin;
            out.nodes[index].count = end - begin;
            return index;
        }
        const glm::dvec3 size = chi - clo;
        const int axis = size.x >= size.y && size.x >= size.z ? 0 : size.y >= size.z ? 1 : 2;
        const uint32_t middle = begin + (end - begin) / 2;
        std::nth_element(order.begin() + begin, order.begin() + middle, order.begin() + end,
                         [&](uint32_t a, uint32_t b) { return centres[a][axis] < centres[b][axis]; });
        build(begin, middle);
        const uint32_t right = build(middle, end);
        out.nodes[index].first = right;
        out.nodes[index].count = 0;
        return index;
    }
};

// Whether the ray o + t d meets the box for some t in [0, tmax].
bool meetsBox(const glm::dvec3& o, const glm::dvec3& inverse, double tmax, const glm::dvec3& lo, const glm::dvec3& hi) {
    double enter = 0, leave = tmax;
    for (int k = 0; k < 3; ++k) {
        double t0 = (lo[k] - o[k]) * inverse[k], t1 = (hi[k] - o[k]) * inverse[k];
        if (t0 != t0 || t1 != t1) {  // d[k] = 0 (0 * inf): inside the slab or not, whatever t is
            if (o[k] < lo[k] || o[k] > hi[k]) return false;
            continue;
        }
        if (t0 > t1) std::swap(t0, t1);
        enter = std::max(enter, t0);
        leave = std::min(leave, t1);
        if (enter > leave) return false;
    }
    return true;
}

// Moller-Trumbore: the ray's parameter and barycentrics where it meets the triangle (edges included), if it does.
bool meetsTriangle(const glm::dvec3& o, const glm::dvec3& d, const ShadowRays::Triangle& tri, double& t, double& b1,
                   double& b2) {
    const glm::dvec3 p = glm::cross(d, tri.e2);
    const double det = glm::dot(tri.e1, p);
    if (!(std::abs(det) > 0)) return false;  // parallel to its plane (or degenerate)
    const double inverse = 1.0 / det;
    const glm::dvec3 s = o - tri.p0;
    b1 = glm::dot(s, p) * inverse;
    if (!(b1 >= 0 && b1 <= 1)) return false;
    const glm::dvec3 q = glm::cross(s, tri.e1);
    b2 = glm::dot(d, q) * inverse;
    if (!(b2 >= 0 && b1 + b2 <= 1)) return false;
    t = glm::dot(tri.e2, q) * inverse;
    return true;
}

// Whether a MASK triangle's fragment at barycentrics (b1, b2) is kept by its alpha test (level 0 of its texture).
bool castsAt(const ShadowRays& rays, const ShadowRays::Triangle& tri, double b1, double b2) {
    const Draw& draw = rays.draws[tri.draw];
    const Scene& scene = *rays.scene;
    if (draw.material >= scene.materials.size() || scene.materials[draw.material].alphaMode != AlphaMode::Mask)
        return true;
    thread_local std::unique_ptr<Fragments<double>> f = std::make_unique<Fragments<double>>();
    *f = Fragments<double>{};
    f->mask = 1;
    f->material = draw.material;
    const Mesh& m = draw.mesh;
    // v0 + b1 (v1 - v0) + b2 (v2 - v0): exact where the corners agree (an alpha at the cutoff stays there).
    auto interpolate = [&](auto span, double* (&&dst)[4], int components) {
        const auto &v0 = span[cornerIndex(m, tri.primitive, 0)], &v1 = span[cornerIndex(m, tri.primitive, 1)],
                   &v2 = span[cornerIndex(m, tri.primitive, 2)];
        for (int c = 0; c < components; ++c)
            *dst[c] = double(v0[c]) + b1 * (double(v1[c]) - double(v0[c])) + b2 * (double(v2[c]) - double(v0[c]));
    };
    if (!m.uvs.empty()) {
        f->varyings |= kVaryUV;
        interpolate(m.uvs, {&f->uv[0][0], &f->uv[1][0], nullptr, nullptr}, 2);
    }
    if (!m.uvs1.empty()) {
        f->varyings |= kVaryUV1;
        interpolate(m.uvs1, {&f->uv1[0][0], &f->uv1[1][0], nullptr, nullptr}, 2);
    }
    if (!m.colors.empty()) {
        f->varyings |= kVaryColor;
        interpolate(m.colors, {&f->color[0][0], &f->color[1][0], &f->color[2][0], &f->color[3][0]}, 4);
    }
    return alphaTestLanes(scene, *f) != 0;
}

}  // namespace

void buildShadowRays(const Scene& scene, std::span<const Draw> draws, ShadowRays& out) {
    out = ShadowRays{};
    out.scene = &scene;
    out.draws = draws;
    glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-lo);
    for (uint32_t d = 0; d < draws.size(); ++d) {
        const Draw& draw = draws[d];
        if (draw.material < scene.materials.size() && scene.materials[draw.material].alphaMode == AlphaMode::Blend)
            continue;
        const Mesh& m = draw.mesh;
        const glm::dmat4 world(draw.worldFromModel);
        for (size_t t = 0, n = triangleCount(m); t < n; ++t) {
            glm::dvec3 p[3];
            bool usable = true;
            for (int k = 0; k < 3 && usable; ++k) {
                const uint32_t i = cornerIndex(m, t, k);
                usable = i < m.positions.size();
                // Rounded to float as the vertex stage rounds them: the shaded points lie on these triangles.
                if (usable) p[k] = glm::dvec3(glm::vec3(world * glm::dvec4(glm::dvec3(m.positions[i]), 1.0)));
                usable = usable && std::isfinite(p[k].x) && std::isfinite(p[k].y) && std::isfinite(p[k].z);
            }
            if (!usable) continue;
            out.triangles.push_back({p[0], p[1] - p[0], p[2] - p[0], d, uint32_t(t)});
            for (const glm::dvec3& v : p) {
                lo = glm::min(lo, v);
                hi = glm::max(hi, v);
            }
        }
    }
    if (out.triangles.empty()) return;
    out.extent = glm::length(hi - lo);
    Builder builder{out, {}, {}};
    builder.centres.reserve(out.triangles.size());
    for (const ShadowRays::Triangle& t : out.triangles) builder.centres.push_back(t.p0 + (t.e1 + t.e2) / 3.0);
    builder.order.resize(out.triangles.size());
    std::iota(builder.order.begin(), builder.order.end(), 0u);
    builder.build(0, uint32_t(out.triangles.size()));
    std::vector<ShadowRays::Triangle> sorted;
    sorted.reserve(out.triangles.size());
    for (uint32_t i : builder.order) sorted.push_back(out.triangles[i]);
    out.triangles.swap(sorted);
}

double rayVisibility(const ShadowRays& rays, const glm::dvec3& surface, const glm::dvec3& n, LightType type,
                     const glm::dvec3& position, const glm::dvec3& toLight) {
    if (rays.nodes.empty()) return 1.0;
    const double offset = kSelfHit * std::max({std::abs(surface.x), std::abs(surface.y), std::abs(surface.z), 1e-30});
    const glm::dvec3 p = surface + offset * n;
    // The ray p + t d: to the light at t = 1, or (directional) a unit direction beyond every caster.
    glm::dvec3 d;
    double tmin, tmax;
    if (type == LightType::Directional) {
        d = toLight;
        tmin = offset;
        tmax = std::numeric_limits<double>::infinity();
    } else {
        d = position - p;
        const double length = glm::length(d);
        if (!(length > offset)) return 1.0;  // at the light
        tmin = offset / length;
        tmax = 1.0 - tmin;  // (a light on a surface is not hidden by it)
    }
    if (!(std::isfinite(d.x) && std::isfinite(d.y) && std::isfinite(d.z))) return 1.0;
    const glm::dvec3 inverse = 1.0 / d;
    uint32_t stack[64];
    int depth = 0;
    stack[depth++] = 0;
    while (depth > 0) {
        const uint32_t index = stack[--depth];
        const ShadowRays::Node& node = rays.nodes[index];
        if (!meetsBox(p, inverse, tmax, node.lo, node.hi)) continue;
        if (node.count == 0) {
            stack[depth++] = index + 1;
            stack[depth++] = node.first;
            continue;
        }
        for (uint32_t i = node.first; i < node.first + node.count; ++i) {
            double t, b1, b2;
            if (meetsTriangle(p, d, rays.triangles[i], t, b1, b2) && t > tmin && t < tmax &&
                castsAt(rays, rays.triangles[i], b1, b2))
                return 0.0;
        }
    }
    return 1.0;
}

}  // namespace tessera
