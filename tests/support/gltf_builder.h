// glTF documents built in memory: a JSON document plus one binary buffer, written as .gltf (data
// URI), .glb or the fuzzers' assembled-GLB input, and the small images (uncompressed PNG, BMP, a
// JPEG) they embed. Shared by tests/io/gltf_test.cpp and fuzz/corpus_seeds.h (the seed corpus, also
// loaded by tests/io/fuzz_regression_test.cpp). Header-only; needs nlohmann/json and GLM.
#pragma once
#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <iterator>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

#include "../../fuzz/fuzz_input.h"

namespace tessera::gltf_builder {

using json = nlohmann::json;
constexpr int kByte = 5120, kUByte = 5121, kShort = 5122, kUShort = 5123, kUInt = 5125, kFloat = 5126;

inline std::string base64(const std::vector<uint8_t>& data) {
    static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (size_t i = 0; i < data.size(); i += 3) {
        const uint32_t b0 = data[i], b1 = i + 1 < data.size() ? data[i + 1] : 0,
                       b2 = i + 2 < data.size() ? data[i + 2] : 0;
        const uint32_t v = b0 << 16 | b1 << 8 | b2;
        out += table[v >> 18 & 63];
        out += table[v >> 12 & 63];
        out += i + 1 < data.size() ? table[v >> 6 & 63] : '=';
        out += i + 2 < data.size() ? table[v & 63] : '=';
    }
    return out;
}

// Appends the bytes of v (host order: little-endian on every target of this project).
template <class T>
void put(std::vector<uint8_t>& out, const T& v) {
    const size_t at = out.size();
    out.resize(at + sizeof(T));
    std::memcpy(out.data() + at, &v, sizeof(T));
}

template <class T>
std::vector<uint8_t> bytesOf(std::initializer_list<T> values) {
    std::vector<uint8_t> out;
    for (const T& v : values) put(out, v);
    return out;
}

template <class T>
std::vector<uint8_t> bytesOf(const std::vector<T>& values) {
    std::vector<uint8_t> out;
    for (const T& v : values) put(out, v);
    return out;
}

inline uint32_t crc32(const uint8_t* p, size_t n, uint32_t crc = 0xffffffffu) {
    for (size_t i = 0; i < n; ++i) {
        crc ^= p[i];
        for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
    }
    return crc;
}

// An uncompressed ("stored" deflate) PNG; rows = height rows of width*channels*(bits/8) bytes.
inline std::vector<uint8_t> png(int width, int height, int colorType, int bits, const std::vector<uint8_t>& pixels,
                                uint8_t filter = 0) {
    const int channels = colorType == 0 ? 1 : colorType == 2 ? 3 : colorType == 4 ? 2 : 4;
    const size_t rowBytes = size_t(width) * size_t(channels) * size_t(bits / 8);
    std::vector<uint8_t> raw;
    for (int y = 0; y < height; ++y) {
        raw.push_back(filter);
        raw.insert(raw.end(), pixels.begin() + long(size_t(y) * rowBytes),
                   pixels.begin() + long(size_t(y + 1) * rowBytes));
    }
    std::vector<uint8_t> z = {0x78, 0x01, 0x01};  // zlib header, one final stored block
    const uint16_t len = uint16_t(raw.size()), nlen = uint16_t(~len);
    put(z, len);
    put(z, nlen);
    z.insert(z.end(), raw.begin(), raw.end());
    uint32_t a = 1, b = 0;
    for (uint8_t c : raw) a = (a + c) % 65521, b = (b + a) % 65521;
    const uint32_t adler = b << 16 | a;
    for (int s = 24; s >= 0; s -= 8) z.push_back(uint8_t(adler >> s));

    std::vector<uint8_t> out = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    auto chunk = [&](const char* type, const std::vector<uint8_t>& data) {
        for (int s = 24; s >= 0; s -= 8) out.push_back(uint8_t(data.size() >> s));
        const size_t start = out.size();
        out.insert(out.end(), type, type + 4);
        out.insert(out.end(), data.begin(), data.end());
        const uint32_t crc = ~crc32(out.data() + start, out.size() - start);
        for (int s = 24; s >= 0; s -= 8) out.push_back(uint8_t(crc >> s));
    };
    std::vector<uint8_t> ihdr;
    for (uint32_t v : {uint32_t(width), uint32_t(height)})
        for (int s = 24; s >= 0; s -= 8) ihdr.push_back(uint8_t(v >> s));
    ihdr.insert(ihdr.end(), {uint8_t(bits), uint8_t(colorType), 0, 0, 0});
    chunk("IHDR", ihdr);
    chunk("IDAT", z);
    chunk("IEND", {});
    return out;
}

// A 24-bit BMP (bottom-up rows, as usual); pixels given top row first, RGB.
inline std::vector<uint8_t> bmp(int w, int h, const std::vector<std::array<uint8_t, 3>>& rgbTopFirst) {
    const int rowBytes = (w * 3 + 3) / 4 * 4;
    const uint32_t imageSize = uint32_t(rowBytes * h), fileSize = 54 + imageSize;
    std::vector<uint8_t> out = {'B', 'M'};
    for (uint32_t v : {fileSize, 0u, 54u, 40u, uint32_t(w), uint32_t(h)}) put(out, v);
    put(out, uint16_t(1));
    put(out, uint16_t(24));
    for (uint32_t v : {0u, imageSize, 2835u, 2835u, 0u, 0u}) put(out, v);
    for (int y = h - 1; y >= 0; --y) {
        for (int x = 0; x < w; ++x) {
            const auto& p = rgbTopFirst[size_t(y * w + x)];
            out.insert(out.end(), {p[2], p[1], p[0]});
        }
        out.resize(out.size() + size_t(rowBytes - w * 3), 0);
    }
    return out;
}

// A 4x4 baseline JPEG (stb_image_write, quality 50).
inline std::vector<uint8_t> jpeg4x4() {
    static const uint8_t kBytes[] = {
        0xff, 0xd8, 0xff, 0xe0, 0x00, 0x10, 0x4a, 0x46, 0x49, 0x46, 0x00, 0x01, 0x01, 0x00, 0x00, 0x01, 0x00, 0x01,
        0x00, 0x00, 0xff, 0xdb, 0x00, 0x84, 0x00, 0x10, 0x0b, 0x0c, 0x0e, 0x0c, 0x0a, 0x10, 0x0e, 0x0d, 0x0e, 0x12,
        0x11, 0x10, 0x13, 0x18, 0x28, 0x1a, 0x18, 0x16, 0x16, 0x18, 0x31, 0x23, 0x25, 0x1d, 0x28, 0x3a, 0x33, 0x3d,
        0x3c, 0x39, 0x33, 0x38, 0x37, 0x40, 0x48, 0x5c, 0x4e, 0x40, 0x44, 0x57, 0x45, 0x37, 0x38, 0x50, 0x6d, 0x51,
        0x57, 0x5f, 0x62, 0x67, 0x68, 0x67, 0x3e, 0x4d, 0x71, 0x79, 0x70, 0x64, 0x78, 0x5c, 0x65, 0x67, 0x63, 0x01,
        0x11, 0x12, 0x12, 0x18, 0x15, 0x18, 0x2f, 0x1a, 0x1a, 0x2f, 0x63, 0x42, 0x38, 0x42, 0x63, 0x63, 0x63, 0x63,
        0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63,
        0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63,
        0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0xff, 0xc0, 0x00, 0x11, 0x08, 0x00, 0x04, 0x00,
        0x04, 0x03, 0x01, 0x22, 0x00, 0x02, 0x11, 0x01, 0x03, 0x11, 0x01, 0xff, 0xc4, 0x01, 0xa2, 0x00, 0x00, 0x01,
        0x05, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x01, 0x02, 0x03,
        0x04, 0x05, 0x06, 0x07, 0x08, 0x09, 0x0a, 0x0b, 0x10, 0x00, 0x02, 0x01, 0x03, 0x03, 0x02, 0x04, 0x03, 0x05,
        0x05, 0x04, 0x04, 0x00, 0x00, 0x01, 0x7d, 0x01, 0x02, 0x03, 0x00, 0x04, 0x11, 0x05, 0x12, 0x21, 0x31, 0x41,
        0x06, 0x13, 0x51, 0x61, 0x07, 0x22, 0x71, 0x14, 0x32, 0x81, 0x91, 0xa1, 0x08, 0x23, 0x42, 0xb1, 0xc1, 0x15,
        0x52, 0xd1, 0xf0, 0x24, 0x33, 0x62, 0x72, 0x82, 0x09, 0x0a, 0x16, 0x17, 0x18, 0x19, 0x1a, 0x25, 0x26, 0x27,
        0x28, 0x29, 0x2a, 0x34, 0x35, 0x36, 0x37, 0x38, 0x39, 0x3a, 0x43, 0x44, 0x45, 0x46, 0x47, 0x48, 0x49, 0x4a,
        0x53, 0x54, 0x55, 0x56, 0x57, 0x58, 0x59, 0x5a, 0x63, 0x64, 0x65, 0x66, 0x67, 0x68, 0x69, 0x6a, 0x73, 0x74,
        0x75, 0x76, 0x77, 0x78, 0x79, 0x7a, 0x83, 0x84, 0x85, 0x86, 0x87, 0x88, 0x89, 0x8a, 0x92, 0x93, 0x94, 0x95,
        0x96, 0x97, 0x98, 0x99, 0x9a, 0xa2, 0xa3, 0xa4, 0xa5, 0xa6, 0xa7, 0xa8, 0xa9, 0xaa, 0xb2, 0xb3, 0xb4, 0xb5,
        0xb6, 0xb7, 0xb8, 0xb9, 0xba, 0xc2, 0xc3, 0xc4, 0xc5, 0xc6, 0xc7, 0xc8, 0xc9, 0xca, 0xd2, 0xd3, 0xd4, 0xd5,
        0xd6, 0xd7, 0xd8, 0xd9, 0xda, 0xe1, 0xe2, 0xe3, 0xe4, 0xe5, 0xe6, 0xe7, 0xe8, 0xe9, 0xea, 0xf1, 0xf2, 0xf3,
        0xf4, 0xf5, 0xf6, 0xf7, 0xf8, 0xf9, 0xfa, 0x01, 0x00, 0x03, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01,
        0x01, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x01, 0x02, 0x03, 0x04, 0x05, 0x06, 0x07, 0x08, 0x09, 0x0a, 0x0b,
        0x11, 0x00, 0x02, 0x01, 0x02, 0x04, 0x04, 0x03, 0x04, 0x07, 0x05, 0x04, 0x04, 0x00, 0x01, 0x02, 0x77, 0x00,
        0x01, 0x02, 0x03, 0x11, 0x04, 0x05, 0x21, 0x31, 0x06, 0x12, 0x41, 0x51, 0x07, 0x61, 0x71, 0x13, 0x22, 0x32,
        0x81, 0x08, 0x14, 0x42, 0x91, 0xa1, 0xb1, 0xc1, 0x09, 0x23, 0x33, 0x52, 0xf0, 0x15, 0x62, 0x72, 0xd1, 0x0a,
        0x16, 0x24, 0x34, 0xe1, 0x25, 0xf1, 0x17, 0x18, 0x19, 0x1a, 0x26, 0x27, 0x28, 0x29, 0x2a, 0x35, 0x36, 0x37,
        0x38, 0x39, 0x3a, 0x43, 0x44, 0x45, 0x46, 0x47, 0x48, 0x49, 0x4a, 0x53, 0x54, 0x55, 0x56, 0x57, 0x58, 0x59,
        0x5a, 0x63, 0x64, 0x65, 0x66, 0x67, 0x68, 0x69, 0x6a, 0x73, 0x74, 0x75, 0x76, 0x77, 0x78, 0x79, 0x7a, 0x82,
        0x83, 0x84, 0x85, 0x86, 0x87, 0x88, 0x89, 0x8a, 0x92, 0x93, 0x94, 0x95, 0x96, 0x97, 0x98, 0x99, 0x9a, 0xa2,
        0xa3, 0xa4, 0xa5, 0xa6, 0xa7, 0xa8, 0xa9, 0xaa, 0xb2, 0xb3, 0xb4, 0xb5, 0xb6, 0xb7, 0xb8, 0xb9, 0xba, 0xc2,
        0xc3, 0xc4, 0xc5, 0xc6, 0xc7, 0xc8, 0xc9, 0xca, 0xd2, 0xd3, 0xd4, 0xd5, 0xd6, 0xd7, 0xd8, 0xd9, 0xda, 0xe2,
        0xe3, 0xe4, 0xe5, 0xe6, 0xe7, 0xe8, 0xe9, 0xea, 0xf2, 0xf3, 0xf4, 0xf5, 0xf6, 0xf7, 0xf8, 0xf9, 0xfa, 0xff,
        0xda, 0x00, 0x0c, 0x03, 0x01, 0x00, 0x02, 0x11, 0x03, 0x11, 0x00, 0x3f, 0x00, 0xcf, 0xbb, 0xb8, 0x8e, 0x14,
        0xb6, 0x2d, 0x65, 0x6d, 0x2f, 0x99, 0x08, 0x7f, 0xde, 0x29, 0xf9, 0x06, 0x48, 0xda, 0xb8, 0x23, 0x00, 0x63,
        0xf9, 0x9e, 0xf5, 0x5f, 0xed, 0xd0, 0xff, 0x00, 0xd0, 0x2e, 0xc7, 0xfe, 0xf8, 0x6f, 0xfe, 0x2a, 0x97, 0x52,
        0xff, 0x00, 0x57, 0x63, 0xff, 0x00, 0x5e, 0xcb, 0xfc, 0xda, 0xa8, 0xd6, 0xd0, 0x6d, 0xad, 0x7b, 0xbf, 0xcc,
        0xc1, 0x9f, 0xff, 0xd9,
    };
    return {std::begin(kBytes), std::end(kBytes)};
}

// A document under construction: JSON plus one binary buffer.
struct Doc {
    json j;
    std::vector<uint8_t> bin;

