// Vertex stage: model -> world -> clip. Normals go through the normal matrix
// transpose(inverse(mat3(worldFromModel))) and are re-normalized here.
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>
#include "tessera/detail/clip.h"
#include "tessera/draw.h"
#include "tessera/detail/isa.h"

namespace tessera {

inline namespace TESSERA_ISA_NAMESPACE {

inline size_t triangleCount(const Mesh& mesh) {
    return (mesh.indices.empty() ? mesh.positions.size() : mesh.indices.size()) / 3;
}

// Vertex index of corner k (0..2) of triangle t.
inline uint32_t cornerIndex(const Mesh& mesh, size_t t, int k) {
    return mesh.indices.empty() ? uint32_t(3 * t + k) : mesh.indices[3 * t + k];
}

}  // namespace TESSERA_ISA_NAMESPACE

// Per-draw results of the vertex stage. Clip positions are not stored (16 B per vertex): setup.h's
// projectVertices projects each vertex once, and the few triangles that need clipping recompute theirs
// with clipPosition, bit-identically.
struct VertexOutput {
    std::vector<glm::vec3> world;   // world-space position; empty when worldFromModel is the identity (worldPositions)
    std::vector<glm::vec3> normal;  // unit world-space normal, or exactly 0 where the input was (near) zero
    glm::dmat4 worldFromModel{1.0};
    glm::dmat4 clipFromModel{1.0};  // camera.h conventions
    bool mirrored = false;          // det(worldFromModel) < 0: winding and face normals flip (glTF)
    ClipVolume volume;              // what setup clipped against (the shade stage re-clips against it)
};

// Sizes out for draw and sets its transforms.
void prepareVertexOutput(const Draw& draw, bool wantNormals, const glm::dmat4& clipFromWorld, const ClipVolume& volume,
                         VertexOutput& out);
// Transforms vertices [begin, end) of draw to world space into out.
void runVertexStage(const Draw& draw, size_t begin, size_t end, VertexOutput& out);

inline namespace TESSERA_ISA_NAMESPACE {

// World-space positions of draw's vertices: its own positions, without a copy, when its transform is the identity.
inline std::span<const glm::vec3> worldPositions(const Draw& draw, const VertexOutput& out) {
    return out.world.empty() ? draw.mesh.positions : std::span<const glm::vec3>(out.world);
}

// Model to clip space, in double, rounded to float. (Called from baseline code only, where no FMA
// contraction can change its roundings.)
inline glm::vec4 clipPosition(const VertexOutput& v, const glm::vec3& model) {
    return glm::vec4(v.clipFromModel * glm::dvec4(glm::dvec3(model), 1.0));
}

}  // namespace TESSERA_ISA_NAMESPACE

// Scale-invariant normalize: exact for denormal input, returns 0 for a zero or non-finite vector.
glm::vec3 safeNormalize(glm::dvec3 v);

}  // namespace tessera
