// glTF 2.0 loading (.gltf and .glb) into a Scene, following docs/scene-and-lighting.md.
#pragma once
#include <cstdint>
#include <string>

#include "tessera/scene.h"

namespace tessera {

// How much work and memory a scene may ask for. The loader adds these up from accessor counts and
// image headers and refuses a scene over any of them before it decodes or allocates that much.
// The render front end holds about 40 B per instanced vertex (world, normal, projected) and
// ~70 B per instanced triangle in view (setup triangle with vector slack, bins), so the defaults bound
// it to about 3.7 GB (measured); the decoded geometry is at most 32 B per vertex and 4 per index, 1.4 GiB.
struct LoadLimits {
    uint64_t triangles = uint64_t(1) << 25;     // instanced: a mesh's triangles count once per node using it
    uint64_t vertices = uint64_t(1) << 25;      // instanced, as the vertex stage transforms them; each morph
                                                // target of a primitive counts its vertices once more
    uint64_t textureBytes = uint64_t(1) << 31;  // base colour textures as decoded: 16 B per texel, mip chains included
    // The glTF document as tinygltf holds it, estimated from the JSON before it is parsed: about 450 B per
    // node, accessor or primitive however short its JSON, so that a small file cannot ask for gigabytes.
    uint64_t documentBytes = uint64_t(128) << 20;
};

// Loads path; throws SceneError naming the file, the object and the problem.
[[nodiscard]] Scene loadGltf(const std::string& path, const LoadLimits& limits = {});

// Loads a glTF document held in memory (JSON or GLB); external URIs are resolved against baseDir.
[[nodiscard]] Scene loadGltfFromMemory(const std::string& name, const unsigned char* data, size_t size, const std::string& baseDir,
                         const LoadLimits& limits = {});

// The built-in default scene: the spotlight demo layout, scenes/demo_spot.gltf, with its spotlight casting
// shadows (shadow.h), which the shipped file's does not.
[[nodiscard]] Scene demoScene();

}  // namespace tessera
