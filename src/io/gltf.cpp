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
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <sstream>
#include <type_traits>
#include <unordered_set>

#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

namespace tessera {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

constexpr int kMaxJsonDepth = 64;                             // glTF itself needs ~6; extras get the rest
constexpr uint64_t kMaxAccessorElements = uint64_t(1) << 26;  // 67M vertices/indices per accessor
constexpr uint64_t kMaxUnbackedElements = uint64_t(1) << 20;  // accessors without a bufferView (zeros)
constexpr uint64_t kMaxTextureTexels = uint64_t(1) << 26;     // 8192 x 8192
constexpr int kMaxTextureSide = 1 << 15;
constexpr uint64_t kMaxExternalFileBytes = uint64_t(1) << 32;

// ---------------------------------------------------------------------------------------------
// Messages

std::string clip(std::string_view s, size_t max = 120) {
    std::string out(s.substr(0, max));
    if (s.size() > max) out += "...";
    for (char& c : out)
        if (static_cast<unsigned char>(c) < 0x20) c = ' ';
    return out;
}

[[noreturn]] void fail(const std::string& file, const std::string& object, const std::string& what) {
    throw SceneError(file + ": " + (object.empty() ? "" : object + ": ") + what);
}

std::string at(const char* array, size_t index) { return std::string(array) + "[" + std::to_string(index) + "]"; }

// A total for messages: exact below 2^53 (totals are summed in double so that they cannot wrap).
std::string amount(double v) {
    if (v < 9007199254740992.0) return std::to_string(uint64_t(v));
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", v);
    return buf;
}

std::string sizeText(double bytes) {
    char buf[48];
    if (bytes >= double(1 << 30))
        std::snprintf(buf, sizeof buf, "%.2f GiB", bytes / double(1 << 30));
    else if (bytes >= double(1 << 20))
        std::snprintf(buf, sizeof buf, "%.1f MiB", bytes / double(1 << 20));
    else
        std::snprintf(buf, sizeof buf, "%.0f bytes", bytes);
    return buf;
}

// ---------------------------------------------------------------------------------------------
// Pre-parse checks on the raw document

// The JSON text of a GLB container (header and chunk layout checked), or the whole input.
std::string_view jsonText(const std::string& file, const unsigned char* data, size_t size, bool& binary) {
    binary = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
    if (!binary) return {reinterpret_cast<const char*>(data), size};
    auto u32 = [&](size_t offset) {
        return uint32_t(data[offset]) | uint32_t(data[offset + 1]) << 8 | uint32_t(data[offset + 2]) << 16 |
               uint32_t(data[offset + 3]) << 24;
    };
    if (size < 20) fail(file, "GLB header", "the file is too short (" + std::to_string(size) + " bytes)");
    if (u32(4) != 2) fail(file, "GLB header", "version " + std::to_string(u32(4)) + " is not 2");
    const uint64_t length = u32(8);
    if (length > size) fail(file, "GLB header", "length " + std::to_string(length) + " exceeds the file size");
    const uint64_t jsonLength = u32(12);
    if (u32(16) != 0x4E4F534Au) fail(file, "GLB chunk 0", "the first chunk is not JSON");
    if (jsonLength == 0 || 20 + jsonLength > length) fail(file, "GLB chunk 0", "length exceeds the file");
    if (jsonLength % 4 != 0) fail(file, "GLB chunk 0", "length is not a multiple of 4");
    const uint64_t binStart = 20 + jsonLength;
    if (binStart < length) {
        if (binStart + 8 > length) fail(file, "GLB chunk 1", "truncated chunk header");
        const uint64_t binLength = u32(size_t(binStart));
        if (u32(size_t(binStart) + 4) != 0x004E4942u) fail(file, "GLB chunk 1", "the second chunk is not BIN");
        if (binStart + 8 + binLength > length) fail(file, "GLB chunk 1", "length exceeds the file");
        if (binLength % 4 != 0) fail(file, "GLB chunk 1", "length is not a multiple of 4");
    }
    std::string_view text(reinterpret_cast<const char*>(data) + 20, size_t(jsonLength));
    while (!text.empty() && text.back() == '\0') text.remove_suffix(1);  // padded with NULs instead of spaces
    return text;
}

// Caps nesting depth before any recursive parser (tinygltf's extras reader is one) sees the text.
void checkJsonDepth(const std::string& file, std::string_view text) {
    int depth = 0;
    bool inString = false;
    for (size_t i = 0; i < text.size(); ++i) {
        const char c = text[i];
        if (inString) {
            if (c == '\\')
                ++i;
            else if (c == '"')
                inString = false;
        } else if (c == '"') {
            inString = true;
        } else if (c == '{' || c == '[') {
            if (++depth > kMaxJsonDepth)
                fail(file, "",
                     "JSON nesting deeper than " + std::to_string(kMaxJsonDepth) + " levels (at byte " +
                         std::to_string(i) + ")");
        } else if (c == '}' || c == ']') {
            --depth;
        }
    }
}

std::string percentDecode(const std::string& s) {
    auto hex = [](char c) -> int {
        if (c >= '0' && c <= '9') return c - '0';
        if (c >= 'a' && c <= 'f') return c - 'a' + 10;
        if (c >= 'A' && c <= 'F') return c - 'A' + 10;
        return -1;
    };
    std::string out;
    for (size_t i = 0; i < s.size(); ++i) {
        if (s[i] == '%' && i + 2 < s.size() && hex(s[i + 1]) >= 0 && hex(s[i + 2]) >= 0) {
            out += char(hex(s[i + 1]) * 16 + hex(s[i + 2]));
            i += 2;
        } else if (s[i] == '+') {
            out += ' ';  // as tinygltf's decoder does
        } else {
            out += s[i];
        }
    }
    return out;
}

// Checks buffers[].uri and images[].uri (data URIs are sized, file URIs must stay in the folder) and
// bufferViews[].byteStride, on the raw JSON, so that the messages can name the object.
void checkDocument(const std::string& file, const Json& root, const std::string& baseDir) {
    auto check = [&](const char* array, bool isBuffer) {
        const auto it = root.find(array);
        if (it == root.end() || !it->is_array()) return;
        for (size_t i = 0; i < it->size(); ++i) {
            const Json& object = (*it)[i];
            if (!object.is_object()) continue;  // tinygltf reports it
            if (const auto lengthIt = object.find("byteLength");
                isBuffer && lengthIt != object.end() && lengthIt->is_number() && !(lengthIt->get<double>() >= 1))
                fail(file, at(array, i), "byteLength " + clip(lengthIt->dump()) + " is not at least 1");
            const auto uriIt = object.find("uri");
            if (uriIt == object.end()) continue;
            const std::string name = at(array, i);
            if (!uriIt->is_string()) fail(file, name, "uri is not a string");
            const std::string& uri = uriIt->get_ref<const std::string&>();
            if (uri.rfind("data:", 0) == 0) {
                const size_t comma = uri.find(',');
                if (comma == std::string::npos || comma < 12 || uri.compare(comma - 7, 7, ";base64") != 0)
                    fail(file, name, "data URI is not base64");
                if (isBuffer) {
                    const auto lengthIt = object.find("byteLength");
                    if (lengthIt != object.end() && lengthIt->is_number_unsigned()) {
                        const uint64_t payload = (uint64_t(uri.size() - comma - 1) * 3 + 3) / 4;  // upper bound
                        const uint64_t byteLength = lengthIt->get<uint64_t>();
                        if (byteLength > payload)
                            fail(file, name,
                                 "byteLength " + std::to_string(byteLength) + " exceeds the data URI's payload");
                    }
                }
                continue;
            }
            const std::string decoded = percentDecode(uri);
            if (decoded.empty()) fail(file, name, "uri is empty");
            const size_t colon = decoded.find(':'), slash = decoded.find_first_of("/\\");
            if (colon != std::string::npos && (slash == std::string::npos || colon < slash))
                fail(file, name, "uri '" + clip(uri) + "' has a scheme; only relative paths and data: URIs are read");
            if (decoded[0] == '/' || decoded[0] == '\\' || decoded.find('\0') != std::string::npos)
                fail(file, name,
                     "uri '" + clip(uri) + "' is an absolute path; only files in the scene's folder are read");
            size_t start = 0;
            while (start <= decoded.size()) {
                size_t end = decoded.find_first_of("/\\", start);
                if (end == std::string::npos) end = decoded.size();
                if (decoded.compare(start, end - start, "..") == 0)
                    fail(file, name, "uri '" + clip(uri) + "' leaves the scene's folder ('..')");
                start = end + 1;
            }
            if (baseDir.empty())
                fail(file, name,
                     "uri '" + clip(uri) + "' names an external file, but no folder was given to read it from");
            std::error_code ec;
            if (!fs::is_regular_file(fs::path(baseDir) / decoded, ec))
                fail(file, name, "file '" + clip(uri) + "' not found in " + baseDir);
        }
    };
    check("buffers", true);
    check("images", false);
    // bufferView strides: tinygltf rejects bad ones too, but without naming the view.
    if (const auto it = root.find("bufferViews"); it != root.end() && it->is_array())
        for (size_t i = 0; i < it->size(); ++i) {
            const Json& view = (*it)[i];
            if (!view.is_object()) continue;
            const auto stride = view.find("byteStride");
            if (stride == view.end()) continue;
            if (!stride->is_number_unsigned() || stride->get<uint64_t>() < 4 || stride->get<uint64_t>() > 252 ||
                stride->get<uint64_t>() % 4 != 0)
                fail(file, at("bufferViews", i),
                     "byteStride " + clip(stride->dump()) + " is not a multiple of 4 in [4, 252]");
        }
}

// ---------------------------------------------------------------------------------------------
// Filesystem callbacks: no shell expansion, nothing outside the scene's folder.

struct FsContext {
    fs::path base;  // absolute, lexically normal, no trailing separator; empty = no file access
};

bool insideBase(const FsContext& ctx, const std::string& path) {
    if (ctx.base.empty()) return false;
    std::error_code ec;
    const fs::path p = fs::absolute(fs::path(path), ec).lexically_normal();
    if (ec) return false;
    auto b = ctx.base.begin(), pi = p.begin();
    for (; b != ctx.base.end(); ++b, ++pi)
        if (pi == p.end() || *pi != *b) return false;
    return pi != p.end();
}

bool fsFileExists(const std::string& path, void* user) {
    const auto& ctx = *static_cast<const FsContext*>(user);
    std::error_code ec;
    return insideBase(ctx, path) && fs::is_regular_file(path, ec);
}

std::string fsExpandFilePath(const std::string& path, void*) { return path; }

bool fsReadWholeFile(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
    const auto& ctx = *static_cast<const FsContext*>(user);
    if (!insideBase(ctx, path)) {
        if (err) *err += "refused to read '" + clip(path) + "' outside the scene's folder\n";
        return false;
    }
    std::ifstream in(path, std::ios::binary | std::ios::ate);
    if (!in) {
        if (err) *err += "cannot open '" + clip(path) + "'\n";
        return false;
    }
    const std::streamoff size = in.tellg();
    if (size < 0 || uint64_t(size) > kMaxExternalFileBytes) {
        if (err) *err += "'" + clip(path) + "' is too large\n";
        return false;
    }
    out->resize(size_t(size));
    in.seekg(0);
    if (size > 0 && !in.read(reinterpret_cast<char*>(out->data()), size)) {
        if (err) *err += "cannot read '" + clip(path) + "'\n";
        return false;
    }
    return true;
}

bool fsWriteWholeFile(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
    if (err) *err += "the loader never writes files\n";
    return false;
}

// Image "loader": keeps the encoded bytes for a later, checked decode. Images in a bufferView are
// not touched at all here: tinygltf 2.7.0 hands them over without a range check.
bool deferImage(tinygltf::Image* image, const int, std::string*, std::string*, int, int, const unsigned char* bytes,
                int size, void*) {
    if (image->bufferView >= 0) return true;
    if (bytes && size > 0) image->image.assign(bytes, bytes + size);
    image->as_is = true;
    return true;
}

// ---------------------------------------------------------------------------------------------
// Small helpers on tinygltf::Value

const tinygltf::Value* member(const tinygltf::Value& v, const char* key) {
    if (!v.IsObject() || !v.Has(key)) return nullptr;
    return &v.Get(key);
}

float toFloat(double v) {
    constexpr double kMax = std::numeric_limits<float>::max();
    return float(std::clamp(v, -kMax, kMax));
}

// ---------------------------------------------------------------------------------------------
// Textures

float srgbToLinear(float c) { return c <= 0.04045f ? c / 12.92f : float(std::pow((double(c) + 0.055) / 1.055, 2.4)); }

// JPEG checks before stb_image decodes (both found by fuzz/fuzz_load). Walks the markers as
// stb_image does (padding skipped between segments, stuffed bytes and restart markers inside
// scans) and refuses, returning the message ("" when there is nothing to refuse):
//  - a DHT table whose 16 code counts add up to more than 256: stb_image 2.27 (Debian 12's libstb)
//    does not check it and writes past its 257-entry size and 256-entry value tables (2.28 does);
//  - a frame with more texels than its bytes can encode: stb_image decodes missing entropy-coded
//    data as zeros, so a few hundred bytes could ask for an 8192x8192 texture (1.3 GB of mip chain).
//    Even a progressive greyscale scan spends at least 1 bit per 8x8 block (512 texels per byte).
// It also sets width and height from the frame header, when there is one.
constexpr uint64_t kMaxJpegTexelsPerByte = 1024;
std::string checkJpeg(const unsigned char* bytes, size_t size, uint64_t& width, uint64_t& height) {
    size_t pos = 0;
    while (pos < size && bytes[pos] == 0xFF) ++pos;
    if (pos == 0 || pos >= size || bytes[pos] != 0xD8) return "";  // not a JPEG (stb_image checks SOI first)
    ++pos;
    auto at = [&](size_t i) -> unsigned { return i < size ? bytes[i] : 0u; };  // stb_image reads 0 past the end
    while (pos < size) {
        if (bytes[pos] != 0xFF) {
            ++pos;  // padding between segments, or entropy-coded data (FF 00 is a stuffed byte)
            continue;
        }
        while (pos < size && bytes[pos] == 0xFF) ++pos;
        if (pos >= size) break;
        const unsigned marker = bytes[pos++];
        if (marker == 0xD9) break;                                                             // EOI
        if (marker == 0x00 || marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7)) continue;  // stuffing, TEM, RSTn
        const size_t length = size_t(at(pos)) << 8 | at(pos + 1);
        if (marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC) {  // SOFn
            const uint64_t h = uint64_t(at(pos + 3)) << 8 | at(pos + 4), w = uint64_t(at(pos + 5)) << 8 | at(pos + 6);
            width = w, height = h;
            if (w * h > kMaxJpegTexelsPerByte * uint64_t(size))
                return "JPEG frame " + std::to_string(w) + "x" + std::to_string(h) + " has more texels than its " +
                       std::to_string(size) + " bytes can encode";
        }
        if (marker == 0xC4) {
            long remaining = long(length) - 2;
            size_t table = pos + 2;
            while (remaining > 0) {
                unsigned n = 0;
                for (size_t i = 0; i < 16; ++i) n += at(table + 1 + i);
                if (n > 256) return "JPEG Huffman table with " + std::to_string(n) + " codes (at most 256)";
                table += 17 + n;
                remaining -= long(17 + n);
            }
        }
        pos += std::max<size_t>(length, 2);  // after SOS, its entropy-coded data is walked byte by byte
    }
    return "";
}

