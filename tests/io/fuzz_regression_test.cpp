// Fuzzing regressions (issue 6): every input kept in fuzz/regressions/ (crashes the fuzzers found,
// each fixed) and every generated corpus seed (fuzz/corpus_seeds.h) goes through
// tessera::loadGltfFromMemory exactly as the fuzz targets feed it (fuzz/fuzz_input.h). The
// requirement: it loads or throws tessera::SceneError, never crashes and never throws anything
// else. Seeds also have a pinned outcome: the valid documents load, the broken ones are refused.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "../../fuzz/corpus_seeds.h"
#include "../../fuzz/fuzz_input.h"
#include "support/gltf_corpus.h"
#include "tessera/gltf.h"
#include "tessera/scene.h"

namespace {

namespace fs = std::filesystem;

// true if the input loaded, false if it was refused with a SceneError (message in `error`).
bool loadsAsFuzzed(const std::vector<unsigned char>& bytes, std::string& error) {
    const tessera_fuzz::Document doc = tessera_fuzz::decodeInput(bytes.data(), bytes.size());
    try {
        const tessera::Scene scene =
            tessera::loadGltfFromMemory(doc.name, doc.data, doc.size, "", tessera_fuzz::kFuzzLimits);
        (void)scene;
        return true;
    } catch (const tessera::SceneError& e) {
        error = e.what();
        return false;
    }
}

std::vector<unsigned char> readFile(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The inputs kept in fuzz/regressions/, in name order.
std::vector<fs::path> regressionInputs() {
    const fs::path dir = fs::path(TESSERA_SOURCE_DIR) / "fuzz" / "regressions";
    REQUIRE(fs::is_directory(dir));
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(dir))
        if (e.is_regular_file() && e.path().filename() != "README.md") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    REQUIRE(!files.empty());
    return files;
}

}  // namespace

TEST_CASE("fuzz regression inputs load or throw SceneError", "[fuzz]") {
    for (const fs::path& f : regressionInputs()) {
        INFO("regression input " << f.filename().string());
        std::string error;
        bool loaded = false;
        CHECK_NOTHROW(loaded = loadsAsFuzzed(readFile(f), error));     // SceneError is caught inside
        if (!loaded) CHECK_THAT(error, Catch::StartsWith("fuzz.gl"));  // the message names the document
    }
}

TEST_CASE("fuzz corpus seeds load or are refused as expected", "[fuzz]") {
    const std::vector<tessera_fuzz::Seed> seeds =
        tessera_fuzz::corpusSeeds(std::string(TESSERA_SOURCE_DIR) + "/scenes");
    REQUIRE(seeds.size() > 100);
    size_t loads = 0, refused = 0;
    for (const tessera_fuzz::Seed& s : seeds) {
        INFO("seed " << s.name);
        std::string error;
        bool loaded = false;
        CHECK_NOTHROW(loaded = loadsAsFuzzed(s.bytes, error));
        INFO("SceneError: " << error);
        if (s.expect == tessera_fuzz::Expect::Loads) CHECK(loaded);
        if (s.expect == tessera_fuzz::Expect::Throws) CHECK(!loaded);
        ++(loaded ? loads : refused);
    }
    CHECK(loads >= 40);
    CHECK(refused >= 100);
}

// For the validator oracle's corpus (tests/tools/gltf_oracle.sh): each regression input, as the fuzz
// targets decode it, loaded with the default LoadLimits and written with its outcome to
// TESSERA_GLTF_CORPUS (tests/support/gltf_corpus.h). Hidden ([.]): only the oracle runs it.
TEST_CASE("fuzz regression inputs recorded for the validator oracle", "[.][gltf-corpus]") {
    const fs::path corpus = tessera::test::gltfCorpusDir();
    REQUIRE(!corpus.empty());
    for (const fs::path& f : regressionInputs()) {
        const std::vector<unsigned char> bytes = readFile(f);
        const tessera_fuzz::Document doc = tessera_fuzz::decodeInput(bytes.data(), bytes.size());
        std::string error;
        bool loaded = true;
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
