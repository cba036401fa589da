// What the rasterizer draws: triangle meshes owned by the caller, placed in the world.
// Spaces: model -> world (worldFromModel) -> the camera's (camera.h); glTF conventions.
#pragma once
#include <cstdint>
#include <span>

#include <glm/glm.hpp>

namespace tessera {

enum class CullMode : uint8_t {
    Back,  // draw only front faces (counter-clockwise as seen in the image)
    None,  // draw both; back faces are flagged so the shader can flip the normal
};

// Vertex data of one draw, owned by the caller.
struct Mesh {
    std::span<const glm::vec3> positions = {};  // model space
    std::span<const glm::vec3> normals = {};    // model space; empty = flat face normals
    std::span<const glm::vec2> uvs = {};        // TEXCOORD_0; empty = none
    std::span<const uint32_t> indices = {};     // triangle list; empty = positions taken in threes
    std::span<const glm::vec2> uvs1 = {};       // TEXCOORD_1; empty = none
    std::span<const glm::vec4> colors = {};     // COLOR_0, linear RGBA; empty = none (white)
    std::span<const glm::vec4> tangents = {};   // TANGENT (xyz model space, w = +-1); empty = derived per triangle
    int8_t tangentUVs = -1;  // without tangents: the UV set (0, 1) they are derived from; -1 = no tangents needed
};

struct Draw {
    Mesh mesh;
    glm::mat4 worldFromModel{1.0f};
    CullMode cull = CullMode::Back;
    uint32_t material = 0;  // handed to the shader untouched
    // The instance and material AOVs' values (framebuffer.h; sceneDraws: the glTF node and material indices).
    uint32_t instance = 0, materialId = 0;
};

}  // namespace tessera
