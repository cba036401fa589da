// Shadows (docs/scene-and-lighting.md, "Shadows"; tessera/shadow.h): the shadow-map pass and its lookup
// (fast path) and the reference path's ray cast, against an independent oracle written here: a brute-force
// double-precision ray cast over the scene's world-space triangles (rounded to float as the vertex stage
// rounds them), started slightly off the surface. A pixel's world point P is recovered from the frame's
// reversed-Z depth and inverse(clipFromWorld) and put back onto the triangle the pixel shows, known from an
// ID pass of the same draws; that triangle gives the face normal.
//
// The contract checked: a shadow-casting light multiplies its diffuse and specular terms by v in [0, 1] and
// leaves its ambient term alone, so a pixel where v = 1 is exactly the image with shadows off, and one where
// v = 0 exactly the image with that light's diffuse and specular set to 0. The fast path may differ from the
// oracle only within its filter's footprint of a shadow edge. A pixel counts as far from every edge when the
// oracle gives its answer at P also at the four points 2 map texels from P across the light's direction
// (which covers the 2x2 bilinear taps, within 1 texel of the lookup point, and the normal offset, at most
// one texel), taken along their light rays onto P's plane and wherever those rays meet P's object near P's
// depth. The second part sees the object's own silhouette from the light (a terminator), where a plane
// would not.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "support/scenes.h"
#include "support/test_scene.h"
#include "tessera/camera.h"
#include "tessera/framebuffer.h"
#include "tessera/phong.h"
#include "tessera/render.h"
#include "tessera/renderer.h"
#include "tessera/scene.h"
#include "tessera/shadow.h"

using namespace tessera;
using namespace tessera::test;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = std::numbers::pi;

// --- scenes ------------------------------------------------------------------------------------

// Appends b's triangles to a (same attributes on both: positions, normals, uvs).
void appendGeometry(Geometry& a, const Geometry& b) {
    const uint32_t base = uint32_t(a.positions.size());
    a.positions.insert(a.positions.end(), b.positions.begin(), b.positions.end());
    a.normals.insert(a.normals.end(), b.normals.begin(), b.normals.end());
    a.uvs.insert(a.uvs.end(), b.uvs.begin(), b.uvs.end());
    for (uint32_t i : b.indices) a.indices.push_back(base + i);
}

// The axis-aligned box [lo, hi]: six faces of two triangles, flat outward normals, counter-clockwise seen
// from outside (planeGeometry's front side is toward cross(u, v)).
Geometry boxGeometry(glm::dvec3 lo, glm::dvec3 hi) {
    const glm::dvec3 c = 0.5 * (lo + hi), h = 0.5 * (hi - lo);
    const glm::dvec3 X(h.x, 0, 0), Y(0, h.y, 0), Z(0, 0, h.z);
    Geometry g;
    appendGeometry(g, planeGeometry(c + X, Y, Z));  // +X: cross(Y, Z) = X
    appendGeometry(g, planeGeometry(c - X, Z, Y));
    appendGeometry(g, planeGeometry(c + Y, Z, X));
    appendGeometry(g, planeGeometry(c - Y, X, Z));
    appendGeometry(g, planeGeometry(c + Z, X, Y));
    appendGeometry(g, planeGeometry(c - Z, Y, X));
    return g;
}

// The floor y = 0 over [-half, half]^2, facing up.
Geometry floorGeometry(double half) { return planeGeometry({0, 0, 0}, {0, 0, half}, {half, 0, 0}); }

Material greyMaterial() { return phongMaterial({0.3f, 0.3f, 0.3f}, {0.7f, 0.65f, 0.6f}, {0.4f, 0.4f, 0.4f}, 24.0f); }
Material blueMaterial() { return phongMaterial({0.2f, 0.25f, 0.3f}, {0.35f, 0.5f, 0.8f}, {0.5f, 0.5f, 0.5f}, 40.0f); }

// Lights from the +X side, a little toward the camera: the box's +X, +Z and top faces (in view) are lit, and its
// shadow falls on the floor toward -X, in view.
Light castingSpot() {
    Light l = spotLight({3.4f, 3.8f, 0.9f}, glm::vec3(-0.6f, 0.0f, -0.1f) - glm::vec3(3.4f, 3.8f, 0.9f), 0.35f, 0.62f,
                        {1.6f, 1.5f, 1.4f}, {0.8f, 0.8f, 0.8f}, {0.08f, 0.08f, 0.08f}, {1, 0, 0.04f});
    l.castsShadows = true;
    return l;
}
Light castingPoint() {
    Light l =
        pointLight({2.6f, 2.9f, 1.5f}, {1.3f, 1.2f, 1.0f}, {0.7f, 0.7f, 0.7f}, {0.06f, 0.05f, 0.05f}, {1, 0, 0.05f});
    l.castsShadows = true;
    return l;
}
Light castingDirectional() {
    Light l = directionalLight({-1.1f, -1.0f, -0.35f}, {0.9f, 0.85f, 0.8f}, {0.6f, 0.6f, 0.6f}, {0.1f, 0.1f, 0.1f});
    l.castsShadows = true;
    return l;
}

// A box floating over a floor: its shadow falls on the floor, apart from it.
Scene boxOverFloor(const std::vector<Light>& lights) {
    Scene s;
    const uint32_t grey = addMaterial(s, greyMaterial()), blue = addMaterial(s, blueMaterial());
    addGeometry(s, floorGeometry(3.0), grey);
    addGeometry(s, boxGeometry({-0.5, 0.6, -0.5}, {0.5, 1.4, 0.5}), blue);
    s.lights = lights;
    return s;
}
Camera boxCamera() { return lookAt({1.7, 3.0, 4.9}, {-0.4, 0.4, 0}, {0, 1, 0}, 50 * kPi / 180, 0.1, 100); }

constexpr int kWidth = 240, kHeight = 180;

// --- rendering ---------------------------------------------------------------------------------

PhongOptions shadowOptions(int mapSize, bool reference = false) {
    PhongOptions o;
    o.shadows = Shadows::PerLight;
    o.shadowMapSize = mapSize;
    o.reference = reference;
    return o;
}
PhongOptions withoutShadows(PhongOptions o) {
    o.shadows = Shadows::Off;
    return o;
}

Framebuffer renderFrame(Renderer& renderer, const Scene& scene, const Camera& camera, int width, int height,
                        const PhongOptions& options, ColorFormat format = ColorFormat::RGBA32F) {
    Framebuffer fb;
    REQUIRE(resizeFramebuffer(fb, width, height, format, DepthOutput::Keep));
    const std::vector<Draw> draws = sceneDraws(scene);
    renderPhong(renderer, scene, draws, camera, options, fb);
    return fb;
}

// The scene with the diffuse and specular terms of the lights whose bit is set in `zeroed` at 0.
Scene withZeroedLights(Scene s, uint32_t zeroed) {
    for (size_t i = 0; i < s.lights.size(); ++i)
        if (zeroed >> i & 1) s.lights[i].diffuse = s.lights[i].specular = glm::vec3(0.0f);
    return s;
}

bool close(float a, float b, double relative = 1e-5) {
    if (a == b) return true;
    return std::abs(double(a) - double(b)) <= relative * std::max(std::abs(double(a)), std::abs(double(b)));
}
bool samePixel(const Framebuffer& a, const Framebuffer& b, size_t pixel, double relative = 1e-5) {
    for (int c = 0; c < 4; ++c)
        if (!close(a.rgba32f[4 * pixel + size_t(c)], b.rgba32f[4 * pixel + size_t(c)], relative)) return false;
    return true;
}
double relativeDifference(const Framebuffer& a, const Framebuffer& b, size_t pixel) {
    double worst = 0;
    for (int c = 0; c < 4; ++c) {
        const double x = a.rgba32f[4 * pixel + size_t(c)], y = b.rgba32f[4 * pixel + size_t(c)];
        if (x != y) worst = std::max(worst, std::abs(x - y) / std::max(std::abs(x), std::abs(y)));
    }
    return worst;
}
size_t differingPixels(const Framebuffer& a, const Framebuffer& b) {
    size_t n = 0;
    for (size_t p = 0; p < size_t(a.width) * size_t(a.height); ++p) n += !samePixel(a, b, p, 0.0);
    return n;
}

// --- the oracle: a brute-force ray cast in double ------------------------------------------------

glm::dvec3 worldCorner(const Scene& scene, const Instance& inst, size_t triangle, int k) {
    const Geometry& g = scene.geometries[inst.geometry];
    const uint32_t i = g.indices.empty() ? uint32_t(3 * triangle + size_t(k)) : g.indices[3 * triangle + size_t(k)];
    // Rounded to float as the vertex stage rounds world positions.
    return glm::dvec3(glm::vec3(glm::dmat4(inst.worldFromModel) * glm::dvec4(glm::dvec3(g.positions[i]), 1.0)));
}

