// Scenes built in code for the Phong, texture and stability tests (a UV sphere, planes, lights),
// a renderer wrapper, and an independent way back from a pixel to what it shows: the camera ray
// through the pixel centre (camera.h conventions written out again) intersected in double with the
// scene's world-space triangles, giving the world point, the interpolated normal and the UVs that
// the contract's "One fragment" needs (evaluated by phong_reference.h).
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstdint>
#include <numbers>
#include <optional>
#include <utility>
#include <stdexcept>
#include <vector>

#include <glm/glm.hpp>

#include "support/phong_reference.h"
#include "tessera/camera.h"
#include "tessera/framebuffer.h"
#include "tessera/phong.h"
#include "tessera/render.h"
#include "tessera/scene.h"

namespace tessera::test {

// --- scene building ------------------------------------------------------------------------

inline uint32_t addMaterial(Scene& scene, const Material& m) {
    scene.materials.push_back(m);
    return uint32_t(scene.materials.size() - 1);
}

inline Material phongMaterial(glm::vec3 ambient, glm::vec3 diffuse, glm::vec3 specular, float shininess,
                              glm::vec3 emissive = glm::vec3(0.0f)) {
    Material m;
    m.ambient = ambient;
    m.diffuse = diffuse;
    m.specular = specular;
    m.shininess = shininess;
    m.emissive = emissive;
    return m;
}

inline uint32_t addGeometry(Scene& scene, Geometry g, uint32_t material,
                            const glm::mat4& worldFromModel = glm::mat4(1.0f)) {
    scene.geometries.push_back(std::move(g));
    Instance inst;
    inst.geometry = uint32_t(scene.geometries.size() - 1);
    inst.material = material;
    inst.worldFromModel = worldFromModel;
    scene.instances.push_back(inst);
    return uint32_t(scene.instances.size() - 1);
}

// A parallelogram centre ± u ± v, two triangles, front side toward cross(u, v), constant normal,
// UVs (0,0)..(uvScale) over the corners (u grows along `u`, v along `v`).
inline Geometry planeGeometry(glm::dvec3 centre, glm::dvec3 u, glm::dvec3 v, glm::dvec2 uvScale = {1, 1}) {
    Geometry g;
    const glm::dvec3 n = glm::normalize(glm::cross(u, v));
    const glm::dvec3 corners[4] = {centre - u - v, centre + u - v, centre + u + v, centre - u + v};
    const glm::dvec2 uvs[4] = {{0, 0}, {uvScale.x, 0}, {uvScale.x, uvScale.y}, {0, uvScale.y}};
    for (int k = 0; k < 4; ++k) {
        g.positions.push_back(glm::vec3(corners[k]));
        g.normals.push_back(glm::vec3(n));
        g.uvs.push_back(glm::vec2(uvs[k]));
    }
    g.indices = {0, 1, 2, 0, 2, 3};
    return g;
}

// A UV sphere with analytic unit normals; triangles wound counter-clockwise seen from outside.
inline Geometry uvSphereGeometry(glm::dvec3 centre, double radius, int slices, int stacks) {
    Geometry g;
    for (int i = 0; i <= stacks; ++i) {
        const double theta = std::numbers::pi * i / stacks;
        for (int j = 0; j <= slices; ++j) {
            const double phi = 2 * std::numbers::pi * j / slices;
            const glm::dvec3 n(std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi));
            g.positions.push_back(glm::vec3(centre + radius * n));
            g.normals.push_back(glm::vec3(n));
            g.uvs.push_back(glm::vec2(float(j) / slices, float(i) / stacks));
        }
    }
    auto id = [&](int i, int j) { return uint32_t(i * (slices + 1) + j); };
    auto tri = [&](uint32_t a, uint32_t b, uint32_t c) {
        const glm::dvec3 pa(g.positions[a]), pb(g.positions[b]), pc(g.positions[c]);
        const glm::dvec3 cr = glm::cross(pb - pa, pc - pa);
        if (glm::dot(cr, cr) == 0) return;  // degenerate at the poles
        if (glm::dot(cr, (pa + pb + pc) / 3.0 - centre) < 0) std::swap(b, c);
        g.indices.insert(g.indices.end(), {a, b, c});
    };
    for (int i = 0; i < stacks; ++i)
        for (int j = 0; j < slices; ++j) {
            tri(id(i, j), id(i + 1, j), id(i + 1, j + 1));
            tri(id(i, j), id(i + 1, j + 1), id(i, j + 1));
        }
    return g;
}

