// The rules of the glTF 2.0 schema and of KHR_lights_punctual that the loader relies on, checked on the
// raw JSON before tinygltf reads it: JSON types, enums, index ranges, required members and minItems.
// tinygltf 2.7.0 checks few of them (it reads 0.5 as index 0, "1" as -1, and skips what it cannot read),
// so without this an invalid file would render as something it does not say. Every message names the
// JSON pointer (RFC 6901) of the offending value.
#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <numbers>
#include <string>

#include <nlohmann/json.hpp>

#include "io/gltf_internal.h"

namespace tessera::gltf {
namespace {

using Json = nlohmann::json;

std::string pointerKey(std::string_view key) {  // RFC 6901: '~' -> "~0", '/' -> "~1"
    std::string out;
    for (char c : key) {
        if (c == '~')
            out += "~0";
        else if (c == '/')
            out += "~1";
        else
            out += c;
    }
    return out;
}

std::string join(std::initializer_list<const char*> values) {
    std::string out;
    for (const char* v : values) out += (out.empty() ? "" : ", ") + std::string(v);
    return out;
}

// Integers as JSON writes them, without a fraction or exponent: tinygltf reads 2.0 as an absent member.
bool isInteger(const Json& v) { return v.is_number_integer(); }

double numberOf(const Json& v) { return v.get<double>(); }

class Schema {
public:
    Schema(const std::string& file, const Json& root) : file_(file), root_(root) {}

    void run() {
        checkAsset();
        for (const char* array : {"accessors", "animations", "buffers", "bufferViews", "cameras", "images",
                                  "materials", "meshes", "nodes", "samplers", "scenes", "skins", "textures"})
            eachObject(root_, "", array, 1, [&](const Json& o, const std::string& p) { checkElement(array, o, p); });
        index(root_, "", "scene", "scenes");
        checkExtensionLists();
        if (const Json* lights = lightsExtension()) {
            const std::string p = "/extensions/KHR_lights_punctual";
            if (!lights->is_object()) error(p, "is not an object");
            if (!lights->contains("lights")) error(p, "has no 'lights' array (KHR_lights_punctual requires it)");
            eachObject(*lights, p, "lights", 1, [&](const Json& o, const std::string& q) { checkLight(o, q); });
        }
    }

private:
    const std::string& file_;
    const Json& root_;

    [[noreturn]] void error(const std::string& pointer, const std::string& what) const {
        fail(file_, pointer.empty() ? "/" : pointer, what);
    }

    const Json* lightsExtension() const {
        const auto ext = root_.find("extensions");
        if (ext == root_.end() || !ext->is_object()) return nullptr;
        const auto it = ext->find("KHR_lights_punctual");
        return it == ext->end() ? nullptr : &*it;
    }

    size_t lightCount() const {
        const Json* ext = lightsExtension();
        if (!ext || !ext->is_object()) return 0;
        const auto it = ext->find("lights");
        return it != ext->end() && it->is_array() ? it->size() : 0;
    }

    size_t countOf(const char* array) const {
        const auto it = root_.find(array);
        return it != root_.end() && it->is_array() ? it->size() : 0;
    }

    // --- Members by kind; each returns null when the member is absent and not required ---

    const Json* member(const Json& o, const std::string& p, const char* key, bool required) const {
        const auto it = o.find(key);
        if (it != o.end()) return &*it;
        if (required) error(p, std::string("'") + key + "' is missing (glTF requires it)");
        return nullptr;
    }

    const Json* object(const Json& o, const std::string& p, const char* key, bool required = false) const {
        const Json* v = member(o, p, key, required);
        if (v && !v->is_object()) error(p + "/" + key, "is " + clip(v->dump(), 40) + ", not an object");
        return v;
    }

    void boolean(const Json& o, const std::string& p, const char* key) const {
        const Json* v = member(o, p, key, false);
        if (v && !v->is_boolean()) error(p + "/" + key, "is " + clip(v->dump(), 40) + ", not true or false");
    }

    const Json* string(const Json& o, const std::string& p, const char* key, bool required = false) const {
        const Json* v = member(o, p, key, required);
        if (v && !v->is_string()) error(p + "/" + key, "is " + clip(v->dump(), 40) + ", not a string");
        return v;
    }