class Oracle {
public:
    // Every instance's world triangles (as the vertex stage rounds them); casters are those of the contract:
    // every instance but BLEND ones, both faces, MASK ones where baseColor.a x COLOR_0.a reaches the cutoff
    // (no MASK material here has a texture).
    explicit Oracle(const Scene& scene) {
        for (uint32_t ii = 0; ii < scene.instances.size(); ++ii) {
            const Instance& inst = scene.instances[ii];
            const Material& m = scene.materials[inst.material];
            const Geometry& g = scene.geometries[inst.geometry];
            Body b;
            b.casts = m.alphaMode != AlphaMode::Blend;
            b.mask = m.alphaMode == AlphaMode::Mask;
            b.cutoff = m.alphaCutoff;
            if (b.mask) REQUIRE(m.baseColorTexture.index < 0);
            const size_t n = (g.indices.empty() ? g.positions.size() : g.indices.size()) / 3;
            for (size_t t = 0; t < n; ++t) {
                Triangle tri;
                glm::dvec3 p[3];
                for (int k = 0; k < 3; ++k) {
                    p[k] = worldCorner(scene, inst, t, k);
                    b.lo = glm::min(b.lo, p[k]);
                    b.hi = glm::max(b.hi, p[k]);
                    const uint32_t i = g.indices.empty() ? uint32_t(3 * t + size_t(k)) : g.indices[3 * t + size_t(k)];
                    tri.alpha[k] = double(m.baseColor.w) * (g.colors.empty() ? 1.0 : double(g.colors[i].w));
                }
                tri.p0 = p[0];
                tri.e1 = p[1] - p[0];
                tri.e2 = p[2] - p[0];
                tri.n = glm::normalize(glm::cross(tri.e1, tri.e2));
                b.triangles.push_back(tri);
            }
            // Runs of consecutive triangles (neighbours, in these meshes) under a box each, so that a ray skips
            // most of a fine mesh; every triangle of a run the ray's line meets is tested.
            for (size_t first = 0; first < b.triangles.size(); first += kRun) {
                Run run;
                run.first = first;
                run.last = std::min(first + kRun, b.triangles.size());
                for (size_t t = run.first; t < run.last; ++t)
                    for (const glm::dvec3& q : {b.triangles[t].p0, b.triangles[t].p0 + b.triangles[t].e1,
                                                b.triangles[t].p0 + b.triangles[t].e2}) {
                        run.lo = glm::min(run.lo, q);
                        run.hi = glm::max(run.hi, q);
                    }
                b.runs.push_back(run);
            }
            bodies_.push_back(std::move(b));
        }
    }

    // Whether a caster meets the ray o + t d for some t in (tmin, tmax).
    bool blocked(const glm::dvec3& o, const glm::dvec3& d, double tmin, double tmax) const {
        for (const Body& b : bodies_) {
            if (!b.casts || !meetsBox(o, d, tmin, tmax, b.lo, b.hi)) continue;
            for (const Run& run : b.runs) {
                if (!meetsBox(o, d, tmin, tmax, run.lo, run.hi)) continue;
                for (size_t i = run.first; i < run.last; ++i) {
                    const Triangle& tri = b.triangles[i];
                    double t, u, v;
                    if (!meets(o, d, tri, t, u, v) || !(t > tmin && t < tmax)) continue;
                    if (b.mask && (1 - u - v) * tri.alpha[0] + u * tri.alpha[1] + v * tri.alpha[2] < b.cutoff) continue;
                    return true;
                }
            }
        }
        return false;
    }

    // 1 if the light reaches surface point P (unit face normal nf on the side being shaded), else 0. A
    // surface facing away from the light (nf . L <= 0) is in its own shadow.
    double visibility(const Light& light, const glm::dvec3& P, const glm::dvec3& nf) const {
        const bool directional = light.type == LightType::Directional;
        const glm::dvec3 toLight =
            directional ? -glm::normalize(glm::dvec3(light.direction)) : glm::normalize(glm::dvec3(light.position) - P);
        if (!(glm::dot(nf, toLight) > 0)) return 0.0;
        const double eps = 1e-5 * std::max({1.0, std::abs(P.x), std::abs(P.y), std::abs(P.z)});
        const glm::dvec3 o = P + eps * nf;
        if (directional) return blocked(o, toLight, 0.0, kInf) ? 0.0 : 1.0;
        return blocked(o, glm::dvec3(light.position) - o, 0.0, 1.0 - 1e-9) ? 0.0 : 1.0;  // (t = 1 at the light)
    }

    // Calls f(point, unit normal cross(e1, e2)) for every triangle of the instance that the line o + t d,
    // t > tmin, meets.
    template <class F>
    void meetInstance(uint32_t instance, const glm::dvec3& o, const glm::dvec3& d, double tmin, F&& f) const {
        const Body& b = bodies_[instance];
        for (const Run& run : b.runs) {
            if (!meetsBox(o, d, tmin, kInf, run.lo, run.hi)) continue;
            for (size_t i = run.first; i < run.last; ++i) {
                const Triangle& tri = b.triangles[i];
                double t, u, v;
                if (meets(o, d, tri, t, u, v) && t > tmin) f(tri.p0 + u * tri.e1 + v * tri.e2, tri.n);
            }
        }
    }

private:
    struct Triangle {
        glm::dvec3 p0, e1, e2, n;
        double alpha[3];
    };
    static constexpr size_t kRun = 32;
    struct Run {
        glm::dvec3 lo{kInf}, hi{-kInf};
        size_t first = 0, last = 0;
    };
    struct Body {
        glm::dvec3 lo{kInf}, hi{-kInf};
        std::vector<Triangle> triangles;
        std::vector<Run> runs;
        bool casts = true, mask = false;
        double cutoff = 0.5;
    };
    // Moller-Trumbore, edges included.
    static bool meets(const glm::dvec3& o, const glm::dvec3& d, const Triangle& tri, double& t, double& u, double& v) {
        const glm::dvec3 pv = glm::cross(d, tri.e2);
        const double det = glm::dot(tri.e1, pv);
        if (det == 0) return false;
        const glm::dvec3 tv = o - tri.p0;
        u = glm::dot(tv, pv) / det;
        if (u < 0 || u > 1) return false;
        const glm::dvec3 qv = glm::cross(tv, tri.e1);
        v = glm::dot(d, qv) / det;
        if (v < 0 || u + v > 1) return false;
        t = glm::dot(tri.e2, qv) / det;
        return true;
    }
    // Slab test of the ray against the box (padded), for t in (tmin, tmax).
    static bool meetsBox(const glm::dvec3& o, const glm::dvec3& d, double tmin, double tmax, glm::dvec3 lo,
                         glm::dvec3 hi) {
        const glm::dvec3 pad = 1e-9 * (glm::abs(lo) + glm::abs(hi)) + 1e-12;
        lo -= pad;
        hi += pad;
        for (int k = 0; k < 3; ++k) {
            if (d[k] == 0) {
                if (o[k] < lo[k] || o[k] > hi[k]) return false;
                continue;
            }
            double t0 = (lo[k] - o[k]) / d[k], t1 = (hi[k] - o[k]) / d[k];
            if (t0 > t1) std::swap(t0, t1);
            tmin = std::max(tmin, t0);
            tmax = std::min(tmax, t1);
            if (tmin > tmax) return false;
        }
        return true;
    }
    std::vector<Body> bodies_;
};

// A unit vector perpendicular to unit a.
glm::dvec3 anyPerpendicular(const glm::dvec3& a) {
    const glm::dvec3 other = std::abs(a.x) < 0.6 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
    return glm::normalize(glm::cross(a, other));
}

// The width of one map texel at P, across the light's direction (tessera/shadow.h's face conventions):
// 2 a / (scale size) for perspective and cube faces (a: depth along the face's axis), 2 / (scale size) for
// an orthographic map.
double texelWidth(const ShadowMap& map, const glm::dvec3& P) {
    const glm::dvec3 r = P - glm::dvec3(map.origin);
    const double scale = map.faces[0].scale, size = map.size;
    switch (map.kind) {
        case ShadowMapKind::Orthographic:
            return 2.0 / (scale * size);
        case ShadowMapKind::Perspective:
            return 2.0 * glm::dot(glm::dvec3(map.faces[0].axis), r) / (scale * size);
        case ShadowMapKind::Cube:
            return 2.0 * std::max({std::abs(r.x), std::abs(r.y), std::abs(r.z)}) / (scale * size);
    }
    return 0;
}

// What a covered pixel shows: its world point (from the depth buffer, or for a pixel without depth, a
// BLEND one, from its camera ray) on the triangle it shows (an ID pass of the same draws), and that
// triangle's unit normal turned toward the eye.
struct Surface {
    bool covered = false;
    glm::dvec3 P{0.0}, nf{0.0};
    uint32_t instance = 0, triangle = 0;
    bool flipped = false;  // nf is -cross(e1, e2)
};

