#include "tessera/vertex.h"

#include <algorithm>
#include <cmath>

namespace tessera {

glm::vec3 safeNormalize(glm::dvec3 v) {
    const double scale = std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)});
    if (!(scale > 0) || !std::isfinite(scale)) return glm::vec3(0.0f);
    v /= scale;  // exact for denormal input: the largest component becomes 1
    return glm::vec3(v / std::sqrt(glm::dot(v, v)));
}

void prepareVertexOutput(const Draw& draw, bool wantNormals, VertexOutput& out) {
    const size_t n = draw.mesh.positions.size();
    out.clip.resize(n);
    out.world.resize(n);
    out.normal.resize(wantNormals && !draw.mesh.normals.empty() ? n : 0);
    out.mirrored = glm::determinant(glm::dmat3(glm::mat3(draw.worldFromModel))) < 0;
}

void runVertexStage(const Draw& draw, const glm::dmat4& clipFromWorld, size_t begin, size_t end, VertexOutput& out) {
    const glm::dmat4 worldFromModel(draw.worldFromModel);
    const glm::dmat4 clipFromModel = clipFromWorld * worldFromModel;
    for (size_t i = begin; i < end; ++i) {
        const glm::dvec4 p(glm::dvec3(draw.mesh.positions[i]), 1.0);
        out.world[i] = glm::vec3(worldFromModel * p);
        out.clip[i] = glm::vec4(clipFromModel * p);
    }
    if (!out.normal.empty()) {
        const glm::dmat3 normalMatrix = glm::transpose(glm::inverse(glm::dmat3(worldFromModel)));
        for (size_t i = begin; i < end; ++i) out.normal[i] = safeNormalize(normalMatrix * glm::dvec3(draw.mesh.normals[i]));
    }
}

}  // namespace tessera