inline Light directionalLight(glm::vec3 direction, glm::vec3 diffuse, glm::vec3 specular,
                              glm::vec3 ambient = glm::vec3(0.0f)) {
    Light l;
    l.type = LightType::Directional;
    l.direction = glm::vec3(glm::normalize(glm::dvec3(direction)));
    l.diffuse = diffuse;
    l.specular = specular;
    l.ambient = ambient;
    return l;
}

inline Light pointLight(glm::vec3 position, glm::vec3 diffuse, glm::vec3 specular, glm::vec3 ambient = glm::vec3(0.0f),
                        glm::vec3 attenuation = {1, 0, 1}, float range = 0) {
    Light l;
    l.type = LightType::Point;
    l.position = position;
    l.diffuse = diffuse;
    l.specular = specular;
    l.ambient = ambient;
    l.constant = attenuation.x;
    l.linear = attenuation.y;
    l.quadratic = attenuation.z;
    l.range = range;
    return l;
}

inline Light spotLight(glm::vec3 position, glm::vec3 direction, float inner, float outer, glm::vec3 diffuse,
                       glm::vec3 specular, glm::vec3 ambient = glm::vec3(0.0f), glm::vec3 attenuation = {1, 0, 1},
                       float range = 0) {
    Light l = pointLight(position, diffuse, specular, ambient, attenuation, range);
    l.type = LightType::Spot;
    l.direction = glm::vec3(glm::normalize(glm::dvec3(direction)));
    l.innerConeAngle = inner;
    l.outerConeAngle = outer;
    return l;
}

// A checkerboard texture (squares of `check` texels, values a and b) with a box-filtered mip chain
// down to 1x1 (width and height powers of two).
inline Texture checkerTexture(int width, int height, int check, glm::vec4 a = glm::vec4(0, 0, 0, 1),
                              glm::vec4 b = glm::vec4(1, 1, 1, 1)) {
    Texture t;
    Texture::Level base;
    base.width = width;
    base.height = height;
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) base.texels.push_back(((x / check + y / check) & 1) ? b : a);
    t.levels.push_back(std::move(base));
    while (t.levels.back().width > 1 || t.levels.back().height > 1) {
        const Texture::Level& src = t.levels.back();
        Texture::Level dst;
        dst.width = std::max(1, src.width / 2);
        dst.height = std::max(1, src.height / 2);
        for (int y = 0; y < dst.height; ++y)
            for (int x = 0; x < dst.width; ++x) {
                glm::dvec4 sum(0.0);
                int n = 0;
                for (int dy = 0; dy < 2; ++dy)
                    for (int dx = 0; dx < 2; ++dx) {
                        const int sx = std::min(2 * x + dx, src.width - 1), sy = std::min(2 * y + dy, src.height - 1);
                        sum += glm::dvec4(src.texels[size_t(sy) * size_t(src.width) + size_t(sx)]);
                        ++n;
                    }
                dst.texels.push_back(glm::vec4(sum / double(n)));
            }
        t.levels.push_back(std::move(dst));
    }
    return t;
}

// --- rendering -------------------------------------------------------------------------------

inline Renderer& testRenderer() {
    static Renderer renderer(2);
    return renderer;
}