    // An integer in [lo, hi].
    const Json* integer(const Json& o, const std::string& p, const char* key, double lo, double hi,
                        bool required = false) const {
        const Json* v = member(o, p, key, required);
        if (!v) return nullptr;
        if (!isInteger(*v)) error(p + "/" + key, "is " + clip(v->dump(), 40) + ", not an integer");
        const double d = numberOf(*v);
        if (d < lo || d > hi)
            error(p + "/" + key, clip(v->dump(), 40) + " is outside [" + amount(lo) + ", " + amount(hi) + "]");
        return v;
    }

    // An index into an array of `count` elements, named `target` in messages.
    void indexInto(const Json& v, const std::string& p, size_t count, const std::string& target) const {
        if (!isInteger(v)) error(p, "is " + clip(v.dump(), 40) + ", not an index (a non-negative integer)");
        const double d = numberOf(v);
        if (d < 0) error(p, clip(v.dump(), 40) + " is negative, not an index");
        if (d >= double(count))
            error(p, clip(v.dump(), 40) + " does not exist in " + target +
                         (count == 0 ? " (there are none)" : " (0 to " + std::to_string(count - 1) + ")"));
    }

    void index(const Json& o, const std::string& p, const char* key, const char* array, bool required = false) const {
        if (const Json* v = member(o, p, key, required)) indexInto(*v, p + "/" + key, countOf(array), std::string("/") + array);
    }

    // A number in [lo, hi], or in (lo, hi] when loExclusive.
    void number(const Json& o, const std::string& p, const char* key, double lo, double hi, bool loExclusive = false,
                bool required = false) const {
        const Json* v = member(o, p, key, required);
        if (v) numberValue(*v, p + "/" + key, lo, hi, loExclusive);
    }

    void numberValue(const Json& v, const std::string& p, double lo, double hi, bool loExclusive = false) const {
        if (!v.is_number()) error(p, "is " + clip(v.dump(), 40) + ", not a number");
        const double d = numberOf(v);
        if (!std::isfinite(d)) error(p, "is not finite");
        if (d < lo || (loExclusive && d == lo) || d > hi) {
            const std::string low = std::isinf(lo) ? "-inf" : clip(Json(lo).dump(), 24);
            const std::string high = std::isinf(hi) ? "inf" : clip(Json(hi).dump(), 24);
            error(p, clip(v.dump(), 40) + " is outside " + (loExclusive ? "(" : "[") + low + ", " + high + "]");
        }
    }

    // An array of exactly n numbers (n = 0: any number of them, at least one), each in [lo, hi].
    void numbers(const Json& o, const std::string& p, const char* key, size_t n, double lo = -INFINITY,
                 double hi = INFINITY) const {
        const Json* v = array(o, p, key, 1);
        if (!v) return;
        if (n && v->size() != n)
            error(p + "/" + key, "has " + std::to_string(v->size()) + " elements, not " + std::to_string(n));
        for (size_t i = 0; i < v->size(); ++i) numberValue((*v)[i], p + "/" + key + "/" + std::to_string(i), lo, hi);
    }

    void integerEnum(const Json& o, const std::string& p, const char* key, std::initializer_list<int> values,
                     const char* names, bool required = false) const {
        const Json* v = member(o, p, key, required);
        if (!v) return;
        if (isInteger(*v))
            for (int value : values)
                if (numberOf(*v) == value) return;
        error(p + "/" + key, clip(v->dump(), 40) + " is not one of " + names);
    }

    void stringEnum(const Json& o, const std::string& p, const char* key, std::initializer_list<const char*> values,
                    bool required = false) const {
        const Json* v = member(o, p, key, required);
        if (!v) return;
        if (v->is_string())
            for (const char* value : values)
                if (v->get_ref<const std::string&>() == value) return;
        error(p + "/" + key, clip(v->dump(), 40) + " is not one of " + join(values));
    }

    const Json* array(const Json& o, const std::string& p, const char* key, size_t minItems,
                      bool required = false) const {
        const Json* v = member(o, p, key, required);
        if (!v) return nullptr;
        if (!v->is_array()) error(p + "/" + key, "is " + clip(v->dump(), 40) + ", not an array");
        if (v->size() < minItems)
            error(p + "/" + key, (v->empty() ? std::string("empty array") : "too few elements") +
                                     " (glTF requires at least " + std::to_string(minItems) + ")");
        return v;
    }

