// glTF 2.0 loader: tinygltf parses, this file validates everything it uses (a file is untrusted) and
// resolves the default scene into tessera::Scene as docs/scene-and-lighting.md defines it.
//
// Hardening beyond tinygltf 2.7.0 (its known loader bugs):
//  - the JSON nesting depth is capped before any recursive parser sees the text;
//  - URIs are checked before tinygltf touches them: absolute paths, schemes and '..' are refused,
//    and custom filesystem callbacks (no wordexp, reads confined to the scene's folder) back this up;
//  - images are not decoded by tinygltf: the decode happens here, after the bufferView range check
//    that 2.7.0 lacks, and only for images that a base colour texture uses;
//  - every accessor is range-checked overflow-safely, stride and alignment rules are enforced,
//    float attributes are checked for NaN/Inf and index values against the vertex count;
//  - the node graph is checked for dangling references, nodes with two parents and cycles, and
//    traversed iteratively;
//  - the work a scene asks for (instanced triangles and vertices, decoded texture bytes) is added
//    up from accessor counts and image headers and held to LoadLimits before anything that large
//    is decoded or allocated.

#include "tessera/gltf.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <unordered_set>

#include "io/gltf_internal.h"
#include "io/pose.h"

namespace tessera {
namespace {

namespace fs = std::filesystem;
using namespace gltf;

// Small helpers on tinygltf::Value

const tinygltf::Value* member(const tinygltf::Value& v, const char* key) {
    if (!v.IsObject() || !v.Has(key)) return nullptr;
    return &v.Get(key);
}

float toFloat(double v) {
    constexpr double kMax = std::numeric_limits<float>::max();
    return float(std::clamp(v, -kMax, kMax));
}

class Loader {
public:
    Loader(const std::string& file, tinygltf::Model& model, Scene& scene, const LoadLimits& limits)
        : file_(file), m_(model), scene_(scene), limits_(limits) {}

    void run() {
        checkExtensions();
        buildHierarchy();
        checkWorkload();  // before materials: they decode the textures
        for (size_t i = 0; i < m_.materials.size(); ++i) scene_.materials.push_back(convertMaterial(i));
        traverse();
        if (rigged_) {
            buildRig();
            poseScene(scene_);  // skins and morph weights apply without a time too
        }
    }

private:
    const std::string& file_;
    tinygltf::Model& m_;
    Scene& scene_;
    const LoadLimits& limits_;
    const Document doc_{file_, m_};
    TextureBudget budget_{limits_.textureBytes};
    static constexpr uint32_t kSkipped = ~0u;
    std::map<std::pair<int, int>, uint32_t> geometryOf_;  // (mesh, primitive) -> Scene::geometries, or kSkipped
    std::map<std::pair<int, int>, int> textureOf_;        // (glTF texture, ColorSpace) -> Scene::textures
    int defaultMaterial_ = -1;
    std::vector<int> parent_;
    // Animations, skins or morph targets: the scene keeps its node graph (Scene::rig) and is posed.
    const bool rigged_ = !m_.animations.empty() || !m_.skins.empty() ||
                         std::any_of(m_.meshes.begin(), m_.meshes.end(), [](const tinygltf::Mesh& mesh) {
                             return std::any_of(mesh.primitives.begin(), mesh.primitives.end(),
                                                [](const tinygltf::Primitive& p) { return !p.targets.empty(); });
                         });

    [[noreturn]] void fail(const std::string& object, const std::string& what) const {
        tessera::fail(file_, object, what);
    }
    void warn(const std::string& object, const std::string& what) {
        scene_.warnings.push_back(file_ + ": " + object + ": " + what);
    }

    // The extensions docs/scene-and-lighting.md defines; any other one a file requires is refused.
    void checkExtensions() {
        static const std::unordered_set<std::string> supported = {
            "KHR_lights_punctual", "KHR_mesh_quantization",           "KHR_texture_transform",
            "KHR_materials_unlit", "KHR_materials_emissive_strength", "KHR_materials_pbrSpecularGlossiness"};
        for (const std::string& ext : m_.extensionsRequired)
            if (!supported.count(ext)) fail("/extensionsRequired", "extension '" + clip(ext) + "' is not supported");
    }

    // --- Phong values from extras --------------------------------------------------------------

    std::optional<glm::vec3> readVec3(const tinygltf::Value* phong, const char* key, const std::string& object) const {
        const tinygltf::Value* v = phong ? member(*phong, key) : nullptr;
        if (!v) return std::nullopt;
        if (!v->IsArray() || v->ArrayLen() != 3)
            fail(object, std::string("extras.phong.") + key + " is not an array of 3 numbers");
        glm::vec3 out;
        for (int c = 0; c < 3; ++c) {
            const tinygltf::Value& e = v->Get(c);
            if (!e.IsNumber() || !std::isfinite(e.GetNumberAsDouble()))
                fail(object, std::string("extras.phong.") + key + " is not an array of 3 numbers");
            out[c] = toFloat(e.GetNumberAsDouble());
        }
        return out;
    }

    const tinygltf::Value* phongOf(const tinygltf::Value& extras, const std::string& object) const {
        const tinygltf::Value* phong = member(extras, "phong");
        if (phong && !phong->IsObject()) fail(object, "extras.phong is not an object");
        return phong;
    }

    glm::vec3 factor3(const std::vector<double>& v, size_t size, const std::string& object, const char* what) const {
        if (v.size() != size) fail(object, std::string(what) + " must have " + std::to_string(size) + " components");
        for (double d : v)
            if (!std::isfinite(d)) fail(object, std::string(what) + " is not finite");
        return {toFloat(v[0]), toFloat(v[1]), toFloat(v[2])};
    }

    // --- Materials -----------------------------------------------------------------------------

    double number(const tinygltf::Value& v, const char* key, double fallback, const std::string& object,
                  const std::string& what) const {
        const tinygltf::Value* n = member(v, key);
        if (!n) return fallback;
        if (!n->IsNumber() || !std::isfinite(n->GetNumberAsDouble())) fail(object, what + " is not a number");
        return n->GetNumberAsDouble();
    }

    // An array of `size` finite numbers at v[key], or fallback.
    std::vector<double> numbers(const tinygltf::Value& v, const char* key, std::vector<double> fallback,
                                const std::string& object, const std::string& what) const {
        const tinygltf::Value* a = member(v, key);
        if (!a) return fallback;
        if (!a->IsArray() || a->ArrayLen() != fallback.size())
            fail(object, what + " is not an array of " + std::to_string(fallback.size()) + " numbers");
        for (size_t i = 0; i < fallback.size(); ++i) {
            const tinygltf::Value& e = a->Get(int(i));
            if (!e.IsNumber() || !std::isfinite(e.GetNumberAsDouble()))
                fail(object, what + " is not an array of " + std::to_string(fallback.size()) + " numbers");
            fallback[i] = e.GetNumberAsDouble();
        }
        return fallback;
    }

