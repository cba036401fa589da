// libFuzzer target: load (as fuzz_load does), then render a 64x48 RGBA32F frame with the Phong
// shader and require every colour and depth value to be finite (docs/scene-and-lighting.md: "No NaN or
// Inf ever reaches a pixel"). The input's size modulo 4 picks the shading options, so that the
// reference, generic and uncalled paths are fuzzed as well as the default one.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "fuzz_input.h"
#include "scene_checks.h"
#include "tessera/gltf.h"
#include "tessera/phong.h"
#include "tessera/render.h"
#include "tessera/scene.h"

namespace {

constexpr int kWidth = 64, kHeight = 48;

tessera::Renderer& renderer() {
    static tessera::Renderer r(1);  // one worker thread; reused across inputs, as an application would
    return r;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const tessera_fuzz::Document doc = tessera_fuzz::decodeInput(data, size);
    tessera::Scene scene;
    try {
        scene = tessera::loadGltfFromMemory(doc.name, doc.data, doc.size, /*baseDir=*/"", tessera_fuzz::kFuzzLimits);
    } catch (const tessera::SceneError&) {
        return 0;
    }
    tessera_fuzz::checkScene(scene);
    if (!scene.rig.animations.empty()) {  // a pose at a time before, within or after the keys
        tessera::poseScene(scene, double(size % 7) * 0.37 - 0.5, size % scene.rig.animations.size());
        tessera_fuzz::checkScene(scene);
    }

    tessera::PhongOptions options;
    switch (size % 4) {
        case 1:
            options.reference = true;
            break;
        case 2:
            options.specialized = false;
            break;
        case 3:
            options.cullLights = false;
            options.cullEpsilon = 1e-3f;
            break;
        default:
            break;
    }
    tessera::Framebuffer fb;
    if (!tessera::resizeFramebuffer(fb, kWidth, kHeight, tessera::ColorFormat::RGBA32F)) std::abort();
    const tessera::Camera camera = tessera::sceneCamera(scene, double(kWidth) / kHeight);
    const std::vector<tessera::Draw> draws = tessera::sceneDraws(scene);
    tessera::renderPhong(renderer(), scene, draws, camera, options, fb);

    for (size_t i = 0; i < fb.rgba32f.size(); ++i)
        if (!std::isfinite(fb.rgba32f[i])) {
            std::fprintf(stderr, "pixel (%zu, %zu) channel %zu is %g (options %zu)\n", i / 4 % kWidth, i / 4 / kWidth,
                         i % 4, double(fb.rgba32f[i]), size % 4);
            std::abort();
        }
    for (size_t i = 0; i < fb.depth.size(); ++i)
        if (!std::isfinite(fb.depth[i])) {
            std::fprintf(stderr, "depth (%zu, %zu) is %g\n", i % kWidth, i / kWidth, double(fb.depth[i]));
            std::abort();
        }
    return 0;
}
