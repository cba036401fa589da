// The README's embedding example, whole: renders a glTF scene (or the built-in demo scene) to a PNG.
//   render_scene [OUT.png [SCENE.gltf|.glb]]   (default: out.png, the built-in scene)
// Built and run against the installed package by the package test (tests/consumer/run.cmake); the README
// quotes renderScene's lines, and tests/tools/readme_example.sh checks that they are these.
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <vector>

#include <tessera/gltf.h>
#include <tessera/image.h>
#include <tessera/phong.h>

namespace {

void renderScene(const char* path, const char* out) {
    tessera::Scene scene = path ? tessera::loadGltf(path) : tessera::demoScene();  // throws SceneError
    std::vector<tessera::Draw> draws = tessera::sceneDraws(scene);
    tessera::Camera camera = tessera::sceneCamera(scene, 16.0 / 9.0);  // the file's camera, or a default one
    tessera::Framebuffer fb;
    if (!tessera::resizeFramebuffer(fb, 1280, 720, tessera::ColorFormat::RGBA8)) throw std::invalid_argument("size");
    tessera::Renderer renderer;  // all hardware threads
    tessera::renderPhong(renderer, scene, draws, camera, tessera::PhongOptions{}, fb);
    tessera::writeImage(out, fb);  // throws ImageError
}

}  // namespace

int main(int argc, char** argv) {
    const char* out = argc > 1 ? argv[1] : "out.png";
    const char* path = argc > 2 ? argv[2] : nullptr;
    try {
        renderScene(path, out);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "render_scene: %s\n", e.what());
        return 1;
    }
    std::printf("wrote %s\n", out);
    return 0;
}
