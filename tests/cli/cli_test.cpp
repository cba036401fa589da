// The tessera command line: exit codes, messages, and that a failure never touches an existing output.
#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imageio.h>
#include <nlohmann/json.hpp>

#include "median.h"
#include "support/forced_isa.h"
#include "support/gltf_builder.h"
#include "tessera/cpu.h"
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

TEST_CASE("files that break glTF's rules exit 1 naming the file and the JSON pointer, in one voice", "[cli]") {
    const fs::path dir = scratchDir();
    const fs::path out = dir / "keep.png";
    {
        std::ofstream old(out, std::ios::binary);
        old << "previous image";
    }
    // A triangle scene with one change each: the eight kinds of invalid file that tinygltf alone renders.
    const std::string base = R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":36,"uri":"data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}],"bufferViews":[{"buffer":0,"byteLength":36}],"accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3"}],"meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],"nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}])";
    const std::string light = R"(,"extensionsUsed":["KHR_lights_punctual"],"extensions":{"KHR_lights_punctual":{"lights":[)";
    const std::pair<std::string, const char*> cases[] = {
        {std::string(base).replace(base.find("2.0"), 3, "3.0") + "}", "/asset/version: '3.0' is not glTF 2.x"},
        {std::string(base).replace(base.find(R"("mesh":0)"), 8, R"("mesh":0.5)") + "}", "/nodes/0/mesh: is 0.5"},
        {std::string(base).replace(base.find(R"("POSITION":0)"), 12, R"("POSITION":"0")") + "}",
         "/meshes/0/primitives/0/attributes/POSITION: is \"0\""},
        {std::string(base).replace(base.find(R"("bufferView":0)"), 14, R"("bufferView":-1)") + "}",
         "/accessors/0/bufferView: -1 is negative"},
        {base + R"(,"meshes":[{"primitives":[]}]})", "/meshes/0/primitives: empty array (glTF requires at least 1)"},
        {base + light + R"({"type":"area"}]}}})", "/extensions/KHR_lights_punctual/lights/0/type: \"area\" is not one of"},
        {base + light + R"({"type":"spot","spot":{"outerConeAngle":-0.5}}]}}})",
         "/extensions/KHR_lights_punctual/lights/0/spot/outerConeAngle: -0.5 is outside"},
        {base + light + R"({"type":"spot","spot":{"innerConeAngle":0.7,"outerConeAngle":0.5}}]}}})",
         "/extensions/KHR_lights_punctual/lights/0/spot: innerConeAngle 0.7 is not less than outerConeAngle 0.5"},
        {base + ",", "invalid JSON at line 1, column "},  // nlohmann's text without its [json.exception...] tag
    };
    {
        std::ofstream(dir / "valid.gltf") << base + "}";
        const Run r = runCli("render '" + (dir / "valid.gltf").string() + "' -o '" + (dir / "valid.png").string() +
                             "' --width 32 --height 32");
        REQUIRE(r.exitCode == 0);  // the unchanged scene renders
    }
    for (const auto& [text, message] : cases) {
        const fs::path scene = dir / "invalid.gltf";
        std::ofstream(scene) << text;
        const Run r = runCli("render '" + scene.string() + "' -o '" + out.string() + "'");
        INFO(r.err);
        CHECK(r.exitCode == 1);
        CHECK(r.err.find(scene.string() + ": " + message) != std::string::npos);
        CHECK(r.err.find("json.exception") == std::string::npos);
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

TEST_CASE("quartiles: the median and the interquartile range the report quotes", "[cli]") {
    const tessera::Quartiles five = tessera::quartiles({5, 1, 4, 2, 3});
    CHECK(five.q1 == 2);
    CHECK(five.median == 3);
    CHECK(five.q3 == 4);
    const tessera::Quartiles four = tessera::quartiles({4, 1, 3, 2});  // between order statistics
    CHECK(four.q1 == 1.75);
    CHECK(four.median == 2.5);
    CHECK(four.q3 == 3.25);
    CHECK(tessera::quantile({7}, 0.25) == 7);
}

namespace {

std::vector<std::string> splitCsv(const std::string& line) {
    std::vector<std::string> fields(1);
    bool quoted = false;
    for (size_t i = 0; i < line.size(); ++i) {
        const char c = line[i];
        if (c == '"' && quoted && i + 1 < line.size() && line[i + 1] == '"')
            fields.back() += '"', ++i;
        else if (c == '"')
            quoted = !quoted;
        else if (c == ',' && !quoted)
            fields.emplace_back();
        else
            fields.back() += c;
    }
    return fields;
}

}  // namespace

// Nothing here depends on how fast a frame ran: the timings are only checked to be ordered quartiles.
TEST_CASE("report: the header, the default marked, and flags that render each variant's image", "[cli]") {
    const fs::path dir = scratchDir() / "report";
    fs::remove_all(dir);
    fs::create_directories(dir);
    // demo_spot with its spotlight casting shadows, so that the shadow-map variants run too.
    nlohmann::json gltf = nlohmann::json::parse(slurp(fs::path(TESSERA_SOURCE_DIR) / "scenes" / "demo_spot.gltf"));
    for (auto& light : gltf["extensions"]["KHR_lights_punctual"]["lights"]) light["extras"]["phong"]["shadows"] = true;
    const fs::path scene = dir / "shadowed.gltf";
    std::ofstream(scene) << gltf.dump();
    const std::string size = " --width 32 --height 18";
    const Run r = runCli("report '" + scene.string() + "' --out '" + (dir / "out").string() + "'" + size +
                         " --frames 5");
    REQUIRE(r.exitCode == 0);
    CHECK(r.err.find("frame 5/5") != std::string::npos);  // progress

    const std::string md = slurp(dir / "out" / "report.md");
    for (const char* header : {"\n- Machine: ", "\n- Instruction set: ", "\n- Resolution: 32x18\n", "\n- Threads: 2",
                               "\n- Frames: 5 timed per variant", "round robin", "q1–q3"}) {
        INFO(header);
        CHECK(md.find(header) != std::string::npos);
    }
    int defaultRows = 0;  // rows of the table of every variant marked "(default)" (the recommendation may be it too)
    const size_t everyVariant = md.find("## Every variant");
    REQUIRE(everyVariant != std::string::npos);
    for (size_t at = md.find("\n| ", everyVariant); at != std::string::npos; at = md.find("\n| ", at + 1))
        defaultRows += md.substr(at, md.find('\n', at + 1) - at).find(" (default) |") != std::string::npos;
    CHECK(defaultRows == 1);
    CHECK(md.find("| poly6 (default) | (none) |") != std::string::npos);

    std::stringstream csv(slurp(dir / "out" / "report.csv"));
    std::string line;
    REQUIRE(std::getline(csv, line));
    const std::vector<std::string> header = splitCsv(line);
    auto column = [&](const char* name) {
        const auto it = std::find(header.begin(), header.end(), name);
        REQUIRE(it != header.end());
        return size_t(it - header.begin());
    };
    const size_t variantCol = column("variant"), defaultCol = column("default"), flagsCol = column("flags"),
                 medianCol = column("median_ms"), q1Col = column("q1_ms"), q3Col = column("q3_ms"),
                 maxAbsCol = column("max_abs_8bit"), rmseCol = column("rmse_8bit");
    std::vector<std::vector<std::string>> rows;
    while (std::getline(csv, line))
        if (!line.empty()) rows.push_back(splitCsv(line));
    REQUIRE(rows.size() >= 15);  // the reference, 13 variants, 3 shadow-map sizes
    int defaults = 0;
    std::vector<std::string> names;
    for (const auto& row : rows) {
        REQUIRE(row.size() == header.size());
        names.push_back(row[variantCol]);
        if (row[defaultCol] == "1") {
            ++defaults;
            CHECK(row[variantCol] == "poly6");
            CHECK(row[flagsCol].empty());
        }
        CHECK(std::stod(row[q1Col]) <= std::stod(row[medianCol]));
        CHECK(std::stod(row[medianCol]) <= std::stod(row[q3Col]));
    }
    CHECK(defaults == 1);
    for (const char* name : {"double-reference", "float-exact", "poly6+rsqrt-exact", "poly4+rsqrt-fast",
                             "poly2+rsqrt-fast", "shadow-map-256"})
        CHECK(std::find(names.begin(), names.end(), name) != names.end());
    CHECK(rows[0][flagsCol] == "--reference");

    // The recommendation, derived again from the CSV: of the two-thread variants other than the reference,
    // those within budget (float RMS rel <= 1e-3 in every channel, 8-bit max abs <= 1); the fastest of those
    // whose q3 is below the default's q1, else the default, else the fastest; with none, "none within budget".
    {
        const size_t threadsCol = column("threads");
        const auto number = [&](const std::vector<std::string>& row, const char* name) { return std::stod(row[column(name)]); };
        const std::vector<std::string>* standard = nullptr;
        for (const auto& row : rows)
            if (row[defaultCol] == "1") standard = &row;
        REQUIRE(standard);
        std::vector<const std::vector<std::string>*> within;
        for (const auto& row : rows) {
            const double rms = std::max({number(row, "rms_rel_r"), number(row, "rms_rel_g"), number(row, "rms_rel_b")});
            if (row[threadsCol] == "2" && row[variantCol] != "double-reference" && rms <= 1e-3 &&
                std::round(number(row, "max_abs_8bit")) <= 1)
                within.push_back(&row);
        }
        const auto fastest = [&](auto keep) {
            const std::vector<std::string>* best = nullptr;
            for (const auto* row : within)
                if (keep(*row) && (!best || number(*row, "median_ms") < number(*best, "median_ms"))) best = row;
            return best;
        };
        const auto* expected = fastest([&](const auto& row) { return number(row, "q3_ms") < number(*standard, "q1_ms"); });
        if (!expected) expected = fastest([&](const auto& row) { return &row == standard; });
        if (!expected) expected = fastest([](const auto&) { return true; });
        const size_t section = md.find("## Fastest within the error budget");
        REQUIRE(section != std::string::npos);
        const size_t at = md.find("\n| shadowed | ", section);
        REQUIRE(at != std::string::npos);
        const std::string row = md.substr(at + 1, md.find('\n', at + 1) - at - 1);
        INFO(row);
        CHECK(row.find("double-reference") == std::string::npos);
        if (expected)
            CHECK(row.find("| shadowed | " + (*expected)[variantCol] + ((*expected)[defaultCol] == "1" ? " (default)" : "") +
                           " | ") == 0);
        else
            CHECK(row.find("| shadowed | none within budget; least float error: ") == 0);
    }

    // Each row's flags, given to tessera render, draw that variant's image: its error against the
    // reference's image is the one the report measured.
    const fs::path reference = dir / "reference.png";
    REQUIRE(runCli("render '" + scene.string() + "' -o '" + reference.string() + "'" + size + " --reference")
                .exitCode == 0);
    const tessera::Framebuffer referenceImage = tessera::readImage(reference.string());
    for (const auto& row : rows) {
        INFO(row[variantCol] << ": " << row[flagsCol]);
        const fs::path image = dir / "variant.png";
        const Run v = runCli("render '" + scene.string() + "' -o '" + image.string() + "'" + size + " " + row[flagsCol]);
        REQUIRE(v.exitCode == 0);
        const tessera::ImageDifference d = tessera::compareImages(tessera::readImage(image.string()), referenceImage);
        CHECK(d.maxAbs == Approx(std::stod(row[maxAbsCol])).epsilon(1e-5));  // (printed to 6 digits)
        CHECK(d.rmse == Approx(std::stod(row[rmseCol])).epsilon(1e-5).margin(1e-9));
    }
}

TEST_CASE("report --help says which scenes it uses without a SCENE argument", "[cli]") {
    const Run r = runCli("report --help");
    CHECK(r.exitCode == 0);
    CHECK(r.out.find("Without SCENE") != std::string::npos);
    CHECK(r.out.find((fs::path(TESSERA_SOURCE_DIR) / "scenes").string()) != std::string::npos);  // (a build tree)
    CHECK(r.out.find("built-in demo scene") != std::string::npos);
}

namespace {

// The report's CSV as rows of named fields.
struct Csv {
    std::vector<std::string> header;
    std::vector<std::vector<std::string>> rows;
    size_t column(const std::string& name) const {
        const auto it = std::find(header.begin(), header.end(), name);
        if (it == header.end()) throw std::runtime_error("report.csv has no column " + name);
        return size_t(it - header.begin());
    }
    double number(size_t row, const std::string& name) const { return std::stod(rows.at(row).at(column(name))); }
    size_t find(const std::string& variant) const {
        for (size_t i = 0; i < rows.size(); ++i)
            if (rows[i][column("variant")] == variant) return i;
        throw std::runtime_error("report.csv has no variant " + variant);
    }
};

Csv readCsv(const fs::path& path) {
    std::stringstream in(slurp(path));
    Csv csv;
    std::string line;
    if (std::getline(in, line)) csv.header = splitCsv(line);
    while (std::getline(in, line))
        if (!line.empty()) csv.rows.push_back(splitCsv(line));
    return csv;
}

// The RMS relative error of channel c of an EXR file against another, over the pixels where the reference
// exceeds 1e-3 (the report's definition).
double rmsRelative(const fs::path& image, const fs::path& reference, int c) {
    OIIO::ImageBuf a(image.string()), r(reference.string());
    std::vector<float> pa(size_t(a.spec().width) * a.spec().height * 4), pr(pa.size());
    REQUIRE(a.get_pixels(OIIO::ROI(0, a.spec().width, 0, a.spec().height, 0, 1, 0, 4), OIIO::TypeDesc::FLOAT,
                         pa.data()));
    REQUIRE(r.get_pixels(OIIO::ROI(0, r.spec().width, 0, r.spec().height, 0, 1, 0, 4), OIIO::TypeDesc::FLOAT,
                         pr.data()));
    double sum = 0;
    size_t lit = 0;
    for (size_t p = 0; p < pa.size() / 4; ++p) {
        const double rv = pr[4 * p + size_t(c)], av = pa[4 * p + size_t(c)];
        if (!(rv > 1e-3)) continue;
        const double x = std::abs(av - rv) / std::max(rv, 1e-3);
        sum += x * x;
        ++lit;
    }
    return lit ? std::sqrt(sum / double(lit)) : 0;
}

// The numbers after name=' in each occurrence of tag in svg.
std::vector<std::vector<double>> attributes(const std::string& svg, const std::string& tag,
                                            const std::vector<std::string>& names) {
    std::vector<std::vector<double>> out;
    for (size_t at = svg.find(tag); at != std::string::npos; at = svg.find(tag, at + 1)) {
        const std::string element = svg.substr(at, svg.find('>', at) - at);
        std::vector<double> values;
        for (const std::string& name : names) {
            const size_t v = element.find(" " + name + "='");
            REQUIRE(v != std::string::npos);
            std::stringstream s(element.substr(v + name.size() + 3));
            double x;
            while (s >> x) values.push_back(x);
        }
        out.push_back(values);
    }
    return out;
}

}  // namespace

// The float error of the linear radiance: columns that exist and agree with each other and with tessera render's
// EXR output, and the ordering the pow bounds imply. No timing is checked.
TEST_CASE("report: the float error of the linear radiance beside the 8-bit error, and plots whose labels never overlap",
          "[cli]") {
    const fs::path dir = scratchDir() / "report_float";
    fs::remove_all(dir);
    fs::create_directories(dir);
    const fs::path scene = fs::path(TESSERA_SOURCE_DIR) / "scenes" / "shininess_sweep.gltf";
    const std::string size = " --width 96 --height 54";
    const Run r = runCli("report '" + scene.string() + "' --out '" + (dir / "out").string() + "'" + size +
                         " --frames 5");
    REQUIRE(r.exitCode == 0);
    const Csv csv = readCsv(dir / "out" / "report.csv");
    REQUIRE(csv.rows.size() >= 14);
    const char* channels[] = {"r", "g", "b"};
    for (size_t i = 0; i < csv.rows.size(); ++i) {
        INFO(csv.rows[i][csv.column("variant")]);
        REQUIRE(csv.rows[i].size() == csv.header.size());
        for (const char* c : channels) {
            const std::string s = std::string("_") + c;
            const double max = csv.number(i, "max_rel" + s), rms = csv.number(i, "rms_rel" + s),
                         worst = csv.number(i, "worst1pct_rms_rel" + s);
            CHECK(rms >= 0);
            CHECK(worst >= rms);  // the worst 1 % is no better than all
            CHECK(max >= worst);
            CHECK(csv.number(i, "lit_px" + s) > 0);
        }
        CHECK(csv.number(i, "max_abs_8bit") >= 0);
        CHECK(csv.number(i, "rmse_8bit") >= 0);
    }
    const size_t reference = csv.find("double-reference"), poly6 = csv.find("poly6"), poly2 = csv.find("poly2");
    for (const char* c : channels) {
        const std::string s = std::string("_") + c;
        CHECK(csv.number(reference, "max_rel" + s) == 0);
        CHECK(csv.number(reference, "worst1pct_rms_rel" + s) == 0);
        // Non-integer shininess: the shortest polynomials (pow within 1e-2) are worse than the default's
        // (2.5e-6), in every channel.
        CHECK(csv.number(poly2, "rms_rel" + s) > csv.number(poly6, "rms_rel" + s));
        CHECK(csv.number(poly2, "max_rel" + s) > csv.number(poly6, "max_rel" + s));
    }

    // The float error is that of tessera render's EXR output with the variant's flags.
    const fs::path referenceExr = dir / "reference.exr", poly2Exr = dir / "poly2.exr";
    REQUIRE(runCli("render '" + scene.string() + "' -o '" + referenceExr.string() + "'" + size + " --reference")
                .exitCode == 0);
    REQUIRE(runCli("render '" + scene.string() + "' -o '" + poly2Exr.string() + "'" + size + " " +
                   csv.rows[poly2][csv.column("flags")])
                .exitCode == 0);
    for (int c = 0; c < 3; ++c)
        CHECK(rmsRelative(poly2Exr, referenceExr, c) ==
              Approx(csv.number(poly2, std::string("rms_rel_") + channels[c])).epsilon(1e-4));

    const std::string md = slurp(dir / "out" / "report.md");
    for (const char* text : {"## Fastest within the error budget", "| float RMS rel |", "| float worst 1 % |",
                             "| 8-bit RMSE (units) |", "reference radiance > 1e-3"}) {
        INFO(text);
        CHECK(md.find(text) != std::string::npos);
    }

    // The plot: a float and an 8-bit panel, every marker labelled, no label over another or over a marker.
    const std::string svg = slurp(dir / "out" / "shininess_sweep.svg");
    CHECK(svg.find("float: RMS relative error") != std::string::npos);
    CHECK(svg.find("8-bit: RMSE") != std::string::npos);
    const auto labels = attributes(svg, "<text class='label'", {"data-box"});
    const auto markers = attributes(svg, "<circle class='marker'", {"cx", "cy", "r"});
    CHECK(markers.size() == 2 * csv.rows.size());
    CHECK(labels.size() == markers.size());
    auto overlap = [](const std::vector<double>& a, const std::vector<double>& b) {
        return a[0] < b[0] + b[2] && b[0] < a[0] + a[2] && a[1] < b[1] + b[3] && b[1] < a[1] + a[3];
    };
    for (size_t i = 0; i < labels.size(); ++i) {
        REQUIRE(labels[i].size() == 4);
        for (size_t j = i + 1; j < labels.size(); ++j) CHECK_FALSE(overlap(labels[i], labels[j]));
        for (const auto& m : markers)
            CHECK_FALSE(overlap(labels[i], {m[0] - m[2], m[1] - m[2], 2 * m[2], 2 * m[2]}));
    }
}

TEST_CASE("render with --time poses an animated scene, and bad times and animation numbers exit 2 naming the problem", "[cli]") {
    using namespace tessera::gltf_builder;
    // A triangle moved from x = -1 to x = 1 over two seconds, seen by a camera that stays.
    Doc d;
    d.mesh({{"attributes", {{"POSITION", d.vec3(kTriangle)}}}});
    d.scene({d.node({{"mesh", 0}})});
    const int input = d.times({0, 2}), output = d.vec3({{-1, 0, 0}, {1, 0, 0}});
    d.channel(0, 0, "translation", input, output);
    const int cam = d.camera({{"type", "perspective"}, {"perspective", {{"yfov", 0.8}, {"znear", 0.1}}}});
    d.j["scenes"][0]["nodes"].push_back(d.node({{"camera", cam}, {"translation", {0.5, 0.5, 4}}}));
    const fs::path dir = scratchDir(), scene = dir / "animated.gltf";
    std::ofstream(scene) << d.gltf();
    const std::string base = "render '" + scene.string() + "' --width 64 --height 48 ";

    const auto render = [&](const std::string& options, const std::string& name) {
        const fs::path out = dir / name;
        const Run r = runCli(base + options + " -o '" + out.string() + "'");
        INFO(r.err);
        REQUIRE(r.exitCode == 0);
        return tessera::readImage(out.string()).rgba8;
    };
    const auto start = render("--time 0", "t0.png"), end = render("--time 2", "t2.png");
    CHECK(start != end);
    CHECK(render("--time -5", "before.png") == start);  // clamped to the first key
    CHECK(render("--time 7 --animation 0", "after.png") == end);
    CHECK(render("", "rest.png") != end);  // without --time the node keeps its own transform (the origin)
    const Run stats = runCli(base + "--time 1.5 --stats json -o '" + (dir / "stats.png").string() + "'");
    REQUIRE(stats.exitCode == 0);
    CHECK(nlohmann::json::parse(stats.out)["time"] == 1.5);

    for (const auto& [options, message] : std::vector<std::pair<std::string, std::string>>{
             {"--time nan", "--time: 'nan' is not a finite number"},
             {"--time inf", "--time: 'inf' is not a finite number"},
             {"--time 1s", "--time: '1s' is not a finite number"},
             {"--time 1,2", "--time takes one time in seconds, not '1,2'"},
             {"--time 1 --animation -1", "--animation must be >= 0, not -1"},
             {"--time 1 --animation 1", "--animation 1: " + scene.string() + " has 1 (0 to 0)"},
             {"--time 1 --animation x", "--animation: 'x' is not a whole number"},
             {"--animation 0", "--animation picks what --time samples: give --time too"}}) {
        INFO(options);
        const Run r = runCli(base + options + " -o '" + (dir / "bad.png").string() + "'");
        CHECK(r.exitCode == 2);
        CHECK(r.err.find(message) != std::string::npos);
    }
    const Run demo = runCli("render --width 32 --height 18 --time 1 -o '" + (dir / "demo.png").string() + "'");
    CHECK(demo.exitCode == 0);
    CHECK(demo.err.find("has no animations: --time poses nothing") != std::string::npos);
}

namespace {

// An EXR's channel names and per-channel formats, and its pixels as 32-bit words (floats as their bits).
struct ExrChannels {
    std::vector<std::string> names;
    std::vector<OIIO::TypeDesc> formats;
    int width = 0, height = 0;
    std::vector<uint32_t> words;
    int index(const std::string& name) const {
        const auto it = std::find(names.begin(), names.end(), name);
        return it == names.end() ? -1 : int(it - names.begin());
    }
    uint32_t id(const std::string& name, size_t pixel) const { return words[pixel * names.size() + size_t(index(name))]; }
    float value(const std::string& name, size_t pixel) const {
        float f;
        const uint32_t w = id(name, pixel);
        std::memcpy(&f, &w, 4);
        return f;
    }
};

ExrChannels readExr(const fs::path& path) {
    auto in = OIIO::ImageInput::open(path.string());
    REQUIRE(in);
    const OIIO::ImageSpec& spec = in->spec();
    ExrChannels e;
    e.names = spec.channelnames;
    for (int c = 0; c < spec.nchannels; ++c) e.formats.push_back(spec.channelformat(c));
    e.width = spec.width;
    e.height = spec.height;
    e.words.resize(size_t(spec.width) * size_t(spec.height) * size_t(spec.nchannels));
    REQUIRE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::UNKNOWN, e.words.data()));
    return e;
}

}  // namespace

