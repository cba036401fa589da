// The rules of the glTF 2.0 schema and of KHR_lights_punctual that the loader relies on, checked on the
// raw JSON before tinygltf reads it: JSON types, enums, index ranges, required members and minItems.
// tinygltf 2.7.0 checks few of them (it reads 0.5 as index 0, "1" as -1, and skips what it cannot read),
// so without this an invalid file would render as something it does not say. Every message names the
// JSON pointer (RFC 6901) of the offending value.
#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <limits>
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

// An accessor's, sparse part's or bufferView's byteOffset (checked already), 0 when absent.
double byteOffsetOf(const Json& o) { return o.contains("byteOffset") ? numberOf(o.at("byteOffset")) : 0; }

class Schema {
public:
    Schema(const std::string& file, const Json& root) : file_(file), root_(root) {}

    void run() {
        checkAsset();
        // Buffers and views first: an accessor's layout is checked against them.
        for (const char* array : {"buffers", "bufferViews", "accessors", "animations", "cameras", "images",
                                  "materials", "meshes", "nodes", "samplers", "scenes", "skins", "textures"})
            eachObject(root_, "", array, 1, [&](const Json& o, const std::string& p) { checkElement(array, o, p); });
        index(root_, "", "scene", "scenes");
        checkExtensionLists();
        checkDeclared(root_, "");
        if (const Json* lights = lightsExtension()) {
            const std::string p = "/extensions/KHR_lights_punctual";
            if (!lights->is_object()) error(p, "is not an object");
            if (!lights->contains("lights")) error(p, "has no 'lights' array (KHR_lights_punctual requires it)");
            eachObject(*lights, p, "lights", 1, [&](const Json& o, const std::string& q) { checkLight(o, q); });
            if (lightCount() > kMaxLights)
                error(p + "/lights", std::to_string(lightCount()) + " lights, more than the limit of " +
                                         std::to_string(kMaxLights));
        }
        checkDeformation();
        checkBufferUse();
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
    static constexpr double kMaxSize = 9007199254740991.0;  // 2^53 - 1, what a double holds exactly
    static constexpr double kMaxInt = 2147483647.0;         // tinygltf keeps these in an int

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
        else if (a == "buffers") integer(o, p, "byteLength", 1, kMaxSize, true);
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
        integer(o, p, "byteOffset", 0, kMaxSize);
        integerEnum(o, p, "componentType", kComponentTypes,
                    "5120 (BYTE), 5121 (UNSIGNED_BYTE), 5122 (SHORT), 5123 (UNSIGNED_SHORT), 5125 (UNSIGNED_INT), "
                    "5126 (FLOAT)",
                    true);
        boolean(o, p, "normalized");
        integer(o, p, "count", 1, kMaxSize, true);
        stringEnum(o, p, "type", {"SCALAR", "VEC2", "VEC3", "VEC4", "MAT2", "MAT3", "MAT4"}, true);
        numbers(o, p, "max", 0);
        numbers(o, p, "min", 0);
        if (const Json* sparse = object(o, p, "sparse")) {
            const std::string q = p + "/sparse";
            const double count = numberOf(o.at("count"));
            if (const Json* n = integer(*sparse, q, "count", 1, kMaxSize, true); numberOf(*n) > count)
                error(q + "/count", clip(n->dump(), 40) + " is more than the accessor's count " + amount(count));
            const Json* idx = object(*sparse, q, "indices", true);
            index(*idx, q + "/indices", "bufferView", "bufferViews", true);
            integer(*idx, q + "/indices", "byteOffset", 0, kMaxInt);
            integerEnum(*idx, q + "/indices", "componentType", {5121, 5123, 5125},
                        "5121 (UNSIGNED_BYTE), 5123 (UNSIGNED_SHORT), 5125 (UNSIGNED_INT)", true);
            const Json* values = object(*sparse, q, "values", true);
            index(*values, q + "/values", "bufferView", "bufferViews", true);
            integer(*values, q + "/values", "byteOffset", 0, kMaxInt);
        }
        checkAccessorLayout(o, p);
    }

