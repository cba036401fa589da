// libFuzzer target: tessera::loadGltfFromMemory on untrusted bytes. A SceneError is the expected
// way to refuse a file; a crash, a sanitizer report, a leak, any other exception escaping, a
// timeout or a loaded Scene that breaks an invariant (scene_checks.h) is a finding.
// The input format (raw JSON, raw GLB, or an assembled GLB) is described in fuzz_input.h.
#include <cstddef>
#include <cstdint>

#include "fuzz_input.h"
#include "scene_checks.h"
#include "tessera/gltf.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const tessera_fuzz::Document doc = tessera_fuzz::decodeInput(data, size);
    try {
        const tessera::Scene scene =
            tessera::loadGltfFromMemory(doc.name, doc.data, doc.size, /*baseDir=*/"", tessera_fuzz::kFuzzLimits);
        tessera_fuzz::checkScene(scene);
    } catch (const tessera::SceneError&) {
        // refused: fine
    }
    return 0;
}
