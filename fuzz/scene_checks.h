// Invariants of a loaded tessera::Scene that the fuzz targets check after every successful load:
// every index the renderer follows is in range and every number it reads is finite. A violation
// aborts (a finding), with a message on stderr.
#pragma once
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "tessera/scene.h"

namespace tessera_fuzz {

[[noreturn]] inline void violation(const char* what) {
    std::fprintf(stderr, "scene invariant violated: %s\n", what);
    std::abort();
}

#define TESSERA_FUZZ_REQUIRE(cond)                     \
    do {                                               \
        if (!(cond)) ::tessera_fuzz::violation(#cond); \
    } while (0)

inline bool finite3(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

inline void checkScene(const tessera::Scene& s) {
    for (const auto& g : s.geometries) {
        TESSERA_FUZZ_REQUIRE(g.normals.empty() || g.normals.size() == g.positions.size());
        TESSERA_FUZZ_REQUIRE(g.uvs.empty() || g.uvs.size() == g.positions.size());
        for (const auto& p : g.positions) TESSERA_FUZZ_REQUIRE(finite3(p));
        for (const auto& n : g.normals) TESSERA_FUZZ_REQUIRE(finite3(n));
        for (const auto& t : g.uvs) TESSERA_FUZZ_REQUIRE(std::isfinite(t.x) && std::isfinite(t.y));
        for (uint32_t i : g.indices) TESSERA_FUZZ_REQUIRE(i < g.positions.size());
    }
    for (const auto& inst : s.instances) {
        TESSERA_FUZZ_REQUIRE(inst.geometry < s.geometries.size());
        TESSERA_FUZZ_REQUIRE(inst.material < s.materials.size());
        for (int c = 0; c < 4; ++c)
            for (int r = 0; r < 4; ++r) TESSERA_FUZZ_REQUIRE(std::isfinite(inst.worldFromModel[c][r]));
    }
    for (const auto& m : s.materials) {
        TESSERA_FUZZ_REQUIRE(finite3(m.ambient) && finite3(m.diffuse) && finite3(m.specular) && finite3(m.emissive));
        TESSERA_FUZZ_REQUIRE(std::isfinite(m.shininess) && m.shininess >= 0);
        TESSERA_FUZZ_REQUIRE(m.baseColorTexture.index >= -1 && m.baseColorTexture.index < int(s.textures.size()));
    }
    for (const auto& t : s.textures) {
        TESSERA_FUZZ_REQUIRE(!t.levels.empty());
        for (const auto& l : t.levels) {
            TESSERA_FUZZ_REQUIRE(l.width >= 1 && l.height >= 1);
            TESSERA_FUZZ_REQUIRE(l.texels.size() == size_t(l.width) * size_t(l.height));
            for (const auto& x : l.texels)
                TESSERA_FUZZ_REQUIRE(std::isfinite(x.x) && std::isfinite(x.y) && std::isfinite(x.z) &&
                                     std::isfinite(x.w));
        }
        TESSERA_FUZZ_REQUIRE(t.levels.back().width == 1 && t.levels.back().height == 1);
    }
    for (const auto& l : s.lights) {
        TESSERA_FUZZ_REQUIRE(finite3(l.position) && finite3(l.direction));
        TESSERA_FUZZ_REQUIRE(finite3(l.ambient) && finite3(l.diffuse) && finite3(l.specular));
        TESSERA_FUZZ_REQUIRE(std::isfinite(l.constant) && std::isfinite(l.linear) && std::isfinite(l.quadratic));
        TESSERA_FUZZ_REQUIRE(std::isfinite(l.range) && l.range >= 0);
        TESSERA_FUZZ_REQUIRE(std::isfinite(l.innerConeAngle) && std::isfinite(l.outerConeAngle));
    }
    if (s.camera) {
        TESSERA_FUZZ_REQUIRE(s.camera->yfov > 0 && s.camera->yfov < 3.1415927 && s.camera->znear > 0);
    }
    // What poseScene follows (scene.h's Rig).
    const tessera::Rig& rig = s.rig;
    for (const auto& inst : s.instances) TESSERA_FUZZ_REQUIRE(rig.empty() || inst.node < rig.nodes.size());
    for (const uint32_t n : rig.order) TESSERA_FUZZ_REQUIRE(n < rig.nodes.size());
    for (const auto& a : rig.animations)
        for (const auto& c : a.channels) TESSERA_FUZZ_REQUIRE(c.sampler < a.samplers.size() && c.node < rig.nodes.size());
    for (const auto& d : rig.deformers) {
        TESSERA_FUZZ_REQUIRE(d.instance < s.instances.size() && d.bind < s.geometries.size());
        TESSERA_FUZZ_REQUIRE(d.skin < int32_t(rig.skins.size()));
        if (d.skin >= 0)
            for (const auto& j : s.geometries[d.bind].joints)
                for (int c = 0; c < 4; ++c) TESSERA_FUZZ_REQUIRE(j[c] < rig.skins[size_t(d.skin)].joints.size());
    }
}

}  // namespace tessera_fuzz
