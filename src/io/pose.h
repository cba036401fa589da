// Posing a scene (pose.cpp): the pieces the glTF loader shares with poseScene, so that a node, a light
// and a keyframe are evaluated one way whether the file is being loaded or posed again.
#pragma once
#include <cstddef>

#include "tessera/scene.h"

namespace tessera::pose {

// The node's local transform: its matrix, or T * R * S (in double, as the loader builds world matrices).
glm::dmat4 localMatrix(const Node& node);

// Places light on a node of world matrix `world`: its position, and its direction -Z of the node. A zero
// direction (zero scale) leaves (0, 0, -1) and returns false; so does a position beyond float range.
struct Placement {
    bool positionFinite = true;
    bool directionDegenerate = false;
};
Placement placeLight(Light& light, const glm::dmat4& world);

// The value of sampler at time t (clamped to its keys) into out[0 .. width): LINEAR by component, or by
// slerp when `rotation`; STEP; CUBICSPLINE by the Hermite form of glTF 2.0 (Appendix C), rotations normalized.
void sample(const AnimationSampler& sampler, double t, size_t width, bool rotation, double* out);

}  // namespace tessera::pose
