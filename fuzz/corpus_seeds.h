// The generated seed corpus: small glTF documents exercising each loader feature (valid ones), one
// document per validation rule (broken ones), GLB variants and the shipped scenes. Used by
// fuzz/make_corpus.cpp (which writes them into a folder for the fuzzers) and by
// tests/fuzz_regression_test.cpp (which loads them in memory). Header-only; needs nlohmann/json.
//
// Each seed is a fuzz input (see fuzz_input.h: raw JSON, raw GLB, or 0x01 JSON 0x00 BIN) with the
// outcome the loader must produce: Loads, Throws (a SceneError), or Either (not pinned down).
#pragma once
#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fuzz_input.h"

namespace tessera_fuzz {

enum class Expect { Loads, Throws, Either };

struct Seed {
    std::string name;  // file name in the corpus folder
    std::vector<unsigned char> bytes;
    Expect expect;
};

namespace seeds {

using json = nlohmann::json;
constexpr int kByte = 5120, kUByte = 5121, kShort = 5122, kUShort = 5123, kUInt = 5125, kFloat = 5126;

inline std::string base64(const std::vector<uint8_t>& data) {
    static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (size_t i = 0; i < data.size(); i += 3) {
        const uint32_t b0 = data[i], b1 = i + 1 < data.size() ? data[i + 1] : 0, b2 = i + 2 < data.size() ? data[i + 2] : 0;
        const uint32_t v = b0 << 16 | b1 << 8 | b2;
        out += table[v >> 18 & 63];
        out += table[v >> 12 & 63];
        out += i + 1 < data.size() ? table[v >> 6 & 63] : '=';
        out += i + 2 < data.size() ? table[v & 63] : '=';
    }
    return out;
}

template <class T>
void put(std::vector<uint8_t>& out, T v) {
    uint8_t b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    out.insert(out.end(), b, b + sizeof(T));
}

template <class T>
std::vector<uint8_t> bytesOf(std::initializer_list<T> values) {
    std::vector<uint8_t> out;
    for (T v : values) put(out, v);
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
        raw.insert(raw.end(), pixels.begin() + long(size_t(y) * rowBytes), pixels.begin() + long(size_t(y + 1) * rowBytes));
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

// A 4x4 baseline JPEG (stb_image_write, quality 50), for the JPEG decoder's seeds.
inline std::vector<uint8_t> jpeg4x4() {
    static const uint8_t kBytes[] = {
    0xff,0xd8,0xff,0xe0,0x00,0x10,0x4a,0x46,0x49,0x46,0x00,0x01,0x01,0x00,0x00,0x01,
    0x00,0x01,0x00,0x00,0xff,0xdb,0x00,0x84,0x00,0x10,0x0b,0x0c,0x0e,0x0c,0x0a,0x10,
    0x0e,0x0d,0x0e,0x12,0x11,0x10,0x13,0x18,0x28,0x1a,0x18,0x16,0x16,0x18,0x31,0x23,
    0x25,0x1d,0x28,0x3a,0x33,0x3d,0x3c,0x39,0x33,0x38,0x37,0x40,0x48,0x5c,0x4e,0x40,
    0x44,0x57,0x45,0x37,0x38,0x50,0x6d,0x51,0x57,0x5f,0x62,0x67,0x68,0x67,0x3e,0x4d,
    0x71,0x79,0x70,0x64,0x78,0x5c,0x65,0x67,0x63,0x01,0x11,0x12,0x12,0x18,0x15,0x18,
    0x2f,0x1a,0x1a,0x2f,0x63,0x42,0x38,0x42,0x63,0x63,0x63,0x63,0x63,0x63,0x63,0x63,
    0x63,0x63,0x63,0x63,0x63,0x63,0x63,0x63,0x63,0x63,0x63,0x63,0x63,0x63,0x63,0x63,
    0x63,0x63,0x63,0x63,0x63,0x63,0x63,0x63,0x63,0x63,0x63,0x63,0x63,0x63,0x63,0x63,
    0x63,0x63,0x63,0x63,0x63,0x63,0x63,0x63,0x63,0x63,0xff,0xc0,0x00,0x11,0x08,0x00,
    0x04,0x00,0x04,0x03,0x01,0x22,0x00,0x02,0x11,0x01,0x03,0x11,0x01,0xff,0xc4,0x01,
    0xa2,0x00,0x00,0x01,0x05,0x01,0x01,0x01,0x01,0x01,0x01,0x00,0x00,0x00,0x00,0x00,
    0x00,0x00,0x00,0x01,0x02,0x03,0x04,0x05,0x06,0x07,0x08,0x09,0x0a,0x0b,0x10,0x00,
    0x02,0x01,0x03,0x03,0x02,0x04,0x03,0x05,0x05,0x04,0x04,0x00,0x00,0x01,0x7d,0x01,
    0x02,0x03,0x00,0x04,0x11,0x05,0x12,0x21,0x31,0x41,0x06,0x13,0x51,0x61,0x07,0x22,
    0x71,0x14,0x32,0x81,0x91,0xa1,0x08,0x23,0x42,0xb1,0xc1,0x15,0x52,0xd1,0xf0,0x24,
    0x33,0x62,0x72,0x82,0x09,0x0a,0x16,0x17,0x18,0x19,0x1a,0x25,0x26,0x27,0x28,0x29,
    0x2a,0x34,0x35,0x36,0x37,0x38,0x39,0x3a,0x43,0x44,0x45,0x46,0x47,0x48,0x49,0x4a,
    0x53,0x54,0x55,0x56,0x57,0x58,0x59,0x5a,0x63,0x64,0x65,0x66,0x67,0x68,0x69,0x6a,
    0x73,0x74,0x75,0x76,0x77,0x78,0x79,0x7a,0x83,0x84,0x85,0x86,0x87,0x88,0x89,0x8a,
    0x92,0x93,0x94,0x95,0x96,0x97,0x98,0x99,0x9a,0xa2,0xa3,0xa4,0xa5,0xa6,0xa7,0xa8,
    0xa9,0xaa,0xb2,0xb3,0xb4,0xb5,0xb6,0xb7,0xb8,0xb9,0xba,0xc2,0xc3,0xc4,0xc5,0xc6,
    0xc7,0xc8,0xc9,0xca,0xd2,0xd3,0xd4,0xd5,0xd6,0xd7,0xd8,0xd9,0xda,0xe1,0xe2,0xe3,
    0xe4,0xe5,0xe6,0xe7,0xe8,0xe9,0xea,0xf1,0xf2,0xf3,0xf4,0xf5,0xf6,0xf7,0xf8,0xf9,
    0xfa,0x01,0x00,0x03,0x01,0x01,0x01,0x01,0x01,0x01,0x01,0x01,0x01,0x00,0x00,0x00,
    0x00,0x00,0x00,0x01,0x02,0x03,0x04,0x05,0x06,0x07,0x08,0x09,0x0a,0x0b,0x11,0x00,
    0x02,0x01,0x02,0x04,0x04,0x03,0x04,0x07,0x05,0x04,0x04,0x00,0x01,0x02,0x77,0x00,
    0x01,0x02,0x03,0x11,0x04,0x05,0x21,0x31,0x06,0x12,0x41,0x51,0x07,0x61,0x71,0x13,
    0x22,0x32,0x81,0x08,0x14,0x42,0x91,0xa1,0xb1,0xc1,0x09,0x23,0x33,0x52,0xf0,0x15,
    0x62,0x72,0xd1,0x0a,0x16,0x24,0x34,0xe1,0x25,0xf1,0x17,0x18,0x19,0x1a,0x26,0x27,
    0x28,0x29,0x2a,0x35,0x36,0x37,0x38,0x39,0x3a,0x43,0x44,0x45,0x46,0x47,0x48,0x49,
    0x4a,0x53,0x54,0x55,0x56,0x57,0x58,0x59,0x5a,0x63,0x64,0x65,0x66,0x67,0x68,0x69,
    0x6a,0x73,0x74,0x75,0x76,0x77,0x78,0x79,0x7a,0x82,0x83,0x84,0x85,0x86,0x87,0x88,
    0x89,0x8a,0x92,0x93,0x94,0x95,0x96,0x97,0x98,0x99,0x9a,0xa2,0xa3,0xa4,0xa5,0xa6,
    0xa7,0xa8,0xa9,0xaa,0xb2,0xb3,0xb4,0xb5,0xb6,0xb7,0xb8,0xb9,0xba,0xc2,0xc3,0xc4,
    0xc5,0xc6,0xc7,0xc8,0xc9,0xca,0xd2,0xd3,0xd4,0xd5,0xd6,0xd7,0xd8,0xd9,0xda,0xe2,
    0xe3,0xe4,0xe5,0xe6,0xe7,0xe8,0xe9,0xea,0xf2,0xf3,0xf4,0xf5,0xf6,0xf7,0xf8,0xf9,
    0xfa,0xff,0xda,0x00,0x0c,0x03,0x01,0x00,0x02,0x11,0x03,0x11,0x00,0x3f,0x00,0xcf,
    0xbb,0xb8,0x8e,0x14,0xb6,0x2d,0x65,0x6d,0x2f,0x99,0x08,0x7f,0xde,0x29,0xf9,0x06,
    0x48,0xda,0xb8,0x23,0x00,0x63,0xf9,0x9e,0xf5,0x5f,0xed,0xd0,0xff,0x00,0xd0,0x2e,
    0xc7,0xfe,0xf8,0x6f,0xfe,0x2a,0x97,0x52,0xff,0x00,0x57,0x63,0xff,0x00,0x5e,0xcb,
    0xfc,0xda,0xa8,0xd6,0xd0,0x6d,0xad,0x7b,0xbf,0xcc,0xc1,0x9f,0xff,0xd9,
    };
    return {std::begin(kBytes), std::end(kBytes)};
}

// A 24-bit bottom-up BMP.
inline std::vector<uint8_t> bmp(int w, int h) {
    const int rowBytes = (w * 3 + 3) / 4 * 4;
    const uint32_t imageSize = uint32_t(rowBytes * h), fileSize = 54 + imageSize;
    std::vector<uint8_t> out = {'B', 'M'};
    for (uint32_t v : {fileSize, 0u, 54u, 40u, uint32_t(w), uint32_t(h)}) put(out, v);
    put(out, uint16_t(1));
    put(out, uint16_t(24));
    for (uint32_t v : {0u, imageSize, 2835u, 2835u, 0u, 0u}) put(out, v);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < rowBytes; ++x) out.push_back(uint8_t(x * 37 + y * 91));
    return out;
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
    int accessor(int view, int componentType, size_t count, const char* type, json extra = json::object()) {
        json a = {{"componentType", componentType}, {"count", count}, {"type", type}};
        if (view >= 0) a["bufferView"] = view;
        a.update(extra);
        j["accessors"].push_back(a);
        return int(j["accessors"].size() - 1);
    }
    int floats(std::initializer_list<float> v, const char* type) {
        const size_t n = type[0] == 'S' ? 1 : size_t(type[3] - '0');
        return accessor(view(bytesOf<float>(v)), kFloat, v.size() / n, type);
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
    int material(json m) {
        j["materials"].push_back(m);
        return int(j["materials"].size() - 1);
    }
    int light(json l) {
        j["extensionsUsed"] = {"KHR_lights_punctual"};
        j["extensions"]["KHR_lights_punctual"]["lights"].push_back(l);
        return int(j["extensions"]["KHR_lights_punctual"]["lights"].size() - 1);
    }
    int camera(json c) {
        j["cameras"].push_back(c);
        return int(j["cameras"].size() - 1);
    }

    std::string gltfText() const {
        json d = j;
        if (!bin.empty())
            d["buffers"] = json::array(
                {{{"byteLength", bin.size()}, {"uri", "data:application/octet-stream;base64," + base64(bin)}}});
        return d.dump();
    }
    std::vector<unsigned char> gltf() const {
        const std::string t = gltfText();
        return {t.begin(), t.end()};
    }
    std::string glbJson() const {
        json d = j;
        if (!bin.empty()) d["buffers"] = json::array({{{"byteLength", bin.size()}}});
        return d.dump();
    }
    std::string binText() const { return std::string(bin.begin(), bin.end()); }
    std::vector<unsigned char> glb() const { return makeGlb(glbJson(), binText()); }
    std::vector<unsigned char> assembled() const { return assembledInput(glbJson(), binText()); }
};

const std::initializer_list<float> kTriangle = {0, 0, 0, 1, 0, 0, 0, 1, 0};
const std::initializer_list<float> kQuad = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};

inline Doc triangleDoc() {
    Doc d;
    d.mesh({{"attributes", {{"POSITION", d.floats(kTriangle, "VEC3")}}}});
    d.scene({d.node({{"mesh", 0}})});
    return d;
}

// A lit, textured, indexed quad seen by a camera: most features in one document.
inline Doc featureDoc(int indexType) {
    Doc d;
    const int pos = d.floats(kQuad, "VEC3");
    const int nrm = d.floats({0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1}, "VEC3");
    const int uv = d.floats({0, 0, 1, 0, 1, 1, 0, 1}, "VEC2");
    std::vector<uint8_t> idx;
    for (uint32_t i : {0u, 1u, 2u, 0u, 2u, 3u}) {
        if (indexType == kUByte) put(idx, uint8_t(i));
        else if (indexType == kUShort) put(idx, uint16_t(i));
        else put(idx, i);
    }
    const int ind = d.accessor(d.view(idx), indexType, 6, "SCALAR");
    std::vector<uint8_t> pixels;
    for (int i = 0; i < 4 * 4 * 4; ++i) pixels.push_back(uint8_t(i * 16));
    d.j["images"] = json::array({{{"uri", "data:image/png;base64," + base64(png(4, 4, 6, 8, pixels))}}});
    d.j["samplers"] = json::array({{{"wrapS", 33071}, {"wrapT", 33648}, {"magFilter", 9728}, {"minFilter", 9987}}});
    d.j["textures"] = json::array({{{"source", 0}, {"sampler", 0}}});
    d.material({{"pbrMetallicRoughness", {{"baseColorFactor", {0.8, 0.6, 0.4, 1}}, {"roughnessFactor", 0.3},
                                          {"baseColorTexture", {{"index", 0}}}}},
                {"emissiveFactor", {0.01, 0.02, 0.03}},
                {"doubleSided", true},
                {"extras", {{"phong", {{"ambient", {0.1, 0.1, 0.1}}, {"specular", {0.5, 0.5, 0.5}}, {"shininess", 32}}}}}});
    d.mesh({{"attributes", {{"POSITION", pos}, {"NORMAL", nrm}, {"TEXCOORD_0", uv}}}, {"indices", ind}, {"material", 0}});
    const int cam = d.camera({{"type", "perspective"}, {"perspective", {{"yfov", 0.8}, {"znear", 0.1}, {"zfar", 100}}}});
    const int l0 = d.light({{"type", "point"}, {"color", {1, 0.9, 0.8}}, {"intensity", 5}, {"range", 20},
                            {"extras", {{"phong", {{"attenuation", {1, 0.1, 0.01}}}}}}});
    const int l1 = d.light({{"type", "spot"}, {"intensity", 3}, {"spot", {{"innerConeAngle", 0.2}, {"outerConeAngle", 0.6}}}});
    const int l2 = d.light({{"type", "directional"}, {"intensity", 0.5},
                            {"extras", {{"phong", {{"ambient", {0.05, 0.05, 0.05}}, {"diffuse", {0.5, 0.5, 0.5}},
                                                   {"specular", {0.2, 0.2, 0.2}}}}}}});
    const int mesh = d.node({{"mesh", 0}, {"rotation", {0, 0.38268343, 0, 0.92387953}}});
    const int camNode = d.node({{"camera", cam}, {"translation", {0.5, 0.5, 3}}});
    const int lp = d.node({{"translation", {0, 1, 2}}, {"extensions", {{"KHR_lights_punctual", {{"light", l0}}}}}});
    const int ls = d.node({{"translation", {0, 0, 4}}, {"extensions", {{"KHR_lights_punctual", {{"light", l1}}}}}});
    const int ld = d.node({{"rotation", {-0.3826834, 0, 0, 0.9238795}}, {"extensions", {{"KHR_lights_punctual", {{"light", l2}}}}}});
    const int group = d.node({{"children", {lp, ls}}, {"scale", {1, 1, 1}}});
    d.scene({mesh, camNode, group, ld});
    return d;
}

inline std::vector<Seed> generated() {
    std::vector<Seed> out;
    auto add = [&](std::string name, std::vector<unsigned char> bytes, Expect e) {
        out.push_back({std::move(name), std::move(bytes), e});
    };
    auto text = [](const std::string& s) { return std::vector<unsigned char>(s.begin(), s.end()); };
    // Each valid document in three forms: .gltf with a data URI, raw .glb, and the assembled GLB input.
    auto all = [&](const std::string& name, const Doc& d, Expect e) {
        add(name + ".gltf", d.gltf(), e);
        add(name + ".glb", d.glb(), e);
        add(name + ".asm", d.assembled(), e);
    };

    // --- Valid documents -----------------------------------------------------------------------
    all("triangle", triangleDoc(), Expect::Loads);
    {
        Doc d;  // no scene: every root node; no material
        d.mesh({{"attributes", {{"POSITION", d.floats(kTriangle, "VEC3")}}}});
        d.node({{"mesh", 0}});
        d.node({{"mesh", 0}, {"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 2, 0, 0, 1}}});
        all("no_scene_matrix", d, Expect::Loads);
    }
    all("features_u8", featureDoc(kUByte), Expect::Loads);
    all("features_u16", featureDoc(kUShort), Expect::Loads);
    all("features_u32", featureDoc(kUInt), Expect::Loads);
    {
        Doc d;  // normalized integer attributes, interleaved (strided) positions, KHR_mesh_quantization
        std::vector<uint8_t> inter;
        for (int v = 0; v < 3; ++v) {
            for (float f : {float(v & 1), float(v >> 1), 0.0f}) put(inter, f);
            put(inter, uint32_t(0xdeadbeef));  // padding inside the stride
        }
        const int pos = d.accessor(d.view(inter, 16), kFloat, 3, "VEC3");
        const int uv = d.accessor(d.view(bytesOf<uint16_t>({0, 0, 65535, 0, 0, 65535})), kUShort, 3, "VEC2", {{"normalized", true}});
        const int nrm = d.accessor(d.view(bytesOf<int8_t>({0, 0, 127, 0, 0, 0, 127, 0, 0, 0, -128, 0}), 4), kByte, 3, "VEC3",
                                   {{"normalized", true}});
        const int qpos = d.accessor(d.view(bytesOf<int16_t>({0, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0}), 8), kShort, 3, "VEC3");
        d.j["extensionsUsed"] = {"KHR_mesh_quantization"};
        d.j["extensionsRequired"] = {"KHR_mesh_quantization"};
        d.mesh(json::array({{{"attributes", {{"POSITION", pos}, {"TEXCOORD_0", uv}, {"NORMAL", nrm}}}},
                            {{"attributes", {{"POSITION", qpos}}}}}));
        d.scene({d.node({{"mesh", 0}})});
        all("interleaved_normalized", d, Expect::Loads);
    }
    {
        Doc d;  // sparse accessors: over a bufferView (u8 indices) and over zeros (u16, u32 indices)
        const int base = d.view(bytesOf<float>(kQuad));
        const int idx8 = d.view(bytesOf<uint8_t>({1, 3}));
        const int idx16 = d.view(bytesOf<uint16_t>({0, 2}));
        const int idx32 = d.view(bytesOf<uint32_t>({1, 2}));
        const int vals = d.view(bytesOf<float>({2, 0, 0, 0, 2, 0}));
        const int p0 = d.accessor(base, kFloat, 4, "VEC3",
                                  {{"sparse", {{"count", 2}, {"indices", {{"bufferView", idx8}, {"componentType", kUByte}}},
                                               {"values", {{"bufferView", vals}}}}}});
        const int p1 = d.accessor(-1, kFloat, 3, "VEC3",
                                  {{"sparse", {{"count", 2}, {"indices", {{"bufferView", idx16}, {"componentType", kUShort}}},
                                               {"values", {{"bufferView", vals}}}}}});
        const int p2 = d.accessor(-1, kFloat, 3, "VEC3",
                                  {{"sparse", {{"count", 2}, {"indices", {{"bufferView", idx32}, {"componentType", kUInt}}},
                                               {"values", {{"bufferView", vals}, {"byteOffset", 0}}}}}});
        const int ind = d.accessor(d.view(bytesOf<uint8_t>({0, 1, 2, 0, 2, 3})), kUByte, 6, "SCALAR");
        d.mesh(json::array({{{"attributes", {{"POSITION", p0}}}, {"indices", ind}},
                            {{"attributes", {{"POSITION", p1}}}},
                            {{"attributes", {{"POSITION", p2}}}}}));
        d.scene({d.node({{"mesh", 0}})});
        all("sparse", d, Expect::Loads);
    }
    {
        Doc d = triangleDoc();  // textures: BMP and 16-bit grey PNG in data URIs, PNG in a bufferView
        std::vector<uint8_t> grey16;
        for (int i = 0; i < 3 * 2; ++i) put(grey16, uint16_t(i * 9000));
        std::vector<uint8_t> ga;
        for (int i = 0; i < 2 * 2 * 2; ++i) ga.push_back(uint8_t(i * 30));
        const int imgView = d.view(png(2, 2, 4, 8, ga, 1));
        d.j["images"] = json::array({{{"uri", "data:image/bmp;base64," + base64(bmp(3, 2))}},
                                     {{"uri", "data:image/png;base64," + base64(png(3, 2, 0, 16, grey16))}},
                                     {{"bufferView", imgView}, {"mimeType", "image/png"}}});
        d.j["samplers"] = json::array({{{"minFilter", 9728}}, {{"minFilter", 9729}, {"magFilter", 9729}}, {{"minFilter", 9984}},
                                       {{"minFilter", 9986}, {"wrapS", 10497}}});
        d.j["textures"] = json::array({{{"source", 0}, {"sampler", 0}}, {{"source", 1}, {"sampler", 1}}, {{"source", 2}, {"sampler", 2}},
                                       {{"source", 0}, {"sampler", 3}}, {{"source", 1}}});
        for (int t = 0; t < 5; ++t) d.material({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", t}}}}}});
        json prims = json::array();
        for (int m = 0; m < 5; ++m) prims.push_back({{"attributes", {{"POSITION", 0}}}, {"material", m}});
        d.j["meshes"][0]["primitives"] = prims;
        all("textures", d, Expect::Loads);
    }
    {
        Doc d = triangleDoc();  // cameras: infinite perspective, orthographic (skipped); nested TRS hierarchy
        const int c0 = d.camera({{"type", "orthographic"}, {"orthographic", {{"xmag", 1}, {"ymag", 1}, {"znear", 0.1}, {"zfar", 10}}}});
        const int c1 = d.camera({{"type", "perspective"}, {"perspective", {{"yfov", 1.0}, {"znear", 0.01}, {"aspectRatio", 1.5}}}});
        const int leaf = d.node({{"camera", c1}, {"translation", {0, 0, 5}}});
        const int mid = d.node({{"children", {leaf}}, {"rotation", {0, 0, 0.7071068, 0.7071068}}, {"scale", {2, 2, 2}}});
        const int ortho = d.node({{"camera", c0}});
        d.j["scenes"][0]["nodes"] = {0, ortho, mid};
        d.j["scenes"].push_back({{"nodes", json::array()}});
        all("cameras_hierarchy", d, Expect::Loads);
    }
    {
        Doc d = triangleDoc();  // skipped things: modes, morph targets, skins, unknown lights, extension textures
        d.j["meshes"][0]["primitives"].push_back({{"attributes", {{"POSITION", 0}}}, {"mode", 1}});
        d.j["meshes"][0]["primitives"].push_back({{"attributes", {{"POSITION", 0}}}, {"mode", 0}});
        d.j["meshes"][0]["primitives"].push_back({{"attributes", {{"POSITION", 0}}}, {"targets", {{{"POSITION", 0}}}}});
        d.j["textures"] = json::array({{{"extensions", {{"EXT_texture_webp", {{"source", 0}}}}}}});
        d.material({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}, {"texCoord", 1}}}}}});
        d.j["meshes"][0]["primitives"][0]["material"] = 0;
        const int l = d.light({{"type", "area"}});
        d.node({{"extensions", {{"KHR_lights_punctual", {{"light", l}}}}}, {"scale", {0, 0, 0}}});
        d.j["scenes"][0]["nodes"].push_back(1);
        all("skipped_features", d, Expect::Loads);
    }

    {
        Doc d = triangleDoc();  // JPEG textures: data URI and bufferView
        const int view = d.view(jpeg4x4());
        d.j["images"] = json::array({{{"uri", "data:image/jpeg;base64," + base64(jpeg4x4())}},
                                     {{"bufferView", view}, {"mimeType", "image/jpeg"}}});
        d.j["textures"] = json::array({{{"source", 0}}, {{"source", 1}}});
        d.material({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}});
        d.material({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 1}}}}}});
        d.j["meshes"][0]["primitives"][0]["material"] = 0;
        d.j["meshes"][0]["primitives"].push_back({{"attributes", {{"POSITION", 0}}}, {"material", 1}});
        all("texture_jpeg", d, Expect::Loads);
    }

    // --- Broken documents: one validation rule each --------------------------------------------
    add("empty.gltf", {}, Expect::Throws);
    add("not_object.gltf", text("[1, 2]"), Expect::Throws);
    add("truncated.gltf", text("{\"asset\": {\"version\": \"2.0\""), Expect::Throws);
    {
        std::string deep = "{\"asset\":{\"version\":\"2.0\"},\"extras\":";
        deep += std::string(200, '[') + std::string(200, ']') + "}";
        add("deep_nesting.gltf", text(deep), Expect::Throws);
    }
    // CVE-2022-3008 (wordexp command injection), traversal, absolute paths, schemes, odd percent escapes.
    int uriIndex = 0;
    for (const char* uri : {"a`echo iamhere > poc`", "../../etc/passwd", "/etc/passwd", "file:///etc/passwd",
                            "%2e%2e/secret.bin", "%!QAAAQAAA5", "sub\\..\\..\\x.bin", "missing.bin"}) {
        json j = {{"asset", {{"version", "2.0"}}}, {"images", {{{"uri", uri}}}}, {"buffers", {{{"uri", uri}, {"byteLength", 4}}}}};
        add("uri_" + std::to_string(uriIndex++) + ".gltf", text(j.dump()), Expect::Throws);
    }
    {
        Doc d = triangleDoc();  // byteLength far beyond the data URI payload (cgltf #307)
        json j = json::parse(d.gltfText());
        j["buffers"][0]["byteLength"] = 18446744073709551615ull;
        add("datauri_huge_length.gltf", text(j.dump()), Expect::Throws);
        j["buffers"][0]["byteLength"] = 6;
        j["buffers"][0]["uri"] = "data:application/octet-stream;base64,@@@@****";
        add("datauri_bad_base64.gltf", text(j.dump()), Expect::Throws);
        j["buffers"][0]["uri"] = "data:application/octet-stream,AAAA";
        add("datauri_not_base64.gltf", text(j.dump()), Expect::Throws);
    }
    auto broken = [&](const std::string& name, auto edit, Expect e = Expect::Throws) {
        Doc d = triangleDoc();
        edit(d);
        all(name, d, e);
    };
    broken("accessor_too_long", [](Doc& d) { d.j["accessors"][0]["count"] = 4; });
    broken("accessor_offset_past_view", [](Doc& d) { d.j["accessors"][0]["byteOffset"] = 4; });
    broken("accessor_offset_wraps", [](Doc& d) { d.j["accessors"][0]["byteOffset"] = 18446744073709551612ull; });
    broken("accessor_count_2_62", [](Doc& d) { d.j["accessors"][0]["count"] = 4611686018427387904ull; });
    broken("accessor_misaligned", [](Doc& d) {
        d.j["bufferViews"][0]["byteLength"] = 38;
        d.j["accessors"][0]["byteOffset"] = 2;
        d.bin.resize(40);
    });
    broken("accessor_count_zero", [](Doc& d) { d.j["accessors"][0]["count"] = 0; });
    broken("accessor_wrong_type", [](Doc& d) { d.j["accessors"][0]["type"] = "MAT4"; });
    broken("accessor_int_component", [](Doc& d) { d.j["accessors"][0]["componentType"] = 5124; });
    broken("accessor_missing", [](Doc& d) { d.j["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 7; });
    broken("view_too_long", [](Doc& d) { d.j["bufferViews"][0]["byteLength"] = 40; });
    broken("view_offset_wraps", [](Doc& d) { d.j["bufferViews"][0]["byteOffset"] = 18446744073709551600ull; });
    broken("view_missing_buffer", [](Doc& d) { d.j["bufferViews"][0]["buffer"] = 3; });
    broken("stride_small", [](Doc& d) { d.j["bufferViews"][0]["byteStride"] = 8; });
    broken("stride_odd", [](Doc& d) { d.j["bufferViews"][0]["byteStride"] = 2; });
    broken("stride_huge", [](Doc& d) { d.j["bufferViews"][0]["byteStride"] = 256; });
    broken("nan_position", [](Doc& d) {
        const float nan = std::numeric_limits<float>::quiet_NaN();
        std::memcpy(d.bin.data() + 4, &nan, 4);
    });
    broken("inf_position", [](Doc& d) {
        const float inf = std::numeric_limits<float>::infinity();
        std::memcpy(d.bin.data() + 8, &inf, 4);
    });
    broken("index_oob", [](Doc& d) {
        d.j["meshes"][0]["primitives"][0]["indices"] = d.accessor(d.view(bytesOf<uint16_t>({0, 1, 3})), kUShort, 3, "SCALAR");
    });
    broken("index_float", [](Doc& d) {
        d.j["meshes"][0]["primitives"][0]["indices"] = d.accessor(d.view(bytesOf<float>({0, 1, 2})), kFloat, 3, "SCALAR");
    });
    broken("sparse_index_oob", [](Doc& d) {
        const int idx = d.view(bytesOf<uint8_t>({0, 5}));
        const int vals = d.view(bytesOf<float>({0, 0, 0, 0, 0, 0}));
        d.j["accessors"][0]["sparse"] = {{"count", 2}, {"indices", {{"bufferView", idx}, {"componentType", kUByte}}},
                                         {"values", {{"bufferView", vals}}}};
    });
    broken("sparse_not_increasing", [](Doc& d) {
        const int idx = d.view(bytesOf<uint8_t>({1, 1}));
        const int vals = d.view(bytesOf<float>({0, 0, 0, 0, 0, 0}));
        d.j["accessors"][0]["sparse"] = {{"count", 2}, {"indices", {{"bufferView", idx}, {"componentType", kUByte}}},
                                         {"values", {{"bufferView", vals}}}};
    });
    broken("sparse_count_overflow", [](Doc& d) {
        const int idx = d.view(bytesOf<uint32_t>({0, 1}));
        const int vals = d.view(bytesOf<float>({0, 0, 0, 0, 0, 0}));
        d.j["accessors"][0]["sparse"] = {{"count", 2147483647}, {"indices", {{"bufferView", idx}, {"componentType", kUInt}}},
                                         {"values", {{"bufferView", vals}, {"byteOffset", 2147483644}}}};
    });
    broken("node_cycle", [](Doc& d) {
        d.j["nodes"][0]["children"] = {1};
        d.node({{"children", {0}}});
    });
    broken("node_self_child", [](Doc& d) { d.j["nodes"][0]["children"] = {0}; });
    broken("node_two_parents", [](Doc& d) {
        const int c = d.node(json::object());
        d.node({{"children", {c}}});
        d.j["nodes"][0]["children"] = {c};
        d.j["scenes"][0]["nodes"] = {0, 2};
    });
    broken("node_child_missing", [](Doc& d) { d.j["nodes"][0]["children"] = {9}; });
    broken("node_listed_twice", [](Doc& d) { d.j["scenes"][0]["nodes"] = {0, 0}; });
    broken("scene_missing", [](Doc& d) { d.j["scene"] = 4; });
    broken("mesh_missing", [](Doc& d) { d.j["nodes"][0]["mesh"] = 2; });
    broken("material_missing", [](Doc& d) { d.j["meshes"][0]["primitives"][0]["material"] = 3; });
    broken("camera_missing", [](Doc& d) { d.j["nodes"][0]["camera"] = 0; });
    broken("light_missing", [](Doc& d) {
        d.j["nodes"][0]["extensions"]["KHR_lights_punctual"]["light"] = 0;
    });
    broken("camera_bad_yfov", [](Doc& d) {
        d.j["nodes"][0]["camera"] = d.camera({{"type", "perspective"}, {"perspective", {{"yfov", 4.0}, {"znear", 0.1}}}});
    });
    broken("camera_zfar_below_znear", [](Doc& d) {
        d.j["nodes"][0]["camera"] = d.camera({{"type", "perspective"}, {"perspective", {{"yfov", 1.0}, {"znear", 2}, {"zfar", 1}}}});
    });
    broken("matrix_short", [](Doc& d) { d.j["nodes"][0]["matrix"] = {1, 0, 0}; });
    broken("rotation_zero", [](Doc& d) { d.j["nodes"][0]["rotation"] = {0, 0, 0, 0}; });
    broken("world_overflow", [](Doc& d) {
        const int c = d.node({{"mesh", 0}, {"scale", {1e30, 1e30, 1e30}}});
        d.j["nodes"][0] = {{"children", {c}}, {"scale", {1e30, 1e30, 1e30}}};
    });
    broken("phong_not_object", [](Doc& d) {
        d.j["meshes"][0]["primitives"][0]["material"] = d.material({{"extras", {{"phong", 3}}}});
    });
    broken("phong_bad_vec3", [](Doc& d) {
        d.j["meshes"][0]["primitives"][0]["material"] = d.material({{"extras", {{"phong", {{"diffuse", {1, "x", 2}}}}}}});
    });
    broken("base_color_short", [](Doc& d) {  // tinygltf reports it but keeps the default: a warning
        d.j["meshes"][0]["primitives"][0]["material"] = d.material({{"pbrMetallicRoughness", {{"baseColorFactor", {1, 1}}}}});
    }, Expect::Either);
    broken("texture_missing", [](Doc& d) {
        d.j["meshes"][0]["primitives"][0]["material"] = d.material({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 2}}}}}});
    });
    broken("image_view_oob", [](Doc& d) {  // tinygltf PR #512
        d.j["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", 30}, {"byteLength", 1000}});
        d.j["images"] = json::array({{{"bufferView", 1}, {"mimeType", "image/png"}}});
        d.j["textures"] = json::array({{{"source", 0}}});
        d.j["meshes"][0]["primitives"][0]["material"] = d.material({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}});
    });
    broken("image_huge_png", [](Doc& d) {
        std::vector<uint8_t> p = png(1, 1, 6, 8, {1, 2, 3, 4});
        p[16] = 0x7f;  // width 0x7f000001
        d.j["images"] = json::array({{{"uri", "data:image/png;base64," + base64(p)}}});
        d.j["textures"] = json::array({{{"source", 0}}});
        d.j["meshes"][0]["primitives"][0]["material"] = d.material({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}});
    });
    broken("image_jpeg_dht_overflow", [](Doc& d) {  // stb_image 2.27 writes past its Huffman tables
        std::vector<uint8_t> j = jpeg4x4();
        for (size_t i = 0; i + 1 < j.size(); ++i)
            if (j[i] == 0xFF && j[i + 1] == 0xC4) {
                for (size_t k = 0; k < 16; ++k) j[i + 5 + k] = 0x20;  // 16 x 32 = 512 codes
                break;
            }
        d.j["images"] = json::array({{{"uri", "data:image/jpeg;base64," + base64(j)}}});
        d.j["textures"] = json::array({{{"source", 0}}});
        d.j["meshes"][0]["primitives"][0]["material"] = d.material({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}});
    });
    broken("image_tga_refused", [](Doc& d) {  // not a glTF image format; stb_image's TGA decoder is refused
        const std::vector<uint8_t> tga = {0, 0, 2, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 1, 0, 24, 0, 10, 20, 30};
        d.j["images"] = json::array({{{"uri", "data:image/png;base64," + base64(tga)}}});
        d.j["textures"] = json::array({{{"source", 0}}});
        d.j["meshes"][0]["primitives"][0]["material"] = d.material({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}});
    });
    broken("image_bmp_bomb", [](Doc& d) {  // a 4096x4096 header on a 1x1 BMP's bytes
        std::vector<uint8_t> b = bmp(1, 1);
        b[18] = 0, b[19] = 0x10, b[22] = 0, b[23] = 0x10;
        d.j["images"] = json::array({{{"uri", "data:image/bmp;base64," + base64(b)}}});
        d.j["textures"] = json::array({{{"source", 0}}});
        d.j["meshes"][0]["primitives"][0]["material"] = d.material({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}});
    });
    broken("image_garbage", [](Doc& d) {
        d.j["images"] = json::array({{{"uri", "data:image/png;base64," + base64({1, 2, 3, 4, 5, 6, 7, 8})}}});
        d.j["textures"] = json::array({{{"source", 0}}});
        d.j["meshes"][0]["primitives"][0]["material"] = d.material({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}});
    });
    broken("sampler_bad_wrap", [](Doc& d) {
        d.j["images"] = json::array({{{"uri", "data:image/bmp;base64," + base64(bmp(1, 1))}}});
        d.j["samplers"] = json::array({{{"wrapS", 1234}}});
        d.j["textures"] = json::array({{{"source", 0}, {"sampler", 0}}});
        d.j["meshes"][0]["primitives"][0]["material"] = d.material({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}});
    });
    broken("extension_required", [](Doc& d) { d.j["extensionsRequired"] = {"KHR_draco_mesh_compression"}; });
    broken("position_missing", [](Doc& d) { d.j["meshes"][0]["primitives"][0]["attributes"] = {{"NORMAL", 0}}; });
    broken("normal_count_mismatch", [](Doc& d) {
        d.j["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = d.floats({0, 0, 1}, "VEC3");
    });
    broken("light_bad_attenuation", [](Doc& d) {
        const int l = d.light({{"type", "point"}, {"intensity", 1}});
        d.j["nodes"][0]["extensions"]["KHR_lights_punctual"]["light"] = l;
        d.j["extensions"]["KHR_lights_punctual"]["lights"][0]["extras"] = {{"phong", {{"attenuation", {1, 0}}}}};
    });

    // --- GLB container variants ----------------------------------------------------------------
    {
        const Doc d = triangleDoc();
        std::vector<unsigned char> g = d.glb();
        auto variant = [&](const std::string& name, auto edit, Expect e) {
            std::vector<unsigned char> v = g;
            edit(v);
            add(name, v, e);
        };
        auto u32at = [](std::vector<unsigned char>& v, size_t o, uint32_t x) {
            for (int i = 0; i < 4; ++i) v[o + size_t(i)] = uint8_t(x >> (8 * i));
        };
        variant("glb_version1.glb", [&](auto& v) { u32at(v, 4, 1); }, Expect::Throws);
        variant("glb_length_big.glb", [&](auto& v) { u32at(v, 8, uint32_t(v.size() + 4)); }, Expect::Throws);
        variant("glb_length_wrap.glb", [&](auto& v) { u32at(v, 12, 0xfffffff0u); }, Expect::Throws);  // tinygltf #372
        variant("glb_json_unaligned.glb", [&](auto& v) { u32at(v, 12, 5); }, Expect::Throws);
        variant("glb_json_zero.glb", [&](auto& v) { u32at(v, 12, 0); }, Expect::Throws);
        variant("glb_not_json.glb", [&](auto& v) { v[16] = 'X'; }, Expect::Throws);
        variant("glb_bin_wrap.glb", [&](auto& v) { u32at(v, 20 + (v[12] | v[13] << 8), 0xfffffffcu); }, Expect::Throws);
        variant("glb_bin_type.glb", [&](auto& v) { v[24 + (v[12] | v[13] << 8)] = 'X'; }, Expect::Throws);
        variant("glb_truncated.glb", [&](auto& v) { v.resize(v.size() - 6); }, Expect::Throws);
        variant("glb_header_only.glb", [&](auto& v) { v.resize(12); }, Expect::Throws);
        // JSON chunk padded with NULs instead of spaces: tolerated.
        std::string j = d.glbJson();
        j += '\0';
        while (j.size() % 4) j += '\0';
        add("glb_nul_padding.glb", makeGlb(j, d.binText()), Expect::Loads);
        add("glb_no_bin_chunk.glb", makeGlb(d.glbJson(), ""), Expect::Throws);  // buffers[0] has no data
        json zero = json::parse(d.glbJson());
        zero["buffers"][0]["byteLength"] = 0;  // tinygltf 2.7.0 threw std::out_of_range
        add("glb_buffer_length_zero.glb", makeGlb(zero.dump(), d.binText()), Expect::Throws);
        Doc empty;
        add("glb_empty_doc.glb", makeGlb(empty.glbJson(), ""), Expect::Loads);
        add("asm_empty_doc.asm", assembledInput(empty.glbJson(), ""), Expect::Loads);
    }
    return out;
}

}  // namespace seeds

// The generated seeds plus, when scenesDir is given, every shipped *.gltf / *.glb in it.
inline std::vector<Seed> corpusSeeds(const std::string& scenesDir = "") {
    std::vector<Seed> out = seeds::generated();
    if (!scenesDir.empty()) {
        std::error_code ec;
        std::vector<std::filesystem::path> files;
        for (const auto& e : std::filesystem::directory_iterator(scenesDir, ec))
            if (e.path().extension() == ".gltf" || e.path().extension() == ".glb") files.push_back(e.path());
        std::sort(files.begin(), files.end());
        for (const auto& f : files) {
            std::ifstream in(f, std::ios::binary);
            std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
            out.push_back({"scene_" + f.filename().string(), std::move(bytes), Expect::Loads});
        }
    }
    return out;
}

}  // namespace tessera_fuzz