    static int componentSize(int componentType) {
        return componentType == 5120 || componentType == 5121 ? 1 : componentType == 5122 || componentType == 5123 ? 2 : 4;
    }
    static int componentCount(const std::string& type) {
        if (type == "SCALAR") return 1;
        if (type == "MAT2") return 4;
        if (type == "MAT3") return 9;  // MAT3 of 1- and 2-byte components has padded columns; see elementSize
        if (type == "MAT4") return 16;
        return type[3] - '0';  // VECn
    }
    // Bytes of one element, with the column padding glTF requires for MAT2 and MAT3 of small components.
    static double elementSize(int componentType, const std::string& type) {
        const int size = componentSize(componentType);
        if (type == "MAT2" && size == 1) return 8;
        if (type == "MAT3" && size < 4) return size == 1 ? 12 : 24;
        return double(size) * componentCount(type);
    }

    // Where an accessor's elements lie must fit its bufferView, aligned to the component size, and a
    // bufferView must fit its buffer: for every accessor, read or not (the validator's rule too).
    void checkAccessorLayout(const Json& o, const std::string& p) const {
        const int componentType = int(numberOf(o.at("componentType")));
        const std::string& type = o.at("type").get_ref<const std::string&>();
        const double size = componentSize(componentType), element = elementSize(componentType, type);
        const double count = numberOf(o.at("count"));
        const double offset = byteOffsetOf(o);
        // A span of bytes [start, start + length) in bufferViews[view], checked and aligned.
        auto fits = [&](const std::string& q, size_t viewIndex, double start, double length, const std::string& what) {
            const Json& view = root_.at("bufferViews").at(viewIndex);
            const double viewOffset = byteOffsetOf(view);
            if (std::fmod(start + viewOffset, size) != 0)
                error(q, "starts at byte " + amount(start + viewOffset) + " of its buffer, not a multiple of its " +
                             amount(size) + "-byte components");
            if (start + length > numberOf(view.at("byteLength")))
                error(q, what + " (bytes " + amount(start) + " to " + amount(start + length) + ") exceed " +
                             at("bufferViews", viewIndex) + "'s " + amount(numberOf(view.at("byteLength"))) + " bytes");
        };
        if (const auto v = o.find("bufferView"); v != o.end()) {
            const size_t viewIndex = size_t(numberOf(*v));
            const Json& view = root_.at("bufferViews").at(viewIndex);
            const double stride = view.contains("byteStride") ? numberOf(view.at("byteStride")) : element;
            if (stride < element)
                error(p, at("bufferViews", viewIndex) + "'s byteStride " + amount(stride) + " is less than its " +
                             amount(element) + "-byte elements");
            fits(p, viewIndex, offset, stride * (count - 1) + element, amount(count) + " elements");
        } else if (o.contains("byteOffset")) {
            error(p + "/byteOffset", "is given without a bufferView");
        }
        if (const auto sparse = o.find("sparse"); sparse != o.end()) {
            const double n = numberOf(sparse->at("count"));
            const Json& indices = sparse->at("indices");
            const Json& values = sparse->at("values");
            const double indexSize = componentSize(int(numberOf(indices.at("componentType"))));
            const Json& indexView = root_.at("bufferViews").at(size_t(numberOf(indices.at("bufferView"))));
            if (std::fmod(byteOffsetOf(indices) + byteOffsetOf(indexView), indexSize) != 0)
                error(p + "/sparse/indices", "is not aligned to its " + amount(indexSize) + "-byte components");
            if (byteOffsetOf(indices) + n * indexSize > numberOf(indexView.at("byteLength")))
                error(p + "/sparse/indices", amount(n) + " indices exceed their bufferView");
            fits(p + "/sparse/values", size_t(numberOf(values.at("bufferView"))), byteOffsetOf(values), n * element,
                 amount(n) + " values");
        }
    }