    Doc() { j["asset"]["version"] = "2.0"; }

    int view(const std::vector<uint8_t>& data, int stride = 0) {
        while (bin.size() % 4) bin.push_back(0);
        json v = {{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", data.size()}};
        if (stride) v["byteStride"] = stride;
        bin.insert(bin.end(), data.begin(), data.end());
        j["bufferViews"].push_back(v);
        return int(j["bufferViews"].size() - 1);
    }
    // view < 0: no bufferView (zeros, then sparse). extra: more members, e.g. normalized or sparse.
    int accessor(int view, int componentType, size_t count, const char* type, json extra = json::object()) {
        json a = {{"componentType", componentType}, {"count", count}, {"type", type}};
        if (view >= 0) a["bufferView"] = view;
        a.update(extra);
        j["accessors"].push_back(a);
        return int(j["accessors"].size() - 1);
    }
    int vec3(const std::vector<glm::vec3>& v) { return accessor(view(bytesOf(v)), kFloat, v.size(), "VEC3"); }
    int vec2(const std::vector<glm::vec2>& v) { return accessor(view(bytesOf(v)), kFloat, v.size(), "VEC2"); }
    int vec4(const std::vector<glm::vec4>& v) { return accessor(view(bytesOf(v)), kFloat, v.size(), "VEC4"); }
    int scalars(const std::vector<float>& v) { return accessor(view(bytesOf(v)), kFloat, v.size(), "SCALAR"); }
    int mat4s(const std::vector<glm::mat4>& v) { return accessor(view(bytesOf(v)), kFloat, v.size(), "MAT4"); }
    // Keyframe times, with the min and max glTF requires of an animation sampler's input.
    int times(const std::vector<float>& t) {
        return accessor(view(bytesOf(t)), kFloat, t.size(), "SCALAR",
                        {{"min", {*std::min_element(t.begin(), t.end())}}, {"max", {*std::max_element(t.begin(), t.end())}}});
    }
    // A channel of animations[animation] (created as needed) animating `path` of `node` by a new sampler.
    void channel(size_t animation, int node, const char* path, int input, int output,
                 const char* interpolation = "LINEAR") {
        while (j["animations"].size() <= animation) j["animations"].push_back({{"channels", json::array()}, {"samplers", json::array()}});
        json& a = j["animations"][animation];
        a["samplers"].push_back({{"input", input}, {"output", output}, {"interpolation", interpolation}});
        a["channels"].push_back({{"sampler", a["samplers"].size() - 1}, {"target", {{"node", node}, {"path", path}}}});
    }
    template <class T>
    int indices(const std::vector<T>& v, int componentType) {
        return accessor(view(bytesOf(v)), componentType, v.size(), "SCALAR");
    }
    int mesh(json primitives) {
        if (primitives.is_object()) primitives = json::array({primitives});
        j["meshes"].push_back({{"primitives", primitives}});
        return int(j["meshes"].size() - 1);
    }
    int node(json n) {
        j["nodes"].push_back(n);
        return int(j["nodes"].size() - 1);
    }
    void scene(std::vector<int> nodes) {
        j["scenes"] = json::array({{{"nodes", nodes}}});
        j["scene"] = 0;
    }
    int material(json m) {  // its extensions are declared
        declareExtensions(m);
        j["materials"].push_back(m);
        return int(j["materials"].size() - 1);
    }
    // Lists an extension in extensionsUsed (and in extensionsRequired if required), once.
    void use(const std::string& extension, bool required = false) {
        auto add = [&](json& names) {
            if (std::find(names.begin(), names.end(), extension) == names.end()) names.push_back(extension);
        };
        add(j["extensionsUsed"]);
        if (required) add(j["extensionsRequired"]);
    }
    // Declares (use) every extension that v or any object within it (extras aside) carries.
    void declareExtensions(const json& v) {
        if (v.is_array())
            for (const json& e : v) declareExtensions(e);
        if (!v.is_object()) return;
        for (const auto& [key, value] : v.items()) {
            if (key == "extensions" && value.is_object())
                for (const auto& [name, extension] : value.items()) use(name);
            if (key != "extras") declareExtensions(value);
        }
    }
    int light(json l) {
        use("KHR_lights_punctual");
        j["extensions"]["KHR_lights_punctual"]["lights"].push_back(l);
        return int(j["extensions"]["KHR_lights_punctual"]["lights"].size() - 1);
    }
    int camera(json c) {
        j["cameras"].push_back(c);
        return int(j["cameras"].size() - 1);
    }

    // .gltf text, the buffer in a data URI.
    std::string gltf() const {
        json d = j;
        if (!bin.empty())
            d["buffers"] = json::array(
                {{{"byteLength", bin.size()}, {"uri", "data:application/octet-stream;base64," + base64(bin)}}});
        return d.dump();
    }
    // The JSON of the GLB form, whose buffer is the BIN chunk.
    std::string glbJson() const {
        json d = j;
        if (!bin.empty()) d["buffers"] = json::array({{{"byteLength", bin.size()}}});
        return d.dump();
    }
    std::string binText() const { return std::string(bin.begin(), bin.end()); }
    std::vector<uint8_t> glb() const { return tessera_fuzz::makeGlb(glbJson(), binText()); }
    std::vector<uint8_t> assembled() const { return tessera_fuzz::assembledInput(glbJson(), binText()); }
};

const std::vector<glm::vec3> kTriangle = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
const std::vector<glm::vec3> kQuad = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};

// One node with one triangle primitive (positions only, accessors[0] in bufferViews[0]), plus
// primitiveExtras merged into the primitive.
inline Doc triangleDoc(const json& primitiveExtras = json::object()) {
    Doc d;
    json prim = {{"attributes", {{"POSITION", d.vec3(kTriangle)}}}};
    prim.update(primitiveExtras);
    d.mesh(prim);
    d.scene({d.node({{"mesh", 0}})});
    return d;
}

}  // namespace tessera::gltf_builder
