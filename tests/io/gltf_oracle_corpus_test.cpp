// The fuzz regression inputs for the validator oracle's corpus (tests/tools/gltf_oracle.sh): each
// file in fuzz/regressions/, as the fuzz targets decode it (fuzz/fuzz_input.h), goes through
// tessera::loadGltfFromMemory with the default LoadLimits, and the document and its outcome are
// written to TESSERA_GLTF_CORPUS (tests/support/gltf_corpus.h). Hidden ([.]): only the oracle runs it.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "../../fuzz/fuzz_input.h"
#include "support/gltf_corpus.h"
#include "tessera/gltf.h"
#include "tessera/scene.h"

TEST_CASE("fuzz regression inputs recorded for the validator oracle", "[.][gltf-corpus]") {
    namespace fs = std::filesystem;
    const fs::path corpus = tessera::test::gltfCorpusDir();
    REQUIRE(!corpus.empty());
    const fs::path dir = fs::path(TESSERA_SOURCE_DIR) / "fuzz" / "regressions";
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(dir))
        if (e.is_regular_file() && e.path().filename() != "README.md") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    REQUIRE(!files.empty());
    for (const fs::path& f : files) {
        std::ifstream in(f, std::ios::binary);
        const std::vector<unsigned char> bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
        const tessera_fuzz::Document doc = tessera_fuzz::decodeInput(bytes.data(), bytes.size());
        bool loaded = true;
        std::string error;
        try {
            (void)tessera::loadGltfFromMemory(doc.name, doc.data, doc.size, "");
        } catch (const tessera::SceneError& e) {
            loaded = false;
            error = e.what();
        }
        tessera::test::recordGltf(corpus, "fuzz_regression " + f.stem().string(), doc.name, doc.data, doc.size,
                                  loaded, error);
    }
}