TEST_CASE("render --aov writes named EXR channels, 32-bit unsigned ids, beside a PNG as OUT.<aov>.exr", "[cli][aov]") {
    const fs::path dir = scratchDir();
    const std::string all = "depth,depth.ndc,normal,position,instance,primitive,material";
    const std::string scene = std::string(TESSERA_SOURCE_DIR) + "/scenes/demo_spot.gltf";
    const Run r = runCli("render '" + scene + "' -o '" + (dir / "aov.exr").string() + "' --width 64 --height 48 --aov " + all);
    REQUIRE(r.exitCode == 0);
    const ExrChannels e = readExr(dir / "aov.exr");
    for (const char* name : {"R", "G", "B", "A", "Z", "depth.ndc", "N.X", "N.Y", "N.Z", "P.X", "P.Y", "P.Z"}) {
        INFO(name);
        REQUIRE(e.index(name) >= 0);
        CHECK(e.formats[size_t(e.index(name))] == OIIO::TypeDesc::FLOAT);
    }
    for (const char* name : {"instance", "primitive", "material"}) {
        INFO(name);
        REQUIRE(e.index(name) >= 0);
        CHECK(e.formats[size_t(e.index(name))] == OIIO::TypeDesc::UINT32);
    }
    size_t visible = 0, background = 0;
    for (size_t p = 0; p < size_t(e.width * e.height); ++p) {
        const bool seen = e.id("instance", p) != 0xFFFFFFFFu;
        visible += seen;
        background += !seen;
        CHECK((e.id("primitive", p) != 0xFFFFFFFFu) == seen);
        CHECK((e.id("material", p) != 0xFFFFFFFFu) == seen);
        CHECK(std::isinf(e.value("Z", p)) == !seen);
        if (!seen) continue;
        CHECK(e.value("Z", p) > 0);
        const double n = std::hypot(e.value("N.X", p), e.value("N.Y", p), e.value("N.Z", p));
        CHECK(std::abs(n - 1) < 1e-6);
    }
    CHECK(visible > 0);
    CHECK(background > 0);  // the sky above the floor

    // A PNG main output: one EXR per AOV beside it, holding that AOV's channels alone.
    const Run png = runCli("render '" + scene + "' -o '" + (dir / "aov.png").string() +
                           "' --width 64 --height 48 --aov depth,normal,instance");
    REQUIRE(png.exitCode == 0);
    CHECK(readExr(dir / "aov.depth.exr").names == std::vector<std::string>{"Z"});
    CHECK(readExr(dir / "aov.normal.exr").names == std::vector<std::string>{"N.X", "N.Y", "N.Z"});
    const ExrChannels ids = readExr(dir / "aov.instance.exr");
    REQUIRE(ids.names == std::vector<std::string>{"instance"});
    for (size_t p = 0; p < size_t(ids.width * ids.height); ++p) CHECK(ids.id("instance", p) == e.id("instance", p));
    CHECK(!fs::exists(dir / "aov.position.exr"));

    const Run bad = runCli("render -o '" + (dir / "bad.png").string() + "' --aov depth,colour");
    CHECK(bad.exitCode == 2);
    CHECK(bad.err.find("'colour' is not depth") != std::string::npos);
}

