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
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_precision.hpp>

#include "tessera/camera.h"
#include "tessera/draw.h"

namespace tessera {

// A morph target of a geometry: per-vertex displacements, each empty or one per vertex.
struct MorphTarget {
    std::vector<glm::vec3> positions, normals, tangents;  // tangents: xyz only (w is kept)
};

// Triangle-list geometry in model space (one glTF primitive).
struct Geometry {
    std::vector<glm::vec3> positions;
    std::vector<glm::vec3> normals;  // empty = flat face normals
    std::vector<glm::vec2> uvs;      // TEXCOORD_0; empty = none
    std::vector<glm::vec2> uvs1;     // TEXCOORD_1; empty = none (or no texture of its materials reads it)
    std::vector<glm::vec4> colors;   // COLOR_0 as linear RGBA; empty = none (white)
    std::vector<glm::vec4>
        tangents;  // TANGENT (xyz, w = +-1); empty = derived per triangle where a normal map needs them
    std::vector<uint32_t> indices;  // empty = non-indexed
    // What deforms it (poseScene): JOINTS_0 and WEIGHTS_0 (empty: not skinned), and the morph targets.
    std::vector<glm::u16vec4> joints;  // into the skin of the node that draws it
    std::vector<glm::vec4> weights;    // non-negative, summing to 1
    std::vector<MorphTarget> targets;
};

// One placement of a geometry (a node's primitive).
struct Instance {
    uint32_t geometry = 0;
    uint32_t material = 0;  // index into Scene::materials
    glm::mat4 worldFromModel{1.0f};
    uint32_t node = 0;  // the glTF node it belongs to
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

// A material's use of a texture: which one, the UV set it reads, and KHR_texture_transform's map of that set.
struct TextureRef {
    int index = -1;               // into Scene::textures; -1 = none
    uint8_t texCoord = 0;         // 0: TEXCOORD_0 (Geometry::uvs), 1: TEXCOORD_1 (Geometry::uvs1)
    bool transformed = false;     // false: transform is the identity
    glm::mat3x2 transform{1.0f};  // uv' = transform * (u, v, 1), that is T * R * S
};

enum class AlphaMode : uint8_t { Opaque, Mask, Blend };

// Phong coefficients as docs/scene-and-lighting.md resolves them from a glTF material. Per fragment,
// diffuse and ambient are multiplied by the base colour's texel and COLOR_0, emissive by its texel,
// the ambient term by occlusion, and (specular-glossiness) specular and shininess follow its texture.
struct Material {
    glm::vec3 ambient{1.0f}, diffuse{1.0f}, specular{0.0f}, emissive{0.0f};  // emissive: strength included
    float shininess = 1.0f;
    glm::vec4 baseColor{1.0f};  // baseColorFactor (or diffuseFactor): the unlit colour, and alpha
    TextureRef baseColorTexture, emissiveTexture, occlusionTexture;
    float occlusionStrength = 1.0f;
    TextureRef normalTexture;  // linear; tangent space
    float normalScale = 1.0f;
    TextureRef specularGlossinessTexture;  // KHR_materials_pbrSpecularGlossiness's, sRGB rgb + linear alpha
    bool specularFromTexture = false;      // specular *= its rgb (no explicit extras.phong.specular)
    bool shininessFromTexture = false;     // shininess from roughness 1 - glossiness * its alpha, per fragment
    float glossiness = 1.0f;               // glossinessFactor (shininessFromTexture)
    AlphaMode alphaMode = AlphaMode::Opaque;
    float alphaCutoff = 0.5f;  // Mask
    bool unlit = false;        // KHR_materials_unlit: the colour is the base colour, no light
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
    bool castsShadows = false;  // extras.phong.shadows (shadow.h)
};

// --- Animation, skins and morph targets (docs/scene-and-lighting.md, "Animation, skins and morph targets") ---

// A glTF node's local transform: its matrix, or else T * R * S.
struct Node {
    int32_t parent = -1;  // Rig::nodes index; -1 = a root
    bool hasMatrix = false;
    glm::dmat4 matrix{1.0};  // hasMatrix: the local transform (glTF forbids animating it)
    glm::dvec3 translation{0.0}, scale{1.0};
    glm::dquat rotation{1.0, 0.0, 0.0, 0.0};  // unit; GLM's (w, x, y, z) order
    std::vector<float> weights;               // morph weights: node.weights, else its mesh's, else zeros
};

enum class Interpolation : uint8_t { Linear, Step, CubicSpline };
enum class AnimationPath : uint8_t { Translation, Rotation, Scale, Weights };

// Keyframes: values holds `width` floats per key (3, 4 for a rotation, the morph target count for weights),
// three groups per key for CubicSpline (in-tangent, value, out-tangent). Rotation values are unit quaternions
// (x, y, z, w).
struct AnimationSampler {
    std::vector<float> times;  // seconds, >= 0, strictly increasing, at least one (two for CubicSpline)
    std::vector<float> values;
    Interpolation interpolation = Interpolation::Linear;
};

struct AnimationChannel {
    uint32_t sampler = 0;  // into Animation::samplers
    uint32_t node = 0;     // into Rig::nodes
    AnimationPath path = AnimationPath::Translation;
};

struct Animation {
    std::string name;
    std::vector<AnimationSampler> samplers;
    std::vector<AnimationChannel> channels;
    double start = 0, end = 0;  // the first and last key times of all its samplers
};

struct Skin {
    std::vector<uint32_t> joints;          // Rig::nodes
    std::vector<glm::dmat4> inverseBind;  // one per joint (the identity when the file has none)
};

// An instance drawn deformed: poseScene writes its geometry from the bind pose, by its node's morph
// weights and then, when skinned, by the joints of its skin (into world space: its worldFromModel is the identity).
struct Deformer {
    uint32_t instance = 0;  // Scene::instances; its geometry is its own, rewritten by every pose
    uint32_t bind = 0;      // Scene::geometries: the primitive as the file has it (joints, weights, targets)
    int32_t skin = -1;      // Rig::skins; -1 = morph targets only
};

// What a scene keeps of its glTF node graph to pose it again. Empty for a scene without animations, skins
// and morph targets: such a scene is drawn as loaded, and poseScene does nothing to it.
struct Rig {
    std::vector<Node> nodes;  // every glTF node, in the file's order
    std::vector<uint32_t> order;  // every node, each after its parent
    std::vector<Animation> animations;
    std::vector<Skin> skins;
    std::vector<Deformer> deformers;
    std::vector<uint32_t> lightNodes;  // Scene::lights[i] is carried by nodes[lightNodes[i]]
    int32_t cameraNode = -1;           // the node of Scene::camera
    uint64_t poses = 0;                // poseScene calls so far: a kept shadow map is rendered again after one

