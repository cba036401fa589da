// The tessera command line: exit codes, messages, and that a failure never touches an existing output.
#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <OpenImageIO/imagebuf.h>
#include <nlohmann/json.hpp>

#include "tessera/image.h"

namespace fs = std::filesystem;

namespace {

struct Run {
    int exitCode;
    std::string out, err;
};

fs::path scratchDir() {
    // One folder per process: ctest -j runs the test cases of this file in parallel.
    const fs::path dir = fs::path(TESSERA_BINARY_DIR) / "cli_test" / std::to_string(::getpid());
    fs::create_directories(dir);
    return dir;
}

std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

Run runCli(const std::string& args) {
    const fs::path dir = scratchDir();
    const std::string command = std::string("'") + TESSERA_CLI + "' " + args + " > '" + (dir / "stdout").string() +
                                "' 2> '" + (dir / "stderr").string() + "'";
    const int status = std::system(command.c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(dir / "stdout"), slurp(dir / "stderr")};
}

}  // namespace

TEST_CASE("render with only -o draws the built-in demo scene", "[cli]") {
    const fs::path out = scratchDir() / "default.png";
    fs::remove(out);
    const Run r = runCli("render -o '" + out.string() + "' --width 160 --height 90");
    REQUIRE(r.exitCode == 0);
    const tessera::Framebuffer image = tessera::readImage(out.string());
    CHECK(image.width == 160);
    CHECK(image.height == 90);
    size_t lit = 0;
    for (size_t i = 0; i < image.rgba8.size(); i += 4)
        lit += (image.rgba8[i] | image.rgba8[i + 1] | image.rgba8[i + 2]) != 0;
    CHECK(lit > image.rgba8.size() / 4 / 4);  // the floor and the cuboids cover much of the frame
}

TEST_CASE("render --stats json reports the frame", "[cli]") {
    const fs::path out = scratchDir() / "stats.png";
    const Run r = runCli("render -o '" + out.string() + "' --width 64 --height 48 --frames 2 --threads 1 --stats json");
    REQUIRE(r.exitCode == 0);
    for (const char* key : {"\"width\": 64", "\"height\": 48", "\"threads\": 1", "\"frames\": 2", "\"median_ms\"",
                            "\"min_ms\"", "\"triangles\"", "\"fragments_shaded\"", "\"lights\": 1"})
        CHECK(r.out.find(key) != std::string::npos);
}

TEST_CASE("the built-in scene's spotlight casts shadows; --no-shadows and --shadows switch them", "[cli]") {
    const fs::path out = scratchDir() / "shadows.png";
    const auto maps = [&](const std::string& flags) {
        const Run r = runCli("render -o '" + out.string() + "' --width 96 --height 54 --stats json " + flags);
        REQUIRE(r.exitCode == 0);
        return nlohmann::json::parse(r.out)["shadow_maps"]["rendered"].get<int>();
    };
    CHECK(maps("") == 1);
    CHECK(maps("--no-shadows") == 0);
    CHECK(maps("--shadows --shadow-map 64") == 1);
    CHECK(maps("--lights rig --shadows") == 2);  // the camera rig's two directional lights
}

TEST_CASE("bad arguments exit 2 with a message", "[cli]") {
    for (const char* args :
         {"render", "render -o x.png --width 0", "render -o x.png --width abc", "render -o x.png --pow fast",
          "render -o x.png --width 12abc", "render -o x.png --height 1e3", "render -o x.png --threads 100000",
          "render -o x.png --camera 1,2", "render a.gltf b.gltf -o x.png", "render -o x.png --pow libm --rsqrt fast",
          "render -o x.png --shadow-map 8", "render -o x.png --shadow-map 9000", "render -o x.png --shadow-map 1k",
          "render -o x.png --shadows --no-shadows", "render -o x.png --camera 0,0,5,0,0,0,0,1,0,0",
          "render -o x.png --camera 0,0,5,0,0,0,0,1,0,180", "render -o x.png --camera 0,0,5,0,0,0,0,1,0,200",
          "render -o x.png --camera 0,0,nan,0,0,0", "render -o x.png --camera 1,1,1,1,1,1",
          "render -o x.png --camera 0,0,5,0,0,0,0,0,0", "render -o x.png --camera 0,5,0,0,0,0,0,1,0",
          "render -o x.png --camera 0,0,5,0,0,0,", "render -o x.png --epsilon abc", "render -o x.png --epsilon 1e-3junk",
          "render -o x.exr --srgb", "help frobnicate", "frobnicate", ""}) {
        INFO(args);
        const Run r = runCli(args);
        CHECK(r.exitCode == 2);
        CHECK(!(r.err.empty() && r.out.empty()));
    }
}

TEST_CASE("options as people type them: --name=value, --output, -h, help COMMAND, typos answered", "[cli]") {
    const fs::path out = scratchDir() / "conventions.png";
    const Run r = runCli("render --width=40 --height=20 --output='" + out.string() + "' --frames=1 --threads 1");
    REQUIRE(r.exitCode == 0);
    CHECK(r.out.find("1 frame at 40x20 on 1 thread:") != std::string::npos);  // (singular)
    CHECK(tessera::readImage(out.string()).width == 40);
    for (const char* help : {"render -h", "render --help", "help render", "help report", "help", "--help"}) {
        INFO(help);
        const Run h = runCli(help);
        CHECK(h.exitCode == 0);
        CHECK(h.out.find("tessera") != std::string::npos);
    }
    const Run typo = runCli("render -o x.png --widht 64");
    CHECK(typo.exitCode == 2);
    CHECK(typo.err.find("did you mean --width?") != std::string::npos);
    CHECK(typo.err.find("tessera render --help") != std::string::npos);
}