namespace {

void writeText(const fs::path& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary);
    out << text;
}

}  // namespace

TEST_CASE("render --views renders each view as a separate --camera render would, bit for bit", "[cli][views]") {
    const fs::path dir = scratchDir();
    const std::string size = " --width 64 --height 48";
    writeText(dir / "views.json", R"([
        {"eye": [3, 2, 6], "target": [0, 0.5, 0]},
        {"eye": [-4, 3, 2], "target": [0, 0, 0], "up": [0.2, 1, 0], "yfov": 60},
        {"matrix": [1, 0, 0, 0,  0, 1, 0, 0,  0, 0, 1, 0,  0, 1, 7, 1], "yfov": 50}
    ])");
    const Run r = runCli("render --views '" + (dir / "views.json").string() + "' -o '" + (dir / "v.exr").string() + "'" + size);
    REQUIRE(r.exitCode == 0);
    const char* cameras[] = {"3,2,6,0,0.5,0", "-4,3,2,0,0,0,0.2,1,0,60", "0,1,7,0,1,0,0,1,0,50"};
    for (int i = 0; i < 3; ++i) {
        INFO("view " << i);
        const fs::path single = dir / ("single" + std::to_string(i) + ".exr");
        REQUIRE(runCli(std::string("render --camera ") + cameras[i] + " -o '" + single.string() + "'" + size).exitCode == 0);
        const ExrChannels a = readExr(dir / ("v_000" + std::to_string(i) + ".exr")), b = readExr(single);
        CHECK(a.words == b.words);
    }
    CHECK(!fs::exists(dir / "v_0003.exr"));
}

