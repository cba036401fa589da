// glTF 2.0 loading (.gltf and .glb) into a Scene, following ../shared/spec/scene-and-lighting.md.
#pragma once
#include <string>

#include "tessera/scene.h"

namespace tessera {

// Loads path; throws SceneError naming the file, the object and the problem.
Scene loadGltf(const std::string& path);

// Loads a glTF document held in memory (JSON or GLB); external URIs are resolved against baseDir.
Scene loadGltfFromMemory(const std::string& name, const unsigned char* data, size_t size, const std::string& baseDir);

// The built-in default scene (the spotlight demo layout), as loaded from glTF.
enum class DemoLight { Spot, Point, Directional };
Scene demoScene(DemoLight light = DemoLight::Spot);

}  // namespace tessera
