// Renders one triangle through the installed tessera package with shaders of its own: one compiled with
// the consumer's flags, and one compiled per instruction set (normal_shader.cpp) and run on this CPU's.
// Exit code 0 when the pixels inside the triangle carry the shaders' colours and the others the
// background, 1 otherwise.
#include <cstdio>
#include <span>
#include <vector>

#include <tessera/camera.h>
#include <tessera/cpu.h>
#include <tessera/framebuffer.h>
#include <tessera/render.h>

#define DECLARE_RENDER_NORMALS(ns)                                                                 \
    namespace ns {                                                                                 \
    void renderNormals(tessera::Renderer&, const tessera::Camera&, std::span<const tessera::Draw>, \
                       tessera::Framebuffer&);                                                     \
    }
// tessera_add_isa_objects builds the levels of the target processor (cmake/tesseraIsa.cmake).
#if defined(__x86_64__)
DECLARE_RENDER_NORMALS(consumer_avx512)
DECLARE_RENDER_NORMALS(consumer_avx2)
DECLARE_RENDER_NORMALS(consumer_sse4)
#elif defined(__aarch64__)
DECLARE_RENDER_NORMALS(consumer_neon)
#endif
DECLARE_RENDER_NORMALS(consumer_baseline)

namespace {

struct FlatShader {
    using Scalar = float;
    static constexpr uint32_t kVaryings = 0;
    void shade(const tessera::Fragments<float>&, tessera::ColorBatch& out) const {
        for (int lane = 0; lane < tessera::kBatchLanes; ++lane) {
            out.rgba[0][lane] = 1.0f;
            out.rgba[1][lane] = 0.5f;
            out.rgba[2][lane] = 0.0f;
            out.rgba[3][lane] = 1.0f;
        }
    }
};

// Pixels well inside the triangle (below the diagonal) that carry colour, and pixels that carry
// neither it nor, well outside, the background.
struct Check {
    int inside = 0, wrong = 0;
};
Check check(const tessera::Framebuffer& fb, const uint8_t (&colour)[4]) {
    Check c;
    for (int y = 0; y < fb.height; ++y) {
        for (int x = 0; x < fb.width; ++x) {
            const uint8_t* p = &fb.rgba8[(size_t(y) * size_t(fb.width) + size_t(x)) * 4];
            const bool shaded = p[0] == colour[0] && p[1] == colour[1] && p[2] == colour[2] && p[3] == colour[3];
            const bool background = p[0] == 0 && p[1] == 0 && p[2] == 0 && p[3] == 255;
            if (x + 2 < y) c.inside += shaded, c.wrong += !shaded;
            if (x > y + 2) c.wrong += !background;
            if (!shaded && !background) ++c.wrong;
        }
    }
    return c;
}

}  // namespace

int main() {
    // The package imposes no GLM configuration: a consumer's own code keeps GLM's colour names.
    const glm::vec3 colour(0.25f, 0.5f, 1.0f);
    if (colour.r != 0.25f || colour.b != 1.0f) return 1;
    const int size = 32;
    tessera::Framebuffer fb;
    if (!tessera::resizeFramebuffer(fb, size, size, tessera::ColorFormat::RGBA8)) return 1;
    // Camera at the origin looking down -Z; the triangle at z = -2 covers the lower-left half of the view.
    const tessera::Camera camera = tessera::lookAt({0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 1.0, 0.1, 100.0);
    const std::vector<glm::vec3> positions = {{-3, 3, -2}, {-3, -3, -2}, {3, -3, -2}};  // counter-clockwise
    tessera::Draw draw;
    draw.mesh.positions = positions;
    const std::span<const tessera::Draw> draws(&draw, 1);
    tessera::Renderer renderer(2);
    tessera::render(renderer, camera, draws, FlatShader{}, fb);
    const Check flat = check(fb, {255, 128, 0, 255});
    std::printf("tessera consumer: flat shader: %d pixels inside, %d wrong, %llu fragments shaded\n", flat.inside,
                flat.wrong, static_cast<unsigned long long>(renderer.stats().fragmentsShaded));

    // The per-ISA normal shader on this CPU's level. The face normal is +Z: colour (0.5, 0.5, 1).
    const tessera::Isa isa = tessera::selectedIsa();
    switch (isa) {
#if defined(__x86_64__)
        case tessera::Isa::Avx512:
            consumer_avx512::renderNormals(renderer, camera, draws, fb);
            break;
        case tessera::Isa::Avx2:
            consumer_avx2::renderNormals(renderer, camera, draws, fb);
            break;
        case tessera::Isa::Sse4:
            consumer_sse4::renderNormals(renderer, camera, draws, fb);
            break;
#elif defined(__aarch64__)
        case tessera::Isa::Neon:
            consumer_neon::renderNormals(renderer, camera, draws, fb);
            break;
#endif
        default:
            consumer_baseline::renderNormals(renderer, camera, draws, fb);
            break;
    }
    const Check normal = check(fb, {128, 128, 255, 255});
    std::printf("tessera consumer: normal shader (%s): %d pixels inside, %d wrong\n", tessera::isaName(isa),
                normal.inside, normal.wrong);
    return flat.inside > 300 && flat.wrong == 0 && normal.inside > 300 && normal.wrong == 0 ? 0 : 1;
}