TEST_CASE("sRGB output (--srgb) is the IEC 61966-2-1 encoding of the linear image, tagged sRGB", "[cli]") {
    const fs::path linear = scratchDir() / "linear.exr", srgb = scratchDir() / "srgb.png";
    REQUIRE(runCli("render -o '" + linear.string() + "' --width 48 --height 27 --threads 1").exitCode == 0);
    REQUIRE(runCli("render -o '" + srgb.string() + "' --width 48 --height 27 --threads 1 --srgb").exitCode == 0);
    OIIO::ImageBuf a(linear.string()), b(srgb.string());
    REQUIRE(a.read(0, 0, true, OIIO::TypeDesc::FLOAT));
    REQUIRE(b.read(0, 0, true, OIIO::TypeDesc::UINT8));
    CHECK(b.spec().get_string_attribute("oiio:ColorSpace") == "sRGB");
    int differ = 0, lit = 0;
    for (int y = 0; y < 27; ++y)
        for (int x = 0; x < 48; ++x)
            for (int c = 0; c < 3; ++c) {
                // The curve, written here from the standard: clamp, 12.92 c or 1.055 c^(1/2.4) - 0.055, round.
                const double v = std::clamp(double(a.getchannel(x, y, 0, c)), 0.0, 1.0);
                const double e = v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1 / 2.4) - 0.055;
                const int expected = int(std::lround(e * 255));
                const int got = int(std::lround(b.getchannel(x, y, 0, c) * 255));
                differ += got != expected;
                lit += expected > 0;
            }
    CHECK(differ == 0);
    CHECK(lit > 1000);
}

TEST_CASE("an absurd output size is a usage error before the scene is read", "[cli]") {
    const fs::path dir = scratchDir();
    const Run r = runCli("render '" + (dir / "no_such_scene.gltf").string() + "' -o '" + (dir / "huge.png").string() +
                         "' --width 100000 --height 100000");
    CHECK(r.exitCode == 2);  // not 1: the missing scene is never looked at
    CHECK(r.err.find("100000x100000") != std::string::npos);
    CHECK(r.err.find("8192") != std::string::npos);
    CHECK(r.err.find("no_such_scene") == std::string::npos);
    CHECK(!fs::exists(dir / "huge.png"));
}

TEST_CASE("a missing or corrupt scene exits 1 and leaves the old output untouched", "[cli]") {
    const fs::path dir = scratchDir();
    const fs::path out = dir / "keep.png";
    {
        std::ofstream old(out, std::ios::binary);
        old << "previous image";
    }
    const fs::path corrupt = dir / "corrupt.gltf";
    {
        std::ofstream f(corrupt);
        f << "{ \"asset\": {\"version\": \"2.0\"}, \"meshes\": [ {\"primitives\": [ {\"attributes\": {\"POSITION\": "
             "7}} ]} ]";
    }
    for (const fs::path& scene : {dir / "does_not_exist.gltf", corrupt}) {
        INFO(scene.string());
        const Run r = runCli("render '" + scene.string() + "' -o '" + out.string() + "'");
        CHECK(r.exitCode == 1);
        CHECK(r.err.find(scene.filename().string()) != std::string::npos);
        CHECK(slurp(out) == "previous image");
    }
}

TEST_CASE("an output that cannot be written is a usage error found before the scene is read", "[cli]") {
    const fs::path dir = scratchDir();
    const fs::path missing = dir / "no_such_scene.gltf";  // never looked at: each run exits on its output first
    const fs::path readOnly = dir / "keep.png";
    {
        std::ofstream old(readOnly, std::ios::binary);
        old << "previous image";
    }
    fs::permissions(readOnly, fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read);
    const std::pair<fs::path, const char*> cases[] = {
        {dir / "x.xyz", "no image format"},
        {dir / "no_such_dir" / "x.png", "does not exist"},
        {readOnly, "read-only"},
        {dir, "is a folder"},
    };
    for (const auto& [out, reason] : cases) {
        INFO(out.string());
        const Run r = runCli("render '" + missing.string() + "' -o '" + out.string() + "' --width 8 --height 8");
        CHECK(r.exitCode == 2);
        CHECK(r.err.find(out.string()) != std::string::npos);
        CHECK(r.err.find(reason) != std::string::npos);
        CHECK(r.err.find("no_such_scene") == std::string::npos);
    }
    CHECK(slurp(readOnly) == "previous image");
    fs::permissions(readOnly, fs::perms::owner_write, fs::perm_options::add);  // (so that the folder can go)
}

TEST_CASE("version and help succeed", "[cli]") {
    CHECK(runCli("--version").exitCode == 0);
    CHECK(runCli("--help").exitCode == 0);
    CHECK(runCli("render --help").exitCode == 0);
}