// Whether the oracle gives v all around P, farther than the filter's footprint from any shadow edge: at the
// four points `texels` map texels from P across the light's direction (a width of one texel: `width`), taken
// along their light rays (1) back onto P's plane and (2) wherever those rays meet P's own object at depths
// near P's (within the plane's own depth change over that distance, plus as much again), which must
// happen: where the object folds away, at its silhouette seen from the light (a terminator), the plane alone
// would not see the fold.
bool sameAround(const Oracle& oracle, const Light& light, const Surface& s, double width, double v,
                double texels = 2.0) {
    const glm::dvec3 &P = s.P, &nf = s.nf;
    const bool directional = light.type == LightType::Directional;
    const glm::dvec3 source(light.position);
    const glm::dvec3 D = directional ? glm::normalize(glm::dvec3(light.direction)) : glm::normalize(P - source);
    const auto depthOf = [&](const glm::dvec3& X) { return directional ? glm::dot(D, X) : glm::length(X - source); };
    const glm::dvec3 a = anyPerpendicular(D), b = glm::cross(D, a);
    for (const glm::dvec3& step : {a, -a, b, -b}) {
        const glm::dvec3 Q = P + texels * width * step;
        glm::dvec3 onPlane;
        if (directional) {
            const double along = glm::dot(nf, D);
            if (!(std::abs(along) > 1e-12)) return false;  // the plane holds the light's direction
            onPlane = Q - D * (glm::dot(nf, Q - P) / along);
        } else {
            const double across = glm::dot(nf, Q - source);
            if (!(std::abs(across) > 1e-12)) return false;
            onPlane = source + (Q - source) * (glm::dot(nf, P - source) / across);
        }
        if (oracle.visibility(light, onPlane, nf) != v) return false;
        const double window = std::abs(depthOf(onPlane) - depthOf(P)) + 2 * texels * width;
        bool same = true, met = false;
        const auto check = [&](const glm::dvec3& X, const glm::dvec3& n) {
            if (!same || !(std::abs(depthOf(X) - depthOf(P)) <= window)) return;
            met = true;
            same = oracle.visibility(light, X, s.flipped ? -n : n) == v;
        };
        if (directional)
            oracle.meetInstance(s.instance, Q - 1e6 * D, D, 0.0, check);
        else
            oracle.meetInstance(s.instance, source, Q - source, 0.0, check);
        // A ray that misses the object there has crossed its silhouette seen from the light: its terminator,
        // a shadow edge of the ray cast (and the edge of the object's own shadow on what lies behind it).
        if (!same || !met) return false;
    }
    return true;
}

std::vector<Surface> surfacesOf(Renderer& renderer, const Scene& scene, const Camera& camera,
                                const Framebuffer& frame) {
    const int w = frame.width, h = frame.height;
    Framebuffer id = makeTarget(w, h);
    const std::vector<Draw> draws = sceneDraws(scene);
    REQUIRE(draws.size() == scene.instances.size());
    render(renderer, camera, draws, IdShader{}, id);
    const glm::dmat4 worldFromClip = glm::inverse(clipFromWorld(camera, double(w) / h));
    const glm::dvec3 eye = cameraPosition(camera);
    std::vector<Surface> out(size_t(w) * size_t(h));
    int inconsistent = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const size_t p = size_t(y) * size_t(w) + size_t(x);
            const float depth = frame.depth[p];
            if (!covered(id, x, y)) {
                inconsistent += depth > 0;
                continue;
            }
            Surface& s = out[p];
            s.covered = true;
            s.instance = uint32_t(pixel(id, x, y)[1]) - 1;
            s.triangle = uint32_t(pixel(id, x, y)[0]) - 1;
            const Instance& inst = scene.instances[s.instance];
            const glm::dvec3 p0 = worldCorner(scene, inst, s.triangle, 0), p1 = worldCorner(scene, inst, s.triangle, 1),
                             p2 = worldCorner(scene, inst, s.triangle, 2);
            s.nf = glm::normalize(glm::cross(p1 - p0, p2 - p0));
            if (depth > 0) {
                const glm::dvec4 clip(2.0 * (x + 0.5) / w - 1.0, 1.0 - 2.0 * (y + 0.5) / h, double(depth), 1.0);
                const glm::dvec4 world = worldFromClip * clip;
                s.P = glm::dvec3(world) / world.w;
            } else {
                const bool blend = scene.materials[inst.material].alphaMode == AlphaMode::Blend;
                inconsistent += !blend;
                const Ray ray = pixelRay(camera, w, h, x, y);
                s.P = ray.origin + ray.direction * (glm::dot(s.nf, p0 - ray.origin) / glm::dot(s.nf, ray.direction));
            }
            if (glm::dot(s.nf, eye - s.P) < 0) {
                s.nf = -s.nf;
                s.flipped = true;
            }
            // Onto the triangle's plane: the depth is that of the triangle as snapped to the subpixel grid, off
            // the plane by up to ~1/256 pixel's width (2e-5 here), more than the oracle's ray start offset.
            s.P -= s.nf * glm::dot(s.nf, s.P - p0);
        }
    CHECK(inconsistent == 0);
    return out;
}

// The shadowed frame against the oracle, for the shadow-casting lights `lights` (indices into scene.lights):
// a pixel (far from every edge of every one of them, when farOnly) must equal, within 1e-5 relative, the
// shadows-off image with the diffuse and specular of exactly the lights the oracle puts P in the shadow of
// set to 0.
struct OracleCheck {
    int covered = 0, checked = 0, nearEdge = 0;
    int wrongWhereLit = 0, wrongWhereShadowed = 0;  // checked pixels unlike their expected image: lit by every
                                                    // light, or shadowed from at least one
    std::vector<int> lit, shadowed;                 // per light: checked pixels of each class where the light shows
    std::vector<int> byMask;                        // checked pixels per set of lights the oracle finds blocked
    double worst = 0;                               // largest relative difference of a wrong pixel
    double lowestShown = 1;                         // one light: the smallest visibility a wrong lit pixel shows
    std::string examples;                           // the first few wrong pixels
};

OracleCheck checkAgainstOracle(const Scene& scene, const Camera& camera, int width, int height,
                               const std::vector<int>& lights, const PhongOptions& options, bool farOnly) {
    Renderer renderer(2);
    const Framebuffer shadowed = renderFrame(renderer, scene, camera, width, height, options);
    const size_t k = lights.size();
    std::vector<Framebuffer> expected;
    for (uint32_t mask = 0; mask < (1u << k); ++mask) {
        uint32_t zeroed = 0;
        for (size_t j = 0; j < k; ++j)
            if (mask >> j & 1) zeroed |= 1u << lights[j];
        expected.push_back(
            renderFrame(renderer, withZeroedLights(scene, zeroed), camera, width, height, withoutShadows(options)));
    }
    std::vector<ShadowMap> maps(k);
    const std::vector<Draw> draws = sceneDraws(scene);
    if (farOnly)
        for (size_t j = 0; j < k; ++j)
            REQUIRE(renderShadowMap(renderer, scene, draws, scene.lights[size_t(lights[j])], camera,
                                    double(width) / height, options.shadowMapSize, maps[j]));
    const Oracle oracle(scene);
    const std::vector<Surface> surfaces = surfacesOf(renderer, scene, camera, shadowed);
    OracleCheck r;
    r.lit.assign(k, 0);
    r.shadowed.assign(k, 0);
    r.byMask.assign(size_t(1) << k, 0);
    int examples = 0;
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            const size_t p = size_t(y) * size_t(width) + size_t(x);
            const Surface& s = surfaces[p];
            if (!s.covered) continue;
            ++r.covered;
            uint32_t mask = 0;
            bool near = false;
            std::vector<double> v(k);
            for (size_t j = 0; j < k && !near; ++j) {
                const Light& light = scene.lights[size_t(lights[j])];
                v[j] = oracle.visibility(light, s.P, s.nf);
                if (farOnly) near = !sameAround(oracle, light, s, texelWidth(maps[j], s.P), v[j]);
                if (v[j] == 0) mask |= 1u << j;
            }
            if (near) {
                ++r.nearEdge;
                continue;
            }
            ++r.checked;
            ++r.byMask[mask];
            for (size_t j = 0; j < k; ++j)
                if (!samePixel(expected[mask], expected[mask ^ (1u << j)], p)) ++(v[j] == 0 ? r.shadowed : r.lit)[j];
            if (samePixel(shadowed, expected[mask], p)) continue;
            ++(mask == 0 ? r.wrongWhereLit : r.wrongWhereShadowed);
            r.worst = std::max(r.worst, relativeDifference(shadowed, expected[mask], p));
            // The visibility the pixel shows, for one light: where it lies between the two images.
            double shown = -1;
            const float* a = &shadowed.rgba32f[4 * p];
            if (k == 1) {
                const float *l = &expected[0].rgba32f[4 * p], *d = &expected[1].rgba32f[4 * p];
                int c = 0;
                for (int i = 1; i < 3; ++i)
                    if (std::abs(l[i] - d[i]) > std::abs(l[c] - d[c])) c = i;
                shown = (double(a[c]) - d[c]) / (double(l[c]) - d[c]);
                if (mask == 0) r.lowestShown = std::min(r.lowestShown, shown);
            }
            if (examples++ < 40) {
                char line[480];
                const float* e = &expected[mask].rgba32f[4 * p];
                std::snprintf(line, sizeof line,
                              "pixel (%d, %d) P (%.5f, %.5f, %.5f) n (%.3f, %.3f, %.3f) oracle-shadowed mask %u: "
                              "got (%.7g, %.7g, %.7g) expected (%.7g, %.7g, %.7g); v shown %.3f, texel %.5f\n",
                              x, y, s.P.x, s.P.y, s.P.z, s.nf.x, s.nf.y, s.nf.z, mask, a[0], a[1], a[2], e[0], e[1],
                              e[2], shown, farOnly ? texelWidth(maps[0], s.P) : 0.0);
                r.examples += line;
            }
        }
    return r;
}

