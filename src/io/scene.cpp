#include "tessera/scene.h"

#include "tessera/framebuffer.h"

#include "tessera/detail/vertex.h"  // safeNormalize

#include <algorithm>
#include <cmath>
#include <numbers>

namespace tessera {

Bounds sceneBounds(const Scene& scene) {
    Bounds b;
    for (const Instance& inst : scene.instances) {
        if (inst.geometry >= scene.geometries.size()) continue;
        const glm::dmat4 m(inst.worldFromModel);
        for (const glm::vec3& p : scene.geometries[inst.geometry].positions) {
            const glm::dvec3 w = glm::dvec3(m * glm::dvec4(glm::dvec3(p), 1.0));
            b.min = glm::min(b.min, w);
            b.max = glm::max(b.max, w);
        }
    }
    return b;
}

bool readsTexCoord1(const Material& m) {
    for (const TextureRef* t :
         {&m.baseColorTexture, &m.emissiveTexture, &m.occlusionTexture, &m.normalTexture, &m.specularGlossinessTexture})
        if (t->index >= 0 && t->texCoord == 1) return true;
    return false;
}

bool usesCameraRig(const Scene& scene, LightSource source) {
    return source == LightSource::CameraRig || (source == LightSource::Auto && scene.lights.empty());
}

std::vector<Light> frameLights(const Scene& scene, const Camera& camera, LightSource source) {
    if (!usesCameraRig(scene, source)) return scene.lights;
    // Travel directions in view space (looking down -Z, +Y up), taken to world space by the camera's rotation.
    struct RigLight {
        glm::dvec3 direction;
        float ambient, diffuse, specular;
    };
    static constexpr RigLight kRig[] = {{{0.4, -0.5, -1.0}, 0.1f, 1.0f, 1.0f}, {{-0.6, 0.2, -1.0}, 0.04f, 0.4f, 0.0f}};
    const glm::dmat3 worldFromView(camera.worldFromView);
    std::vector<Light> lights;
    for (const RigLight& r : kRig) {
        Light light;
        light.type = LightType::Directional;
        light.direction = glm::vec3(safeNormalize(worldFromView * glm::normalize(r.direction)));
        light.ambient = glm::vec3(r.ambient);
        light.diffuse = glm::vec3(r.diffuse);
        light.specular = glm::vec3(r.specular);
        lights.push_back(light);
    }
    return lights;
}

Camera sceneCamera(const Scene& scene, double aspect) {
    if (scene.camera) return *scene.camera;
    return orbitCamera(scene, aspect, 0.0);
}

Camera orbitCamera(const Scene& scene, double aspect, double angle) {
    if (!(aspect > 0) || !std::isfinite(aspect)) aspect = 1.0;
    const Bounds b = sceneBounds(scene);
    glm::dvec3 c(0.0);
    double r = 0;
    const bool empty = !(b.min.x <= b.max.x && b.min.y <= b.max.y && b.min.z <= b.max.z);
    if (!empty) {
        c = 0.5 * (b.min + b.max);
        r = 0.5 * glm::length(b.max - b.min);
    }
    // Degenerate boxes (empty, a point): a unit sphere; a tiny box far from the origin is widened just
    // enough that the eye stays distinct from the centre in double precision.
    const double extent = std::max({std::abs(c.x), std::abs(c.y), std::abs(c.z)});
    if (!(r > 0) || !std::isfinite(r)) r = 1.0;
    r = std::max(r, 1e-7 * extent);
    const double yfov = std::numbers::pi / 4;
    const double half = std::min(yfov / 2, std::atan(std::tan(yfov / 2) * aspect));
    const double dist = r / std::sin(half);
    const glm::dvec3 eye = c + dist * glm::dvec3(std::sin(angle), 0.0, std::cos(angle));
    return lookAt(eye, c, glm::dvec3(0, 1, 0), yfov, (dist - r) / 2, 2 * (dist + r));
}

std::vector<Draw> sceneDraws(const Scene& scene) {
    std::vector<Draw> draws;
    draws.reserve(scene.instances.size());
    for (const Instance& inst : scene.instances) {
        if (inst.geometry >= scene.geometries.size()) continue;
        const Geometry& g = scene.geometries[inst.geometry];
        Draw d;
        d.mesh.positions = g.positions;
        d.mesh.normals = g.normals;
        d.mesh.uvs = g.uvs;
        d.mesh.colors = g.colors;
        d.mesh.indices = g.indices;
        d.worldFromModel = inst.worldFromModel;
        const Material* m = inst.material < scene.materials.size() ? &scene.materials[inst.material] : nullptr;
        if (m && readsTexCoord1(*m)) d.mesh.uvs1 = g.uvs1;  // else no shader reads it: not interpolated
        if (m && m->normalTexture.index >= 0) {             // else no tangent frame is set up or interpolated
            d.mesh.tangents = g.tangents;
            d.mesh.tangentUVs = int8_t(m->normalTexture.texCoord);
        }
        d.cull = m && m->doubleSided ? CullMode::None : CullMode::Back;
        d.material = inst.material;
        d.instance = inst.node;
        d.materialId = int64_t(inst.material) == scene.defaultMaterial ? kAovDefaultMaterial : inst.material;
        draws.push_back(d);
    }
    return draws;
}

}  // namespace tessera
