// Internals of the glTF loader (gltf.cpp), one file per thing a file is checked for: the raw document
// before and during parsing (gltf_document.cpp), buffers and accessors (gltf_accessors.cpp), and
// images (texture_decode.cpp). Every failure throws SceneError naming the file, the object and the problem.
#pragma once
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json_fwd.hpp>
#include <tiny_gltf.h>

#include "tessera/scene.h"

namespace tessera::gltf {

inline constexpr uint64_t kMaxAccessorElements = uint64_t(1) << 26;  // 67M vertices/indices per accessor
inline constexpr uint64_t kMaxUnbackedElements = uint64_t(1) << 20;  // accessors without a bufferView (zeros)
inline constexpr size_t kMaxLights = 65536;  // in KHR_lights_punctual and as the nodes carry them
// How far from 1 a rotation quaternion's length may be (the Khronos validator's tolerance).
inline constexpr double kUnitQuaternionTolerance = 0.00769;

// --- Messages (gltf_document.cpp) ---
std::string clip(std::string_view s, size_t max = 120);  // at most max characters, control characters blanked
[[noreturn]] void fail(const std::string& file, const std::string& object, const std::string& what);
std::string at(const char* array, size_t index);  // "/array/index", a JSON pointer (RFC 6901) to a top-level element
std::string amount(double v);                     // a count summed in double, exact below 2^53
std::string sizeText(double bytes);               // "1.5 MiB"

// --- The document (gltf_document.cpp) ---
// Parses data (JSON or GLB) after the checks tinygltf lacks; external URIs resolve against baseDir and
// must stay inside it; a document that tinygltf would hold in more than documentBytes is refused first
// (LoadLimits::documentBytes). `file`, if given, holds data: it is released once parsed. tinygltf's warnings
// are appended to warnings.
void parseDocument(const std::string& name, const unsigned char* data, size_t size, const std::string& baseDir,
                   uint64_t documentBytes, std::vector<unsigned char>* file, tinygltf::Model& model,
                   std::vector<std::string>& warnings);

// --- The schema (gltf_schema.cpp) ---
// The glTF 2.0 and KHR_lights_punctual schema rules the loader relies on (types, enums, index ranges,
// required members, minItems, asset.version), on the raw JSON; errors name the JSON pointer.
void checkSchema(const std::string& file, const nlohmann::json& root);

// --- Buffers and accessors (gltf_accessors.cpp) ---
struct Document {
    const std::string& file;  // for messages
    const tinygltf::Model& model;
};

// The bytes of bufferViews[index], checked against its buffer; user names who asks, for messages.
std::pair<const unsigned char*, size_t> bufferViewBytes(const Document& doc, int index, const std::string& user);

template <class V>  // float for attributes, uint32_t for indices: what the geometry keeps, so no wider copy
struct AccessorData {
    std::vector<V> values;  // count * components
    size_t count = 0;
    int components = 0;
};

// Reads accessors[index], used by `user` as `role` (for messages), into V: uint32_t for indices
// (exact), else float. Range, stride, alignment, sparse and finiteness are checked.
template <class V>
AccessorData<V> readAccessor(const Document& doc, int index, int expectedType, const std::string& user,
                             const char* role);

// --- Images (texture_decode.cpp) ---
enum class ColorSpace : uint8_t {
    Srgb,    // colour images: rgb sRGB-decoded to linear, alpha linear
    Linear,  // data images (normal, occlusion): every channel as stored
};

// The decoded bytes a scene's textures may take, and what they take so far (16 B per texel, mips included).
struct TextureBudget {
    uint64_t limitBytes = 0;
    double usedBytes = 0;
};

// Decodes a PNG, JPEG or BMP image (object names it in messages) into a texture with its mip chain.
// Sizes are checked against the header before decoding and against budget before anything is allocated.
Texture decodeTexture(const std::string& file, const std::string& object, const unsigned char* bytes, size_t size,
                      ColorSpace space, TextureBudget& budget);

}  // namespace tessera::gltf