    // Scratch for poseScene, kept so that posing again allocates nothing.
    std::vector<Node> posed;
    std::vector<glm::dmat4> world;
    std::vector<glm::mat4> joints;
    std::vector<double> sampled;
    bool empty() const { return nodes.empty(); }
};

struct Scene {
    std::string name;  // file name, for messages
    std::vector<Geometry> geometries;
    std::vector<Instance> instances;
    std::vector<Material> materials;
    int defaultMaterial = -1;  // index into materials of glTF's default (primitives without one); -1 = none
    std::vector<Texture> textures;
    std::vector<Light> lights;
    std::optional<Camera> camera;       // the first camera node, when there is one
    std::vector<std::string> warnings;  // skipped primitives and the like
    Rig rig;                            // animations, skins and morph targets (poseScene)
};

// Poses scene at `time` seconds of rig.animations[animation] (times outside its keys take the first or
// last key): the nodes' transforms, then the instances, lights and camera they carry, then the morphed and
// skinned vertices. Without a time every node keeps its own transform (the pose loadGltf leaves) while
// skins and morph weights still apply. Allocates nothing once the scene has been posed once; draws made by
// sceneDraws keep pointing at the right vertices, but hold copies of the instances' transforms: make them again
// after a pose that moves nodes. Throws std::invalid_argument for a non-finite time or an animation that does not
// exist. A Renderer's kept shadow maps (PhongOptions::keepShadowMaps) are rendered again after every pose.
void poseScene(Scene& scene, std::optional<double> time = std::nullopt, size_t animation = 0);

// Phong shininess for a glTF roughness r (clamped to [0, 1]): 2 / max(a^2, 1e-4) - 2 with a = r^2, in [1, 2048].
template <class T>
T shininessForRoughness(T roughness) {
    const T r = roughness > T(0) ? (roughness < T(1) ? roughness : T(1)) : T(0), a = r * r, a2 = a * a;
    const T s = T(2) / (a2 > T(1e-4) ? a2 : T(1e-4)) - T(2);
    return s > T(1) ? (s < T(2048) ? s : T(2048)) : T(1);
}

// A file that cannot be used. The message names the file, the glTF object and the problem,
// for example "scene.gltf: accessors[3]: byteOffset + count * stride exceeds bufferViews[1]".
struct SceneError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// World-space bounding box of all instances (min > max when the scene is empty).
struct Bounds {
    glm::dvec3 min{std::numeric_limits<double>::infinity()}, max{-std::numeric_limits<double>::infinity()};
};
[[nodiscard]] Bounds sceneBounds(const Scene& scene);

// The scene's camera, or the contract's default camera looking at the bounding box from +Z.
[[nodiscard]] Camera sceneCamera(const Scene& scene, double aspect);

// The contract's default camera turned by `angle` radians about the vertical (+Y) axis through the
// bounding box's centre (a turntable; 0 = the default camera, from +Z; pi/2 from +X), whatever camera
// the scene has.
[[nodiscard]] Camera orbitCamera(const Scene& scene, double aspect, double angle);

// Where a frame's light comes from (docs/scene-and-lighting.md, "Light when a scene brings none").
enum class LightSource : uint8_t {
    Auto,       // the scene's lights, or the camera rig when the scene has none
    Scene,      // the scene's lights only (none: only emissive colour shows)
    CameraRig,  // the camera rig only
};

// Whether a frame is lit by the camera rig rather than by the scene's lights.
[[nodiscard]] bool usesCameraRig(const Scene& scene, LightSource source);

// The lights a frame seen by camera is lit by, in world space: scene.lights, or the camera rig, two
// grey directional lights fixed to the camera (a key light from the upper right, a dimmer fill from the left).
[[nodiscard]] std::vector<Light> frameLights(const Scene& scene, const Camera& camera, LightSource source = LightSource::Auto);

// Whether a texture of m reads TEXCOORD_1.
[[nodiscard]] bool readsTexCoord1(const Material& m);

// Draws for the rasterizer, pointing into scene (which must outlive them).
[[nodiscard]] std::vector<Draw> sceneDraws(const Scene& scene);

}  // namespace tessera