    template <class F>
    void eachObject(const Json& o, const std::string& p, const char* key, size_t minItems, F&& check,
                    bool required = false) const {
        const Json* v = array(o, p, key, minItems, required);
        if (!v) return;
        for (size_t i = 0; i < v->size(); ++i) {
            const std::string q = p + "/" + key + "/" + std::to_string(i);
            if (!(*v)[i].is_object()) error(q, "is " + clip((*v)[i].dump(), 40) + ", not an object");
            check((*v)[i], q);
        }
    }

    // An array of unique indices into `target` (count elements).
    void indices(const Json& o, const std::string& p, const char* key, const char* target, bool required = false) const {
        const Json* v = array(o, p, key, 1, required);
        if (!v) return;
        std::vector<bool> seen(countOf(target));
        for (size_t i = 0; i < v->size(); ++i) {
            const std::string q = p + "/" + key + "/" + std::to_string(i);
            indexInto((*v)[i], q, seen.size(), std::string("/") + target);
            const size_t k = size_t(numberOf((*v)[i]));
            if (seen[k]) error(q, std::to_string(k) + " is listed twice");
            seen[k] = true;
        }
    }

    // --- The document ---

    void checkAsset() const {
        const Json* asset = object(root_, "", "asset", true);
        const Json* version = string(*asset, "/asset", "version", true);
        auto majorMinor = [&](const Json& v, const std::string& p) {
            const std::string& s = v.get_ref<const std::string&>();
            const size_t dot = s.find('.');
            auto digits = [](std::string_view t) {
                return !t.empty() && t.find_first_not_of("0123456789") == std::string_view::npos &&
                       (t.size() == 1 || t[0] != '0');
            };
            if (dot == std::string::npos || !digits(std::string_view(s).substr(0, dot)) ||
                !digits(std::string_view(s).substr(dot + 1)))
                error(p, "'" + clip(s, 40) + "' is not a version of the form major.minor");
            return std::pair(std::stoull(s.substr(0, std::min<size_t>(dot, 9))),
                             std::stoull(s.substr(dot + 1, 9)));
        };
        const auto [major, minor] = majorMinor(*version, "/asset/version");
        if (major != 2) error("/asset/version", "'" + clip(version->get<std::string>(), 40) + "' is not glTF 2.x");
        if (const Json* min = string(*asset, "/asset", "minVersion")) {
            const auto [minMajor, minMinor] = majorMinor(*min, "/asset/minVersion");
            if (minMajor != 2 || minMinor != 0)
                error("/asset/minVersion", "'" + clip(min->get<std::string>(), 40) +
                                               "' is newer than glTF 2.0, the version this loader reads");
            if (minMinor > minor) error("/asset/minVersion", "is newer than /asset/version");
        }
    }

    void checkExtensionLists() const {
        for (const char* key : {"extensionsUsed", "extensionsRequired"}) {
            const Json* list = array(root_, "", key, 1);
            if (!list) continue;
            for (size_t i = 0; i < list->size(); ++i) {
                const std::string q = std::string("/") + key + "/" + std::to_string(i);
                if (!(*list)[i].is_string()) error(q, "is " + clip((*list)[i].dump(), 40) + ", not a string");
                for (size_t j = 0; j < i; ++j)
                    if ((*list)[j] == (*list)[i]) error(q, clip((*list)[i].dump(), 40) + " is listed twice");
            }
        }
        const Json* required = array(root_, "", "extensionsRequired", 1);
        if (!required) return;
        const auto used = root_.find("extensionsUsed");
        for (size_t i = 0; i < required->size(); ++i) {
            const bool listed = used != root_.end() && std::find(used->begin(), used->end(), (*required)[i]) != used->end();
            if (!listed)
                error("/extensionsRequired/" + std::to_string(i),
                      clip((*required)[i].dump(), 60) + " is not in /extensionsUsed (glTF requires it there too)");
        }
    }