inline Framebuffer renderImage(const Scene& scene, const Camera& camera, int width, int height,
                               const PhongOptions& options, ColorFormat format) {
    Framebuffer fb;
    if (!resizeFramebuffer(fb, width, height, format)) throw std::invalid_argument("renderImage: size");
    const std::vector<Draw> draws = sceneDraws(scene);
    renderPhong(testRenderer(), scene, draws, camera, options, fb);
    return fb;
}

// How far two RGBA8 images of one size differ in RGB: the largest channel difference and the share of
// pixels with a channel off by more than one unit. Written out here so that the core's tests need no image
// library; tessera::image's compareImages reports the same two measures through OpenImageIO.
struct Rgb8Difference {
    int maxAbs = 0;
    double fractionAbove1 = 0;
};
inline Rgb8Difference rgb8Difference(const Framebuffer& a, const Framebuffer& b) {
    if (a.width != b.width || a.height != b.height || a.rgba8.size() != b.rgba8.size())
        throw std::invalid_argument("rgb8Difference: the images differ in size or format");
    Rgb8Difference d;
    size_t above1 = 0;
    for (size_t p = 0; p + 4 <= a.rgba8.size(); p += 4) {
        int worst = 0;
        for (size_t c = 0; c < 3; ++c) worst = std::max(worst, std::abs(int(a.rgba8[p + c]) - int(b.rgba8[p + c])));
        d.maxAbs = std::max(d.maxAbs, worst);
        above1 += worst > 1;
    }
    d.fractionAbove1 = double(above1) / (double(a.width) * a.height);
    return d;
}

inline PhongOptions referenceOptions() {
    PhongOptions o;
    o.reference = true;
    return o;
}

inline bool depthWritten(const Framebuffer& fb, int x, int y) {
    return fb.depth[size_t(y) * size_t(fb.width) + size_t(x)] > 0.0f;
}

inline glm::dvec3 pixelRGB32F(const Framebuffer& fb, int x, int y) {
    const float* p = &fb.rgba32f[(size_t(y) * size_t(fb.width) + size_t(x)) * 4];
    return {p[0], p[1], p[2]};
}
inline glm::ivec3 pixelRGB8(const Framebuffer& fb, int x, int y) {
    const uint8_t* p = &fb.rgba8[(size_t(y) * size_t(fb.width) + size_t(x)) * 4];
    return {p[0], p[1], p[2]};
}

// --- from a pixel back to the surface ---------------------------------------------------------

struct Ray {
    glm::dvec3 origin, direction;  // direction unit
};

// The ray from the eye through screen point (sx, sy) (pixels, y down; a pixel centre is x + 0.5).
inline Ray screenRay(const Camera& camera, int width, int height, double sx, double sy) {
    glm::dvec3 right(camera.worldFromView[0]), up(camera.worldFromView[1]), back(camera.worldFromView[2]);
    right = glm::normalize(right);
    up = glm::normalize(up);
    back = glm::normalize(back);
    const double t = std::tan(camera.yfov / 2), aspect = double(width) / height;
    const double nx = 2.0 * sx / width - 1.0, ny = 1.0 - 2.0 * sy / height;
    return {glm::dvec3(camera.worldFromView[3]), glm::normalize(right * (nx * t * aspect) + up * (ny * t) - back)};
}
inline Ray pixelRay(const Camera& camera, int width, int height, int x, int y) {
    return screenRay(camera, width, height, x + 0.5, y + 0.5);
}

struct Hit {
    double t = 0;
    glm::dvec3 P{0.0};
    glm::dvec3 normal{0.0};  // interpolated corner normals (not normalized), flipped on a drawn back face
    glm::dvec3 face{0.0};    // unit geometric normal of the side facing... the front side (flipped on a back face)
    glm::dvec2 uv{0.0};
    double b[3] = {0, 0, 0};  // barycentrics of the corners
    uint32_t instance = 0, triangle = 0, material = 0;
    bool backFacing = false;
};

