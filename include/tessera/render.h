// Rendering with a fragment shader of one's own: render<Shader>, whose tile loop is compiled into the
// caller with the shader inlined.
#pragma once
#include <span>

#include "tessera/camera.h"
#include "tessera/draw.h"
#include "tessera/framebuffer.h"
#include "tessera/renderer.h"
#include "tessera/shader.h"

namespace tessera {

// template <class Shader>
// void render(Renderer& renderer, const Camera& camera, std::span<const Draw> draws, const Shader& shader,
//             Framebuffer& target);
//
// Renders draws seen by camera into target (sized by resizeFramebuffer) with shader (shader.h). An image
// rendered on any number of threads is bit-identical to one rendered on one. Before any work it checks
// the input and throws std::invalid_argument naming the problem ("draws[2]: normals has 3 elements, fewer
// than its 4 positions"): a Mesh attribute span that is neither empty nor as long as positions, a
// tangentUVs other than -1, 0, 1, or a target whose buffers do not match its size. Triangles with an
// index beyond positions, or a non-finite vertex, are skipped (RenderStats::skippedTriangles). The tile loop is
// compiled in the caller's translation unit, for its instruction set (4 SIMD lanes with default x86-64 flags);
// tessera_add_isa_objects (cmake/tesseraIsa.cmake) compiles a shader once per instruction set.

}  // namespace tessera

#include "tessera/detail/render.h"  // render<Shader>
