// Clip stage: triangles against the near plane, the far plane (when finite) and the guard band,
// in homogeneous clip space and double precision.
// An edge crossing a plane is always cut from its inside end towards its outside end, so two
// triangles sharing the edge get bit-identical new vertices: a clipped mesh stays watertight.
#pragma once
#include <cstdint>

#include <glm/glm.hpp>

namespace tessera {

struct ClipVertex {
    glm::dvec4 position;    // clip space
    double b1 = 0, b2 = 0;  // barycentrics of this vertex in the source triangle (b0 = 1 - b1 - b2)
};

struct ClipVolume {
    double guardX = 1, guardY = 1;  // guard band: |x| <= guardX * w, |y| <= guardY * w
    bool farPlane = false;          // clip z >= 0 (reversed-Z far plane)
};

inline constexpr int kMaxClipVertices = 3 + 6;  // one more per plane at most

// Bit i set: the vertex is outside plane i (near, far, -x, +x, -y, +y). 0 = inside all.
uint32_t outcode(const glm::dvec4& p, const ClipVolume& volume);

// Sutherland-Hodgman clip of a triangle; returns the vertex count of the convex polygon (0 if gone).
int clipTriangle(const ClipVertex in[3], const ClipVolume& volume, ClipVertex out[kMaxClipVertices]);

}  // namespace tessera
