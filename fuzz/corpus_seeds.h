// The generated seed corpus: small glTF documents exercising each loader feature (valid ones), one
// document per validation rule (broken ones), GLB variants and the shipped scenes. Used by
// fuzz/make_corpus.cpp (which writes them into a folder for the fuzzers) and by
// tests/io/fuzz_regression_test.cpp (which loads them in memory). Header-only; the documents are built
// with tests/support/gltf_builder.h (nlohmann/json, GLM).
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

#include "../tests/support/gltf_builder.h"
#include "fuzz_input.h"

namespace tessera_fuzz {

enum class Expect { Loads, Throws, Either };

struct Seed {
    std::string name;  // file name in the corpus folder
    std::vector<unsigned char> bytes;
    Expect expect;
};

namespace seeds {

using namespace tessera::gltf_builder;

// A w x h BMP of arbitrary colours.
inline std::vector<uint8_t> patternBmp(int w, int h) {
    std::vector<std::array<uint8_t, 3>> rgb;
    for (int i = 0; i < w * h; ++i) rgb.push_back({uint8_t(i * 37), uint8_t(i * 91), uint8_t(i * 53 + 7)});
    return bmp(w, h, rgb);
}

// A lit, textured, indexed quad seen by a camera: most features in one document.
inline Doc featureDoc(int indexType) {
    Doc d;
    const int pos = d.vec3(kQuad);
    const int nrm = d.vec3({{0, 0, 1}, {0, 0, 1}, {0, 0, 1}, {0, 0, 1}});
    const int uv = d.vec2({{0, 0}, {1, 0}, {1, 1}, {0, 1}});
    std::vector<uint8_t> idx;
    for (uint32_t i : {0u, 1u, 2u, 0u, 2u, 3u}) {
        if (indexType == kUByte)
            put(idx, uint8_t(i));
        else if (indexType == kUShort)
            put(idx, uint16_t(i));
        else
            put(idx, i);
    }
    const int ind = d.accessor(d.view(idx), indexType, 6, "SCALAR");
    std::vector<uint8_t> pixels;
    for (int i = 0; i < 4 * 4 * 4; ++i) pixels.push_back(uint8_t(i * 16));
    d.j["images"] = json::array({{{"uri", "data:image/png;base64," + base64(png(4, 4, 6, 8, pixels))}}});
    d.j["samplers"] = json::array({{{"wrapS", 33071}, {"wrapT", 33648}, {"magFilter", 9728}, {"minFilter", 9987}}});
    d.j["textures"] = json::array({{{"source", 0}, {"sampler", 0}}});
    d.material(
        {{"pbrMetallicRoughness",
          {{"baseColorFactor", {0.8, 0.6, 0.4, 1}}, {"roughnessFactor", 0.3}, {"baseColorTexture", {{"index", 0}}}}},
         {"emissiveFactor", {0.01, 0.02, 0.03}},
         {"doubleSided", true},
         {"extras", {{"phong", {{"ambient", {0.1, 0.1, 0.1}}, {"specular", {0.5, 0.5, 0.5}}, {"shininess", 32}}}}}});
    d.mesh(
        {{"attributes", {{"POSITION", pos}, {"NORMAL", nrm}, {"TEXCOORD_0", uv}}}, {"indices", ind}, {"material", 0}});
    const int cam =
        d.camera({{"type", "perspective"}, {"perspective", {{"yfov", 0.8}, {"znear", 0.1}, {"zfar", 100}}}});
    const int l0 = d.light({{"type", "point"},
                            {"color", {1, 0.9, 0.8}},
                            {"intensity", 5},
                            {"range", 20},
                            {"extras", {{"phong", {{"attenuation", {1, 0.1, 0.01}}}}}}});
    const int l1 =
        d.light({{"type", "spot"}, {"intensity", 3}, {"spot", {{"innerConeAngle", 0.2}, {"outerConeAngle", 0.6}}}});
    const int l2 =
        d.light({{"type", "directional"},
                 {"intensity", 0.5},
                 {"extras",
                  {{"phong",
                    {{"ambient", {0.05, 0.05, 0.05}}, {"diffuse", {0.5, 0.5, 0.5}}, {"specular", {0.2, 0.2, 0.2}}}}}}});
    const int mesh = d.node({{"mesh", 0}, {"rotation", {0, 0.38268343, 0, 0.92387953}}});
    const int camNode = d.node({{"camera", cam}, {"translation", {0.5, 0.5, 3}}});
    const int lp = d.node({{"translation", {0, 1, 2}}, {"extensions", {{"KHR_lights_punctual", {{"light", l0}}}}}});
    const int ls = d.node({{"translation", {0, 0, 4}}, {"extensions", {{"KHR_lights_punctual", {{"light", l1}}}}}});
    const int ld = d.node(
        {{"rotation", {-0.3826834, 0, 0, 0.9238795}}, {"extensions", {{"KHR_lights_punctual", {{"light", l2}}}}}});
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
        add(name + ".gltf", text(d.gltf()), e);
        add(name + ".glb", d.glb(), e);
        add(name + ".asm", d.assembled(), e);
    };