    Material convertMaterial(size_t index) {
        const tinygltf::Material& src = m_.materials[index];
        const std::string object = at("materials", index);
        const auto& pbr = src.pbrMetallicRoughness;
        Material mat;
        const tinygltf::Value* phong = phongOf(src.extras, object);
        const auto extension = [&](const char* name) -> const tinygltf::Value* {
            const auto it = src.extensions.find(name);
            if (it == src.extensions.end()) return nullptr;
            if (!it->second.IsObject()) fail(object, std::string("extensions.") + name + " is not an object");
            return &it->second;
        };
        const tinygltf::Value* specGloss = extension("KHR_materials_pbrSpecularGlossiness");
        glm::vec4 base;
        double roughness;
        glm::vec3 defaultSpecular;
        if (specGloss) {  // replaces metallic-roughness
            const std::string what = "KHR_materials_pbrSpecularGlossiness.";
            const std::vector<double> d =
                numbers(*specGloss, "diffuseFactor", {1, 1, 1, 1}, object, what + "diffuseFactor");
            const std::vector<double> sp =
                numbers(*specGloss, "specularFactor", {1, 1, 1}, object, what + "specularFactor");
            mat.glossiness = float(
                std::clamp(number(*specGloss, "glossinessFactor", 1.0, object, what + "glossinessFactor"), 0.0, 1.0));
            base = {toFloat(d[0]), toFloat(d[1]), toFloat(d[2]), toFloat(d[3])};
            defaultSpecular = {toFloat(sp[0]), toFloat(sp[1]), toFloat(sp[2])};
            roughness = 1.0 - mat.glossiness;
            if (const tinygltf::Value* t = member(*specGloss, "diffuseTexture"))
                mat.baseColorTexture = textureRef(*t, object, what + "diffuseTexture", ColorSpace::Srgb);
            if (const tinygltf::Value* t = member(*specGloss, "specularGlossinessTexture"))
                mat.specularGlossinessTexture =
                    textureRef(*t, object, what + "specularGlossinessTexture", ColorSpace::Srgb);
        } else {
            const glm::vec3 rgb = factor3(pbr.baseColorFactor, 4, object, "pbrMetallicRoughness.baseColorFactor");
            base = {rgb, toFloat(pbr.baseColorFactor[3])};
            if (!std::isfinite(pbr.roughnessFactor)) fail(object, "roughnessFactor is not finite");
            roughness = std::clamp(pbr.roughnessFactor, 0.0, 1.0);
            defaultSpecular = glm::vec3(float((1.0 - roughness) * 0.5));
            if (pbr.baseColorTexture.index >= 0)
                mat.baseColorTexture =
                    textureRef(pbr.baseColorTexture, object, "pbrMetallicRoughness.baseColorTexture", ColorSpace::Srgb);
        }
        mat.baseColor = base;
        mat.diffuse = readVec3(phong, "diffuse", object).value_or(glm::vec3(base));
        mat.ambient = readVec3(phong, "ambient", object).value_or(mat.diffuse);
        const std::optional<glm::vec3> specular = readVec3(phong, "specular", object);
        mat.specular = specular.value_or(defaultSpecular);
        mat.specularFromTexture = mat.specularGlossinessTexture.index >= 0 && !specular;
        mat.shininess = shininessForRoughness(roughness);
        mat.shininessFromTexture = mat.specularGlossinessTexture.index >= 0;
        if (const tinygltf::Value* s = phong ? member(*phong, "shininess") : nullptr) {
            if (!s->IsNumber() || !std::isfinite(s->GetNumberAsDouble()))
                fail(object, "extras.phong.shininess is not a number");
            mat.shininess = toFloat(std::max(0.0, s->GetNumberAsDouble()));
            mat.shininessFromTexture = false;
        }
        double strength = 1.0;
        if (const tinygltf::Value* e = extension("KHR_materials_emissive_strength")) {
            strength = number(*e, "emissiveStrength", 1.0, object, "KHR_materials_emissive_strength.emissiveStrength");
            if (strength < 0) fail(object, "KHR_materials_emissive_strength.emissiveStrength is negative");
        }
        const glm::dvec3 emissive(factor3(src.emissiveFactor, 3, object, "emissiveFactor"));
        for (int c = 0; c < 3; ++c) mat.emissive[c] = toFloat(emissive[c] * strength);
        if (src.emissiveTexture.index >= 0)
            mat.emissiveTexture = textureRef(src.emissiveTexture, object, "emissiveTexture", ColorSpace::Srgb);
        if (src.occlusionTexture.index >= 0) {
            if (!std::isfinite(src.occlusionTexture.strength)) fail(object, "occlusionTexture.strength is not finite");
            mat.occlusionStrength = toFloat(src.occlusionTexture.strength);
            mat.occlusionTexture = textureRef(src.occlusionTexture, object, "occlusionTexture", ColorSpace::Linear);
        }
        if (src.normalTexture.index >= 0) {
            if (!std::isfinite(src.normalTexture.scale)) fail(object, "normalTexture.scale is not finite");
            mat.normalScale = toFloat(src.normalTexture.scale);
            mat.normalTexture = textureRef(src.normalTexture, object, "normalTexture", ColorSpace::Linear);
        }
        if (src.alphaMode == "MASK") {
            mat.alphaMode = AlphaMode::Mask;
            if (!std::isfinite(src.alphaCutoff)) fail(object, "alphaCutoff is not finite");
            mat.alphaCutoff = toFloat(src.alphaCutoff);
        } else if (src.alphaMode == "BLEND") {
            mat.alphaMode = AlphaMode::Blend;
        } else if (!src.alphaMode.empty() && src.alphaMode != "OPAQUE") {
            fail(object, "alphaMode '" + clip(src.alphaMode) + "' is not OPAQUE, MASK or BLEND");
        }
        mat.unlit = extension("KHR_materials_unlit") != nullptr;
        mat.doubleSided = src.doubleSided;
        return mat;
    }

    uint32_t defaultMaterial() {
        if (defaultMaterial_ < 0) {
            Material mat;  // glTF's default: baseColor (1,1,1), roughness 1, metallic 1
            mat.diffuse = mat.ambient = glm::vec3(1.0f);
            mat.specular = glm::vec3(0.0f);
            mat.shininess = 1.0f;  // 2/max(1,1e-4) - 2 = 0, clamped to 1
            defaultMaterial_ = scene_.defaultMaterial = int(scene_.materials.size());
            scene_.materials.push_back(mat);
        }
        return uint32_t(defaultMaterial_);
    }

    // --- Textures ------------------------------------------------------------------------------