std::string describe(const OracleCheck& r) {
    std::ostringstream s;
    s << "covered " << r.covered << ", checked " << r.checked << ", near an edge " << r.nearEdge << ", wrong where lit "
      << r.wrongWhereLit << ", wrong where shadowed " << r.wrongWhereShadowed << ", worst relative difference "
      << r.worst;
    for (size_t j = 0; j < r.lit.size(); ++j)
        s << "\nlight " << j << ": lit " << r.lit[j] << ", shadowed " << r.shadowed[j];
    s << "\nchecked pixels by the lights blocked (bit set):";
    for (size_t m = 0; m < r.byMask.size(); ++m) s << " " << m << ": " << r.byMask[m];
    s << "\nlowest visibility shown where the ray cast finds every light unblocked: " << r.lowestShown << "\n"
      << r.examples;
    return s.str();
}

const char* lightName(LightType t) {
    return t == LightType::Spot ? "spot" : t == LightType::Point ? "point" : "directional";
}

}  // namespace

// The box's +Z face is lit at a steep angle next to its convex edges with the top and the +X face, where the
// taps reach the neighbouring faces: what the normal offset's grazing term is for.
TEST_CASE(
    "Away from shadow edges, a pixel is exactly the lit image where the ray cast reaches the light and "
    "exactly the ambient-only image where it does not, for a spot, a point and a directional light",
    "[shadow]") {
    const int mapSize = GENERATE(256, 512);
    for (const Light& light : {castingSpot(), castingPoint(), castingDirectional()}) {
        const Scene scene = boxOverFloor({light});
        const OracleCheck r =
            checkAgainstOracle(scene, boxCamera(), kWidth, kHeight, {0}, shadowOptions(mapSize), true);
        INFO(lightName(light.type) << " light, map " << mapSize << ": " << describe(r));
        // Not vacuous: both classes hold many pixels where the light's diffuse or specular term shows.
        CHECK(r.lit[0] > kWidth * kHeight / 10);
        CHECK(r.shadowed[0] > kWidth * kHeight / 100);
        CHECK(r.nearEdge < r.checked / 10);
        CHECK(r.wrongWhereLit == 0);
        CHECK(r.wrongWhereShadowed == 0);
    }
}

TEST_CASE("No acne: a large plane lit at 80 degrees incidence renders bit for bit as with shadows off", "[shadow]") {
    Scene scene;
    addGeometry(scene, planeGeometry({0, 0, 0}, {0, 0, 6}, {6, 0, 0}), addMaterial(scene, greyMaterial()));
    const double incidence = 80 * kPi / 180;
    const glm::dvec3 toLight(std::sin(incidence) * 0.8, std::cos(incidence), std::sin(incidence) * 0.6);
    const Camera camera = lookAt({0.5, 4.0, 6.0}, {0, 0, -0.5}, {0, 1, 0}, 55 * kPi / 180, 0.1, 100);
    const int mapSize = GENERATE(256, 512);
    SECTION("directional") {
        Light light = directionalLight(glm::vec3(-toLight), {1, 1, 1}, {1, 1, 1}, {0.05f, 0.05f, 0.05f});
        light.castsShadows = true;
        scene.lights = {light};
    }
    SECTION("spot") {
        // At 80 degrees from the normal where its axis meets the plane's centre.
        const glm::dvec3 position = 6.0 * toLight;
        Light light = spotLight(glm::vec3(position), glm::vec3(-position), 0.3f, 0.5f, {3, 3, 3}, {2, 2, 2},
                                {0.05f, 0.05f, 0.05f}, {1, 0, 0.05f});
        light.castsShadows = true;
        scene.lights = {light};
    }
    Renderer renderer(2);
    const Framebuffer on = renderFrame(renderer, scene, camera, kWidth, kHeight, shadowOptions(mapSize));
    CHECK(renderer.stats().shadowMapsRendered == 1);
    const Framebuffer off =
        renderFrame(renderer, scene, camera, kWidth, kHeight, withoutShadows(shadowOptions(mapSize)));
    const Framebuffer dark = renderFrame(renderer, withZeroedLights(scene, 1), camera, kWidth, kHeight,
                                         withoutShadows(shadowOptions(mapSize)));
    INFO(lightName(scene.lights[0].type) << " light, map " << mapSize << ": " << differingPixels(on, off)
                                         << " pixels differ from shadows off");
    CHECK(differingPixels(off, dark) > size_t(kWidth * kHeight / 4));  // the light shows
    CHECK(sameBits(on.rgba32f, off.rgba32f));
}

// With the point light from higher up and a 512 map, facets at ~80 degrees incidence lie next to less steep
// ones: the grazing case of the normal offset on a curved surface.
TEST_CASE(
    "No acne on a curved surface: no pixel of a smooth tessellated sphere that the ray cast says is lit "
    "(away from shadow edges) differs from the lit image",
    "[shadow]") {
    Scene scene;
    addGeometry(scene, floorGeometry(3.0), addMaterial(scene, greyMaterial()));
    const uint32_t sphere =
        addGeometry(scene, uvSphereGeometry({0, 1.1, 0}, 0.9, 40, 20), addMaterial(scene, blueMaterial()));
    const Camera camera = lookAt({0.3, 2.2, 3.6}, {0, 0.9, 0}, {0, 1, 0}, 50 * kPi / 180, 0.1, 100);
    const int mapSize = GENERATE(256, 512);
    // Lights on the camera's side, a little apart from it: the lit hemisphere is in view, with its terminator.
    Light spot = spotLight({1.5f, 3.8f, 2.4f}, {-1.6f, -2.8f, -2.6f}, 0.3f, 0.5f, {1.6f, 1.5f, 1.4f},
                           {0.8f, 0.8f, 0.8f}, {0.08f, 0.08f, 0.08f}, {1, 0, 0.04f});
    Light point =
        pointLight({-1.6f, 2.9f, 1.9f}, {1.3f, 1.2f, 1.0f}, {0.7f, 0.7f, 0.7f}, {0.06f, 0.05f, 0.05f}, {1, 0, 0.05f});
    Light sun = directionalLight({-0.6f, -1.0f, -0.8f}, {0.9f, 0.85f, 0.8f}, {0.6f, 0.6f, 0.6f}, {0.1f, 0.1f, 0.1f});
    // And from higher up, from the sides: more of the terminator in view.
    Light highSpot = spotLight({1.6f, 4.0f, 1.3f}, {-1.8f, -4.0f, -1.5f}, 0.35f, 0.62f, {1.6f, 1.5f, 1.4f},
                               {0.8f, 0.8f, 0.8f}, {0.08f, 0.08f, 0.08f}, {1, 0, 0.04f});
    Light highPoint =
        pointLight({-1.3f, 3.1f, 1.0f}, {1.3f, 1.2f, 1.0f}, {0.7f, 0.7f, 0.7f}, {0.06f, 0.05f, 0.05f}, {1, 0, 0.05f});
    Light highSun =
        directionalLight({-0.5f, -1.0f, -0.35f}, {0.9f, 0.85f, 0.8f}, {0.6f, 0.6f, 0.6f}, {0.1f, 0.1f, 0.1f});
    for (Light light : {spot, point, sun, highSpot, highPoint, highSun}) {
        light.castsShadows = true;
        scene.lights = {light};
        Renderer renderer(2);
        const PhongOptions options = shadowOptions(mapSize);
        const Framebuffer on = renderFrame(renderer, scene, camera, kWidth, kHeight, options);
        const Framebuffer off = renderFrame(renderer, scene, camera, kWidth, kHeight, withoutShadows(options));
        const Framebuffer dark =
            renderFrame(renderer, withZeroedLights(scene, 1), camera, kWidth, kHeight, withoutShadows(options));
        ShadowMap map;
        const std::vector<Draw> draws = sceneDraws(scene);
        REQUIRE(renderShadowMap(renderer, scene, draws, light, camera, double(kWidth) / kHeight, mapSize, map));
        const Oracle oracle(scene);
        const std::vector<Surface> surfaces = surfacesOf(renderer, scene, camera, on);
        int litSphere = 0, acneSphere = 0, litFloor = 0, acneFloor = 0;
        double worst = 0;
        std::string examples;
        for (size_t p = 0; p < surfaces.size(); ++p) {
            const Surface& s = surfaces[p];
            if (!s.covered || samePixel(off, dark, p)) continue;  // (only where the light shows)
            if (oracle.visibility(light, s.P, s.nf) != 1.0) continue;
            if (!sameAround(oracle, light, s, texelWidth(map, s.P), 1.0)) continue;
            const bool onSphere = s.instance == sphere;
            ++(onSphere ? litSphere : litFloor);
            if (samePixel(on, off, p)) continue;
            ++(onSphere ? acneSphere : acneFloor);
            worst = std::max(worst, relativeDifference(on, off, p));
            if (examples.size() < 1200) {
                const glm::dvec3 L = light.type == LightType::Directional
                                         ? -glm::normalize(glm::dvec3(light.direction))
                                         : glm::normalize(glm::dvec3(light.position) - s.P);
                const double shown = (double(on.rgba32f[4 * p + 2]) - dark.rgba32f[4 * p + 2]) /
                                     (double(off.rgba32f[4 * p + 2]) - dark.rgba32f[4 * p + 2]);
                char line[200];
                std::snprintf(line, sizeof line,
                              "pixel (%zu, %zu): P (%.4f, %.4f, %.4f) face n.L %.4f, v shown %.3f, texel %.4f\n",
                              p % kWidth, p / kWidth, s.P.x, s.P.y, s.P.z, glm::dot(s.nf, L), shown,
                              texelWidth(map, s.P));
                examples += line;
            }
        }
        INFO(lightName(light.type) << " light, map " << mapSize << ": lit sphere pixels " << litSphere << ", acne "
                                   << acneSphere << "; lit floor pixels " << litFloor << ", acne " << acneFloor
                                   << "; worst relative difference " << worst << "\n"
                                   << examples);
        CHECK(litSphere > 2000);
        CHECK(acneSphere == 0);
        CHECK(acneFloor == 0);
    }
}

