#include "tessera/detail/vertex.h"

#include <algorithm>
#include <cmath>

namespace tessera {

glm::vec3 safeNormalize(glm::dvec3 v) {
    const double scale = std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)});
    if (!(scale > 0) || !std::isfinite(scale)) return glm::vec3(0.0f);
    v /= scale;  // exact for denormal input: the largest component becomes 1
    return glm::vec3(v / std::sqrt(glm::dot(v, v)));
}

void prepareVertexOutput(const Draw& draw, bool wantNormals, const glm::dmat4& clipFromWorld, const ClipVolume& volume,
                         VertexOutput& out) {
    const size_t n = draw.mesh.positions.size();
    const bool identity = draw.worldFromModel == glm::mat4(1.0f);
    out.world.resize(identity ? 0 : n);
    out.normal.resize(wantNormals && !draw.mesh.normals.empty() ? n : 0);
    out.worldFromModel = glm::dmat4(draw.worldFromModel);
    out.clipFromModel = clipFromWorld * out.worldFromModel;
    out.mirrored = glm::determinant(glm::dmat3(glm::mat3(draw.worldFromModel))) < 0;
    out.volume = volume;
}

void runVertexStage(const Draw& draw, size_t begin, size_t end, VertexOutput& out) {
    if (!out.world.empty())
        for (size_t i = begin; i < end; ++i)
            out.world[i] = glm::vec3(out.worldFromModel * glm::dvec4(glm::dvec3(draw.mesh.positions[i]), 1.0));
    if (!out.normal.empty()) {
        const glm::dmat3 normalMatrix = glm::transpose(glm::inverse(glm::dmat3(out.worldFromModel)));
        for (size_t i = begin; i < end; ++i)
            out.normal[i] = safeNormalize(normalMatrix * glm::dvec3(draw.mesh.normals[i]));
    }
}

}  // namespace tessera