    // A material's texture reference: textures[index] read through UV set texCoord, transformed by
    // KHR_texture_transform when `extensions` has it (its texCoord overrides). role names it in messages.
    TextureRef textureRef(int index, int texCoord, const tinygltf::ExtensionMap& extensions, const std::string& user,
                          const std::string& role, ColorSpace space) {
        TextureRef ref;
        if (const auto it = extensions.find("KHR_texture_transform"); it != extensions.end()) {
            const tinygltf::Value& t = it->second;
            const std::string what = role + ".extensions.KHR_texture_transform.";
            const std::vector<double> offset = numbers(t, "offset", {0, 0}, user, what + "offset");
            const std::vector<double> scale = numbers(t, "scale", {1, 1}, user, what + "scale");
            const double rotation = number(t, "rotation", 0.0, user, what + "rotation");
            if (member(t, "texCoord")) texCoord = int(number(t, "texCoord", 0.0, user, what + "texCoord"));
            const double c = std::cos(rotation), s = std::sin(rotation);
            // uv' = T R S uv, R = [[cos, sin], [-sin, cos]] on the column (u, v) (docs/scene-and-lighting.md).
            const glm::dmat3x2 m(c * scale[0], -s * scale[0], s * scale[1], c * scale[1], offset[0], offset[1]);
            ref.transform = glm::mat3x2(m);
            for (int col = 0; col < 3; ++col)
                for (int row = 0; row < 2; ++row)
                    if (!std::isfinite(ref.transform[col][row])) fail(user, what + " overflows float");
            ref.transformed = m != glm::dmat3x2(1.0);
        }
        if (texCoord < 0 || texCoord > 1)
            fail(user, role + ".texCoord " + std::to_string(texCoord) + " is not supported (only TEXCOORD_0 and _1)");
        ref.texCoord = uint8_t(texCoord);
        ref.index = texture(index, user, role, space);
        return ref;
    }
    // The same from one of tinygltf's textureInfo structs (TextureInfo, OcclusionTextureInfo, NormalTextureInfo).
    template <class Info>
    TextureRef textureRef(const Info& info, const std::string& user, const std::string& role, ColorSpace space) {
        return textureRef(info.index, info.texCoord, info.extensions, user, role, space);
    }
    // The same from an extension's textureInfo object.
    TextureRef textureRef(const tinygltf::Value& info, const std::string& user, const std::string& role,
                          ColorSpace space) {
        const tinygltf::Value* index = member(info, "index");
        if (!index || !index->IsInt()) fail(user, role + ".index is not an integer");
        tinygltf::ExtensionMap extensions;
        if (const tinygltf::Value* e = member(info, "extensions"); e && e->IsObject())
            for (const std::string& key : e->Keys()) extensions[key] = e->Get(key);
        return textureRef(index->GetNumberAsInt(), int(number(info, "texCoord", 0.0, user, role + ".texCoord")),
                          extensions, user, role, space);
    }

    // Scene::textures index of glTF texture `index` decoded in `space`, decoding it on first use; -1
    // for a texture without an image source (an extension image), with a warning.
    int texture(int index, const std::string& user, const std::string& role, ColorSpace space) {
        if (index < 0 || size_t(index) >= m_.textures.size())
            fail(user, role + ".index " + std::to_string(index) + " does not exist");
        const auto key = std::make_pair(index, int(space));
        if (auto it = textureOf_.find(key); it != textureOf_.end()) return it->second;
        const tinygltf::Texture& src = m_.textures[size_t(index)];
        const std::string object = at("textures", size_t(index));
        if (src.source < 0) {
            warn(object, "no image source (an extension image?); " + role + " is ignored");
            return textureOf_[key] = -1;
        }
        if (size_t(src.source) >= m_.images.size())
            fail(object, "source " + std::to_string(src.source) + " does not exist");
        Texture tex = decodeImage(size_t(src.source), space);
        if (src.sampler >= 0) {
            if (size_t(src.sampler) >= m_.samplers.size())
                fail(object, "sampler " + std::to_string(src.sampler) + " does not exist");
            applySampler(m_.samplers[size_t(src.sampler)], at("samplers", size_t(src.sampler)), tex);
        }
        const int result = int(scene_.textures.size());
        scene_.textures.push_back(std::move(tex));
        return textureOf_[key] = result;
    }

    void applySampler(const tinygltf::Sampler& s, const std::string& object, Texture& tex) const {
        auto wrap = [&](int mode, const char* what) {
            switch (mode) {
                case TINYGLTF_TEXTURE_WRAP_REPEAT:
                    return Wrap::Repeat;
                case TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE:
                    return Wrap::ClampToEdge;
                case TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT:
                    return Wrap::MirroredRepeat;
            }
            fail(object, std::string(what) + " " + std::to_string(mode) + " is not a glTF wrap mode");
        };
        tex.wrapS = wrap(s.wrapS, "wrapS");
        tex.wrapT = wrap(s.wrapT, "wrapT");
        switch (s.magFilter) {
            case -1:
            case TINYGLTF_TEXTURE_FILTER_LINEAR:
                tex.magFilter = Filter::Linear;
                break;
            case TINYGLTF_TEXTURE_FILTER_NEAREST:
                tex.magFilter = Filter::Nearest;
                break;
            default:
                fail(object, "magFilter " + std::to_string(s.magFilter) + " is not a glTF filter");
        }
        tex.mipmaps = true;
        tex.minFilter = tex.mipFilter = Filter::Linear;
        switch (s.minFilter) {
            case -1:
                break;  // undefined: trilinear, as without a sampler
            case TINYGLTF_TEXTURE_FILTER_NEAREST:
                tex.minFilter = Filter::Nearest;
                tex.mipmaps = false;
                break;
            case TINYGLTF_TEXTURE_FILTER_LINEAR:
                tex.minFilter = Filter::Linear;
                tex.mipmaps = false;
                break;
            case TINYGLTF_TEXTURE_FILTER_NEAREST_MIPMAP_NEAREST:
                tex.minFilter = tex.mipFilter = Filter::Nearest;
                break;
            case TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_NEAREST:
                tex.mipFilter = Filter::Nearest;
                break;
            case TINYGLTF_TEXTURE_FILTER_NEAREST_MIPMAP_LINEAR:
                tex.minFilter = Filter::Nearest;
                break;
            case TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR:
                break;
            default:
                fail(object, "minFilter " + std::to_string(s.minFilter) + " is not a glTF filter");
        }
    }

    Texture decodeImage(size_t index, ColorSpace space) {
        tinygltf::Image& img = m_.images[index];
        const std::string object = at("images", index);
        const unsigned char* bytes = nullptr;
        size_t size = 0;
        if (img.bufferView >= 0) {
            const auto view = bufferViewBytes(doc_, img.bufferView, object);
            bytes = view.first;
            size = view.second;
        } else if (img.as_is && !img.image.empty()) {
            bytes = img.image.data();
            size = img.image.size();
        } else {
            fail(object, img.uri.empty() ? "no image data" : "file '" + clip(img.uri) + "' not found or not readable");
        }
        return decodeTexture(file_, object, bytes, size, space, budget_);
    }
    // --- Geometry ------------------------------------------------------------------------------