TEST_CASE(
    "No peter-panning: floor points one texel width from the foot of a box standing on the floor, on its "
    "side away from the light, are fully in its shadow, all along the wall",
    "[shadow]") {
    const bool thin = GENERATE(false, true);  // a cube, or a wall 0.08 thick (a few texels)
    const double halfX = thin ? 0.04 : 0.5;
    Scene scene;
    addGeometry(scene, floorGeometry(3.0), addMaterial(scene, greyMaterial()));
    addGeometry(scene, boxGeometry({-halfX, 0, -0.5}, {halfX, 1.0, 0.5}), addMaterial(scene, blueMaterial()));
    // The lights shine from +X at 45 degrees above the foot of the wall on -X, the shadow side.
    const glm::dvec3 foot(-halfX, 0, 0);
    Light spot = spotLight(glm::vec3(foot + glm::dvec3(3, 3, 0)), {-1, -1, 0}, 0.3f, 0.5f, {2, 2, 2}, {1, 1, 1});
    Light point = pointLight(glm::vec3(foot + glm::dvec3(2.5, 2.5, 0)), {2, 2, 2}, {1, 1, 1});
    Light sun = directionalLight({-1, -1, 0}, {1, 1, 1}, {1, 1, 1});
    const Camera camera = lookAt({-3.0, 2.5, 2.5}, {0, 0.3, 0}, {0, 1, 0}, 50 * kPi / 180, 0.1, 100);
    const int mapSize = GENERATE(256, 512);
    Renderer renderer(2);
    const std::vector<Draw> draws = sceneDraws(scene);
    const Oracle oracle(scene);
    for (Light light : {spot, point, sun}) {
        light.castsShadows = true;
        ShadowMap map;
        REQUIRE(renderShadowMap(renderer, scene, draws, light, camera, double(kWidth) / kHeight, mapSize, map));
        int lit = 0, inShadow = 0;
        float highest = 0;
        double widest = 0;  // texel width
        for (int i = 0; i <= 32; ++i) {
            const double z = -0.4 + 0.8 * i / 32;  // along the wall, away from its ends
            const glm::dvec3 F(-halfX, 0, z);
            widest = std::max(widest, texelWidth(map, F));
            const glm::dvec3 P = F - glm::dvec3(texelWidth(map, F), 0, 0);
            inShadow += oracle.visibility(light, P, {0, 1, 0}) == 0;
            // Exactly 0, not merely <= 0.5: the four taps lie within one texel of the lookup point (P raised by at
            // most a texel along the floor's normal), so every tap's light ray passes within two texels of P and,
            // at 45 degrees, meets the box's top or lit side, at least the box's thickness (3.4 texels or more
            // for the thin wall) nearer the light than P, far beyond the one-texel polygon offset, before it reaches P:
            // each tap is shadowed, whatever its bilinear weight.
            const float v = shadowVisibility(map, glm::vec3(P), glm::vec3(0, 1, 0));
            lit += v != 0.0f;
            highest = std::max(highest, v);
        }
        INFO(lightName(light.type) << " light, " << (thin ? "thin wall" : "cube") << ", map " << mapSize << ": " << lit
                                   << " of 33 points not fully shadowed, highest v " << highest << ", box thickness "
                                   << 2 * halfX / widest << " texels or more");
        CHECK(inShadow == 33);  // (the points are in the ray cast's shadow)
        CHECK(lit == 0);
    }
}

TEST_CASE(
    "Two overlapping shadow-casting lights: each pixel far from both lights' shadow edges is the image in "
    "which exactly the lights the ray cast finds blocked have no diffuse and specular term",
    "[shadow]") {  // (and against A, on the box's +Z face)
    const Scene scene = boxOverFloor({castingSpot(), castingPoint()});
    const OracleCheck r = checkAgainstOracle(scene, boxCamera(), kWidth, kHeight, {0, 1}, shadowOptions(512), true);
    INFO(describe(r));
    for (int j = 0; j < 2; ++j) {
        CHECK(r.lit[size_t(j)] > kWidth * kHeight / 10);
        CHECK(r.shadowed[size_t(j)] > kWidth * kHeight / 100);
    }
    CHECK(r.byMask[3] > 100);  // in both shadows at once
    CHECK(r.wrongWhereLit == 0);
    CHECK(r.wrongWhereShadowed == 0);
}

TEST_CASE(
    "A point light inside a closed box adds only its ambient term outside it, on the fast path and on the "
    "reference path",
    "[shadow]") {
    Scene scene;
    addGeometry(scene, floorGeometry(3.0), addMaterial(scene, greyMaterial()));
    addGeometry(scene, boxGeometry({-0.6, 0.8, -0.6}, {0.6, 2.0, 0.6}), addMaterial(scene, blueMaterial()));
    Light inside = pointLight({0.13f, 1.41f, -0.07f}, {2, 2, 2}, {1, 1, 1}, {0.1f, 0.1f, 0.1f}, {1, 0, 0.1f});
    inside.castsShadows = true;
    scene.lights = {inside, directionalLight({0.3f, -1, -0.5f}, {0.3f, 0.3f, 0.3f}, {0.1f, 0.1f, 0.1f})};
    const Camera camera = lookAt({3.2, 3.6, 4.4}, {0, 0.8, 0}, {0, 1, 0}, 50 * kPi / 180, 0.1, 100);
    const bool reference = GENERATE(false, true);
    const int mapSize = GENERATE(256, 512);
    const PhongOptions options = shadowOptions(mapSize, reference);
    Renderer renderer(2);
    const Framebuffer on = renderFrame(renderer, scene, camera, kWidth, kHeight, options);
    const uint32_t maps = renderer.stats().shadowMapsRendered;
    const Framebuffer off = renderFrame(renderer, scene, camera, kWidth, kHeight, withoutShadows(options));
    const Framebuffer outside =
        renderFrame(renderer, withZeroedLights(scene, 1), camera, kWidth, kHeight, withoutShadows(options));
    INFO((reference ? "reference" : "fast path") << ", map " << mapSize << ": " << differingPixels(on, outside)
                                                 << " pixels differ from the light without diffuse and specular");
    CHECK(maps == (reference ? 0u : 1u));
    CHECK(differingPixels(off, outside) > size_t(kWidth * kHeight / 5));  // without shadows it lights the floor
    CHECK(sameBits(on.rgba32f, outside.rgba32f));
}

