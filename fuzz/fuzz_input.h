// How a fuzz input becomes a document for tessera::loadGltfFromMemory. Shared by the fuzz targets
// and tests/io/fuzz_regression_test.cpp, so that a saved crash input replays exactly as it was fuzzed.
//
// The first byte decides:
//   "glTF..."        a raw GLB container, passed through unchanged (header and chunk fuzzing);
//   0x01 JSON 0x00 BIN  a well-formed GLB is assembled from the JSON text (up to the first NUL) and
//                    the BIN payload (the rest; no BIN chunk when it is empty), both padded to 4 bytes,
//                    so mutations reach the JSON and the binary buffer without breaking the container;
//   anything else    glTF JSON text, passed through unchanged.
#pragma once
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "tessera/gltf.h"

namespace tessera_fuzz {

inline constexpr unsigned char kAssembledGlb = 0x01;

// The loader's limits while fuzzing, scaled to -timeout=10 under ASan and -rss_limit_mb=2048: the
// defaults allow 2^25 instanced vertices, seconds of work even in a release build, and the fuzzer
// finds such inputs within minutes.
inline constexpr tessera::LoadLimits kFuzzLimits{.triangles = 1 << 18, .vertices = 1 << 18, .textureBytes = 256 << 20};

struct Document {
    std::string name;                  // "fuzz.glb" or "fuzz.gltf" (only used in messages)
    std::vector<unsigned char> owned;  // the assembled GLB, when one was built
    const unsigned char* data = nullptr;
    size_t size = 0;
};

inline void appendU32(std::vector<unsigned char>& out, uint32_t v) {
    for (int i = 0; i < 4; ++i) out.push_back(static_cast<unsigned char>(v >> (8 * i)));
}

// A GLB container holding json (padded with spaces) and bin (padded with zeros; omitted when empty).
inline std::vector<unsigned char> makeGlb(std::string_view json, std::string_view bin) {
    const size_t jsonPadded = (json.size() + 3) & ~size_t(3);
    const size_t binPadded = (bin.size() + 3) & ~size_t(3);
    const size_t total = 12 + 8 + jsonPadded + (bin.empty() ? 0 : 8 + binPadded);
    std::vector<unsigned char> out;
    out.reserve(total);
    out.insert(out.end(), {'g', 'l', 'T', 'F'});
    appendU32(out, 2);
    appendU32(out, uint32_t(total));
    appendU32(out, uint32_t(jsonPadded));
    appendU32(out, 0x4E4F534Au);  // "JSON"
    out.insert(out.end(), json.begin(), json.end());
    out.resize(out.size() + (jsonPadded - json.size()), ' ');
    if (!bin.empty()) {
        appendU32(out, uint32_t(binPadded));
        appendU32(out, 0x004E4942u);  // "BIN\0"
        out.insert(out.end(), bin.begin(), bin.end());
        out.resize(out.size() + (binPadded - bin.size()), 0);
    }
    return out;
}

// The structured-mode fuzz input that assembles to makeGlb(json, bin).
inline std::vector<unsigned char> assembledInput(std::string_view json, std::string_view bin) {
    std::vector<unsigned char> out;
    out.push_back(kAssembledGlb);
    out.insert(out.end(), json.begin(), json.end());
    out.push_back(0);
    out.insert(out.end(), bin.begin(), bin.end());
    return out;
}

inline Document decodeInput(const unsigned char* data, size_t size) {
    Document doc;
    if (size > 0 && data[0] == kAssembledGlb) {
        const char* text = reinterpret_cast<const char*>(data) + 1;
        const size_t rest = size - 1;
        const void* nul = std::memchr(text, 0, rest);
        const size_t jsonSize = nul ? size_t(static_cast<const char*>(nul) - text) : rest;
        const std::string_view json(text, jsonSize);
        const std::string_view bin =
            nul ? std::string_view(text + jsonSize + 1, rest - jsonSize - 1) : std::string_view();
        doc.owned = makeGlb(json, bin);
        doc.name = "fuzz.glb";
        doc.data = doc.owned.data();
        doc.size = doc.owned.size();
        return doc;
    }
    doc.name = size >= 4 && std::memcmp(data, "glTF", 4) == 0 ? "fuzz.glb" : "fuzz.gltf";
    doc.data = data;
    doc.size = size;
    return doc;
}

}  // namespace tessera_fuzz
