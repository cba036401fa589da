// The builders of the scenes the project ships (scenes/, written by tools/make_scenes.cpp), as glTF
// models, so that they go through the same loader as any scene file. Not part of the library: used by
// the generator and the benchmarks. (The built-in default scene is scenes/demo_spot.gltf, embedded.)
//
// Every scene is plain glTF 2.0: triangle primitives with POSITION, NORMAL and indices, Phong
// overrides in material.extras.phong / light.extras.phong, KHR_lights_punctual lights and one
// perspective camera node framed for a 16:9 image (docs/scene-and-lighting.md).
// All builders are deterministic: the same program writes bit-identical files.
#pragma once
#include <span>
#include <string>
#include <string_view>

#include <tiny_gltf.h>

#include "tessera/scene.h"

namespace tessera::demo {

// The shadow-mapping demo layout: a 40x40-cell floor and six coloured cuboids (~7.8k triangles),
// lit by one light of the given type (demo_spot, demo_point, demo_directional).
enum class LayoutLight { Spot, Point, Directional };
tinygltf::Model buildLayoutScene(LayoutLight light);

// An 8x8 grid of UV spheres (1520 triangles each) on a floor, lit by lightCount point lights with a
// `range`, so that each reaches only a few spheres (spheres_64, spheres_256).
tinygltf::Model buildSpheresScene(int lightCount);

// One bumpy (2,3) torus knot with smooth normals, 2 * segments * sides triangles (mesh_1m uses
// 2000 x 250 = 1,000,000), lit by a directional, two point and one spot light.
tinygltf::Model buildMeshScene(int segments, int sides);

// quadCount large quads facing the camera, each covering most of the image, in node order farthest
// first (so that every one passes the depth test), lit by four lights (overdraw_32).
tinygltf::Model buildOverdrawScene(int quadCount);

// The scenes that make each approximation of the fast path visible in tessera report (scenes/README.md):
// shininess_sweep (non-integer shininess 1.5 to 1000), unranged_lights (lights without range, for the
// culling tolerance), grazing_light (N.L near 0), overlap_lights (24 overlapping ranged lights),
// hdr_highlights (radiance far above 1, non-integer shininess).
tinygltf::Model buildShininessScene();
tinygltf::Model buildUnrangedScene();
tinygltf::Model buildGrazingScene();
tinygltf::Model buildOverlapScene();
tinygltf::Model buildHdrScene();

// One shipped scene.
struct SceneInfo {
    std::string_view name;         // file stem, e.g. "demo_spot"
    std::string_view description;  // one line, for listings
    bool binary;                   // written as .glb rather than .gltf
    bool large;                    // too big to commit: generated into the build tree instead
    tinygltf::Model (*build)();
};

// All shipped scenes, the default one (demo_spot) first.
std::span<const SceneInfo> sceneCatalog();

// The entry named name, or nullptr.
const SceneInfo* findScene(std::string_view name);

// "name.gltf" or "name.glb".
std::string sceneFileName(const SceneInfo& info);

// The model as a self-contained document: glTF JSON with base64 data URIs, or GLB.
std::string serializeModel(const tinygltf::Model& model, bool binary);

// Triangles drawn by the default scene of model (every node instance of every triangle primitive).
size_t countTriangles(const tinygltf::Model& model);

// Every real-world material feature at once, as a Scene (its textures are procedural): a floor with a
// checker base colour, a normal map and an occlusion map; spheres with COLOR_0; MASK cut-out panels
// (alpha from a texture); BLEND glass panes in front. No lights: the camera rig lights it. frame_bench
// times it whole and with one feature at a time left out.
struct MaterialsFeatures {
    bool normalMap = true, occlusion = true, vertexColours = true, mask = true, blend = true, textures = true;
};
Scene buildMaterialsScene(const MaterialsFeatures& features = {});

}  // namespace tessera::demo