// Area-weighted box filter taps of one axis: destination texel i covers source [i*s, (i+1)*s).
struct Tap {
    int index;
    float weight;
};
std::vector<std::vector<Tap>> boxTaps(int src, int dst) {
    std::vector<std::vector<Tap>> taps(static_cast<size_t>(dst));
    const double scale = double(src) / dst;
    for (int i = 0; i < dst; ++i) {
        const double lo = i * scale, hi = (i + 1) * scale;
        for (int k = int(std::floor(lo)); k < src && k < hi; ++k) {
            const double w = std::min<double>(hi, k + 1) - std::max<double>(lo, k);
            if (w > 1e-12) taps[size_t(i)].push_back({k, float(w / scale)});
        }
    }
    return taps;
}

Texture::Level downsample(const Texture::Level& src) {
    Texture::Level dst;
    dst.width = std::max(1, src.width / 2);
    dst.height = std::max(1, src.height / 2);
    const auto tx = boxTaps(src.width, dst.width), ty = boxTaps(src.height, dst.height);
    std::vector<glm::vec4> rows(size_t(dst.width) * size_t(src.height));
    for (int y = 0; y < src.height; ++y)
        for (int x = 0; x < dst.width; ++x) {
            glm::vec4 sum(0.0f);
            for (const Tap& t : tx[size_t(x)])
                sum += t.weight * src.texels[size_t(y) * size_t(src.width) + size_t(t.index)];
            rows[size_t(y) * size_t(dst.width) + size_t(x)] = sum;
        }
    dst.texels.resize(size_t(dst.width) * size_t(dst.height));
    for (int y = 0; y < dst.height; ++y)
        for (int x = 0; x < dst.width; ++x) {
            glm::vec4 sum(0.0f);
            for (const Tap& t : ty[size_t(y)]) sum += t.weight * rows[size_t(t.index) * size_t(dst.width) + size_t(x)];
            dst.texels[size_t(y) * size_t(dst.width) + size_t(x)] = sum;
        }
    return dst;
}