// Nearest intersection of ray with the scene's triangles (brute force, double precision), with the
// contract's culling (single-sided materials cull back faces) and corner-normal rules.
inline std::optional<Hit> castRay(const Scene& scene, const Ray& ray) {
    std::optional<Hit> best;
    for (uint32_t ii = 0; ii < scene.instances.size(); ++ii) {
        const Instance& inst = scene.instances[ii];
        const Geometry& g = scene.geometries[inst.geometry];
        const glm::dmat4 m(inst.worldFromModel);
        const glm::dmat3 nm = glm::transpose(glm::inverse(glm::dmat3(m)));
        const bool mirrored = glm::determinant(glm::dmat3(m)) < 0;
        const bool doubleSided = scene.materials[inst.material].doubleSided;
        const size_t triangles = (g.indices.empty() ? g.positions.size() : g.indices.size()) / 3;
        for (size_t t = 0; t < triangles; ++t) {
            uint32_t idx[3];
            glm::dvec3 p[3];
            for (int k = 0; k < 3; ++k) {
                idx[k] = g.indices.empty() ? uint32_t(3 * t + size_t(k)) : g.indices[3 * t + size_t(k)];
                // World positions as the vertex stage stores them (float).
                p[k] = glm::dvec3(glm::vec3(m * glm::dvec4(glm::dvec3(g.positions[idx[k]]), 1.0)));
            }
            const glm::dvec3 e1 = p[1] - p[0], e2 = p[2] - p[0];
            glm::dvec3 face = refNormalize(glm::cross(e1, e2));
            if (mirrored) face = -face;
            if (face == glm::dvec3(0.0)) continue;
            const bool back = glm::dot(face, ray.origin - p[0]) < 0;
            if (back && !doubleSided) continue;
            // Moller-Trumbore.
            const glm::dvec3 pv = glm::cross(ray.direction, e2);
            const double det = glm::dot(e1, pv);
            if (det == 0) continue;
            const glm::dvec3 tv = ray.origin - p[0];
            const double u = glm::dot(tv, pv) / det;
            const glm::dvec3 qv = glm::cross(tv, e1);
            const double v = glm::dot(ray.direction, qv) / det;
            const double dist = glm::dot(e2, qv) / det;
            if (u < 0 || v < 0 || u + v > 1 || !(dist > 0)) continue;
            if (best && best->t <= dist) continue;
            Hit h;
            h.t = dist;
            h.P = (1 - u - v) * p[0] + u * p[1] + v * p[2];  // on the triangle's plane, as interpolation gives it
            h.b[0] = 1 - u - v;
            h.b[1] = u;
            h.b[2] = v;
            h.instance = ii;
            h.triangle = uint32_t(t);
            h.material = inst.material;
            h.backFacing = back;
            h.face = face;
            for (int k = 0; k < 3; ++k) {
                glm::dvec3 n = face;
                if (!g.normals.empty()) {
                    const glm::dvec3 w = refNormalize(nm * glm::dvec3(g.normals[idx[k]]));
                    if (w != glm::dvec3(0.0)) n = w;  // a zero-length normal takes the face normal
                }
                h.normal += h.b[k] * n;
                if (!g.uvs.empty()) h.uv += h.b[k] * glm::dvec2(g.uvs[idx[k]]);
            }
            if (back) {
                h.normal = -h.normal;
                h.face = -h.face;
            }
            best = h;
        }
    }
    return best;
}

inline std::optional<Hit> pixelHit(const Scene& scene, const Camera& camera, int width, int height, int x, int y) {
    return castRay(scene, pixelRay(camera, width, height, x, y));
}

// The contract's value (E + color, unclamped) at a hit, without texture.
inline glm::dvec3 expectedAt(const Scene& scene, const Camera& camera, const Hit& hit) {
    const glm::dvec3 eye(camera.worldFromView[3]);
    const glm::dvec3 N = refFragmentNormal(hit.normal, hit.face, hit.P, eye);
    return refShade(hit.P, N, eye, refMaterial(scene.materials[hit.material]), scene.lights);
}

}  // namespace tessera::test