    // bufferViews lie in their buffers; each serves one use (image, vertex, index or other data, such
    // as a sparse accessor's), as its target says if it has one; views that two accessors of vertex
    // attributes share have a byteStride.
    void checkBufferUse() const {
        const auto views = root_.find("bufferViews");
        if (views == root_.end()) return;
        for (size_t i = 0; i < views->size(); ++i) {
            const Json& view = (*views)[i];
            const Json& buffer = root_.at("buffers").at(size_t(numberOf(view.at("buffer"))));
            const double offset = byteOffsetOf(view);
            if (offset + numberOf(view.at("byteLength")) > numberOf(buffer.at("byteLength")))
                error(at("bufferViews", i), "bytes " + amount(offset) + " to " + amount(offset + numberOf(view.at("byteLength"))) +
                                                " exceed " + at("buffers", size_t(numberOf(view.at("buffer")))) +
                                                "'s byteLength " + amount(numberOf(buffer.at("byteLength"))));
        }
        enum Use { None, Image, Vertex, Index, Other };
        static constexpr const char* kUseNames[] = {"", "image", "vertex", "index", "other (sparse, animation or skin)"};
        std::vector<Use> useOf(views->size(), None);
        std::vector<std::string> firstUser(views->size());
        std::vector<int> accessorsOf(views->size(), 0);
        auto use = [&](const Json& viewIndex, Use u, const std::string& user) {
            const size_t view = size_t(numberOf(viewIndex));
            if (useOf[view] == None) {
                if (const auto t = (*views)[view].find("target"); t != (*views)[view].end()) {
                    const Use targetUse = numberOf(*t) == 34962 ? Vertex : Index;
                    if (u != targetUse)
                        error(user, "reads " + at("bufferViews", view) + " as " + kUseNames[u] + " data, but its target says " +
                                        kUseNames[targetUse] + " data");
                }
                useOf[view] = u, firstUser[view] = user;
            } else if (useOf[view] != u) {
                error(user, "reads " + at("bufferViews", view) + " as " + kUseNames[u] + " data, which " + firstUser[view] +
                                " reads as " + kUseNames[useOf[view]] + " data");
            }
        };
        if (const auto images = root_.find("images"); images != root_.end())
            for (size_t i = 0; i < images->size(); ++i)
                if (const auto v = (*images)[i].find("bufferView"); v != (*images)[i].end())
                    use(*v, Image, at("images", i) + "/bufferView");
        const auto accessors = root_.find("accessors");
        if (accessors == root_.end()) return;
        for (size_t i = 0; i < accessors->size(); ++i) {
            const Json& a = (*accessors)[i];
            if (const auto v = a.find("bufferView"); v != a.end()) ++accessorsOf[size_t(numberOf(*v))];
            if (const auto sparse = a.find("sparse"); sparse != a.end())
                for (const char* part : {"indices", "values"})
                    use(sparse->at(part).at("bufferView"), Other, at("accessors", i) + "/sparse/" + part);
        }
        const auto other = [&](const Json& accessor, const std::string& user) {
            if (const auto v = (*accessors)[size_t(numberOf(accessor))].find("bufferView"); v != (*accessors)[size_t(numberOf(accessor))].end())
                use(*v, Other, user);
        };
        eachElement("animations", [&](const Json& a, const std::string& p) {
            for (size_t k = 0; k < a.at("samplers").size(); ++k)
                for (const char* part : {"input", "output"})
                    other(a.at("samplers")[k].at(part), p + "/samplers/" + std::to_string(k) + "/" + part);
        });
        eachElement("skins", [&](const Json& skin, const std::string& p) {
            if (const auto ibm = skin.find("inverseBindMatrices"); ibm != skin.end()) other(*ibm, p + "/inverseBindMatrices");
        });
        const auto meshes = root_.find("meshes");
        if (meshes == root_.end()) return;
        for (size_t m = 0; m < meshes->size(); ++m) {
            const Json& primitives = (*meshes)[m].at("primitives");
            for (size_t k = 0; k < primitives.size(); ++k) {
                const std::string q = at("meshes", m) + at("primitives", k);
                auto check = [&](const Json& index, const std::string& r, Use u) {
                    const Json& accessor = (*accessors)[size_t(numberOf(index))];
                    const auto v = accessor.find("bufferView");
                    if (v == accessor.end()) return;
                    use(*v, u, r);
                    const size_t view = size_t(numberOf(*v));
                    if (u == Vertex && accessorsOf[view] > 1 && !(*views)[view].contains("byteStride"))
                        error(r, at("bufferViews", view) + " is shared by " + std::to_string(accessorsOf[view]) +
                                     " accessors, so glTF requires it to have a byteStride");
                };
                for (const auto& [name, value] : primitives[k].at("attributes").items())
                    check(value, q + "/attributes/" + pointerKey(name), Vertex);
                if (const auto i = primitives[k].find("indices"); i != primitives[k].end()) check(*i, q + "/indices", Index);
            }
        }
    }

