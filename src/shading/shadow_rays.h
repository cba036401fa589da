// The reference path's shadows (docs/scene-and-lighting.md, "Shadows"): a light's visibility at a point by
// casting one ray in double precision against the casters' triangles, through a bounding volume hierarchy.
// Exact where shadow maps approximate: `tessera report` measures the maps' error against it.
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "tessera/draw.h"
#include "tessera/scene.h"

namespace tessera {

struct ShadowRays {
    struct Triangle {
        glm::dvec3 p0, e1, e2;  // world space: p0, p1 - p0, p2 - p0
        uint32_t draw, primitive;
    };
    // Leaf: count > 0 triangles from first. Inner: count 0, children at this node + 1 and at first.
    struct Node {
        glm::dvec3 lo, hi;
        uint32_t first, count;
    };
    std::vector<Triangle> triangles;
    std::vector<Node> nodes;
    const Scene* scene = nullptr;
    std::span<const Draw> draws;
    double extent = 0;  // the casters' bounding-box diagonal
};

// The casters of draws, as renderShadowMap takes them (tessera/shadow.h): all but BLEND, both faces.
void buildShadowRays(const Scene& scene, std::span<const Draw> draws, ShadowRays& out);

// 1 if nothing casts between surface point p and the light (at `position`; directional: infinitely far
// along toLight), else 0. n: p's unit normal on the side being lit; the ray starts a little off the surface
// along it (shadow_rays.cpp, kSelfHit).
double rayVisibility(const ShadowRays& rays, const glm::dvec3& p, const glm::dvec3& n, LightType type,
                     const glm::dvec3& position, const glm::dvec3& toLight);

}  // namespace tessera