TEST_CASE("Shadows are identical on 1 and 2 threads", "[shadow]") {
    Scene scene = boxOverFloor({castingSpot(), castingPoint(), castingDirectional()});
    addGeometry(scene, uvSphereGeometry({1.2, 0.5, -0.9}, 0.5, 32, 16), addMaterial(scene, greyMaterial()));
    Renderer one(1), two(2);
    const bool reference = GENERATE(false, true);
    const PhongOptions options = shadowOptions(512, reference);
    const Framebuffer a = renderFrame(one, scene, boxCamera(), kWidth, kHeight, options, ColorFormat::RGBA8);
    const Framebuffer b = renderFrame(two, scene, boxCamera(), kWidth, kHeight, options, ColorFormat::RGBA8);
    const Framebuffer off =
        renderFrame(two, scene, boxCamera(), kWidth, kHeight, withoutShadows(options), ColorFormat::RGBA8);
    CHECK(a.rgba8 != off.rgba8);  // there are shadows
    CHECK(a.rgba8 == b.rgba8);
    if (!reference) {
        const std::vector<Draw> draws = sceneDraws(scene);
        for (const Light& light : scene.lights) {
            ShadowMap m1, m2;
            REQUIRE(renderShadowMap(one, scene, draws, light, boxCamera(), double(kWidth) / kHeight, 512, m1));
            REQUIRE(renderShadowMap(two, scene, draws, light, boxCamera(), double(kWidth) / kHeight, 512, m2));
            INFO(lightName(light.type) << " light");
            CHECK(m1.rendered == m2.rendered);
            CHECK(sameBits(m1.depth, m2.depth));
        }
    }
}

TEST_CASE(
    "The reference path's ray cast agrees with the brute-force oracle at every pixel but a few right on "
    "shadow edges",
    "[shadow]") {
    for (const Light& light : {castingSpot(), castingPoint(), castingDirectional()}) {
        const Scene scene = boxOverFloor({light});
        const OracleCheck r =
            checkAgainstOracle(scene, boxCamera(), kWidth, kHeight, {0}, shadowOptions(512, true), false);
        INFO(lightName(light.type) << " light: " << describe(r));
        CHECK(r.lit[0] > kWidth * kHeight / 10);
        CHECK(r.shadowed[0] > kWidth * kHeight / 100);
        // Both cast exact rays against the same float-rounded triangles; they start from different points
        // (the reference from the fragment's interpolated position, the oracle from the depth buffer's, put back
        // on the triangle's plane: apart by ~1e-6 here) and off the surface by different amounts (2^-18 of the
        // largest coordinate along the shading normal, 1e-5 along the face normal). Only a pixel whose world
        // point lies that close to a shadow edge can differ: a pixel-wide band of the image's shadow outlines
        // (~1000 pixels) holds such a point with a probability of ~1e-4 each. Bound: 0.1 % of the covered pixels.
        CHECK(r.wrongWhereLit + r.wrongWhereShadowed <= r.covered / 1000);
    }
}

namespace {

// A floor under a small quad high above it, lit from above by a spot and a directional light that cast shadows;
// the camera sees the floor only, the quad being above its frustum (so that no pixel shows the quad itself).
// The quad has vertex colours (alpha `vertexAlpha`) whatever its mode, so that every variant is shaded by the
// same (textured) shader.
Scene quadOverFloor(AlphaMode mode, float factorAlpha, float vertexAlpha) {
    Scene s;
    addGeometry(s, floorGeometry(3.0), addMaterial(s, greyMaterial()));
    Geometry quad = planeGeometry({0, 2.2, 0}, {0.45, 0, 0}, {0, 0, 0.45});  // facing down
    quad.colors.assign(quad.positions.size(), glm::vec4(1, 1, 1, vertexAlpha));
    Material m = blueMaterial();
    m.alphaMode = mode;
    m.alphaCutoff = 0.5f;
    m.baseColor.w = factorAlpha;
    addGeometry(s, quad, addMaterial(s, m));
    Light spot = spotLight({0.1f, 4.0f, 0.05f}, {0, -1, 0}, 0.4f, 0.7f, {3, 3, 3}, {1, 1, 1}, {0.05f, 0.05f, 0.05f},
                           {1, 0, 0.05f});
    Light sun = directionalLight({0.15f, -1, 0.1f}, {0.5f, 0.5f, 0.5f}, {0.3f, 0.3f, 0.3f}, {0.05f, 0.05f, 0.05f});
    spot.castsShadows = sun.castsShadows = true;
    s.lights = {spot, sun};
    return s;
}
Camera quadCamera() { return lookAt({0, 1.2, 3.2}, {0, 0, -0.3}, {0, 1, 0}, 50 * kPi / 180, 0.1, 100); }

}  // namespace

TEST_CASE("BLEND primitives cast no shadow, MASK ones cast where their alpha reaches the cutoff", "[shadow]") {
    const bool reference = GENERATE(false, true);
    const PhongOptions options = shadowOptions(512, reference);
    Renderer renderer(2);
    const auto frame = [&](const Scene& scene, const PhongOptions& o) {
        return renderFrame(renderer, scene, quadCamera(), kWidth, kHeight, o);
    };
    const Scene opaque = quadOverFloor(AlphaMode::Opaque, 1.0f, 1.0f);
    {  // The quad is out of view, but between the lights and the floor in view.
        const Framebuffer f = frame(opaque, options);
        const std::vector<Surface> surfaces = surfacesOf(renderer, opaque, quadCamera(), f);
        CHECK(std::none_of(surfaces.begin(), surfaces.end(),
                           [](const Surface& s) { return s.covered && s.instance == 1; }));
    }
    const Framebuffer off = frame(opaque, withoutShadows(options));
    const Framebuffer opaqueOn = frame(opaque, options);
    INFO((reference ? "reference" : "fast path"));
    CHECK(differingPixels(opaqueOn, off) > size_t(kWidth * kHeight / 20));  // an OPAQUE quad casts
    SECTION("BLEND") {
        const Framebuffer on = frame(quadOverFloor(AlphaMode::Blend, 0.5f, 1.0f), options);
        INFO(differingPixels(on, off) << " pixels differ from shadows off");
        CHECK(sameBits(on.rgba32f, off.rgba32f));
    }
    SECTION("MASK below the cutoff everywhere") {
        for (const auto& [factor, vertex] : {std::pair{0.3f, 1.0f}, std::pair{1.0f, 0.3f}, std::pair{0.7f, 0.7f}}) {
            const Framebuffer on = frame(quadOverFloor(AlphaMode::Mask, factor, vertex), options);
            INFO("alpha factor " << factor << ", vertex alpha " << vertex << ": " << differingPixels(on, off)
                                 << " pixels differ from shadows off");
            CHECK(sameBits(on.rgba32f, off.rgba32f));
        }
    }
    SECTION("MASK above the cutoff everywhere") {
        for (const auto& [factor, vertex] : {std::pair{0.8f, 1.0f}, std::pair{1.0f, 0.8f}, std::pair{0.6f, 0.9f}}) {
            const Framebuffer on = frame(quadOverFloor(AlphaMode::Mask, factor, vertex), options);
            INFO("alpha factor " << factor << ", vertex alpha " << vertex << ": " << differingPixels(on, opaqueOn)
                                 << " pixels differ from the OPAQUE quad's");
            CHECK(sameBits(on.rgba32f, opaqueOn.rgba32f));
        }
    }
}

// An alpha equal to the cutoff passes the test; the reference's rays interpolate it exactly where the corners agree.
TEST_CASE("A MASK quad whose alpha equals the cutoff everywhere casts like an OPAQUE one", "[shadow]") {
    const bool reference = GENERATE(false, true);
    const PhongOptions options = shadowOptions(512, reference);
    Renderer renderer(2);
    for (const auto& [factor, vertex] : {std::pair{1.0f, 0.5f}, std::pair{0.5f, 1.0f}}) {
        const Scene opaque = quadOverFloor(AlphaMode::Opaque, factor, vertex);
        const Framebuffer off = renderFrame(renderer, opaque, quadCamera(), kWidth, kHeight, withoutShadows(options));
        const Framebuffer opaqueOn = renderFrame(renderer, opaque, quadCamera(), kWidth, kHeight, options);
        const Framebuffer on = renderFrame(renderer, quadOverFloor(AlphaMode::Mask, factor, vertex), quadCamera(),
                                           kWidth, kHeight, options);
        INFO((reference ? "reference" : "fast path")
             << ", alpha factor " << factor << ", vertex alpha " << vertex << ": " << differingPixels(on, opaqueOn)
             << " of the " << differingPixels(opaqueOn, off) << " pixels the OPAQUE quad shadows differ from it");
        CHECK(sameBits(on.rgba32f, opaqueOn.rgba32f));
    }
}