    // The geometry of meshes[mesh].primitives[prim], converted once; nullopt if it is skipped.
    std::optional<uint32_t> geometry(int mesh, int prim) {
        const auto key = std::make_pair(mesh, prim);
        if (auto it = geometryOf_.find(key); it != geometryOf_.end())
            return it->second == kSkipped ? std::nullopt : std::optional<uint32_t>(it->second);
        const tinygltf::Primitive& p = m_.meshes[size_t(mesh)].primitives[size_t(prim)];
        const std::string object = at("meshes", size_t(mesh)) + at("primitives", size_t(prim));
        const int mode = p.mode < 0 ? TINYGLTF_MODE_TRIANGLES : p.mode;
        if (mode != TINYGLTF_MODE_TRIANGLES) {
            static const char* names[] = {"POINTS",    "LINES",          "LINE_LOOP",   "LINE_STRIP",
                                          "TRIANGLES", "TRIANGLE_STRIP", "TRIANGLE_FAN"};
            warn(object, "mode " + std::to_string(mode) +
                             (mode <= 6 ? std::string(" (") + names[mode] + ")" : std::string()) +
                             " is not TRIANGLES; primitive skipped");
            geometryOf_[key] = kSkipped;
            return std::nullopt;
        }
        Geometry g;
        const auto pos = p.attributes.find("POSITION");
        if (pos == p.attributes.end()) fail(object, "POSITION is missing");
        // Each accessor's temporary is released before the next is read: with the document's buffers
        // they set the loader's peak memory.
        size_t vertexCount = 0;
        {
            const AccessorData<float> positions =
                readAccessor<float>(doc_, pos->second, TINYGLTF_TYPE_VEC3, object, "POSITION");
            vertexCount = positions.count;
            g.positions.resize(positions.count);
            for (size_t i = 0; i < positions.count; ++i)
                for (int c = 0; c < 3; ++c) {
                    g.positions[i][c] = positions.values[i * 3 + size_t(c)];
                    if (!std::isfinite(g.positions[i][c]))
                        fail(object, "POSITION element " + std::to_string(i) + " is not finite");
                }
        }
        // An optional per-vertex attribute of `attributes` (the primitive's or a morph target's, named by
        // `owner`), with as many elements as POSITION.
        const auto readFrom = [&](const std::map<std::string, int>& attributes, const std::string& owner,
                                  const char* name, int type, auto& out) {
            const auto it = attributes.find(name);
            if (it == attributes.end()) return;
            constexpr int kComponents = std::decay_t<decltype(out)>::value_type::length();
            const AccessorData<float> data = readAccessor<float>(doc_, it->second, type, owner, name);
            if (data.count != vertexCount)
                fail(owner, std::string(name) + " has " + std::to_string(data.count) + " elements, POSITION has " +
                                std::to_string(vertexCount));
            out.resize(data.count);
            for (size_t i = 0; i < data.count; ++i)
                for (int c = 0; c < kComponents; ++c)
                    out[i][c] = typename std::decay_t<decltype(out)>::value_type::value_type(
                        data.values[i * kComponents + size_t(c)]);
        };
        const auto readAttribute = [&](const char* name, int type, auto& out) {
            readFrom(p.attributes, object, name, type, out);
        };
        readAttribute("NORMAL", TINYGLTF_TYPE_VEC3, g.normals);
        readAttribute("TEXCOORD_0", TINYGLTF_TYPE_VEC2, g.uvs);
        readAttribute("TEXCOORD_1", TINYGLTF_TYPE_VEC2, g.uvs1);
        readAttribute("TANGENT", TINYGLTF_TYPE_VEC4, g.tangents);
        readAttribute("JOINTS_0", TINYGLTF_TYPE_VEC4, g.joints);
        readAttribute("WEIGHTS_0", TINYGLTF_TYPE_VEC4, g.weights);
        checkSkinWeights(g, object, p.attributes.count("WEIGHTS_1") > 0);
        g.targets.resize(p.targets.size());
        for (size_t k = 0; k < p.targets.size(); ++k) {  // other target attributes than these are not read
            const std::string owner = object + "/targets/" + std::to_string(k);
            readFrom(p.targets[k], owner, "POSITION", TINYGLTF_TYPE_VEC3, g.targets[k].positions);
            readFrom(p.targets[k], owner, "NORMAL", TINYGLTF_TYPE_VEC3, g.targets[k].normals);
            readFrom(p.targets[k], owner, "TANGENT", TINYGLTF_TYPE_VEC3, g.targets[k].tangents);
            if (g.normals.empty()) g.targets[k].normals.clear();  // checkSchema refuses a target without a base
            if (g.tangents.empty()) g.targets[k].tangents.clear();
        }
        if (const auto color = p.attributes.find("COLOR_0"); color != p.attributes.end()) {
            // VEC3 or VEC4 (alpha 1); normalized integers decode to [0, 1] (readAccessor).
            const int type = size_t(color->second) < m_.accessors.size() &&
                                     m_.accessors[size_t(color->second)].type == TINYGLTF_TYPE_VEC3
                                 ? TINYGLTF_TYPE_VEC3
                                 : TINYGLTF_TYPE_VEC4;
            const AccessorData<float> data = readAccessor<float>(doc_, color->second, type, object, "COLOR_0");
            if (data.count != vertexCount)
                fail(object, "COLOR_0 has " + std::to_string(data.count) + " elements, POSITION has " +
                                 std::to_string(vertexCount));
            g.colors.assign(data.count, glm::vec4(1.0f));
            for (size_t i = 0; i < data.count; ++i)
                for (int c = 0; c < data.components; ++c)
                    g.colors[i][c] = data.values[i * size_t(data.components) + size_t(c)];
        }
        if (p.indices >= 0) {
            AccessorData<uint32_t> indices =
                readAccessor<uint32_t>(doc_, p.indices, TINYGLTF_TYPE_SCALAR, object, "indices");
            for (size_t i = 0; i < indices.count; ++i) {
                const uint32_t v = indices.values[i];
                if (v >= vertexCount)
                    fail(object, "indices: " + at("accessors", size_t(p.indices)) + ": index " + std::to_string(v) +
                                     " at " + std::to_string(i) + " is out of range (POSITION has " +
                                     std::to_string(vertexCount) + " vertices)");
            }
            g.indices = std::move(indices.values);
            if (g.indices.size() % 3 != 0)
                warn(object,
                     std::to_string(g.indices.size()) + " indices is not a multiple of 3; the last ones are ignored");
        } else if (g.positions.size() % 3 != 0) {
            warn(object,
                 std::to_string(g.positions.size()) + " vertices is not a multiple of 3; the last ones are ignored");
        }
        const uint32_t result = uint32_t(scene_.geometries.size());
        scene_.geometries.push_back(std::move(g));
        geometryOf_[key] = result;
        return result;
    }