    // --- Valid documents -----------------------------------------------------------------------
    all("triangle", triangleDoc(), Expect::Loads);
    {
        Doc d;  // no scene: every root node; no material
        d.mesh({{"attributes", {{"POSITION", d.vec3(kTriangle)}}}});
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
        const int uv = d.accessor(d.view(bytesOf<uint16_t>({0, 0, 65535, 0, 0, 65535})), kUShort, 3, "VEC2",
                                  {{"normalized", true}});
        const int nrm = d.accessor(d.view(bytesOf<int8_t>({0, 0, 127, 0, 0, 0, 127, 0, 0, 0, -128, 0}), 4), kByte, 3,
                                   "VEC3", {{"normalized", true}});
        const int qpos =
            d.accessor(d.view(bytesOf<int16_t>({0, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0}), 8), kShort, 3, "VEC3");
        d.use("KHR_mesh_quantization", true);
        d.mesh(json::array({{{"attributes", {{"POSITION", pos}, {"TEXCOORD_0", uv}, {"NORMAL", nrm}}}},
                            {{"attributes", {{"POSITION", qpos}}}}}));
        d.scene({d.node({{"mesh", 0}})});
        all("interleaved_normalized", d, Expect::Loads);
    }
    {
        Doc d;  // sparse accessors: over a bufferView (u8 indices) and over zeros (u16, u32 indices)
        const int base = d.view(bytesOf(kQuad));
        const int idx8 = d.view(bytesOf<uint8_t>({1, 3}));
        const int idx16 = d.view(bytesOf<uint16_t>({0, 2}));
        const int idx32 = d.view(bytesOf<uint32_t>({1, 2}));
        const int vals = d.view(bytesOf<float>({2, 0, 0, 0, 2, 0}));
        const int p0 = d.accessor(base, kFloat, 4, "VEC3",
                                  {{"sparse",
                                    {{"count", 2},
                                     {"indices", {{"bufferView", idx8}, {"componentType", kUByte}}},
                                     {"values", {{"bufferView", vals}}}}}});
        const int p1 = d.accessor(-1, kFloat, 3, "VEC3",
                                  {{"sparse",
                                    {{"count", 2},
                                     {"indices", {{"bufferView", idx16}, {"componentType", kUShort}}},
                                     {"values", {{"bufferView", vals}}}}}});
        const int p2 = d.accessor(-1, kFloat, 3, "VEC3",
                                  {{"sparse",
                                    {{"count", 2},
                                     {"indices", {{"bufferView", idx32}, {"componentType", kUInt}}},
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
        d.j["images"] = json::array({{{"uri", "data:image/bmp;base64," + base64(patternBmp(3, 2))}},
                                     {{"uri", "data:image/png;base64," + base64(png(3, 2, 0, 16, grey16))}},
                                     {{"bufferView", imgView}, {"mimeType", "image/png"}}});
        d.j["samplers"] = json::array({{{"minFilter", 9728}},
                                       {{"minFilter", 9729}, {"magFilter", 9729}},
                                       {{"minFilter", 9984}},
                                       {{"minFilter", 9986}, {"wrapS", 10497}}});
        d.j["textures"] = json::array({{{"source", 0}, {"sampler", 0}},
                                       {{"source", 1}, {"sampler", 1}},
                                       {{"source", 2}, {"sampler", 2}},
                                       {{"source", 0}, {"sampler", 3}},
                                       {{"source", 1}}});
        for (int t = 0; t < 5; ++t) d.material({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", t}}}}}});
        json prims = json::array();
        for (int m = 0; m < 5; ++m) prims.push_back({{"attributes", {{"POSITION", 0}}}, {"material", m}});
        d.j["meshes"][0]["primitives"] = prims;
        all("textures", d, Expect::Loads);
    }
    {
        Doc d = triangleDoc();  // cameras: infinite perspective, orthographic (skipped); nested TRS hierarchy
        const int c0 = d.camera(
            {{"type", "orthographic"}, {"orthographic", {{"xmag", 1}, {"ymag", 1}, {"znear", 0.1}, {"zfar", 10}}}});
        const int c1 = d.camera(
            {{"type", "perspective"}, {"perspective", {{"yfov", 1.0}, {"znear", 0.01}, {"aspectRatio", 1.5}}}});
        const int leaf = d.node({{"camera", c1}, {"translation", {0, 0, 5}}});
        const int mid =
            d.node({{"children", {leaf}}, {"rotation", {0, 0, 0.7071068, 0.7071068}}, {"scale", {2, 2, 2}}});
        const int ortho = d.node({{"camera", c0}});
        d.j["scenes"][0]["nodes"] = {0, ortho, mid};
        d.j["scenes"].push_back(json::object());  // a scene without nodes
        all("cameras_hierarchy", d, Expect::Loads);
    }
    {
        Doc d = triangleDoc();  // skipped things: modes, extension textures; a light without a direction
        d.j["meshes"][0]["primitives"].push_back({{"attributes", {{"POSITION", 0}}}, {"mode", 1}});
        d.j["meshes"][0]["primitives"].push_back({{"attributes", {{"POSITION", 0}}}, {"mode", 0}});
        d.j["textures"] = json::array({{{"extensions", {{"EXT_texture_webp", {{"source", 0}}}}}}});
        d.use("EXT_texture_webp");
        d.material({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}, {"texCoord", 1}}}}}});
        d.j["meshes"][0]["primitives"][0]["material"] = 0;
        const int l = d.light({{"type", "directional"}});
        d.node({{"extensions", {{"KHR_lights_punctual", {{"light", l}}}}}, {"scale", {0, 0, 0}}});
        d.j["scenes"][0]["nodes"].push_back(1);
        all("skipped_features", d, Expect::Loads);
    }

    {
        Doc d;  // posed: a morph target, its weight and the node's TRS animated (LINEAR, STEP, CUBICSPLINE)
        const int pos = d.vec3(kTriangle), delta = d.vec3({{0, 0, 0}, {1, 0, 0}, {0, 0, 0}});
        d.mesh({{"attributes", {{"POSITION", pos}}}, {"targets", {{{"POSITION", delta}}}}});
        d.scene({d.node({{"mesh", 0}})});
        const int times = d.times({0, 1}), moves = d.vec3({{0, 0, 0}, {2, 0, 0}}), weights = d.scalars({0, 1});
        const int turns = d.vec4({{0, 0, 0, 1}, {0, 0, 0.7071068f, 0.7071068f}});
        const int cubic = d.vec3({{0, 0, 0}, {1, 1, 1}, {0, 0, 0}, {0, 0, 0}, {2, 2, 2}, {0, 0, 0}});
        d.channel(0, 0, "translation", times, moves);
        d.channel(0, 0, "weights", times, weights, "STEP");
        d.channel(0, 0, "rotation", times, turns);
        d.channel(1, 0, "scale", times, cubic, "CUBICSPLINE");
        all("posed", d, Expect::Loads);
    }
    {
        Doc d;  // skinned: a triangle on one joint, whose rotation is animated
        const int pos = d.vec3(kTriangle), nor = d.vec3({{0, 0, 1}, {0, 0, 1}, {0, 0, 1}});
        const int joints = d.accessor(d.view(bytesOf(std::vector<uint8_t>(12, 0))), kUByte, 3, "VEC4");
        const int weights = d.vec4({{1, 0, 0, 0}, {1, 0, 0, 0}, {1, 0, 0, 0}});
        d.mesh({{"attributes", {{"POSITION", pos}, {"NORMAL", nor}, {"JOINTS_0", joints}, {"WEIGHTS_0", weights}}}});
        const int joint = d.node({{"translation", {0, 1, 0}}});
        d.j["skins"] = json::array({{{"joints", {joint}}, {"inverseBindMatrices", d.mat4s({glm::mat4(1.0f)})}}});
        d.scene({d.node({{"mesh", 0}, {"skin", 0}}), joint});
        const int times = d.times({0, 1}), turns = d.vec4({{0, 0, 0, 1}, {0, 0.7071068f, 0, 0.7071068f}});
        d.channel(0, joint, "rotation", times, turns);
        all("skinned", d, Expect::Loads);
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
        json j = {{"asset", {{"version", "2.0"}}},
                  {"images", {{{"uri", uri}}}},
                  {"buffers", {{{"uri", uri}, {"byteLength", 4}}}}};
        add("uri_" + std::to_string(uriIndex++) + ".gltf", text(j.dump()), Expect::Throws);
    }
    {
        Doc d = triangleDoc();  // byteLength far beyond the data URI payload (cgltf #307)
        json j = json::parse(d.gltf());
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
        d.j["meshes"][0]["primitives"][0]["indices"] =
            d.accessor(d.view(bytesOf<uint16_t>({0, 1, 3})), kUShort, 3, "SCALAR");
    });
    broken("index_float", [](Doc& d) {
        d.j["meshes"][0]["primitives"][0]["indices"] =
            d.accessor(d.view(bytesOf<float>({0, 1, 2})), kFloat, 3, "SCALAR");
    });
    broken("sparse_index_oob", [](Doc& d) {
        const int idx = d.view(bytesOf<uint8_t>({0, 5}));
        const int vals = d.view(bytesOf<float>({0, 0, 0, 0, 0, 0}));
        d.j["accessors"][0]["sparse"] = {{"count", 2},
                                         {"indices", {{"bufferView", idx}, {"componentType", kUByte}}},
                                         {"values", {{"bufferView", vals}}}};
    });
    broken("sparse_not_increasing", [](Doc& d) {
        const int idx = d.view(bytesOf<uint8_t>({1, 1}));
        const int vals = d.view(bytesOf<float>({0, 0, 0, 0, 0, 0}));
        d.j["accessors"][0]["sparse"] = {{"count", 2},
                                         {"indices", {{"bufferView", idx}, {"componentType", kUByte}}},
                                         {"values", {{"bufferView", vals}}}};
    });
    broken("sparse_count_overflow", [](Doc& d) {
        const int idx = d.view(bytesOf<uint32_t>({0, 1}));
        const int vals = d.view(bytesOf<float>({0, 0, 0, 0, 0, 0}));
        d.j["accessors"][0]["sparse"] = {{"count", 2147483647},
                                         {"indices", {{"bufferView", idx}, {"componentType", kUInt}}},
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
    broken("light_missing", [](Doc& d) { d.j["nodes"][0]["extensions"]["KHR_lights_punctual"]["light"] = 0; });
    broken("camera_bad_yfov", [](Doc& d) {
        d.j["nodes"][0]["camera"] =
            d.camera({{"type", "perspective"}, {"perspective", {{"yfov", 4.0}, {"znear", 0.1}}}});
    });
    broken("camera_zfar_below_znear", [](Doc& d) {
        d.j["nodes"][0]["camera"] =
            d.camera({{"type", "perspective"}, {"perspective", {{"yfov", 1.0}, {"znear", 2}, {"zfar", 1}}}});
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
        d.j["meshes"][0]["primitives"][0]["material"] =
            d.material({{"extras", {{"phong", {{"diffuse", {1, "x", 2}}}}}}});
    });
    broken(
        "base_color_short",
        [](Doc& d) {  // tinygltf reports it but keeps the default: a warning
            d.j["meshes"][0]["primitives"][0]["material"] =
                d.material({{"pbrMetallicRoughness", {{"baseColorFactor", {1, 1}}}}});
        },
        Expect::Either);
    broken("texture_missing", [](Doc& d) {
        d.j["meshes"][0]["primitives"][0]["material"] =
            d.material({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 2}}}}}});
    });
    broken("image_view_oob", [](Doc& d) {  // tinygltf PR #512
        d.j["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", 30}, {"byteLength", 1000}});
        d.j["images"] = json::array({{{"bufferView", 1}, {"mimeType", "image/png"}}});
        d.j["textures"] = json::array({{{"source", 0}}});
        d.j["meshes"][0]["primitives"][0]["material"] =
            d.material({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}});
    });
    broken("image_huge_png", [](Doc& d) {
        std::vector<uint8_t> p = png(1, 1, 6, 8, {1, 2, 3, 4});
        p[16] = 0x7f;  // width 0x7f000001
        d.j["images"] = json::array({{{"uri", "data:image/png;base64," + base64(p)}}});
        d.j["textures"] = json::array({{{"source", 0}}});
        d.j["meshes"][0]["primitives"][0]["material"] =
            d.material({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}});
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
        d.j["meshes"][0]["primitives"][0]["material"] =
            d.material({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}});
    });
    broken("image_tga_refused", [](Doc& d) {  // not a glTF image format; stb_image's TGA decoder is refused
        const std::vector<uint8_t> tga = {0, 0, 2, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 1, 0, 24, 0, 10, 20, 30};
        d.j["images"] = json::array({{{"uri", "data:image/png;base64," + base64(tga)}}});
        d.j["textures"] = json::array({{{"source", 0}}});
        d.j["meshes"][0]["primitives"][0]["material"] =
            d.material({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}});
    });
    broken("image_bmp_bomb", [](Doc& d) {  // a 4096x4096 header on a 1x1 BMP's bytes
        std::vector<uint8_t> b = patternBmp(1, 1);
        b[18] = 0, b[19] = 0x10, b[22] = 0, b[23] = 0x10;
        d.j["images"] = json::array({{{"uri", "data:image/bmp;base64," + base64(b)}}});
        d.j["textures"] = json::array({{{"source", 0}}});
        d.j["meshes"][0]["primitives"][0]["material"] =
            d.material({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}});
    });
    broken("image_jpeg_too_wide", [](Doc& d) {  // 40000x1 in the frame header: refused before decoding
        std::vector<uint8_t> j = jpeg4x4();
        for (size_t i = 0; i + 8 < j.size(); ++i)
            if (j[i] == 0xFF && j[i + 1] == 0xC0) {
                j[i + 5] = 0, j[i + 6] = 1, j[i + 7] = 0x9C, j[i + 8] = 0x40;
                break;
            }
        d.j["images"] = json::array({{{"uri", "data:image/jpeg;base64," + base64(j)}}});
        d.j["textures"] = json::array({{{"source", 0}}});
        d.j["meshes"][0]["primitives"][0]["material"] =
            d.material({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}});
    });
    broken("instanced_triangles_over_limit", [](Doc& d) {  // 100 nodes x 2^20 / 3 triangles > 2^25
        d.j["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = d.accessor(-1, kFloat, 1 << 20, "VEC3");
        for (int i = 0; i < 100; ++i) d.j["scenes"][0]["nodes"].push_back(d.node({{"mesh", 0}}));
    });
    broken("image_garbage", [](Doc& d) {
        d.j["images"] = json::array({{{"uri", "data:image/png;base64," + base64({1, 2, 3, 4, 5, 6, 7, 8})}}});
        d.j["textures"] = json::array({{{"source", 0}}});
        d.j["meshes"][0]["primitives"][0]["material"] =
            d.material({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}});
    });
    broken("sampler_bad_wrap", [](Doc& d) {
        d.j["images"] = json::array({{{"uri", "data:image/bmp;base64," + base64(patternBmp(1, 1))}}});
        d.j["samplers"] = json::array({{{"wrapS", 1234}}});
        d.j["textures"] = json::array({{{"source", 0}, {"sampler", 0}}});
        d.j["meshes"][0]["primitives"][0]["material"] =
            d.material({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}});
    });
    broken("extension_required", [](Doc& d) { d.use("KHR_draco_mesh_compression", true); });
    broken("position_missing", [](Doc& d) { d.j["meshes"][0]["primitives"][0]["attributes"] = {{"NORMAL", 0}}; });
    broken("normal_count_mismatch", [](Doc& d) {
        d.j["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = d.vec3({{0, 0, 1}});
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
        variant(
            "glb_version1.glb", [&](auto& v) { u32at(v, 4, 1); }, Expect::Throws);
        variant(
            "glb_length_big.glb", [&](auto& v) { u32at(v, 8, uint32_t(v.size() + 4)); }, Expect::Throws);
        variant(
            "glb_length_wrap.glb", [&](auto& v) { u32at(v, 12, 0xfffffff0u); }, Expect::Throws);  // tinygltf #372
        variant(
            "glb_json_unaligned.glb", [&](auto& v) { u32at(v, 12, 5); }, Expect::Throws);
        variant(
            "glb_json_zero.glb", [&](auto& v) { u32at(v, 12, 0); }, Expect::Throws);
        variant(
            "glb_not_json.glb", [&](auto& v) { v[16] = 'X'; }, Expect::Throws);
        variant(
            "glb_bin_wrap.glb", [&](auto& v) { u32at(v, 20 + (v[12] | v[13] << 8), 0xfffffffcu); }, Expect::Throws);
        variant(
            "glb_bin_type.glb", [&](auto& v) { v[24 + (v[12] | v[13] << 8)] = 'X'; }, Expect::Throws);
        variant(
            "glb_truncated.glb", [&](auto& v) { v.resize(v.size() - 6); }, Expect::Throws);
        variant(
            "glb_header_only.glb", [&](auto& v) { v.resize(12); }, Expect::Throws);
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