    void checkElement(const char* array, const Json& o, const std::string& p) const {
        const std::string_view a = array;
        if (a == "accessors") checkAccessor(o, p);
        else if (a == "animations") checkAnimation(o, p);
        else if (a == "buffers") integer(o, p, "byteLength", 1, 9007199254740991.0, true);
        else if (a == "bufferViews") checkBufferView(o, p);
        else if (a == "cameras") checkCamera(o, p);
        else if (a == "images") checkImage(o, p);
        else if (a == "materials") checkMaterial(o, p);
        else if (a == "meshes") checkMesh(o, p);
        else if (a == "nodes") checkNode(o, p);
        else if (a == "samplers") checkSampler(o, p);
        else if (a == "scenes") indices(o, p, "nodes", "nodes");
        else if (a == "skins") checkSkin(o, p);
        else if (a == "textures") checkTexture(o, p);
    }

    static constexpr std::initializer_list<int> kComponentTypes = {5120, 5121, 5122, 5123, 5125, 5126};

    void checkAccessor(const Json& o, const std::string& p) const {
        index(o, p, "bufferView", "bufferViews");
        integer(o, p, "byteOffset", 0, 9007199254740991.0);
        integerEnum(o, p, "componentType", kComponentTypes,
                    "5120 (BYTE), 5121 (UNSIGNED_BYTE), 5122 (SHORT), 5123 (UNSIGNED_SHORT), 5125 (UNSIGNED_INT), "
                    "5126 (FLOAT)",
                    true);
        boolean(o, p, "normalized");
        integer(o, p, "count", 1, 9007199254740991.0, true);
        stringEnum(o, p, "type", {"SCALAR", "VEC2", "VEC3", "VEC4", "MAT2", "MAT3", "MAT4"}, true);
        numbers(o, p, "max", 0);
        numbers(o, p, "min", 0);
        if (const Json* sparse = object(o, p, "sparse")) {
            const std::string q = p + "/sparse";
            integer(*sparse, q, "count", 1, 9007199254740991.0, true);
            const Json* idx = object(*sparse, q, "indices", true);
            index(*idx, q + "/indices", "bufferView", "bufferViews", true);
            integer(*idx, q + "/indices", "byteOffset", 0, 9007199254740991.0);
            integerEnum(*idx, q + "/indices", "componentType", {5121, 5123, 5125},
                        "5121 (UNSIGNED_BYTE), 5123 (UNSIGNED_SHORT), 5125 (UNSIGNED_INT)", true);
            const Json* values = object(*sparse, q, "values", true);
            index(*values, q + "/values", "bufferView", "bufferViews", true);
            integer(*values, q + "/values", "byteOffset", 0, 9007199254740991.0);
        }
    }

    void checkAnimation(const Json& o, const std::string& p) const {
        const Json* samplers = array(o, p, "samplers", 1, true);
        eachObject(o, p, "channels", 1, [&](const Json& c, const std::string& q) {
            if (const Json* s = member(c, q, "sampler", true))
                indexInto(*s, q + "/sampler", samplers->size(), p + "/samplers");
            const Json* target = object(c, q, "target", true);
            index(*target, q + "/target", "node", "nodes");
            stringEnum(*target, q + "/target", "path", {"translation", "rotation", "scale", "weights"}, true);
        }, true);
        eachObject(o, p, "samplers", 1, [&](const Json& s, const std::string& q) {
            index(s, q, "input", "accessors", true);
            index(s, q, "output", "accessors", true);
            stringEnum(s, q, "interpolation", {"LINEAR", "STEP", "CUBICSPLINE"});
        });
    }

    void checkBufferView(const Json& o, const std::string& p) const {
        index(o, p, "buffer", "buffers", true);
        integer(o, p, "byteOffset", 0, 9007199254740991.0);
        integer(o, p, "byteLength", 1, 9007199254740991.0, true);
        integerEnum(o, p, "target", {34962, 34963}, "34962 (ARRAY_BUFFER), 34963 (ELEMENT_ARRAY_BUFFER)");
    }

    void checkCamera(const Json& o, const std::string& p) const {
        stringEnum(o, p, "type", {"perspective", "orthographic"}, true);
        const bool perspective = o.at("type") == "perspective";
        if (const Json* c = object(o, p, "perspective", perspective)) {
            const std::string q = p + "/perspective";
            number(*c, q, "yfov", 0, INFINITY, true, true);
            number(*c, q, "znear", 0, INFINITY, true, true);
            number(*c, q, "zfar", 0, INFINITY, true);
            number(*c, q, "aspectRatio", 0, INFINITY, true);
        }
        if (const Json* c = object(o, p, "orthographic", !perspective)) {
            const std::string q = p + "/orthographic";
            number(*c, q, "xmag", -INFINITY, INFINITY, false, true);
            number(*c, q, "ymag", -INFINITY, INFINITY, false, true);
            number(*c, q, "zfar", 0, INFINITY, true, true);
            number(*c, q, "znear", 0, INFINITY, false, true);
        }
    }