// A BLEND surface is shaded, so it receives shadows: the contract's v applies to every fragment. With the
// directional light, the floor lies beyond every caster: the orthographic depth range must hold receivers too.
TEST_CASE(
    "A BLEND surface receives shadows like an opaque one: away from shadow edges it is lit where the ray "
    "cast reaches the light and ambient-only where it does not",
    "[shadow]") {
    for (const Light& light : {castingSpot(), castingPoint(), castingDirectional()}) {
        Scene scene = boxOverFloor({light});
        scene.materials[0].alphaMode = AlphaMode::Blend;  // the floor
        scene.materials[0].baseColor.w = 0.75f;
        const OracleCheck r = checkAgainstOracle(scene, boxCamera(), kWidth, kHeight, {0}, shadowOptions(512), true);
        INFO(lightName(light.type) << " light: " << describe(r));
        CHECK(r.lit[0] > kWidth * kHeight / 10);
        CHECK(r.shadowed[0] > kWidth * kHeight / 100);
        CHECK(r.wrongWhereLit == 0);
        CHECK(r.wrongWhereShadowed == 0);
    }
}

namespace {

size_t nonFinite(const Framebuffer& fb) {
    return size_t(std::count_if(fb.rgba32f.begin(), fb.rgba32f.end(), [](float v) { return !std::isfinite(v); }));
}

}  // namespace

TEST_CASE(
    "Stiff cases give finite colours only: a light on a surface, a light at a box corner, a tiny cone, a "
    "huge scene, a tiny near plane",
    "[shadow]") {
    struct Case {
        std::string name;
        Scene scene;
        Camera camera;
    };
    std::vector<Case> cases;
    const auto casting = [](Light l) {
        l.castsShadows = true;
        return l;
    };
    {
        Light onFloor = pointLight({0.9f, 0.0f, 0.7f}, {2, 2, 2}, {1, 1, 1}, {0.1f, 0.1f, 0.1f}, {1, 0, 0.1f});
        Light spotOnFloor = spotLight({-0.8f, 0.0f, 0.9f}, {0.3f, 0.0f, -1.0f}, 0.5f, 0.9f, {2, 2, 2}, {1, 1, 1});
        Light wideOnFloor = spotLight({0.3f, 0.0f, -0.9f}, {0.0f, 1.0f, 0.0f}, 0.8f, 1.4f, {2, 2, 2}, {1, 1, 1});
        cases.push_back({"lights on the floor's surface",
                         boxOverFloor({casting(onFloor), casting(spotOnFloor), casting(wideOnFloor)}), boxCamera()});
    }
    {
        Light corner = pointLight({0.5f, 1.4f, 0.5f}, {2, 2, 2}, {1, 1, 1}, {0.1f, 0.1f, 0.1f}, {1, 0, 0.1f});
        Light bottom = spotLight({-0.5f, 0.6f, 0.5f}, {0, -1, 0}, 0.3f, 0.5f, {2, 2, 2}, {1, 1, 1});
        Light inward = spotLight({0.5f, 0.6f, -0.5f}, {-1, 1, 1}, 0.3f, 0.5f, {2, 2, 2}, {1, 1, 1});
        cases.push_back(
            {"lights at box corners", boxOverFloor({casting(corner), casting(bottom), casting(inward)}), boxCamera()});
    }
    {
        Light tiny = spotLight({1.5f, 3.5f, 1.5f}, {-1.5f, -2.5f, -1.5f}, 0.0f, 1e-6f, {2, 2, 2}, {1, 1, 1});
        Light small = spotLight({-1.5f, 3.5f, 1.5f}, {1.5f, -2.5f, -1.5f}, 5e-4f, 1e-3f, {2, 2, 2}, {1, 1, 1});
        Light zero = spotLight({0.0f, 3.5f, 0.0f}, {0, -1, 0}, 0.0f, 0.0f, {2, 2, 2}, {1, 1, 1});
        cases.push_back({"tiny cones", boxOverFloor({casting(tiny), casting(small), casting(zero)}), boxCamera()});
    }
    {
        const double k = 1e5;
        Scene s = boxOverFloor({casting(castingSpot()), casting(castingPoint()), casting(castingDirectional())});
        for (Instance& inst : s.instances) {
            inst.worldFromModel = glm::mat4(float(k));  // uniform scale
            inst.worldFromModel[3][3] = 1.0f;
        }
        for (Light& l : s.lights) {
            l.position *= float(k);
            l.quadratic /= float(k * k);
        }
        Camera c = boxCamera();
        c.worldFromView[3] = glm::dvec4(glm::dvec3(c.worldFromView[3]) * k, 1.0);
        c.znear = 0.1;
        c.zfar = kInfinity;
        cases.push_back({"a scene 1e5 times larger (near plane 0.1)", s, c});
    }
    {
        Camera c = boxCamera();
        c.znear = 1e-5;
        c.zfar = kInfinity;
        cases.push_back(
            {"a near plane at 1e-5", boxOverFloor({castingSpot(), castingPoint(), castingDirectional()}), c});
        Camera close = lookAt({0.45, 1.0, 0.6}, {0.0, 0.9, 0.5}, {0, 1, 0}, 50 * kPi / 180, 1e-5, kInfinity);
        cases.push_back({"a near plane at 1e-5, the eye almost on the box",
                         boxOverFloor({castingSpot(), castingPoint(), castingDirectional()}), close});
    }
    Renderer renderer(2);
    for (const Case& c : cases) {
        for (const bool reference : {false, true}) {
            INFO(c.name << (reference ? ", reference" : ", fast path"));
            const Framebuffer fb = renderFrame(renderer, c.scene, c.camera, 160, 120, shadowOptions(256, reference));
            CHECK(nonFinite(fb) == 0);
        }
        // The maps' visibility itself, at the pixels' world points: in [0, 1].
        const std::vector<Draw> draws = sceneDraws(c.scene);
        Framebuffer fb;
        REQUIRE(resizeFramebuffer(fb, 160, 120, ColorFormat::RGBA32F));
        renderPhong(renderer, c.scene, draws, c.camera, withoutShadows(shadowOptions(256)), fb);
        const glm::dmat4 worldFromClip = glm::inverse(clipFromWorld(c.camera, 160.0 / 120.0));
        for (const Light& light : c.scene.lights) {
            ShadowMap map;
            if (!renderShadowMap(renderer, c.scene, draws, light, c.camera, 160.0 / 120.0, 256, map)) continue;
            int outside = 0;
            for (int y = 0; y < 120; ++y)
                for (int x = 0; x < 160; ++x) {
                    const float depth = fb.depth[size_t(y) * 160 + size_t(x)];
                    if (!(depth > 0)) continue;
                    const glm::dvec4 w =
                        worldFromClip * glm::dvec4(2.0 * (x + 0.5) / 160 - 1, 1 - 2.0 * (y + 0.5) / 120, depth, 1);
                    const float v = shadowVisibility(map, glm::vec3(glm::dvec3(w) / w.w), glm::vec3(0, 1, 0));
                    outside += !(v >= 0.0f && v <= 1.0f);
                }
            INFO(c.name << ", " << lightName(light.type) << " light's map");
            CHECK(outside == 0);
        }
    }
}

TEST_CASE(
    "A shadow map is kept while the light, the draws and the camera are unchanged and rendered anew when "
    "one changes or when keepShadowMaps is off (a spot light's perspective map whatever the camera); a kept map "
    "gives the image a new one does",
    "[shadow]") {
    Scene scene = boxOverFloor({castingSpot(), castingPoint()});
    Renderer renderer(2);
    PhongOptions keep = shadowOptions(512), rebuild = keep;
    rebuild.keepShadowMaps = false;
    const auto frame = [&](const PhongOptions& o, const Camera& camera = boxCamera()) {
        return renderFrame(renderer, scene, camera, kWidth, kHeight, o);
    };
    const auto stats = [&]() {
        return std::pair{renderer.stats().shadowMapsRendered, renderer.stats().shadowMapsKept};
    };
    using Counts = std::pair<uint32_t, uint32_t>;  // (rendered, kept)

    const Framebuffer first = frame(keep);
    CHECK(stats() == Counts{2, 0});
    const Framebuffer second = frame(keep);
    CHECK(stats() == Counts{0, 2});
    CHECK(sameBits(second.rgba32f, first.rgba32f));
    const Framebuffer rebuilt = frame(rebuild);
    CHECK(stats() == Counts{2, 0});
    CHECK(sameBits(rebuilt.rgba32f, first.rgba32f));
    frame(rebuild);
    CHECK(stats() == Counts{2, 0});  // every frame

    // Moving one light renders its map anew and keeps the other's.
    scene.lights[0].position.x += 0.3f;
    const Framebuffer moved = frame(keep);
    CHECK(stats() == Counts{1, 1});
    CHECK(differingPixels(moved, first) > 100);
    {
        Renderer fresh(2);
        CHECK(sameBits(moved.rgba32f, renderFrame(fresh, scene, boxCamera(), kWidth, kHeight, keep).rgba32f));
    }
    frame(keep);
    CHECK(stats() == Counts{0, 2});
    // So do a moved draw, a moved camera and another map size.
    scene.instances[1].worldFromModel[3].x += 0.1f;
    frame(keep);
    CHECK(stats() == Counts{2, 0});
    Camera camera = boxCamera();
    camera.worldFromView[3].y += 0.2;
    const Framebuffer otherView = frame(keep, camera);
    CHECK(stats() == Counts{1, 1});  // the point light's cube map anew; the spot's cone map serves any view
    {
        Renderer fresh(2);
        CHECK(sameBits(otherView.rgba32f, renderFrame(fresh, scene, camera, kWidth, kHeight, keep).rgba32f));
    }
    PhongOptions bigger = keep;
    bigger.shadowMapSize = 256;
    frame(bigger, camera);
    CHECK(stats() == Counts{2, 0});
    const Framebuffer last = frame(bigger, camera);
    CHECK(stats() == Counts{0, 2});
    {
        Renderer fresh(2);
        CHECK(sameBits(last.rgba32f, renderFrame(fresh, scene, camera, kWidth, kHeight, bigger).rgba32f));
    }
}

