// Renders one triangle through the installed tessera package with a shader of its own.
// Exit code 0 when the pixels inside the triangle carry the shader's colour and the others the
// background, 1 otherwise.
#include <cstdio>
#include <span>
#include <vector>

#include <tessera/camera.h>
#include <tessera/framebuffer.h>
#include <tessera/render.h>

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

}  // namespace

int main() {
    const int size = 32;
    tessera::Framebuffer fb;
    if (!tessera::resizeFramebuffer(fb, size, size, tessera::ColorFormat::RGBA8)) return 1;
    // Camera at the origin looking down -Z; the triangle at z = -2 covers the lower-left half of the view.
    const tessera::Camera camera = tessera::lookAt({0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 1.0, 0.1, 100.0);
    const std::vector<glm::vec3> positions = {{-3, 3, -2}, {-3, -3, -2}, {3, -3, -2}};  // counter-clockwise
    tessera::Draw draw;
    draw.mesh.positions = positions;
    tessera::Renderer renderer(2);
    tessera::render(renderer, camera, std::span<const tessera::Draw>(&draw, 1), FlatShader{}, fb);

    int inside = 0, wrong = 0;
    for (int y = 0; y < size; ++y) {
        for (int x = 0; x < size; ++x) {
            const uint8_t* p = &fb.rgba8[(size_t(y) * size + size_t(x)) * 4];
            const bool shaded = p[0] == 255 && p[1] == 128 && p[2] == 0 && p[3] == 255;
            const bool background = p[0] == 0 && p[1] == 0 && p[2] == 0 && p[3] == 255;
            // Well inside (below the diagonal) or well outside (above it).
            if (x + 2 < y) inside += shaded, wrong += !shaded;
            if (x > y + 2) wrong += !background;
            if (!shaded && !background) ++wrong;
        }
    }
    std::printf("tessera consumer: %d pixels inside, %d wrong, %llu fragments shaded\n", inside, wrong,
                static_cast<unsigned long long>(renderer.stats().fragmentsShaded));
    return inside > 300 && wrong == 0 ? 0 : 1;
}