    // --- Skins, morph targets and animations ----------------------------------------------------

    // JOINTS_0 and WEIGHTS_0 as the Khronos validator wants them, but for the sum: weights >= 0, not all 0,
    // and a joint listed once with a non-zero weight. Weights that do not sum to 1 (within the validator's
    // 2e-7 per non-zero weight, in float) are scaled to, with a warning, as exporters write such files.
    void checkSkinWeights(Geometry& g, const std::string& object, bool moreSets) {
        if (moreSets) warn(object, "JOINTS_1/WEIGHTS_1 and further sets are ignored (set 0 is scaled to sum to 1)");
        size_t scaled = 0;
        for (size_t i = 0; i < g.weights.size(); ++i) {
            float sum = 0;
            double tolerance = 0;
            for (int c = 0; c < 4; ++c) {
                const float w = g.weights[i][c];
                if (w == 0) continue;
                if (w < 0) fail(object, "WEIGHTS_0 element " + std::to_string(i) + " has a negative weight");
                for (int b = 0; b < c; ++b)
                    if (g.weights[i][b] != 0 && g.joints[i][b] == g.joints[i][c])
                        fail(object, "JOINTS_0 element " + std::to_string(i) + " lists joint " +
                                         std::to_string(g.joints[i][c]) + " twice");
                sum += w;
                tolerance += 2e-7;
            }
            if (!(sum > 0)) fail(object, "WEIGHTS_0 element " + std::to_string(i) + " has no non-zero weight");
            if (std::abs(double(sum) - 1) > tolerance) g.weights[i] /= sum, ++scaled;
        }
        if (scaled)
            warn(object, "WEIGHTS_0 of " + std::to_string(scaled) + " vertices do not sum to 1; scaled to");
    }

    // An instance of a skinned or morphed primitive draws a copy of its own, which every pose rewrites
    // from the bind pose; joints, weights and targets stay with the bind pose.
    void deformed(Instance& inst, const tinygltf::Node& node, const std::string& object) {
        Deformer d;
        d.instance = uint32_t(scene_.instances.size());
        d.bind = inst.geometry;
        const Geometry& bind = scene_.geometries[inst.geometry];
        if (node.skin >= 0 && !bind.joints.empty()) {  // one without joints is drawn by its node's transform
            const size_t joints = m_.skins[size_t(node.skin)].joints.size();
            for (size_t i = 0; i < bind.joints.size(); ++i)
                for (int c = 0; c < 4; ++c)
                    if (bind.joints[i][c] >= joints)
                        fail(object, "JOINTS_0 element " + std::to_string(i) + " names joint " +
                                         std::to_string(bind.joints[i][c]) + ", but " + at("skins", size_t(node.skin)) +
                                         " has " + std::to_string(joints));
            d.skin = node.skin;
        }
        Geometry drawn;
        drawn.positions = bind.positions;
        drawn.normals = bind.normals;
        drawn.uvs = bind.uvs;
        drawn.uvs1 = bind.uvs1;
        drawn.colors = bind.colors;
        drawn.tangents = bind.tangents;
        drawn.indices = bind.indices;
        inst.geometry = uint32_t(scene_.geometries.size());
        scene_.geometries.push_back(std::move(drawn));
        scene_.rig.deformers.push_back(d);
    }

    void buildRig() {
        Rig& rig = scene_.rig;
        const size_t count = m_.nodes.size();
        rig.nodes.resize(count);
        for (size_t n = 0; n < count; ++n) {
            rig.nodes[n] = node(n);
            const tinygltf::Node& src = m_.nodes[n];
            if (src.mesh < 0 || size_t(src.mesh) >= m_.meshes.size()) continue;
            const tinygltf::Mesh& mesh = m_.meshes[size_t(src.mesh)];
            const size_t targets = mesh.primitives.empty() ? 0 : mesh.primitives[0].targets.size();
            const std::vector<double>& w = src.weights.empty() ? mesh.weights : src.weights;
            rig.nodes[n].weights.assign(targets, 0.0f);
            for (size_t k = 0; k < targets && k < w.size(); ++k) rig.nodes[n].weights[k] = toFloat(w[k]);
        }
        for (size_t n = 0; n < count; ++n) {  // each root, then its descendants depth-first
            if (parent_[n] >= 0) continue;
            std::vector<size_t> stack = {n};
            while (!stack.empty()) {
                const size_t v = stack.back();
                stack.pop_back();
                rig.order.push_back(uint32_t(v));
                for (const int c : m_.nodes[v].children) stack.push_back(size_t(c));
            }
        }
        for (size_t s = 0; s < m_.skins.size(); ++s) rig.skins.push_back(skin(s));
        for (size_t a = 0; a < m_.animations.size(); ++a) rig.animations.push_back(animation(a));
    }

    Skin skin(size_t index) const {
        const tinygltf::Skin& src = m_.skins[index];
        const std::string object = at("skins", index);
        Skin out;
        for (const int j : src.joints) out.joints.push_back(uint32_t(j));  // checkSchema: each a node
        out.inverseBind.assign(out.joints.size(), glm::dmat4(1.0));
        if (src.inverseBindMatrices < 0) return out;
        const AccessorData<float> data =
            readAccessor<float>(doc_, src.inverseBindMatrices, TINYGLTF_TYPE_MAT4, object, "inverseBindMatrices");
        if (data.count < out.joints.size())
            fail(object, "inverseBindMatrices has " + std::to_string(data.count) + " matrices for " +
                             std::to_string(out.joints.size()) + " joints");
        for (size_t j = 0; j < out.joints.size(); ++j) {
            const float* m = &data.values[j * 16];
            if (m[3] != 0 || m[7] != 0 || m[11] != 0 || m[15] != 1)
                fail(object, "inverseBindMatrices element " + std::to_string(j) + " has a last row other than (0, 0, 0, 1)");
            for (int c = 0; c < 4; ++c)
                for (int r = 0; r < 4; ++r) out.inverseBind[j][c][r] = m[c * 4 + r];
        }
        return out;
    }