// The cache's key holds what a MASK material's alpha test reads.
TEST_CASE("A kept shadow map follows a change of a MASK material's alpha", "[shadow]") {
    Scene scene = quadOverFloor(AlphaMode::Mask, 0.3f, 1.0f);  // casts nothing
    Renderer renderer(2);
    const PhongOptions options = shadowOptions(512);
    const Framebuffer before = renderFrame(renderer, scene, quadCamera(), kWidth, kHeight, options);
    scene.materials[1].baseColor.w = 0.8f;  // now casts
    const Framebuffer after = renderFrame(renderer, scene, quadCamera(), kWidth, kHeight, options);
    const uint32_t rendered = renderer.stats().shadowMapsRendered;
    Renderer fresh(2);
    const Framebuffer expected = renderFrame(fresh, scene, quadCamera(), kWidth, kHeight, options);
    INFO(differingPixels(after, expected)
         << " pixels differ from a fresh renderer's; " << rendered << " maps rendered anew");
    CHECK(differingPixels(before, expected) > 100);
    CHECK(rendered == 2);
    CHECK(sameBits(after.rgba32f, expected.rgba32f));
}

TEST_CASE(
    "renderShadowMap renders no map for a light that reaches nothing the camera sees, and rejects a size "
    "outside [kMinShadowMapSize, kMaxShadowMapSize]",
    "[shadow]") {
    Scene scene = boxOverFloor({});
    const std::vector<Draw> draws = sceneDraws(scene);
    Renderer renderer(2);
    const double aspect = double(kWidth) / kHeight;
    ShadowMap map;
    SECTION("a point light whose range ends short of the scene") {
        Light far = pointLight({12, 3, 12}, {2, 2, 2}, {1, 1, 1}, {0.1f, 0.1f, 0.1f}, {1, 0, 0.1f}, 2.0f);
        far.castsShadows = true;
        map.rendered = 0xFF;
        CHECK_FALSE(renderShadowMap(renderer, scene, draws, far, boxCamera(), aspect, 256, map));
        CHECK(map.rendered == 0);
        Light near = far;
        near.range = 30;
        CHECK(renderShadowMap(renderer, scene, draws, near, boxCamera(), aspect, 256, map));
        CHECK(map.rendered != 0);
        // renderPhong renders none either, and shades as without shadows.
        scene.lights = {far, castingDirectional()};
        scene.lights[1].castsShadows = false;
        const Framebuffer on = renderFrame(renderer, scene, boxCamera(), kWidth, kHeight, shadowOptions(256));
        CHECK(renderer.stats().shadowMapsRendered == 0);
        CHECK(renderer.stats().shadowMapsKept == 0);
        const Framebuffer off =
            renderFrame(renderer, scene, boxCamera(), kWidth, kHeight, withoutShadows(shadowOptions(256)));
        CHECK(sameBits(on.rgba32f, off.rgba32f));
    }
    SECTION("a spot light whose cone misses the scene") {
        Light up = spotLight({0, 10, 0}, {0, 1, 0}, 0.2f, 0.3f, {2, 2, 2}, {1, 1, 1});
        map.rendered = 0xFF;
        CHECK_FALSE(renderShadowMap(renderer, scene, draws, up, boxCamera(), aspect, 256, map));
        CHECK(map.rendered == 0);
    }
    SECTION("sizes") {
        const Light light = castingSpot();
        for (int size : {kMinShadowMapSize - 1, kMaxShadowMapSize + 1, 0, -256}) {
            INFO("size " << size);
            CHECK_THROWS_AS(renderShadowMap(renderer, scene, draws, light, boxCamera(), aspect, size, map),
                            std::invalid_argument);
        }
        CHECK(renderShadowMap(renderer, scene, draws, light, boxCamera(), aspect, kMinShadowMapSize, map));
        CHECK(map.size == kMinShadowMapSize);
        CHECK(map.depth.size() == size_t(kMinShadowMapSize * kMinShadowMapSize));
        // Through renderPhong's option as well.
        scene.lights = {light};
        PhongOptions o = shadowOptions(kMaxShadowMapSize + 1);
        Framebuffer fb;
        REQUIRE(resizeFramebuffer(fb, kWidth, kHeight, ColorFormat::RGBA32F));
        CHECK_THROWS_AS(renderPhong(renderer, scene, draws, boxCamera(), o, fb), std::invalid_argument);
    }
}

TEST_CASE("A cube map leaves out the faces through which no visible point can be lit", "[shadow]") {
    // A point light above a small floor seen from above: the whole floor lies in the -Y face's pyramid.
    Scene scene;
    addGeometry(scene, floorGeometry(1.5), addMaterial(scene, greyMaterial()));
    Light light = pointLight({0.1f, 2.0f, -0.05f}, {2, 2, 2}, {1, 1, 1}, {0.1f, 0.1f, 0.1f}, {1, 0, 0.1f});
    light.castsShadows = true;
    scene.lights = {light};
    const Camera camera = lookAt({0, 6, 0.01}, {0, 0, 0}, {0, 0, -1}, 50 * kPi / 180, 0.1, 100);
    Renderer renderer(2);
    ShadowMap map;
    REQUIRE(renderShadowMap(renderer, scene, sceneDraws(scene), light, camera, double(kWidth) / kHeight, 256, map));
    CHECK(map.kind == ShadowMapKind::Cube);
    CHECK(map.rendered == 1u << 3);  // -Y only
    CHECK(map.depth.size() == size_t(256 * 256));
    // and the floor is lit everywhere, as without shadows.
    const Framebuffer on = renderFrame(renderer, scene, camera, kWidth, kHeight, shadowOptions(256));
    const Framebuffer off = renderFrame(renderer, scene, camera, kWidth, kHeight, withoutShadows(shadowOptions(256)));
    CHECK(sameBits(on.rgba32f, off.rgba32f));
}

// A bounding-sphere test of the cone cannot tell with the light inside the sphere, and the large floor below
// is outside no single side plane of the +Y face's pyramid (only behind it).
TEST_CASE(
    "No map, and no cube face, is rendered through which no visible point can be lit, also where a "
    "bounding sphere or a single side plane cannot tell",
    "[shadow]") {
    Renderer renderer(2);
    ShadowMap map;
    SECTION("a spot light pointing up, just above the scene") {
        const Scene scene = boxOverFloor({});
        const Light up = spotLight({0, 3, 0}, {0, 1, 0}, 0.2f, 0.3f, {2, 2, 2}, {1, 1, 1});
        CHECK_FALSE(
            renderShadowMap(renderer, scene, sceneDraws(scene), up, boxCamera(), double(kWidth) / kHeight, 256, map));
        CHECK(map.rendered == 0);
    }
    SECTION("a point light above a large floor") {
        Scene scene;
        addGeometry(scene, floorGeometry(5.0), addMaterial(scene, greyMaterial()));
        const Light light = pointLight({0.1f, 2.0f, -0.05f}, {2, 2, 2}, {1, 1, 1});
        const Camera camera = lookAt({0, 9, 0.01}, {0, 0, 0}, {0, 0, -1}, 70 * kPi / 180, 0.1, 100);
        REQUIRE(renderShadowMap(renderer, scene, sceneDraws(scene), light, camera, double(kWidth) / kHeight, 256, map));
        INFO("faces rendered: " << int(map.rendered));
        CHECK((map.rendered & 1u << 2) == 0);  // +Y sees only the sky
    }
}
