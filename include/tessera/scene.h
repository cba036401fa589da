// A scene as docs/scene-and-lighting.md defines it: geometry instances, Phong materials,
// textures, punctual lights and an optional camera, all resolved to world space.
#pragma once
#include <cstdint>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "tessera/camera.h"
#include "tessera/draw.h"

namespace tessera {

// Triangle-list geometry in model space (one glTF primitive).
struct Geometry {
    std::vector<glm::vec3> positions;
    std::vector<glm::vec3> normals;  // empty = flat face normals
    std::vector<glm::vec2> uvs;      // TEXCOORD_0; empty = none
    std::vector<uint32_t> indices;   // empty = non-indexed
};

// One placement of a geometry (a node's primitive).
struct Instance {
    uint32_t geometry = 0;
    uint32_t material = 0;  // index into Scene::materials
    glm::mat4 worldFromModel{1.0f};
};

enum class Wrap : uint8_t { Repeat, ClampToEdge, MirroredRepeat };
enum class Filter : uint8_t { Nearest, Linear };

// A texture as linear RGBA (sRGB-decoded for base colour), with its full mip chain.
struct Texture {
    struct Level {
        int width = 0, height = 0;
        std::vector<glm::vec4> texels;  // row-major, row 0 = v = 0
    };
    std::vector<Level> levels;  // level 0 first, down to 1x1
    Wrap wrapS = Wrap::Repeat, wrapT = Wrap::Repeat;
    Filter magFilter = Filter::Linear;
    Filter minFilter = Filter::Linear;  // filter within a level
    bool mipmaps = true;                // false: minification reads level 0 only
    Filter mipFilter = Filter::Linear;  // between levels
};

struct Material {
    glm::vec3 ambient{1.0f}, diffuse{1.0f}, specular{0.0f}, emissive{0.0f};
    float shininess = 1.0f;
    int baseColorTexture = -1;  // index into Scene::textures, or -1
    bool doubleSided = false;
};

enum class LightType : uint8_t { Directional, Point, Spot };

struct Light {
    LightType type = LightType::Point;
    glm::vec3 position{0.0f};                // world space (point, spot)
    glm::vec3 direction{0.0f, 0.0f, -1.0f};  // unit, world space: where the light points
    glm::vec3 ambient{0.0f}, diffuse{1.0f}, specular{1.0f};
    float constant = 1, linear = 0, quadratic = 1;                   // attenuation 1/(c + l*d + q*d^2)
    float range = 0;                                                 // > 0: nothing beyond it; 0 = unbounded
    float innerConeAngle = 0, outerConeAngle = 0.7853981633974483f;  // radians (spot)
};

struct Scene {
    std::string name;  // file name, for messages
    std::vector<Geometry> geometries;
    std::vector<Instance> instances;
    std::vector<Material> materials;
    std::vector<Texture> textures;
    std::vector<Light> lights;
    std::optional<Camera> camera;       // the first camera node, when there is one
    std::vector<std::string> warnings;  // skipped primitives and the like
};

// A file that cannot be used. The message names the file, the glTF object and the problem,
// for example "scene.gltf: accessors[3]: byteOffset + count * stride exceeds bufferViews[1]".
struct SceneError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// World-space bounding box of all instances (min > max when the scene is empty).
struct Bounds {
    glm::dvec3 min{std::numeric_limits<double>::infinity()}, max{-std::numeric_limits<double>::infinity()};
};
Bounds sceneBounds(const Scene& scene);

// The scene's camera, or the contract's default camera looking at the bounding box from +Z.
Camera sceneCamera(const Scene& scene, double aspect);

// Where a frame's light comes from (docs/scene-and-lighting.md, "Light when a scene brings none").
enum class LightSource : uint8_t {
    Auto,       // the scene's lights, or the camera rig when the scene has none
    Scene,      // the scene's lights only (none: only emissive colour shows)
    CameraRig,  // the camera rig only
};

// Whether a frame is lit by the camera rig rather than by the scene's lights.
bool usesCameraRig(const Scene& scene, LightSource source);

// The lights a frame seen by camera is lit by, in world space: scene.lights, or the camera rig, two
// grey directional lights fixed to the camera (a key light from the upper right, a dimmer fill from the left).
std::vector<Light> frameLights(const Scene& scene, const Camera& camera, LightSource source = LightSource::Auto);

// Draws for the rasterizer, pointing into scene (which must outlive them).
std::vector<Draw> sceneDraws(const Scene& scene);

}  // namespace tessera
