// A shader of the consumer's own, compiled once per instruction set by tessera_add_isa_objects:
// TESSERA_ISA_NAMESPACE names this copy (consumer_avx512, consumer_avx2, ...), and main.cpp calls the
// copy for the CPU it runs on.
#include <tessera/render.h>

namespace {

// Colour = the normal mapped to [0, 1]: needs the normal varying, so interpolation runs too.
struct NormalShader {
    using Scalar = float;
    static constexpr uint32_t kVaryings = tessera::kVaryNormal;
    void shade(const tessera::Fragments<float>& f, tessera::ColorBatch& out) const {
        for (int lane = 0; lane < tessera::kBatchLanes; ++lane) {
            for (int c = 0; c < 3; ++c) out.rgba[c][lane] = 0.5f + 0.5f * f.normal[c][lane];
            out.rgba[3][lane] = 1.0f;
        }
    }
};

}  // namespace

namespace TESSERA_ISA_NAMESPACE {

void renderNormals(tessera::Renderer& renderer, const tessera::Camera& camera, std::span<const tessera::Draw> draws,
                   tessera::Framebuffer& target) {
    tessera::render(renderer, camera, draws, NormalShader{}, target);
}

}  // namespace TESSERA_ISA_NAMESPACE