    Animation animation(size_t index) const {
        const tinygltf::Animation& src = m_.animations[index];
        const std::string object = at("animations", index);
        Animation out;
        out.name = src.name;
        out.start = std::numeric_limits<double>::infinity();
        out.end = -out.start;
        out.samplers.resize(src.samplers.size());
        std::vector<bool> read(src.samplers.size(), false);
        for (size_t c = 0; c < src.channels.size(); ++c) {  // checkSchema: targets and formats
            const tinygltf::AnimationChannel& ch = src.channels[c];
            if (ch.target_node < 0) continue;  // glTF: a channel without a node is ignored
            AnimationChannel channel;
            channel.sampler = uint32_t(ch.sampler);
            channel.node = uint32_t(ch.target_node);
            const std::string& path = ch.target_path;
            channel.path = path == "translation" ? AnimationPath::Translation
                           : path == "rotation"  ? AnimationPath::Rotation
                           : path == "scale"     ? AnimationPath::Scale
                                                 : AnimationPath::Weights;
            out.channels.push_back(channel);
            if (read[channel.sampler]) continue;
            read[channel.sampler] = true;
            const size_t width =
                channel.path == AnimationPath::Rotation  ? 4
                : channel.path == AnimationPath::Weights ? scene_.rig.nodes[channel.node].weights.size()
                                                         : 3;
            AnimationSampler& s = out.samplers[channel.sampler];
            readSampler(src.samplers[channel.sampler], object + "/samplers/" + std::to_string(channel.sampler), width,
                        channel.path, s);
            out.start = std::min(out.start, double(s.times.front()));
            out.end = std::max(out.end, double(s.times.back()));
        }
        if (!(out.start <= out.end)) out.start = out.end = 0;  // no channels
        return out;
    }

    void readSampler(const tinygltf::AnimationSampler& src, const std::string& object, size_t width,
                     AnimationPath path, AnimationSampler& out) const {
        out.interpolation = src.interpolation == "STEP"          ? Interpolation::Step
                            : src.interpolation == "CUBICSPLINE" ? Interpolation::CubicSpline
                                                                 : Interpolation::Linear;
        out.times = readAccessor<float>(doc_, src.input, TINYGLTF_TYPE_SCALAR, object, "input").values;
        for (size_t k = 0; k < out.times.size(); ++k) {
            if (out.times[k] < 0)
                fail(object + "/input", "time " + std::to_string(k) + " is negative (" + std::to_string(out.times[k]) + ")");
            if (k > 0 && !(out.times[k] > out.times[k - 1]))
                fail(object + "/input", "time " + std::to_string(k) + " (" + std::to_string(out.times[k]) +
                                            ") is not greater than the one before");
        }
        const bool cubic = out.interpolation == Interpolation::CubicSpline;
        const int type = path == AnimationPath::Rotation  ? TINYGLTF_TYPE_VEC4
                         : path == AnimationPath::Weights ? TINYGLTF_TYPE_SCALAR
                                                          : TINYGLTF_TYPE_VEC3;
        out.values = readAccessor<float>(doc_, src.output, type, object, "output").values;
        const size_t stride = (cubic ? 3 : 1) * width;
        if (out.values.size() != out.times.size() * stride)
            fail(object + "/output", std::to_string(out.values.size()) + " numbers, not " +
                                         std::to_string(out.times.size() * stride) + " for " +
                                         std::to_string(out.times.size()) + " keys");
        if (path != AnimationPath::Rotation) return;
        for (size_t k = 0; k < out.times.size(); ++k) {  // values only: tangents need not be unit
            float* q = &out.values[k * stride + (cubic ? 4 : 0)];
            const double len = std::sqrt(double(q[0]) * q[0] + double(q[1]) * q[1] + double(q[2]) * q[2] + double(q[3]) * q[3]);
            if (std::abs(len - 1) > kUnitQuaternionTolerance)
                fail(object + "/output", "rotation " + std::to_string(k) + " is not a unit quaternion (length " +
                                             std::to_string(len) + ")");
            for (int c = 0; c < 4; ++c) q[c] = float(q[c] / len);
        }
    }

    // --- Work limits ---------------------------------------------------------------------------

    // Refuses a scene that asks for more than limits_ before anything is decoded: the triangles and
    // vertices instanced by every node reached from the roots, from accessor counts. Dangling
    // references count nothing here; traverse() reports them. Every decoded mesh is instanced at
    // least once, so this also bounds the decoded geometry (32 B per vertex, 4 per index).
    void checkWorkload() const {
        struct Work {
            double triangles = 0, vertices = 0;
        };
        auto count = [&](int accessor) -> double {  // 0 where readAccessor will refuse the accessor
            if (accessor < 0 || size_t(accessor) >= m_.accessors.size()) return 0;
            const uint64_t n = m_.accessors[size_t(accessor)].count;
            return n > kMaxAccessorElements ? 0 : double(n);
        };
        auto meshWork = [&](const tinygltf::Mesh& mesh) {  // as geometry() will decode it
            Work w;
            for (const tinygltf::Primitive& p : mesh.primitives) {
                if (p.mode >= 0 && p.mode != TINYGLTF_MODE_TRIANGLES) continue;  // skipped
                const auto position = p.attributes.find("POSITION");
                const double vertices = position == p.attributes.end() ? 0 : count(position->second);
                w.triangles += std::floor((p.indices >= 0 ? count(p.indices) : vertices) / 3);
                w.vertices += vertices * double(1 + p.targets.size());  // a morph target holds as much again
            }
            return w;
        };

        Work total;
        std::optional<size_t> trianglesAt, verticesAt;  // the node that crosses each limit
        std::vector<uint8_t> visited(m_.nodes.size(), 0);
        std::vector<std::optional<Work>> work(m_.meshes.size());  // per mesh
        const std::vector<int> roots = rootNodes();
        std::vector<int> stack(roots.rbegin(), roots.rend());
        while (!stack.empty()) {
            const size_t n = size_t(stack.back());
            stack.pop_back();
            if (visited[n]) continue;  // traverse() refuses it
            visited[n] = 1;
            const tinygltf::Node& node = m_.nodes[n];
            stack.insert(stack.end(), node.children.rbegin(), node.children.rend());
            if (node.mesh < 0 || size_t(node.mesh) >= m_.meshes.size()) continue;
            const size_t mesh = size_t(node.mesh);
            if (!work[mesh]) work[mesh] = meshWork(m_.meshes[mesh]);
            total.triangles += work[mesh]->triangles;
            total.vertices += work[mesh]->vertices;
            if (!trianglesAt && total.triangles > double(limits_.triangles)) trianglesAt = n;
            if (!verticesAt && total.vertices > double(limits_.vertices)) verticesAt = n;
        }
        if (trianglesAt)
            fail(at("nodes", *trianglesAt), "scene instances " + amount(total.triangles) +
                                                " triangles, more than the limit of " +
                                                amount(double(limits_.triangles)));
        if (verticesAt)
            fail(at("nodes", *verticesAt), "scene instances " + amount(total.vertices) +
                                               " vertices, more than the limit of " + amount(double(limits_.vertices)));
    }

    // --- Node graph ----------------------------------------------------------------------------