TEST_CASE("render --orbit N --range I:J renders views I..J-1 of the turntable, named by their index", "[cli][views]") {
    const fs::path dir = scratchDir();
    // spheres_64 without its camera, so that the default camera is the turntable's view 0.
    nlohmann::json gltf = nlohmann::json::parse(slurp(fs::path(TESSERA_SOURCE_DIR) / "scenes/spheres_64.gltf"));
    gltf.erase("cameras");
    for (auto& node : gltf["nodes"]) node.erase("camera");
    writeText(dir / "nocamera.gltf", gltf.dump());
    const std::string size = " '" + (dir / "nocamera.gltf").string() + "' --width 48 --height 32";
    for (const char* f : {"o_0000.exr", "o_0001.exr", "o_0002.exr", "o_0003.exr", "r_0000.exr", "r_0003.exr"})
        fs::remove(dir / f);
    REQUIRE(runCli("render --orbit 4 -o '" + (dir / "o.exr").string() + "'" + size).exitCode == 0);
    const Run part = runCli("render --orbit 4 --range 1:3 -o '" + (dir / "r.exr").string() + "'" + size);
    REQUIRE(part.exitCode == 0);
    CHECK(part.out.find("2 views at 48x32") != std::string::npos);
    CHECK(!fs::exists(dir / "r_0000.exr"));
    CHECK(!fs::exists(dir / "r_0003.exr"));
    for (int i = 1; i < 3; ++i)
        CHECK(readExr(dir / ("r_000" + std::to_string(i) + ".exr")).words ==
              readExr(dir / ("o_000" + std::to_string(i) + ".exr")).words);
    CHECK(readExr(dir / "o_0001.exr").words != readExr(dir / "o_0002.exr").words);
    // View 0 is the default camera.
    REQUIRE(runCli("render -o '" + (dir / "default.exr").string() + "'" + size).exitCode == 0);
    CHECK(readExr(dir / "o_0000.exr").words == readExr(dir / "default.exr").words);
}