// Texels of a w x h level 0 and its mip chain, halved as downsample() halves them.
uint64_t mipChainTexels(uint64_t w, uint64_t h) {
    uint64_t sum = w * h;
    while (w > 1 || h > 1) {
        w = std::max<uint64_t>(1, w / 2), h = std::max<uint64_t>(1, h / 2);
        sum += w * h;
    }
    return sum;
}

// ---------------------------------------------------------------------------------------------
// The loader proper

template <class V>  // float for attributes, uint32_t for indices: what the geometry keeps, so no wider copy
struct AccessorData {
    std::vector<V> values;  // count * components
    size_t count = 0;
    int components = 0;
};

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
    }

private:
    const std::string& file_;
    tinygltf::Model& m_;
    Scene& scene_;
    const LoadLimits& limits_;
    double textureBytes_ = 0;  // decoded so far, mip chains included
    static constexpr uint32_t kSkipped = ~0u;
    std::map<std::pair<int, int>, uint32_t> geometryOf_;  // (mesh, primitive) -> Scene::geometries, or kSkipped
    std::map<int, int> textureOf_;                        // glTF texture -> Scene::textures
    int defaultMaterial_ = -1;
    std::vector<int> parent_;
    bool warnedSkin_ = false;

    [[noreturn]] void fail(const std::string& object, const std::string& what) const {
        tessera::fail(file_, object, what);
    }
    void warn(const std::string& object, const std::string& what) {
        scene_.warnings.push_back(file_ + ": " + object + ": " + what);
    }

    void checkExtensions() {
        static const std::unordered_set<std::string> supported = {"KHR_lights_punctual", "KHR_mesh_quantization"};
        for (const std::string& ext : m_.extensionsRequired)
            if (!supported.count(ext)) fail("extensionsRequired", "extension '" + clip(ext) + "' is not supported");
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

    Material convertMaterial(size_t index) {
        const tinygltf::Material& src = m_.materials[index];
        const std::string object = at("materials", index);
        const auto& pbr = src.pbrMetallicRoughness;
        Material mat;
        const glm::vec3 base = factor3(pbr.baseColorFactor, 4, object, "pbrMetallicRoughness.baseColorFactor");
        if (!std::isfinite(pbr.roughnessFactor)) fail(object, "roughnessFactor is not finite");
        const double roughness = std::clamp(pbr.roughnessFactor, 0.0, 1.0);
        const tinygltf::Value* phong = phongOf(src.extras, object);

        mat.diffuse = readVec3(phong, "diffuse", object).value_or(base);
        mat.ambient = readVec3(phong, "ambient", object).value_or(mat.diffuse);
        mat.specular = readVec3(phong, "specular", object).value_or(glm::vec3(float((1.0 - roughness) * 0.5)));
        const double a = roughness * roughness;
        mat.shininess = float(std::clamp(2.0 / std::max(a * a, 1e-4) - 2.0, 1.0, 2048.0));
        if (const tinygltf::Value* s = phong ? member(*phong, "shininess") : nullptr) {
            if (!s->IsNumber() || !std::isfinite(s->GetNumberAsDouble()))
                fail(object, "extras.phong.shininess is not a number");
            mat.shininess = toFloat(std::max(0.0, s->GetNumberAsDouble()));
        }
        mat.emissive = factor3(src.emissiveFactor, 3, object, "emissiveFactor");
        mat.doubleSided = src.doubleSided;
        if (pbr.baseColorTexture.index >= 0) {
            if (pbr.baseColorTexture.texCoord != 0)
                warn(object, "baseColorTexture uses TEXCOORD_" + std::to_string(pbr.baseColorTexture.texCoord) +
                                 "; only TEXCOORD_0 is read");
            mat.baseColorTexture = texture(pbr.baseColorTexture.index, object);
        }
        return mat;
    }

    uint32_t defaultMaterial() {
        if (defaultMaterial_ < 0) {
            Material mat;  // glTF's default: baseColor (1,1,1), roughness 1, metallic 1
            mat.diffuse = mat.ambient = glm::vec3(1.0f);
            mat.specular = glm::vec3(0.0f);
            mat.shininess = 1.0f;  // 2/max(1,1e-4) - 2 = 0, clamped to 1
            defaultMaterial_ = int(scene_.materials.size());
            scene_.materials.push_back(mat);
        }
        return uint32_t(defaultMaterial_);
    }

    // --- Textures ------------------------------------------------------------------------------

    int texture(int index, const std::string& user) {
        if (index < 0 || size_t(index) >= m_.textures.size())
            fail(user, "baseColorTexture.index " + std::to_string(index) + " does not exist");
        if (auto it = textureOf_.find(index); it != textureOf_.end()) return it->second;
        const tinygltf::Texture& src = m_.textures[size_t(index)];
        const std::string object = at("textures", size_t(index));
        if (src.source < 0) {
            warn(object, "no image source (an extension image?); the base colour texture is ignored");
            return textureOf_[index] = -1;
        }
        if (size_t(src.source) >= m_.images.size())
            fail(object, "source " + std::to_string(src.source) + " does not exist");
        Texture tex = decodeImage(size_t(src.source));
        if (src.sampler >= 0) {
            if (size_t(src.sampler) >= m_.samplers.size())
                fail(object, "sampler " + std::to_string(src.sampler) + " does not exist");
            applySampler(m_.samplers[size_t(src.sampler)], at("samplers", size_t(src.sampler)), tex);
        }
        const int result = int(scene_.textures.size());
        scene_.textures.push_back(std::move(tex));
        return textureOf_[index] = result;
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

    // Refuses a w x h texture that is too large by itself, or that would take the scene's decoded
    // textures past limits_.textureBytes.
    void checkTextureSize(const std::string& object, uint64_t w, uint64_t h) const {
        const std::string size = std::to_string(w) + "x" + std::to_string(h);
        if (w > uint64_t(kMaxTextureSide) || h > uint64_t(kMaxTextureSide) || w * h > kMaxTextureTexels)
            fail(object, "image " + size + " is too large (at most " + std::to_string(kMaxTextureTexels) + " texels, " +
                             std::to_string(kMaxTextureSide) + " per side)");
        const double total = textureBytes_ + double(sizeof(glm::vec4) * mipChainTexels(w, h));
        if (total > double(limits_.textureBytes))
            fail(object, "image " + size + " takes the scene's base colour textures to " + sizeText(total) +
                             " decoded (16 B per texel, mip chains included), more than the limit of " +
                             sizeText(double(limits_.textureBytes)));
    }

    Texture decodeImage(size_t index) {
        tinygltf::Image& img = m_.images[index];
        const std::string object = at("images", index);
        const unsigned char* bytes = nullptr;
        size_t size = 0;
        if (img.bufferView >= 0) {
            const auto view = bufferViewBytes(img.bufferView, object);
            bytes = view.first;
            size = view.second;
        } else if (img.as_is && !img.image.empty()) {
            bytes = img.image.data();
            size = img.image.size();
        } else {
            fail(object, img.uri.empty() ? "no image data" : "could not read '" + clip(img.uri) + "'");
        }
        if (size > uint64_t(std::numeric_limits<int>::max())) fail(object, "encoded image too large");
        uint64_t headerW = 0, headerH = 0;  // from the PNG, JPEG or BMP header: sizes are refused before decoding
        static const unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
        if (size >= 24 && std::memcmp(bytes, kPng, 8) == 0) {
            auto be32 = [&](size_t o) {
                return uint64_t(bytes[o]) << 24 | uint64_t(bytes[o + 1]) << 16 | uint64_t(bytes[o + 2]) << 8 |
                       bytes[o + 3];
            };
            headerW = be32(16), headerH = be32(20);
            // stb_image 2.27 copies the first IDAT chunk into a buffer that it allocates only for a
            // non-empty chunk: an empty one is a memcpy to null (UBSan; found by fuzz/fuzz_render).
            for (uint64_t pos = 8; pos + 8 <= size; pos += 12 + be32(size_t(pos)))
                if (std::memcmp(bytes + pos + 4, "IDAT", 4) == 0) {
                    if (be32(size_t(pos)) == 0) fail(object, "the PNG's first IDAT chunk is empty");
                    break;
                }
        }
        if (const std::string bad = checkJpeg(bytes, size, headerW, headerH); !bad.empty()) fail(object, bad);
        // Only PNG, JPEG (glTF's image formats) and BMP reach stb_image: its other decoders (TGA, PSD,
        // GIF, HDR, PIC, PNM) are not glTF formats, and its TGA decoder turned a 1 KB file into a
        // texture big enough to time out (found by fuzz/fuzz_render). An uncompressed BMP (stb_image
        // reads no RLE BMP) needs at least 1 bit per texel; stb_image would read zeros for the rest.
        const bool isPng = size >= 8 && std::memcmp(bytes, kPng, 8) == 0;
        const bool isBmp = size >= 2 && bytes[0] == 'B' && bytes[1] == 'M';
        size_t ff = 0;
        while (ff < size && bytes[ff] == 0xFF) ++ff;
        const bool isJpeg = ff > 0 && ff < size && bytes[ff] == 0xD8;
        if (!isPng && !isJpeg && !isBmp) fail(object, "cannot decode the image (not a PNG, JPEG or BMP file)");
        if (isBmp && size >= 26) {
            auto le = [&](size_t o, int n) {
                uint32_t v = 0;
                for (int k = n - 1; k >= 0; --k) v = v << 8 | bytes[o + size_t(k)];
                return v;
            };
            const bool core = le(14, 4) == 12;  // BITMAPCOREHEADER: 16-bit width and height
            const uint64_t w = core ? le(18, 2) : uint64_t(std::abs(int64_t(int32_t(le(18, 4)))));
            const uint64_t h = core ? le(20, 2) : uint64_t(std::abs(int64_t(int32_t(le(22, 4)))));
            if (w * h > 8 * uint64_t(size))
                fail(object, "BMP image " + std::to_string(w) + "x" + std::to_string(h) + " has more texels than its " +
                                 std::to_string(size) + " bytes can hold");
            headerW = w, headerH = h;
        }
        checkTextureSize(object, headerW, headerH);
        tinygltf::Image decoded;
        decoded.name = img.name;
        std::string err, warn;
        if (!tinygltf::LoadImageData(&decoded, int(index), &err, &warn, 0, 0, bytes, int(size), nullptr))
            fail(object, "cannot decode the image (" + clip(err.empty() ? "unknown format" : err, 200) + ")");
        const int w = decoded.width, h = decoded.height, comp = decoded.component, bits = decoded.bits;
        if (w < 1 || h < 1) fail(object, "image " + std::to_string(w) + "x" + std::to_string(h) + " is empty");
        checkTextureSize(object, uint64_t(w), uint64_t(h));  // again: the decoder is the authority on the size
        textureBytes_ += double(sizeof(glm::vec4) * mipChainTexels(uint64_t(w), uint64_t(h)));
        if (comp < 1 || comp > 4 || (bits != 8 && bits != 16) ||
            decoded.image.size() != size_t(w) * size_t(h) * size_t(comp) * size_t(bits / 8))
            fail(object, "unexpected decoded image layout");

        static const auto lut = [] {
            std::array<float, 256> t{};
            for (int i = 0; i < 256; ++i) t[size_t(i)] = srgbToLinear(float(i) / 255.0f);
            return t;
        }();
        Texture tex;
        Texture::Level level;
        level.width = w;
        level.height = h;
        level.texels.resize(size_t(w) * size_t(h));
        const unsigned char* p = decoded.image.data();
        for (size_t t = 0; t < level.texels.size(); ++t) {
            float raw[4];
            float lin[4];
            for (int c = 0; c < comp; ++c) {
                if (bits == 8) {
                    const unsigned char v = p[t * size_t(comp) + size_t(c)];
                    raw[c] = float(v) / 255.0f;
                    lin[c] = lut[v];
                } else {
                    uint16_t v;
                    std::memcpy(&v, p + (t * size_t(comp) + size_t(c)) * 2, 2);
                    raw[c] = float(v) / 65535.0f;
                    lin[c] = srgbToLinear(raw[c]);
                }
            }
            glm::vec4& out = level.texels[t];
            if (comp <= 2)
                out = glm::vec4(lin[0], lin[0], lin[0], comp == 2 ? raw[1] : 1.0f);
            else
                out = glm::vec4(lin[0], lin[1], lin[2], comp == 4 ? raw[3] : 1.0f);  // alpha stays linear
        }
        tex.levels.push_back(std::move(level));
        while (tex.levels.back().width > 1 || tex.levels.back().height > 1)
            tex.levels.push_back(downsample(tex.levels.back()));
        return tex;
    }

    // --- Buffers and accessors -----------------------------------------------------------------

    // The bytes of bufferViews[index], checked against its buffer.
    std::pair<const unsigned char*, size_t> bufferViewBytes(int index, const std::string& user) const {
        if (index < 0 || size_t(index) >= m_.bufferViews.size())
            fail(user, "bufferView " + std::to_string(index) + " does not exist");
        const tinygltf::BufferView& view = m_.bufferViews[size_t(index)];
        const std::string object = user + ": " + at("bufferViews", size_t(index));
        if (view.buffer < 0 || size_t(view.buffer) >= m_.buffers.size())
            fail(object, "buffer " + std::to_string(view.buffer) + " does not exist");
        const auto& data = m_.buffers[size_t(view.buffer)].data;
        if (view.byteLength == 0) fail(object, "byteLength is 0");
        if (view.byteOffset > data.size() || view.byteLength > data.size() - view.byteOffset)
            fail(object, "byteOffset + byteLength (" + std::to_string(view.byteOffset) + " + " +
                             std::to_string(view.byteLength) + ") exceeds " + at("buffers", size_t(view.buffer)) +
                             " (" + std::to_string(data.size()) + " bytes)");
        return {data.data() + view.byteOffset, view.byteLength};
    }

    static int componentSize(int type) {
        switch (type) {
            case TINYGLTF_COMPONENT_TYPE_BYTE:
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
                return 1;
            case TINYGLTF_COMPONENT_TYPE_SHORT:
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
                return 2;
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
            case TINYGLTF_COMPONENT_TYPE_FLOAT:
                return 4;
        }
        return 0;  // INT and DOUBLE are not glTF 2.0 component types
    }

    static double readComponent(const unsigned char* p, int type, bool normalized) {
        switch (type) {
            case TINYGLTF_COMPONENT_TYPE_BYTE: {
                int8_t v;
                std::memcpy(&v, p, 1);
                return normalized ? std::max(v / 127.0, -1.0) : v;
            }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
                return normalized ? p[0] / 255.0 : p[0];
            case TINYGLTF_COMPONENT_TYPE_SHORT: {
                int16_t v;
                std::memcpy(&v, p, 2);
                return normalized ? std::max(v / 32767.0, -1.0) : v;
            }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
                uint16_t v;
                std::memcpy(&v, p, 2);
                return normalized ? v / 65535.0 : v;
            }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
                uint32_t v;
                std::memcpy(&v, p, 4);
                return v;
            }
            default: {
                float v;
                std::memcpy(&v, p, 4);
                return v;
            }
        }
    }

    static const char* typeName(int type) {
        switch (type) {
            case TINYGLTF_TYPE_SCALAR:
                return "SCALAR";
            case TINYGLTF_TYPE_VEC2:
                return "VEC2";
            case TINYGLTF_TYPE_VEC3:
                return "VEC3";
            case TINYGLTF_TYPE_VEC4:
                return "VEC4";
        }
        return "a matrix type";
    }

    // Checks that `count` elements of `elementSize` bytes at `offset` with `stride` fit in `length` bytes.
    void checkRange(uint64_t offset, uint64_t stride, uint64_t count, uint64_t elementSize, uint64_t length,
                    const std::string& object, const std::string& view) const {
        const bool fits =
            offset <= length && elementSize <= length - offset &&
            (count == 0 || (count - 1) <= (length - offset - elementSize) / std::max<uint64_t>(stride, 1));
        if (!fits)
            fail(object, "byteOffset + stride * (count - 1) + element size (" + std::to_string(offset) + " + " +
                             std::to_string(stride) + " * " + std::to_string(count ? count - 1 : 0) + " + " +
                             std::to_string(elementSize) + ") exceeds " + view + " (" + std::to_string(length) +
                             " bytes)");
    }

    // Reads accessors[index], used by `user` as `role`, into V: uint32_t for indices (exact), else float.
    template <class V>
    AccessorData<V> readAccessor(int index, int expectedType, const std::string& user, const char* role) const {
        constexpr bool isIndex = std::is_same_v<V, uint32_t>;
        if (index < 0 || size_t(index) >= m_.accessors.size())
            fail(user, std::string(role) + ": accessor " + std::to_string(index) + " does not exist");
        const tinygltf::Accessor& a = m_.accessors[size_t(index)];
        const std::string object = user + ": " + role + ": " + at("accessors", size_t(index));
        if (a.type != expectedType)
            fail(object, std::string("type is ") + typeName(a.type) + ", " + role + " needs " + typeName(expectedType));
        const int csize = componentSize(a.componentType);
        const bool allowed = isIndex ? (a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
                                        a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ||
                                        a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
                                     : (csize > 0 && a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT);
        if (!allowed) fail(object, "componentType " + std::to_string(a.componentType) + " is not allowed for " + role);
        if (a.count == 0) fail(object, "count is 0");
        if (a.count > kMaxAccessorElements || (a.bufferView < 0 && a.count > kMaxUnbackedElements))
            fail(object, "count " + std::to_string(a.count) + " is too large");
        const int n = tinygltf::GetNumComponentsInType(uint32_t(a.type));
        const uint64_t elementSize = uint64_t(csize) * uint64_t(n);

        AccessorData<V> out;
        out.count = a.count;
        out.components = n;
        const unsigned char* base = nullptr;
        uint64_t stride = elementSize;
        if (a.bufferView >= 0) {  // range-checked before anything is allocated for count
            const auto [bytes, length] = bufferViewBytes(a.bufferView, object);
            const tinygltf::BufferView& view = m_.bufferViews[size_t(a.bufferView)];
            if (view.byteStride != 0) {
                if (view.byteStride < 4 || view.byteStride > 252 || view.byteStride % uint64_t(csize) != 0)
                    fail(at("bufferViews", size_t(a.bufferView)),
                         "byteStride " + std::to_string(view.byteStride) +
                             " is not in [4, 252] or not a multiple of the component size");
                if (view.byteStride < elementSize)
                    fail(object, "byteStride " + std::to_string(view.byteStride) + " of " +
                                     at("bufferViews", size_t(a.bufferView)) + " is smaller than the element size " +
                                     std::to_string(elementSize));
                stride = view.byteStride;
            }
            if (a.byteOffset % uint64_t(csize) != 0 || (view.byteOffset + a.byteOffset) % uint64_t(csize) != 0)
                fail(object, "byteOffset is not aligned to the component size");
            checkRange(a.byteOffset, stride, a.count, elementSize, length, object,
                       at("bufferViews", size_t(a.bufferView)));
            base = bytes + a.byteOffset;
        }
        out.values.assign(a.count * size_t(n), V(0));  // no bufferView: zeros (then sparse)
        if (base) {
            for (size_t i = 0; i < a.count; ++i)
                for (int c = 0; c < n; ++c)
                    out.values[i * size_t(n) + size_t(c)] =
                        V(readComponent(base + i * stride + size_t(c) * size_t(csize), a.componentType, a.normalized));
        }

        if (a.sparse.isSparse) {
            const auto& sp = a.sparse;
            const std::string sparse = object + ".sparse";
            if (sp.count < 1 || uint64_t(sp.count) > a.count)
                fail(sparse, "count " + std::to_string(sp.count) + " is not in [1, " + std::to_string(a.count) + "]");
            const int icType = sp.indices.componentType;
            if (icType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && icType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
                icType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
                fail(sparse, "indices.componentType " + std::to_string(icType) + " is not an unsigned integer type");
            if (sp.indices.byteOffset < 0 || sp.values.byteOffset < 0) fail(sparse, "negative byteOffset");
            const int isize = componentSize(icType);
            const auto [ibytes, ilength] = bufferViewBytes(sp.indices.bufferView, sparse + ".indices");
            checkRange(uint64_t(sp.indices.byteOffset), uint64_t(isize), uint64_t(sp.count), uint64_t(isize), ilength,
                       sparse + ".indices", at("bufferViews", size_t(sp.indices.bufferView)));
            const auto [vbytes, vlength] = bufferViewBytes(sp.values.bufferView, sparse + ".values");
            checkRange(uint64_t(sp.values.byteOffset), elementSize, uint64_t(sp.count), elementSize, vlength,
                       sparse + ".values", at("bufferViews", size_t(sp.values.bufferView)));
            double previous = -1;
            for (int k = 0; k < sp.count; ++k) {
                const double target =
                    readComponent(ibytes + size_t(sp.indices.byteOffset) + size_t(k) * size_t(isize), icType, false);
                if (target >= double(a.count) || target <= previous)
                    fail(sparse, "index " + std::to_string(uint64_t(target)) + " at " + std::to_string(k) +
                                     " is out of range or not strictly increasing");
                previous = target;
                for (int c = 0; c < n; ++c)
                    out.values[size_t(target) * size_t(n) + size_t(c)] = V(readComponent(
                        vbytes + size_t(sp.values.byteOffset) + size_t(k) * elementSize + size_t(c) * size_t(csize),
                        a.componentType, a.normalized));
            }
        }

        if (a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT)
            for (size_t i = 0; i < out.values.size(); ++i)
                if (!std::isfinite(out.values[i]))
                    fail(object, "element " + std::to_string(i / size_t(n)) + " has a NaN or infinite component");
        return out;
    }

    // --- Geometry ------------------------------------------------------------------------------

    // The geometry of meshes[mesh].primitives[prim], converted once; nullopt if it is skipped.
    std::optional<uint32_t> geometry(int mesh, int prim) {
        const auto key = std::make_pair(mesh, prim);
        if (auto it = geometryOf_.find(key); it != geometryOf_.end())
            return it->second == kSkipped ? std::nullopt : std::optional<uint32_t>(it->second);
        const tinygltf::Primitive& p = m_.meshes[size_t(mesh)].primitives[size_t(prim)];
        const std::string object = at("meshes", size_t(mesh)) + "." + at("primitives", size_t(prim));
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
        if (!p.targets.empty()) warn(object, "morph targets are ignored");
        Geometry g;
        const auto pos = p.attributes.find("POSITION");
        if (pos == p.attributes.end()) fail(object, "POSITION is missing");
        // Each accessor's temporary is released before the next is read: with the document's buffers
        // they set the loader's peak memory.
        size_t vertexCount = 0;
        {
            const AccessorData<float> positions =
                readAccessor<float>(pos->second, TINYGLTF_TYPE_VEC3, object, "POSITION");
            vertexCount = positions.count;
            g.positions.resize(positions.count);
            for (size_t i = 0; i < positions.count; ++i)
                for (int c = 0; c < 3; ++c) {
                    g.positions[i][c] = positions.values[i * 3 + size_t(c)];
                    if (!std::isfinite(g.positions[i][c]))
                        fail(object, "POSITION element " + std::to_string(i) + " is not finite");
                }
        }
        // An optional per-vertex attribute, with as many elements as POSITION.
        const auto readAttribute = [&](const char* name, int type, auto& out) {
            const auto it = p.attributes.find(name);
            if (it == p.attributes.end()) return;
            constexpr int kComponents = std::decay_t<decltype(out)>::value_type::length();
            const AccessorData<float> data = readAccessor<float>(it->second, type, object, name);
            if (data.count != vertexCount)
                fail(object, std::string(name) + " has " + std::to_string(data.count) + " elements, POSITION has " +
                                 std::to_string(vertexCount));
            out.resize(data.count);
            for (size_t i = 0; i < data.count; ++i)
                for (int c = 0; c < kComponents; ++c) out[i][c] = data.values[i * kComponents + size_t(c)];
        };
        readAttribute("NORMAL", TINYGLTF_TYPE_VEC3, g.normals);
        readAttribute("TEXCOORD_0", TINYGLTF_TYPE_VEC2, g.uvs);
        if (p.indices >= 0) {
            AccessorData<uint32_t> indices = readAccessor<uint32_t>(p.indices, TINYGLTF_TYPE_SCALAR, object, "indices");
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
                w.vertices += vertices;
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
                    fail(object, "children[" + std::to_string(k) + "] = " + std::to_string(c) + " does not exist");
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

    glm::dmat4 localMatrix(size_t index) const {
        const tinygltf::Node& n = m_.nodes[index];
        const std::string object = at("nodes", index);
        auto finite = [&](const std::vector<double>& v, const char* what) {
            for (double d : v)
                if (!std::isfinite(d)) fail(object, std::string(what) + " is not finite");
        };
        if (!n.matrix.empty()) {
            if (n.matrix.size() != 16) fail(object, "matrix must have 16 numbers");
            finite(n.matrix, "matrix");
            glm::dmat4 m;
            for (int c = 0; c < 4; ++c)
                for (int r = 0; r < 4; ++r) m[c][r] = n.matrix[size_t(c * 4 + r)];
            return m;
        }
        glm::dvec3 t(0.0), s(1.0);
        glm::dvec4 q(0, 0, 0, 1);
        if (!n.translation.empty()) {
            if (n.translation.size() != 3) fail(object, "translation must have 3 numbers");
            finite(n.translation, "translation");
            t = {n.translation[0], n.translation[1], n.translation[2]};
        }
        if (!n.rotation.empty()) {
            if (n.rotation.size() != 4) fail(object, "rotation must have 4 numbers");
            finite(n.rotation, "rotation");
            q = {n.rotation[0], n.rotation[1], n.rotation[2], n.rotation[3]};
            const double len = glm::length(q);
            if (!(len > 1e-12) || !std::isfinite(len)) fail(object, "rotation is not a unit quaternion");
            q /= len;
        }
        if (!n.scale.empty()) {
            if (n.scale.size() != 3) fail(object, "scale must have 3 numbers");
            finite(n.scale, "scale");
            s = {n.scale[0], n.scale[1], n.scale[2]};
        }
        const double x = q.x, y = q.y, z = q.z, w = q.w;
        glm::dmat4 m(1.0);  // m[column][row] = T * R * S
        m[0] = glm::dvec4(1 - 2 * (y * y + z * z), 2 * (x * y + z * w), 2 * (x * z - y * w), 0) * s.x;
        m[1] = glm::dvec4(2 * (x * y - z * w), 1 - 2 * (x * x + z * z), 2 * (y * z + x * w), 0) * s.y;
        m[2] = glm::dvec4(2 * (x * z + y * w), 2 * (y * z - x * w), 1 - 2 * (x * x + y * y), 0) * s.z;
        m[3] = glm::dvec4(t, 1);
        return m;
    }

    std::vector<int> rootNodes() const {
        if (m_.defaultScene >= 0 || !m_.scenes.empty()) {
            const size_t s = m_.defaultScene >= 0 ? size_t(m_.defaultScene) : 0;
            if (s >= m_.scenes.size()) fail("scene", "scene " + std::to_string(m_.defaultScene) + " does not exist");
            const auto& nodes = m_.scenes[s].nodes;
            for (size_t k = 0; k < nodes.size(); ++k) {
                const std::string object = at("scenes", s);
                if (nodes[k] < 0 || size_t(nodes[k]) >= m_.nodes.size())
                    fail(object, "nodes[" + std::to_string(k) + "] = " + std::to_string(nodes[k]) + " does not exist");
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
            const glm::dmat4 world = parentWorld * localMatrix(size_t(index));
            visitNode(size_t(index), world);
            const auto& children = m_.nodes[size_t(index)].children;
            for (auto c = children.rbegin(); c != children.rend(); ++c) stack.emplace_back(*c, world);
        }
    }

    void visitNode(size_t index, const glm::dmat4& world) {
        const tinygltf::Node& node = m_.nodes[index];
        const std::string object = at("nodes", index);
        if (node.skin >= 0 && !warnedSkin_) {
            warn(object, "skins are ignored (meshes are drawn in their bind pose)");
            warnedSkin_ = true;
        }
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
                    fail(at("meshes", size_t(node.mesh)) + "." + at("primitives", p),
                         "material " + std::to_string(material) + " does not exist");
                inst.material = material >= 0 ? uint32_t(material) : defaultMaterial();
                inst.worldFromModel = worldF;
                scene_.instances.push_back(inst);
            }
        } else if (node.mesh < -1) {
            fail(object, "mesh " + std::to_string(node.mesh) + " does not exist");
        }
        if (node.camera >= 0 || node.camera < -1) {
            if (node.camera < 0 || size_t(node.camera) >= m_.cameras.size())
                fail(object, "camera " + std::to_string(node.camera) + " does not exist");
            if (!scene_.camera) addCamera(size_t(node.camera), world);
        }
        if (auto it = node.extensions.find("KHR_lights_punctual"); it != node.extensions.end()) {
            const tinygltf::Value* light = member(it->second, "light");
            if (!light || !light->IsInt()) fail(object, "extensions.KHR_lights_punctual.light is not an index");
            const int l = light->GetNumberAsInt();
            if (l < 0 || size_t(l) >= m_.lights.size())
                fail(object, "KHR_lights_punctual light " + std::to_string(l) + " does not exist");
            addLight(size_t(l), world, object);
        }
    }

    void addCamera(size_t index, const glm::dmat4& world) {
        const tinygltf::Camera& cam = m_.cameras[index];
        const std::string object = at("cameras", index);
        if (cam.type != "perspective") {
            warn(object, "camera type '" + clip(cam.type) + "' is not supported (only perspective); camera skipped");
            return;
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
    }

    void addLight(size_t index, const glm::dmat4& world, const std::string& node) {
        const tinygltf::Light& src = m_.lights[index];
        const std::string object = "KHR_lights_punctual." + at("lights", index);
        Light light;
        if (src.type == "directional")
            light.type = LightType::Directional;
        else if (src.type == "point")
            light.type = LightType::Point;
        else if (src.type == "spot")
            light.type = LightType::Spot;
        else {
            warn(object, "light type '" + clip(src.type) + "' is unknown; light skipped");
            return;
        }
        const glm::vec3 color = src.color.empty() ? glm::vec3(1.0f) : factor3(src.color, 3, object, "color");
        if (!std::isfinite(src.intensity)) fail(object, "intensity is not finite");
        const glm::vec3 radiance = color * toFloat(src.intensity);
        const tinygltf::Value* phong = phongOf(src.extras, object);
        light.ambient = readVec3(phong, "ambient", object).value_or(0.1f * radiance);
        light.diffuse = readVec3(phong, "diffuse", object).value_or(radiance);
        light.specular = readVec3(phong, "specular", object).value_or(radiance);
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
        const glm::dvec3 position(world[3]);
        const glm::dvec3 dir = -glm::dvec3(world[2]);  // world 3x3 (scale included) * (0, 0, -1)
        const double len = glm::length(dir);
        if (!std::isfinite(position.x) || !std::isfinite(position.y) || !std::isfinite(position.z))
            fail(node, "light position is not finite");
        light.position = glm::vec3(position);
        if (len > 0 && std::isfinite(len)) {
            light.direction = glm::vec3(dir / len);
        } else {
            light.direction = glm::vec3(0, 0, -1);
            if (light.type != LightType::Point)
                warn(node, "light direction is degenerate (zero scale); using (0, 0, -1)");
        }
        scene_.lights.push_back(light);
    }
};

// `file`, if given, holds data: it is released once parsed (tinygltf keeps its own copy of the buffers).
Scene load(const std::string& name, const unsigned char* data, size_t size, const std::string& baseDir,
           const LoadLimits& limits, std::vector<unsigned char>* file = nullptr) {
    if (!data || size == 0) fail(name, "", "the file is empty");
    if (size > std::numeric_limits<unsigned int>::max()) fail(name, "", "the file is larger than 4 GiB");
    bool binary = false;
    const std::string_view text = jsonText(name, data, size, binary);
    checkJsonDepth(name, text);
    Json root;
    try {
        root = Json::parse(text.begin(), text.end());
    } catch (const Json::exception& e) {
        fail(name, "", std::string("invalid JSON: ") + clip(e.what(), 200));
    }
    if (!root.is_object()) fail(name, "", "the JSON document is not an object");

    FsContext ctx;
    std::string base;
    if (!baseDir.empty()) {
        std::error_code ec;
        ctx.base = fs::absolute(fs::path(baseDir), ec).lexically_normal();
        if (ec) fail(name, "", "cannot resolve the folder '" + clip(baseDir) + "'");
        if (!ctx.base.has_filename() && ctx.base.has_parent_path() && ctx.base != ctx.base.root_path())
            ctx.base = ctx.base.parent_path();
        base = ctx.base.string();
    }
    checkDocument(name, root, base);

    tinygltf::TinyGLTF gltf;
    gltf.SetFsCallbacks(
        tinygltf::FsCallbacks{&fsFileExists, &fsExpandFilePath, &fsReadWholeFile, &fsWriteWholeFile, &ctx});
    gltf.SetImageLoader(&deferImage, nullptr);
    tinygltf::Model model;
    std::string err, warn;
    bool ok = false;
    try {  // tinygltf 2.7.0 can throw, e.g. std::out_of_range for a GLB buffer of byteLength 0 (fuzz_render)
        ok = binary ? gltf.LoadBinaryFromMemory(&model, &err, &warn, data, unsigned(size), base)
                    : gltf.LoadASCIIFromString(&model, &err, &warn, reinterpret_cast<const char*>(data), unsigned(size),
                                               base);
    } catch (const std::exception& e) {
        fail(name, "", std::string("glTF parse error: ") + clip(e.what(), 200));
    }
    if (file) std::vector<unsigned char>().swap(*file);
    root = Json();
    Scene scene;
    scene.name = name;
    auto lines = [](const std::string& s) {
        std::vector<std::string> out;
        std::istringstream in(s);
        for (std::string line; std::getline(in, line);)
            if (!line.empty()) out.push_back(clip(line, 300));
        return out;
    };
    if (!ok) {
        std::string message;
        for (const std::string& line : lines(err)) message += (message.empty() ? "" : "; ") + line;
        fail(name, "", "glTF parse error: " + (message.empty() ? std::string("unknown") : message));
    }
    for (const std::string& line : lines(err + warn)) scene.warnings.push_back(name + ": " + line);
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