    void buildHierarchy() {
        const size_t count = m_.nodes.size();
        parent_.assign(count, -1);
        for (size_t n = 0; n < count; ++n) {
            const auto& children = m_.nodes[n].children;
            for (size_t k = 0; k < children.size(); ++k) {
                const int c = children[k];
                const std::string object = at("nodes", n);
                if (c < 0 || size_t(c) >= count)
                    fail(object + "/children/" + std::to_string(k), std::to_string(c) + " does not exist");
                if (size_t(c) == n) fail(object, "node is its own child (cycle)");
                if (parent_[size_t(c)] >= 0)
                    fail(at("nodes", size_t(c)),
                         "node has two parents (" + at("nodes", size_t(parent_[size_t(c)])) + " and " + object + ")");
                parent_[size_t(c)] = int(n);
            }
        }
        // Each node has at most one parent now: a cycle is a closed parent chain.
        std::vector<uint8_t> state(count, 0);  // 0 unknown, 1 on the current chain, 2 leads to a root
        std::vector<size_t> chain;
        for (size_t n = 0; n < count; ++n) {
            chain.clear();
            for (size_t v = n;;) {
                if (state[v] == 2) break;
                if (state[v] == 1) fail(at("nodes", v), "the node hierarchy has a cycle through this node");
                state[v] = 1;
                chain.push_back(v);
                if (parent_[v] < 0) break;
                v = size_t(parent_[v]);
            }
            for (size_t c : chain) state[c] = 2;
        }
    }

    // The node's local transform as the file gives it, checked.
    Node node(size_t index) const {
        const tinygltf::Node& n = m_.nodes[index];
        const std::string object = at("nodes", index);
        auto finite = [&](const std::vector<double>& v, const char* what) {
            for (double d : v)
                if (!std::isfinite(d)) fail(object, std::string(what) + " is not finite");
        };
        Node out;
        out.parent = parent_[index];
        if (!n.matrix.empty()) {
            if (n.matrix.size() != 16) fail(object, "matrix must have 16 numbers");
            finite(n.matrix, "matrix");
            out.hasMatrix = true;
            for (int c = 0; c < 4; ++c)
                for (int r = 0; r < 4; ++r) out.matrix[c][r] = n.matrix[size_t(c * 4 + r)];
            return out;
        }
        if (!n.translation.empty()) {
            if (n.translation.size() != 3) fail(object, "translation must have 3 numbers");
            finite(n.translation, "translation");
            out.translation = {n.translation[0], n.translation[1], n.translation[2]};
        }
        if (!n.rotation.empty()) {
            if (n.rotation.size() != 4) fail(object, "rotation must have 4 numbers");
            finite(n.rotation, "rotation");
            glm::dvec4 q(n.rotation[0], n.rotation[1], n.rotation[2], n.rotation[3]);
            const double len = glm::length(q);
            if (!(len > 1e-12) || !std::isfinite(len)) fail(object, "rotation is not a unit quaternion");
            q /= len;
            out.rotation = glm::dquat(q.w, q.x, q.y, q.z);
        }
        if (!n.scale.empty()) {
            if (n.scale.size() != 3) fail(object, "scale must have 3 numbers");
            finite(n.scale, "scale");
            out.scale = {n.scale[0], n.scale[1], n.scale[2]};
        }
        return out;
    }

    std::vector<int> rootNodes() const {
        if (m_.defaultScene >= 0 || !m_.scenes.empty()) {
            const size_t s = m_.defaultScene >= 0 ? size_t(m_.defaultScene) : 0;
            if (s >= m_.scenes.size()) fail("/scene", std::to_string(m_.defaultScene) + " does not exist");
            const auto& nodes = m_.scenes[s].nodes;
            for (size_t k = 0; k < nodes.size(); ++k) {
                const std::string object = at("scenes", s);
                if (nodes[k] < 0 || size_t(nodes[k]) >= m_.nodes.size())
                    fail(object + "/nodes/" + std::to_string(k), std::to_string(nodes[k]) + " does not exist");
                if (parent_[size_t(nodes[k])] >= 0)
                    fail(object, at("nodes", size_t(nodes[k])) + " is listed as a root but is a child of " +
                                     at("nodes", size_t(parent_[size_t(nodes[k])])));
            }
            return nodes;
        }
        std::vector<int> roots;  // no scenes: every root node
        for (size_t n = 0; n < m_.nodes.size(); ++n)
            if (parent_[n] < 0) roots.push_back(int(n));
        return roots;
    }

    void traverse() {
        std::vector<uint8_t> visited(m_.nodes.size(), 0);
        std::vector<std::pair<int, glm::dmat4>> stack;
        const std::vector<int> roots = rootNodes();
        for (auto it = roots.rbegin(); it != roots.rend(); ++it) stack.emplace_back(*it, glm::dmat4(1.0));
        while (!stack.empty()) {
            const auto [index, parentWorld] = stack.back();
            stack.pop_back();
            const std::string object = at("nodes", size_t(index));
            if (visited[size_t(index)]) fail(object, "node is reached twice from the scene's roots");
            visited[size_t(index)] = 1;
            const glm::dmat4 world = parentWorld * pose::localMatrix(node(size_t(index)));
            visitNode(size_t(index), world);
            const auto& children = m_.nodes[size_t(index)].children;
            for (auto c = children.rbegin(); c != children.rend(); ++c) stack.emplace_back(*c, world);
        }
    }

    void visitNode(size_t index, const glm::dmat4& world) {
        const tinygltf::Node& node = m_.nodes[index];
        const std::string object = at("nodes", index);
        if (node.mesh >= 0) {
            if (size_t(node.mesh) >= m_.meshes.size())
                fail(object, "mesh " + std::to_string(node.mesh) + " does not exist");
            const glm::mat4 worldF(world);
            for (int c = 0; c < 4; ++c)
                for (int r = 0; r < 4; ++r)
                    if (!std::isfinite(worldF[c][r])) fail(object, "world matrix overflows float precision");
            const auto& primitives = m_.meshes[size_t(node.mesh)].primitives;
            for (size_t p = 0; p < primitives.size(); ++p) {
                const auto g = geometry(node.mesh, int(p));
                if (!g) continue;
                Instance inst;
                inst.geometry = *g;
                const int material = primitives[p].material;
                if (material >= 0 && size_t(material) >= m_.materials.size())
                    fail(at("meshes", size_t(node.mesh)) + at("primitives", p),
                         "material " + std::to_string(material) + " does not exist");
                inst.material = material >= 0 ? uint32_t(material) : defaultMaterial();
                inst.worldFromModel = worldF;
                inst.node = uint32_t(index);
                const Geometry& bind = scene_.geometries[*g];
                if (rigged_ && ((node.skin >= 0 && !bind.joints.empty()) || !bind.targets.empty()))
                    deformed(inst, node, object);
                scene_.instances.push_back(inst);
            }
        } else if (node.mesh < -1) {
            fail(object, "mesh " + std::to_string(node.mesh) + " does not exist");
        }
        if (node.camera >= 0 || node.camera < -1) {
            if (node.camera < 0 || size_t(node.camera) >= m_.cameras.size())
                fail(object, "camera " + std::to_string(node.camera) + " does not exist");
            if (!scene_.camera && addCamera(size_t(node.camera), world)) scene_.rig.cameraNode = int32_t(index);
        }
        if (auto it = node.extensions.find("KHR_lights_punctual"); it != node.extensions.end()) {
            const tinygltf::Value* light = member(it->second, "light");
            if (!light || !light->IsInt()) fail(object, "extensions.KHR_lights_punctual.light is not an index");
            const int l = light->GetNumberAsInt();
            if (l < 0 || size_t(l) >= m_.lights.size())
                fail(object, "KHR_lights_punctual light " + std::to_string(l) + " does not exist");
            addLight(size_t(l), world, object, uint32_t(index));
        }
    }