    void checkImage(const Json& o, const std::string& p) const {
        string(o, p, "uri");
        index(o, p, "bufferView", "bufferViews");
        string(o, p, "mimeType");  // the schema allows any string beside image/jpeg and image/png
        if (o.contains("uri") == o.contains("bufferView"))
            error(p, "needs exactly one of 'uri' and 'bufferView'");
        if (o.contains("bufferView") && !o.contains("mimeType"))
            error(p, "'mimeType' is missing (glTF requires it with 'bufferView')");
    }

    void textureInfo(const Json& o, const std::string& p, const char* key) const {
        const Json* info = object(o, p, key);
        if (!info) return;
        const std::string q = p + "/" + key;
        index(*info, q, "index", "textures", true);
        integer(*info, q, "texCoord", 0, 9007199254740991.0);
        if (const Json* ext = object(*info, q, "extensions"))
            if (const Json* t = object(*ext, q + "/extensions", "KHR_texture_transform")) {
                const std::string r = q + "/extensions/KHR_texture_transform";
                numbers(*t, r, "offset", 2);
                number(*t, r, "rotation", -INFINITY, INFINITY);
                numbers(*t, r, "scale", 2);
                integer(*t, r, "texCoord", 0, 9007199254740991.0);
            }
    }

    void checkMaterial(const Json& o, const std::string& p) const {
        if (const Json* pbr = object(o, p, "pbrMetallicRoughness")) {
            const std::string q = p + "/pbrMetallicRoughness";
            numbers(*pbr, q, "baseColorFactor", 4, 0, 1);
            textureInfo(*pbr, q, "baseColorTexture");
            number(*pbr, q, "metallicFactor", 0, 1);
            number(*pbr, q, "roughnessFactor", 0, 1);
            textureInfo(*pbr, q, "metallicRoughnessTexture");
        }
        textureInfo(o, p, "normalTexture");
        if (const Json* n = object(o, p, "normalTexture")) number(*n, p + "/normalTexture", "scale", -INFINITY, INFINITY);
        textureInfo(o, p, "occlusionTexture");
        if (const Json* n = object(o, p, "occlusionTexture")) number(*n, p + "/occlusionTexture", "strength", 0, 1);
        textureInfo(o, p, "emissiveTexture");
        numbers(o, p, "emissiveFactor", 3, 0, 1);
        stringEnum(o, p, "alphaMode", {"OPAQUE", "MASK", "BLEND"});
        number(o, p, "alphaCutoff", 0, INFINITY);
        boolean(o, p, "doubleSided");
        const Json* ext = object(o, p, "extensions");
        if (!ext) return;
        const std::string q = p + "/extensions";
        if (const Json* e = object(*ext, q, "KHR_materials_emissive_strength"))
            number(*e, q + "/KHR_materials_emissive_strength", "emissiveStrength", 0, INFINITY);
        if (const Json* sg = object(*ext, q, "KHR_materials_pbrSpecularGlossiness")) {
            const std::string r = q + "/KHR_materials_pbrSpecularGlossiness";
            numbers(*sg, r, "diffuseFactor", 4, 0, 1);
            textureInfo(*sg, r, "diffuseTexture");
            numbers(*sg, r, "specularFactor", 3, 0, 1);
            number(*sg, r, "glossinessFactor", 0, 1);
            textureInfo(*sg, r, "specularGlossinessTexture");
        }
        object(*ext, q, "KHR_materials_unlit");
    }

