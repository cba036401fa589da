// The built-in default scene: scenes/demo_spot.gltf, embedded in the library at configure time
// (CMakeLists.txt writes its bytes to demo_scene_data.cpp), loaded like any file.
#include <cstddef>

#include "tessera/gltf.h"

namespace tessera {

extern const unsigned char kDemoSceneGltf[];
extern const size_t kDemoSceneGltfSize;

// Its spotlight casts shadows, as the file's does not (the shipped file stays the unshadowed benchmark scene).
Scene demoScene() {
    Scene scene = loadGltfFromMemory("demo_spot.gltf", kDemoSceneGltf, kDemoSceneGltfSize, "");
    for (Light& light : scene.lights) light.castsShadows = true;
    return scene;
}

}  // namespace tessera