TEST_CASE("a bad views file or range exits non-zero naming the file and the JSON pointer, writing nothing",
          "[cli][views]") {
    const fs::path dir = scratchDir();
    const fs::path old = dir / "keep_0000.png";
    writeText(old, "not an image, but someone's file");
    const std::string views = (dir / "views.json").string();
    const struct {
        const char* json;
        const char* message;
    } cases[] = {
        {"[{\"eye\": [0, 0, 5], \"target\": [0, 0, 0]", ": is not JSON ("},
        {"{\"eye\": [0, 0, 5]}", ": /: expected an array of views"},
        {"[]", ": /: the array of views is empty"},
        {"[{\"eye\": [0, 0, 5], \"target\": [0, 0, 0]}, 7]", ": /1: expected an object"},
        {"[{\"eye\": [0, 0, 5]}]", ": /0: has no \"target\""},
        {"[{\"eye\": [0, 0, \"5\"], \"target\": [0, 0, 0]}]", ": /0/eye/2: is not a number"},
        {"[{\"eye\": [0, 0], \"target\": [0, 0, 0]}]", ": /0/eye: expected an array of 3 numbers"},
        {"[{\"eye\": [0, 0, 1e999], \"target\": [0, 0, 0]}]", ": a number is not finite in double precision"},
        {"[{\"eye\": [1, 2, 3], \"target\": [1, 2, 3]}]", ": /0/target: is the eye"},
        {"[{\"eye\": [0, 5, 0], \"target\": [0, 0, 0]}]", ": /0/up: is parallel to the view direction"},
        {"[{\"eye\": [0, 0, 5], \"target\": [0, 0, 0], \"up\": [0, 0, 0]}]", ": /0/up: is zero"},
        {"[{\"eye\": [0, 0, 5], \"target\": [0, 0, 0], \"yfov\": 180}]", ": /0/yfov: must be in (0, 180) degrees"},
        {"[{\"eye\": [0, 0, 5], \"target\": [0, 0, 0], \"fov\": 40}]", ": /0/fov: is not a member of a view"},
        {"[{\"matrix\": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 5]}]", ": /0/matrix: expected an array of 16 numbers"},
        {"[{\"matrix\": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 5, 2]}]", ": /0/matrix: is not a camera-to-world"},
        {"[{\"matrix\": [1, 0, 0, 0, 1, 0, 0, 0, 0, 0, 1, 0, 0, 0, 5, 1]}]", ": /0/matrix: has no rotation"},
        {"[{\"matrix\": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 5, 1], \"eye\": [0, 0, 1]}]",
         ": /0/eye: a view is given by a matrix or by eye and target, not both"},
    };
    for (const auto& c : cases) {
        INFO(c.json);
        writeText(views, c.json);
        const Run r = runCli("render --views '" + views + "' -o '" + (dir / "keep.png").string() + "' --width 8 --height 8");
        CHECK(r.exitCode == 1);
        CHECK(r.err.find(views + c.message) != std::string::npos);
        CHECK(slurp(old) == "not an image, but someone's file");
    }
    writeText(views, "[{\"eye\": [0, 0, 5], \"target\": [0, 0, 0]}, {\"eye\": [0, 0, 6], \"target\": [0, 0, 0]}]");
    for (const char* range : {"2:1", "0:3", "-1:1", "1", "a:b", "1:1"}) {
        INFO(range);
        const Run r = runCli("render --views '" + views + "' --range " + range + " -o '" + (dir / "keep.png").string() + "'");
        CHECK(r.exitCode == 2);
        CHECK(r.err.find("--range") != std::string::npos);
    }
    CHECK(runCli("render --orbit 0 -o '" + (dir / "keep.png").string() + "'").exitCode == 2);
    CHECK(runCli("render --orbit 2 --camera 0,0,5,0,0,0 -o '" + (dir / "keep.png").string() + "'").exitCode == 2);
    CHECK(runCli("render --range 0:1 -o '" + (dir / "keep.png").string() + "'").exitCode == 2);
    CHECK(slurp(old) == "not an image, but someone's file");
}

