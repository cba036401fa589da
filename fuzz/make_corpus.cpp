// Writes the seed corpus (corpus_seeds.h, plus seeds that need stb_image_write) into a folder:
//   tessera-fuzz-make-corpus OUT_DIR [SCENES_DIR]
// then loads every seed once and reports how many load and how many are refused, flagging any
// seed whose outcome differs from the expected one (tests/io/fuzz_regression_test.cpp enforces it).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <stb/stb_image_write.h>

#include "corpus_seeds.h"
#include "tessera/gltf.h"

namespace {

using namespace tessera_fuzz;
using seeds::json;

void appendBytes(void* context, void* data, int size) {
    auto* out = static_cast<std::vector<uint8_t>*>(context);
    const auto* p = static_cast<const uint8_t*>(data);
    out->insert(out->end(), p, p + size);
}

// A triangle textured with an image encoded by stb_image_write (JPEG, TGA, compressed PNG).
Seed encodedTexture(const char* format) {
    const int w = 8, h = 8, comp = 3;
    std::vector<uint8_t> pixels(size_t(w * h * comp));
    for (size_t i = 0; i < pixels.size(); ++i) pixels[i] = uint8_t(i * 29 + i / 7);
    std::vector<uint8_t> encoded;
    const std::string f = format;
    std::string mime = "image/png";
    if (f == "jpg") {
        stbi_write_jpg_to_func(appendBytes, &encoded, w, h, comp, pixels.data(), 90);
        mime = "image/jpeg";
    } else if (f == "tga") {
        stbi_write_tga_to_func(appendBytes, &encoded, w, h, comp, pixels.data());
        mime = "image/png";  // tinygltf accepts only a few MIME types in data URIs; stb sniffs the format
    } else {
        stbi_write_png_to_func(appendBytes, &encoded, w, h, comp, pixels.data(), w * comp);
    }
    seeds::Doc d = seeds::triangleDoc();
    d.j["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"] = d.vec2({{0, 0}, {1, 0}, {0, 1}});
    const int view = d.view(encoded);
    d.j["images"] = json::array(
        {{{"uri", "data:" + mime + ";base64," + seeds::base64(encoded)}}, {{"bufferView", view}, {"mimeType", mime}}});
    d.j["textures"] = json::array({{{"source", 0}}, {{"source", 1}}});
    d.material({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}});
    d.material({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 1}}}}}});
    d.j["meshes"][0]["primitives"][0]["material"] = 0;
    d.j["meshes"][0]["primitives"].push_back(d.j["meshes"][0]["primitives"][0]);
    d.j["meshes"][0]["primitives"][1]["material"] = 1;
    // TGA is not a glTF image format: the loader refuses it (stb_image would decode it).
    return {std::string("texture_") + format + ".asm", d.assembled(), f == "tga" ? Expect::Throws : Expect::Loads};
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2 || argc > 3) {
        std::fprintf(stderr, "usage: %s OUT_DIR [SCENES_DIR]\n", argv[0]);
        return 2;
    }
    const std::filesystem::path dir = argv[1];
    std::filesystem::create_directories(dir);
    std::vector<Seed> all = corpusSeeds(argc == 3 ? argv[2] : "");
    for (const char* f : {"jpg", "tga", "png"}) all.push_back(encodedTexture(f));

    int loads = 0, throws = 0, unexpected = 0;
    for (const Seed& s : all) {
        std::ofstream(dir / s.name, std::ios::binary)
            .write(reinterpret_cast<const char*>(s.bytes.data()), std::streamsize(s.bytes.size()));
        const Document doc = decodeInput(s.bytes.data(), s.bytes.size());
        bool loaded = false;
        std::string error;
        try {
            (void)tessera::loadGltfFromMemory(doc.name, doc.data, doc.size, "", kFuzzLimits);
            loaded = true;
        } catch (const tessera::SceneError& e) {
            error = e.what();
        }
        ++(loaded ? loads : throws);
        if ((s.expect == Expect::Loads && !loaded) || (s.expect == Expect::Throws && loaded)) {
            ++unexpected;
            std::fprintf(stderr, "unexpected: %s %s %s\n", s.name.c_str(), loaded ? "loaded" : "threw:", error.c_str());
        }
    }
    std::printf("%zu seeds written to %s: %d load, %d are refused, %d unexpected\n", all.size(), dir.c_str(), loads,
                throws, unexpected);
    return unexpected ? 1 : 0;
}
