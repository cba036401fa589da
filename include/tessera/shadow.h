// Shadow maps (docs/scene-and-lighting.md, "Shadows"): the rasterizer's depth-only pass seen from a light,
// and the visibility a fragment reads from the map. renderPhong builds and reads them itself; a caller
// with a shader of its own calls renderShadowMap and shadowVisibility.
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "tessera/camera.h"
#include "tessera/draw.h"
#include "tessera/renderer.h"
#include "tessera/scene.h"

namespace tessera {

enum class ShadowMapKind : uint8_t {
    Perspective,   // a spot light whose outer cone is at most kMaxPerspectiveCone: one map over the cone
    Cube,          // a point light, or a wider spot: six 90-degree faces
    Orthographic,  // a directional light: one map fitted to the part of the scene the camera sees
};
inline constexpr float kMaxPerspectiveCone = 1.0471975511965976f;  // 60 degrees

// One face of a map. A world point P, r = P - ShadowMap::origin, has depth a = dot(axis, r) and
//   (u, v) = (dot(right, r), dot(up, r)) * scale / a   (perspective, cube)
//   (u, v) = (dot(right, r), dot(up, r)) * scale       (orthographic)
// in [-1, 1] across the face, at texel (x, y) = ((u + 1) size / 2, (1 - v) size / 2) (row 0 at v = 1;
// texel centres at half-integers, as pixel centres are). Faces are one texel wider than what they must
// cover (the cone, the cube face's 90 degrees, the fitted box), so that the filter stays inside.
struct ShadowFace {
    glm::vec3 right{1, 0, 0}, up{0, 1, 0}, axis{0, 0, -1};  // orthonormal, right = cross(axis, up)
    float scale = 1;
};

// Texels per side of each map, cube face and cascade: the default, and what renderShadowMap accepts.
inline constexpr int kDefaultShadowMapSize = 1024, kMinShadowMapSize = 16, kMaxShadowMapSize = 8192;

struct ShadowMap {
    ShadowMapKind kind = ShadowMapKind::Perspective;
    int size = 0;             // texels per side of each face
    glm::vec3 origin{0.0f};   // the light's position; orthographic: a point on the map's near plane
    ShadowFace faces[6];      // faces[0] (perspective, orthographic); cube: +X -X +Y -Y +Z -Z
    uint8_t rendered = 0;     // bit f: face f holds depths; a face no visible point can be lit through is left out
    uint32_t faceStart[6]{};  // where face f's texels start in depth
    // Per rendered face, size x size texels, row-major: the reversed-Z depth z of the nearest caster through
    // the texel centre (1 near the light, smaller farther away): z = zScale / a (perspective, cube) or
    // zOffset - zScale * a (orthographic), as the rasterizer computed it, pushed back by the caster's own depth
    // slope over one texel (a polygon offset, so that a plane never shadows itself within the filter) and by
    // float rounding's margin; 0 or less where no caster is. A point is lit through a texel if its own z is
    // >= the texel's.
    std::vector<float> depth;
    float zScale = 1, zOffset = 0;
    // A texel's width: texelWidth * a (perspective, cube) or texelWidth (orthographic). A point is looked up
    // moved along its normal by 0.5 + 0.5 sin(theta) of it, theta the angle between its normal and the light.
    float texelWidth = 0;
};

// Renders light's shadow map for a frame of draws seen by camera (with width/height aspect) at size x size
// texels per face (kMinShadowMapSize..kMaxShadowMapSize, else std::invalid_argument). Casters: every
// triangle of draws, both faces, except those of BLEND materials; MASK fragments cast where alpha >=
// alphaCutoff. Returns false, leaving map.rendered 0, when the light can reach no point of the scene
// that the camera sees (its range or cone misses it): no map is needed.
bool renderShadowMap(Renderer& renderer, const Scene& scene, std::span<const Draw> draws, const Light& light,
                     const Camera& camera, double aspect, int size, ShadowMap& map);

// The fraction of map's filter taps through which nothing lies between the light and world point p, with
// unit normal n (on the side being shaded): the 2x2 texels around p's lookup point, each weighted by its
// bilinear weight. 1 outside the map (where a spot light's cone or a directional map's box ends).
[[nodiscard]] float shadowVisibility(const ShadowMap& map, glm::vec3 p, glm::vec3 n);

}  // namespace tessera