    // Every extension object outside extras is named in extensionsUsed.
    void checkDeclared(const Json& v, const std::string& p) const {
        if (v.is_array()) {
            for (size_t i = 0; i < v.size(); ++i) checkDeclared(v[i], p + "/" + std::to_string(i));
            return;
        }
        if (!v.is_object()) return;
        for (const auto& [key, value] : v.items()) {
            if (key == "extras") continue;  // free-form
            const std::string q = p + "/" + pointerKey(key);
            if (key == "extensions" && value.is_object()) {
                const auto used = root_.find("extensionsUsed");
                for (const auto& [name, extension] : value.items()) {
                    if (used == root_.end() || std::find(used->begin(), used->end(), name) == used->end())
                        error(q + "/" + pointerKey(name), "is not declared in /extensionsUsed");
                    checkDeclared(extension, q + "/" + pointerKey(name));
                }
                continue;
            }
            checkDeclared(value, q);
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

    // f(element, pointer) for each element of the top-level array (checked already).
    template <class F>
    void eachElement(const char* array, F&& f) const {
        const auto it = root_.find(array);
        if (it == root_.end()) return;
        for (size_t i = 0; i < it->size(); ++i) f((*it)[i], at(array, i));
    }

    const Json& accessorAt(const Json& index) const { return root_.at("accessors").at(size_t(numberOf(index))); }
    double countOfAccessor(const Json& index) const { return numberOf(accessorAt(index).at("count")); }

    struct Format {
        const char* type;
        int componentType;
        bool normalized = false;
    };
    // The accessor at `index` (referred to at p) has one of the formats, which `what` names for the message.
    void accessorFormat(const Json& index, const std::string& p, std::initializer_list<Format> formats,
                        const char* what) const {
        const Json& a = accessorAt(index);
        const std::string& type = a.at("type").get_ref<const std::string&>();
        const int componentType = int(numberOf(a.at("componentType")));
        const bool normalized = a.value("normalized", false);
        for (const Format& f : formats)
            if (type == f.type && componentType == f.componentType && normalized == f.normalized) return;
        error(p, at("accessors", size_t(numberOf(index))) + " is " + type + " of componentType " +
                     std::to_string(componentType) + (normalized ? " (normalized)" : "") + ", not " + what);
    }

    // Animation and inverse bind matrix data is tightly packed: its bufferView has no byteStride.
    void unstrided(const Json& index, const std::string& p) const {
        const Json& a = accessorAt(index);
        const auto v = a.find("bufferView");
        if (v != a.end() && root_.at("bufferViews").at(size_t(numberOf(*v))).contains("byteStride"))
            error(p, "reads " + at("bufferViews", size_t(numberOf(*v))) +
                         ", which has a byteStride (glTF forbids one for animation and inverse bind matrix data)");
    }

    size_t morphTargetsOf(const Json& node) const {
        const auto mesh = node.find("mesh");
        if (mesh == node.end()) return 0;
        const Json& primitive = root_.at("meshes").at(size_t(numberOf(*mesh))).at("primitives").at(0);
        const auto targets = primitive.find("targets");
        return targets == primitive.end() ? 0 : targets->size();
    }

    static constexpr int kUByte = 5121, kUShort = 5123, kFloatType = 5126, kByte = 5120, kShort = 5122;

    // What animations, skins and morph targets refer to, once every element has been checked on its own.
    void checkDeformation() const {
        eachElement("meshes", [&](const Json& mesh, const std::string& p) { checkMorphTargets(mesh, p); });
        eachElement("nodes", [&](const Json& node, const std::string& p) {
            const bool hasMesh = node.contains("mesh");
            for (const char* key : {"skin", "weights"})
                if (node.contains(key) && !hasMesh) error(p + "/" + key, "is given for a node without a mesh");
            if (const auto w = node.find("weights"); w != node.end() && w->size() != morphTargetsOf(node))
                error(p + "/weights", "has " + std::to_string(w->size()) + " weights for " +
                                          std::to_string(morphTargetsOf(node)) + " morph targets");
            if (!node.contains("skin")) return;
            const Json& primitives = root_.at("meshes").at(size_t(numberOf(node.at("mesh")))).at("primitives");
            if (std::none_of(primitives.begin(), primitives.end(),
                             [](const Json& prim) { return prim.at("attributes").contains("JOINTS_0"); }))
                error(p + "/skin", "is given, but " + at("meshes", size_t(numberOf(node.at("mesh")))) +
                                       " has no JOINTS_0 (no primitive is skinned)");
        });
        eachElement("skins", [&](const Json& skin, const std::string& p) {
            const auto ibm = skin.find("inverseBindMatrices");
            if (ibm == skin.end()) return;
            const std::string q = p + "/inverseBindMatrices";
            accessorFormat(*ibm, q, {{"MAT4", kFloatType}}, "MAT4 of floats");
            unstrided(*ibm, q);
            if (countOfAccessor(*ibm) < double(skin.at("joints").size()))
                error(q, at("accessors", size_t(numberOf(*ibm))) + " has " + amount(countOfAccessor(*ibm)) +
                             " matrices for " + std::to_string(skin.at("joints").size()) + " joints");
        });
        eachElement("animations", [&](const Json& a, const std::string& p) { checkAnimationData(a, p); });
    }

    void checkMorphTargets(const Json& mesh, const std::string& p) const {
        const Json& primitives = mesh.at("primitives");
        const auto targetsOf = [](const Json& prim) {
            const auto t = prim.find("targets");
            return t == prim.end() ? size_t(0) : t->size();
        };
        const size_t targets = targetsOf(primitives[0]);
        if (const auto w = mesh.find("weights"); w != mesh.end() && w->size() != targets)
            error(p + "/weights", "has " + std::to_string(w->size()) + " weights for " + std::to_string(targets) +
                                      " morph targets");
        for (size_t k = 0; k < primitives.size(); ++k) {
            const Json& prim = primitives[k];
            const std::string q = p + at("primitives", k);
            if (targetsOf(prim) != targets)
                error(q, "has " + std::to_string(targetsOf(prim)) + " morph targets, " + p + at("primitives", 0) +
                             " has " + std::to_string(targets) + " (glTF requires the same number)");
            const Json& attributes = prim.at("attributes");
            for (const auto& [name, index] : attributes.items()) {
                const std::string r = q + "/attributes/" + pointerKey(name);
                const std::string_view n = name;
                if (n.substr(0, 7) == "JOINTS_") {
                    accessorFormat(index, r, {{"VEC4", kUByte}, {"VEC4", kUShort}}, "VEC4 of unsigned bytes or shorts");
                    if (!attributes.contains("WEIGHTS_" + name.substr(7))) error(r, "has no WEIGHTS_" + name.substr(7) + " beside it");
                } else if (n.substr(0, 8) == "WEIGHTS_") {
                    accessorFormat(index, r, {{"VEC4", kFloatType}, {"VEC4", kUByte, true}, {"VEC4", kUShort, true}},
                                   "VEC4 of floats or of normalized unsigned bytes or shorts");
                    if (!attributes.contains("JOINTS_" + name.substr(8))) error(r, "has no JOINTS_" + name.substr(8) + " beside it");
                }
            }
            for (size_t t = 0; t < targetsOf(prim); ++t)
                for (const auto& [name, index] : prim.at("targets")[t].items()) {
                    const std::string r = q + "/targets/" + std::to_string(t) + "/" + pointerKey(name);
                    if (!attributes.contains(name)) error(r, "is a morph target of " + name + ", which the primitive does not have");
                    if (countOfAccessor(index) != countOfAccessor(attributes.at(name)))
                        error(r, at("accessors", size_t(numberOf(index))) + " has " + amount(countOfAccessor(index)) +
                                     " elements, the primitive's " + name + " has " + amount(countOfAccessor(attributes.at(name))));
                }
        }
    }

    void checkAnimationData(const Json& a, const std::string& p) const {
        const Json& samplers = a.at("samplers");
        for (size_t k = 0; k < samplers.size(); ++k) {
            const Json& s = samplers[k];
            const std::string q = p + "/samplers/" + std::to_string(k);
            accessorFormat(s.at("input"), q + "/input", {{"SCALAR", kFloatType}}, "SCALAR of floats (times)");
            unstrided(s.at("input"), q + "/input");
            unstrided(s.at("output"), q + "/output");
            if (s.value("interpolation", "LINEAR") == "CUBICSPLINE" && countOfAccessor(s.at("input")) < 2)
                error(q + "/input", "has 1 key; CUBICSPLINE needs at least 2");
        }
        const Json& channels = a.at("channels");
        for (size_t c = 0; c < channels.size(); ++c) {
            const Json& target = channels[c].at("target");
            const std::string q = p + "/channels/" + std::to_string(c);
            if (!target.contains("node")) continue;  // glTF: such a channel is ignored
            const Json& node = root_.at("nodes").at(size_t(numberOf(target.at("node"))));
            const std::string& path = target.at("path").get_ref<const std::string&>();
            for (size_t d = 0; d < c; ++d)
                if (channels[d].at("target").value("node", -1.0) == numberOf(target.at("node")) &&
                    channels[d].at("target").at("path") == path)
                    error(q + "/target", "has the same node and path as " + p + "/channels/" + std::to_string(d));
            const Json& sampler = samplers.at(size_t(numberOf(channels[c].at("sampler"))));
            const std::string r = p + "/samplers/" + std::to_string(size_t(numberOf(channels[c].at("sampler")))) + "/output";
            double width = 1;
            if (path == "weights") {
                width = double(morphTargetsOf(node));
                if (width == 0) error(q + "/target", "animates the weights of a node whose mesh has no morph targets");
                accessorFormat(sampler.at("output"), r,
                               {{"SCALAR", kFloatType}, {"SCALAR", kByte, true}, {"SCALAR", kUByte, true},
                                {"SCALAR", kShort, true}, {"SCALAR", kUShort, true}},
                               "SCALAR of floats or of normalized integers (weights)");
            } else {
                if (node.contains("matrix"))
                    error(q + "/target", "animates the " + path + " of a node that has a matrix (glTF forbids it)");
                if (path == "rotation")
                    accessorFormat(sampler.at("output"), r,
                                   {{"VEC4", kFloatType}, {"VEC4", kByte, true}, {"VEC4", kUByte, true},
                                    {"VEC4", kShort, true}, {"VEC4", kUShort, true}},
                                   "VEC4 of floats or of normalized integers (rotations)");
                else
                    accessorFormat(sampler.at("output"), r, {{"VEC3", kFloatType}}, "VEC3 of floats");
            }
            const double keys = countOfAccessor(sampler.at("input"));
            const double expected = keys * width * (sampler.value("interpolation", "LINEAR") == "CUBICSPLINE" ? 3 : 1);
            if (countOfAccessor(sampler.at("output")) != expected)
                error(r, at("accessors", size_t(numberOf(sampler.at("output")))) + " has " +
                             amount(countOfAccessor(sampler.at("output"))) + " elements, not " + amount(expected) +
                             " for " + amount(keys) + " keys of " + path);
        }
    }

    void checkBufferView(const Json& o, const std::string& p) const {
        index(o, p, "buffer", "buffers", true);
        integer(o, p, "byteOffset", 0, kMaxSize);
        integer(o, p, "byteLength", 1, kMaxSize, true);
        if (const Json* stride = integer(o, p, "byteStride", 4, 252); stride && numberOf(*stride) / 4 != std::floor(numberOf(*stride) / 4))
            error(p + "/byteStride", clip(stride->dump(), 40) + " is not a multiple of 4");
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
        stringEnum(o, p, "mimeType", {"image/jpeg", "image/png", "image/bmp"});  // BMP: docs/scene-and-lighting.md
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
        integer(*info, q, "texCoord", 0, kMaxInt);
        if (const Json* ext = object(*info, q, "extensions"))
            if (const Json* t = object(*ext, q + "/extensions", "KHR_texture_transform")) {
                const std::string r = q + "/extensions/KHR_texture_transform";
                numbers(*t, r, "offset", 2);
                number(*t, r, "rotation", -INFINITY, INFINITY);
                numbers(*t, r, "scale", 2);
                integer(*t, r, "texCoord", 0, kMaxInt);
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

    static bool isAttributeName(std::string_view name) {
        if (name == "POSITION" || name == "NORMAL" || name == "TANGENT" || (!name.empty() && name[0] == '_')) return true;
        for (std::string_view prefix : {"TEXCOORD_", "COLOR_", "JOINTS_", "WEIGHTS_"}) {
            if (name.substr(0, prefix.size()) != prefix) continue;
            const std::string_view n = name.substr(prefix.size());
            return !n.empty() && n.find_first_not_of("0123456789") == std::string_view::npos && (n.size() == 1 || n[0] != '0');
        }
        return false;
    }

    void checkMesh(const Json& o, const std::string& p) const {
        eachObject(o, p, "primitives", 1, [&](const Json& prim, const std::string& q) {
            const Json* attributes = object(prim, q, "attributes", true);
            if (attributes->empty()) error(q + "/attributes", "is empty (glTF requires at least one attribute)");
            for (const auto& [name, value] : attributes->items()) {
                if (!isAttributeName(name))
                    error(q + "/attributes/" + pointerKey(name),
                          "is not a glTF attribute name (POSITION, NORMAL, TANGENT, TEXCOORD_n, COLOR_n, JOINTS_n, "
                          "WEIGHTS_n, or _application_specific)");
                indexInto(value, q + "/attributes/" + pointerKey(name), countOf("accessors"), "/accessors");
            }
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
        if (o.contains("matrix")) {
            for (const char* trs : {"translation", "rotation", "scale"})
                if (o.contains(trs)) error(p, std::string("has both a matrix and a ") + trs);
            checkDecomposable(o.at("matrix"), p + "/matrix");
        }
        if (const auto r = o.find("rotation"); r != o.end()) {
            double norm = 0;
            for (const Json& c : *r) norm += numberOf(c) * numberOf(c);
            // The validator's tolerance on the length (not its square), so that the two agree.
            if (std::fabs(std::sqrt(norm) - 1) > kUnitQuaternionTolerance)
                error(p + "/rotation", "is not a unit quaternion (length " + clip(Json(std::sqrt(norm)).dump(), 24) + ")");
        }
        const Json* ext = object(o, p, "extensions");
        if (!ext) return;
        if (const Json* light = object(*ext, p + "/extensions", "KHR_lights_punctual")) {
            const std::string q = p + "/extensions/KHR_lights_punctual";
            if (const Json* v = member(*light, q, "light", true))
                indexInto(*v, q + "/light", lightCount(), "/extensions/KHR_lights_punctual/lights");
        }
    }

    // glTF requires a node matrix to be a translation, a rotation and a scale: an affine last row and
    // three mutually orthogonal columns, none of them zero.
    void checkDecomposable(const Json& matrix, const std::string& p) const {
        double m[16];
        for (int i = 0; i < 16; ++i) m[i] = numberOf(matrix[size_t(i)]);
        for (int i = 0; i < 16; ++i)  // Tessera draws in float, as the validator decomposes
            if (std::fabs(m[i]) > double(std::numeric_limits<float>::max()))
                error(p + "/" + std::to_string(i), "is beyond float range");
        if (m[3] != 0 || m[7] != 0 || m[11] != 0 || m[15] != 1)
            error(p, "is not a translation, rotation and scale: its last row is not (0, 0, 0, 1)");
        for (int a = 0; a < 3; ++a)  // as the validator decomposes it: a zero scale leaves no rotation to find
            if (m[4 * a] == 0 && m[4 * a + 1] == 0 && m[4 * a + 2] == 0)
                error(p, "is not a translation, rotation and scale: column " + std::to_string(a) +
                             " is zero (a zero scale belongs in 'scale', with 'rotation' beside it)");
        for (int a = 0; a < 3; ++a)
            for (int b = a + 1; b < 3; ++b) {
                const double* u = m + 4 * a;
                const double* v = m + 4 * b;
                const double dot = u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
                const double lengths = std::sqrt((u[0] * u[0] + u[1] * u[1] + u[2] * u[2]) * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]));
                if (!(std::fabs(dot) <= 1e-4 * lengths))
                    error(p, "is not a translation, rotation and scale: columns " + std::to_string(a) + " and " +
                                 std::to_string(b) + " are not orthogonal (it shears)");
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