    // False when the camera is skipped.
    bool addCamera(size_t index, const glm::dmat4& world) {
        const tinygltf::Camera& cam = m_.cameras[index];
        const std::string object = at("cameras", index);
        if (cam.type != "perspective") {
            warn(object, "camera type '" + clip(cam.type) + "' is not supported (only perspective); camera skipped");
            return false;
        }
        const auto& p = cam.perspective;
        if (!(p.yfov > 0) || !(p.yfov < std::numbers::pi) || !std::isfinite(p.yfov))
            fail(object, "perspective.yfov must be in (0, pi)");
        if (!(p.znear > 0) || !std::isfinite(p.znear)) fail(object, "perspective.znear must be > 0");
        if (!std::isfinite(p.zfar) || p.zfar < 0) fail(object, "perspective.zfar must be > znear");
        if (p.zfar > 0 && p.zfar <= p.znear) fail(object, "perspective.zfar must be > znear");
        for (int c = 0; c < 4; ++c)
            for (int r = 0; r < 4; ++r)
                if (!std::isfinite(world[c][r])) fail(object, "camera node world matrix is not finite");
        Camera c;
        c.worldFromView = world;
        c.yfov = p.yfov;
        c.znear = p.znear;
        c.zfar = p.zfar > 0 ? p.zfar : double(kInfinity);  // tinygltf: 0 = absent
        scene_.camera = c;
        return true;
    }

    void addLight(size_t index, const glm::dmat4& world, const std::string& node, uint32_t nodeIndex) {
        const tinygltf::Light& src = m_.lights[index];
        const std::string object = "/extensions/KHR_lights_punctual" + at("lights", index);
        Light light;
        if (src.type == "directional")
            light.type = LightType::Directional;
        else if (src.type == "point")
            light.type = LightType::Point;
        else if (src.type == "spot")
            light.type = LightType::Spot;
        else
            fail(object, "type '" + clip(src.type) + "' is not directional, point or spot");  // checkSchema's too
        if (scene_.lights.size() >= kMaxLights)
            fail(node, "the scene's nodes carry more than " + std::to_string(kMaxLights) + " lights");
        const glm::vec3 color = src.color.empty() ? glm::vec3(1.0f) : factor3(src.color, 3, object, "color");
        if (!std::isfinite(src.intensity)) fail(object, "intensity is not finite");
        const glm::vec3 radiance = color * toFloat(src.intensity);
        const tinygltf::Value* phong = phongOf(src.extras, object);
        light.ambient = readVec3(phong, "ambient", object).value_or(0.1f * radiance);
        light.diffuse = readVec3(phong, "diffuse", object).value_or(radiance);
        light.specular = readVec3(phong, "specular", object).value_or(radiance);
        if (const tinygltf::Value* shadows = phong ? member(*phong, "shadows") : nullptr) {
            if (!shadows->IsBool()) fail(object, "extras.phong.shadows is not a boolean");
            light.castsShadows = shadows->Get<bool>();
        }
        if (light.type == LightType::Directional) {
            light.constant = 1, light.linear = 0, light.quadratic = 0;  // ignored: att = 1
        } else {
            const glm::vec3 att = readVec3(phong, "attenuation", object).value_or(glm::vec3(1, 0, 1));
            light.constant = att[0], light.linear = att[1], light.quadratic = att[2];
        }
        if (!std::isfinite(src.range)) fail(object, "range is not finite");
        if (light.type != LightType::Directional && src.range > 0) light.range = toFloat(src.range);
        if (light.type == LightType::Spot) {
            const double inner = src.spot.innerConeAngle, outer = src.spot.outerConeAngle;
            if (!std::isfinite(inner) || !std::isfinite(outer)) fail(object, "spot cone angles are not finite");
            light.innerConeAngle = toFloat(inner);  // float(1e300) would be inf (found by fuzz/fuzz_render)
            light.outerConeAngle = toFloat(outer);
        }
        const pose::Placement placed = pose::placeLight(light, world);
        if (!placed.positionFinite) fail(node, "light position is not finite in float");
        if (placed.directionDegenerate && light.type != LightType::Point)
            warn(node, "light direction is degenerate (zero scale); using (0, 0, -1)");
        scene_.lights.push_back(light);
        if (rigged_) scene_.rig.lightNodes.push_back(nodeIndex);
    }
};

// `file`, if given, holds data: it is released once parsed (tinygltf keeps its own copy of the buffers).
Scene load(const std::string& name, const unsigned char* data, size_t size, const std::string& baseDir,
           const LoadLimits& limits, std::vector<unsigned char>* file = nullptr) {
    tinygltf::Model model;
    Scene scene;
    scene.name = name;
    parseDocument(name, data, size, baseDir, limits.documentBytes, file, model, scene.warnings);
    Loader(name, model, scene, limits).run();
    return scene;
}

}  // namespace

Scene loadGltf(const std::string& path, const LoadLimits& limits) {
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) fail(path, "", "file not found (or not a regular file)");
    std::ifstream in(path, std::ios::binary | std::ios::ate);
    if (!in) fail(path, "", "cannot open the file");
    const std::streamoff size = in.tellg();
    if (size < 0) fail(path, "", "cannot read the file");
    if (uint64_t(size) > std::numeric_limits<unsigned int>::max()) fail(path, "", "the file is larger than 4 GiB");
    std::vector<unsigned char> bytes(static_cast<size_t>(size));
    in.seekg(0);
    if (size > 0 && !in.read(reinterpret_cast<char*>(bytes.data()), size)) fail(path, "", "cannot read the file");
    fs::path dir = fs::path(path).parent_path();
    if (dir.empty()) dir = ".";
    return load(path, bytes.data(), bytes.size(), dir.string(), limits, &bytes);
}

Scene loadGltfFromMemory(const std::string& name, const unsigned char* data, size_t size, const std::string& baseDir,
                         const LoadLimits& limits) {
    return load(name, data, size, baseDir, limits);
}

}  // namespace tessera