    void checkMesh(const Json& o, const std::string& p) const {
        eachObject(o, p, "primitives", 1, [&](const Json& prim, const std::string& q) {
            const Json* attributes = object(prim, q, "attributes", true);
            if (attributes->empty()) error(q + "/attributes", "is empty (glTF requires at least one attribute)");
            for (const auto& [name, value] : attributes->items())
                indexInto(value, q + "/attributes/" + pointerKey(name), countOf("accessors"), "/accessors");
            index(prim, q, "indices", "accessors");
            index(prim, q, "material", "materials");
            integerEnum(prim, q, "mode", {0, 1, 2, 3, 4, 5, 6},
                        "0 (POINTS), 1 (LINES), 2 (LINE_LOOP), 3 (LINE_STRIP), 4 (TRIANGLES), 5 (TRIANGLE_STRIP), "
                        "6 (TRIANGLE_FAN)");
            eachObject(prim, q, "targets", 1, [&](const Json& target, const std::string& r) {
                for (const auto& [name, value] : target.items())
                    indexInto(value, r + "/" + pointerKey(name), countOf("accessors"), "/accessors");
            });
        }, true);
        numbers(o, p, "weights", 0);
    }

    void checkNode(const Json& o, const std::string& p) const {
        index(o, p, "camera", "cameras");
        indices(o, p, "children", "nodes");
        index(o, p, "skin", "skins");
        numbers(o, p, "matrix", 16);
        index(o, p, "mesh", "meshes");
        numbers(o, p, "rotation", 4, -1, 1);
        numbers(o, p, "scale", 3);
        numbers(o, p, "translation", 3);
        numbers(o, p, "weights", 0);
        const Json* ext = object(o, p, "extensions");
        if (!ext) return;
        if (const Json* light = object(*ext, p + "/extensions", "KHR_lights_punctual")) {
            const std::string q = p + "/extensions/KHR_lights_punctual";
            if (const Json* v = member(*light, q, "light", true))
                indexInto(*v, q + "/light", lightCount(), "/extensions/KHR_lights_punctual/lights");
        }
    }

    void checkSampler(const Json& o, const std::string& p) const {
        integerEnum(o, p, "magFilter", {9728, 9729}, "9728 (NEAREST), 9729 (LINEAR)");
        integerEnum(o, p, "minFilter", {9728, 9729, 9984, 9985, 9986, 9987},
                    "9728 (NEAREST), 9729 (LINEAR), 9984, 9985, 9986, 9987 (the MIPMAP filters)");
        for (const char* wrap : {"wrapS", "wrapT"})
            integerEnum(o, p, wrap, {33071, 33648, 10497},
                        "33071 (CLAMP_TO_EDGE), 33648 (MIRRORED_REPEAT), 10497 (REPEAT)");
    }

    void checkSkin(const Json& o, const std::string& p) const {
        index(o, p, "inverseBindMatrices", "accessors");
        index(o, p, "skeleton", "nodes");
        indices(o, p, "joints", "nodes", true);
    }

    void checkTexture(const Json& o, const std::string& p) const {
        index(o, p, "sampler", "samplers");
        index(o, p, "source", "images");
    }

    // KHR_lights_punctual's schema: what a light is and the ranges of its numbers.
    void checkLight(const Json& o, const std::string& p) const {
        stringEnum(o, p, "type", {"directional", "point", "spot"}, true);
        // Finite and >= 0 only: Tessera reads colours above 1 (see docs/scene-and-lighting.md).
        numbers(o, p, "color", 3, 0, INFINITY);
        number(o, p, "intensity", 0, INFINITY);
        number(o, p, "range", 0, INFINITY, true);
        const bool spot = o.at("type") == "spot";
        const Json* cone = object(o, p, "spot", spot);
        if (!cone) return;
        if (!spot) error(p + "/spot", "is given for a light of type " + clip(o.at("type").dump(), 40));
        const std::string q = p + "/spot";
        number(*cone, q, "innerConeAngle", 0, std::numbers::pi / 2);
        number(*cone, q, "outerConeAngle", 0, std::numbers::pi / 2, true);
        const double inner = cone->contains("innerConeAngle") ? numberOf(cone->at("innerConeAngle")) : 0.0;
        const double outer = cone->contains("outerConeAngle") ? numberOf(cone->at("outerConeAngle")) : std::numbers::pi / 4;
        if (!(inner < outer))
            error(q, "innerConeAngle " + clip(Json(inner).dump(), 24) + " is not less than outerConeAngle " +
                         clip(Json(outer).dump(), 24));
    }
};

}  // namespace

void checkSchema(const std::string& file, const Json& root) { Schema(file, root).run(); }

}  // namespace tessera::gltf