// With exact reciprocals (--rsqrt exact) the AVX-512 and AVX2 kernels run the same IEEE operations in the same
// order, FMA included (both have it, and the compiler fuses the same expressions), so their float images are the same
// bits. (The default's estimates differ between the two, and SSE4 and the baseline have no FMA.)
TEST_CASE("render --rsqrt exact: the AVX-512 and AVX2 kernels give bit-identical float images of every shipped scene",
          "[cli][isa]") {
    if (!tessera::cpuHas(tessera::Isa::Avx512)) {
        WARN("this CPU has no AVX-512: nothing to compare");
        return;
    }
    int scenes = 0;
    for (const auto& entry : fs::directory_iterator(fs::path(TESSERA_SOURCE_DIR) / "scenes")) {
        if (entry.path().extension() != ".gltf") continue;
        std::vector<uint32_t> images[2];  // the files' channels, as 32-bit words
        for (int i = 0; i < 2; ++i) {
            const tessera::test::ForcedIsa forced(i == 0 ? "avx512" : "avx2");
            const fs::path out = scratchDir() / (entry.path().stem().string() + (i == 0 ? ".avx512.exr" : ".avx2.exr"));
            REQUIRE(runCli("render '" + entry.path().string() + "' -o '" + out.string() +
                           "' --width 192 --height 108 --rsqrt exact").exitCode == 0);
            images[i] = readExr(out).words;
        }
        INFO(entry.path().filename().string());
        CHECK(images[0] == images[1]);
        ++scenes;
    }
    CHECK(scenes >= 11);
}
