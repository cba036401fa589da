// The corpus of the validator oracle test (tests/tools/gltf_oracle.sh): while TESSERA_GLTF_CORPUS names
// a folder, every document that a test loads through loadAndRecord (tests/io/gltf_test.cpp's loadText
// and loadBytes) with the default LoadLimits is written there, with Tessera's outcome beside it:
//
//   <test>-<hash>.gltf|.glb           the document's bytes (.glb when they start with "glTF", as the
//                                     loader decides)
//   <test>-<hash>.gltf|.glb.tessera.json  {"test", "name", "loaded": bool, "error": SceneError message}
//
// <test> is the Catch test case's name made file-safe, <hash> the FNV-1a hash of the name and the bytes,
// so a document loaded twice is written once. Without the variable this is loadGltfFromMemory alone.
#pragma once
#include <catch2/catch.hpp>

#include <cctype>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "tessera/gltf.h"
#include "tessera/scene.h"

namespace tessera::test {

// The folder named by TESSERA_GLTF_CORPUS, or empty.
inline std::filesystem::path gltfCorpusDir() {
    const char* dir = std::getenv("TESSERA_GLTF_CORPUS");
    return dir ? std::filesystem::path(dir) : std::filesystem::path();
}

inline bool isDefault(const LoadLimits& limits) {
    const LoadLimits d;
    return limits.triangles == d.triangles && limits.vertices == d.vertices && limits.textureBytes == d.textureBytes &&
           limits.documentBytes == d.documentBytes;
}

// Writes the document and its outcome (error empty: it loaded) into dir, named after label.
inline void recordGltf(const std::filesystem::path& dir, const std::string& label, const std::string& name,
                       const unsigned char* data, size_t size, bool loaded, const std::string& error) {
    uint64_t hash = 14695981039346656037ull;  // FNV-1a 64
    auto mix = [&](const unsigned char* p, size_t n) {
        for (size_t i = 0; i < n; ++i) hash = (hash ^ p[i]) * 1099511628211ull;
    };
    mix(reinterpret_cast<const unsigned char*>(name.data()), name.size());
    mix(data, size);
    std::string slug;
    for (char c : label.substr(0, 60)) slug += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(hash));
    const bool glb = size >= 4 && std::string_view(reinterpret_cast<const char*>(data), 4) == "glTF";
    const std::string file = slug + "-" + hex + (glb ? ".glb" : ".gltf");
    std::filesystem::create_directories(dir);
    std::ofstream(dir / file, std::ios::binary).write(reinterpret_cast<const char*>(data), std::streamsize(size));
    nlohmann::json outcome = {{"test", label}, {"name", name}, {"loaded", loaded}};
    if (!loaded) outcome["error"] = error;
    std::ofstream(dir / (file + ".tessera.json")) << outcome.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace)
                                                  << "\n";
}

// loadGltfFromMemory(name, data, size, "", limits), recorded as above when TESSERA_GLTF_CORPUS is set and
// limits are the defaults. A SceneError is recorded and rethrown; any other exception is not recorded.
inline Scene loadAndRecord(const std::string& name, const unsigned char* data, size_t size,
                           const LoadLimits& limits = {}) {
    const std::filesystem::path dir = gltfCorpusDir();
    // Documents over 1 MB are the resource caps' tests (a million nodes): the validator takes seconds on
    // each and has no caps to compare with.
    if (dir.empty() || !isDefault(limits) || size > (size_t(1) << 20)) return loadGltfFromMemory(name, data, size, "", limits);
    const std::string label = Catch::getResultCapture().getCurrentTestName();
    try {
        Scene scene = loadGltfFromMemory(name, data, size, "", limits);
        recordGltf(dir, label, name, data, size, true, "");
        return scene;
    } catch (const SceneError& e) {
        recordGltf(dir, label, name, data, size, false, e.what());
        throw;
    }
}

}  // namespace tessera::test
