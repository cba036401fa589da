// glTF loader: every expectation is derived by hand from the glTF spec and
// docs/scene-and-lighting.md, never from saved loader output.
#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "support/gltf_builder.h"
#include "support/gltf_corpus.h"
#include "support/vec_checks.h"
#include "tessera/gltf.h"
#include "tessera/scene.h"
#include "tessera/detail/vertex.h"  // triangleCount

using namespace tessera;
using namespace tessera::gltf_builder;
namespace fs = std::filesystem;

namespace {

const double kSqrtHalf = std::sqrt(0.5);

// loadGltfFromMemory, recorded for the validator oracle when TESSERA_GLTF_CORPUS is set (support/gltf_corpus.h).
Scene loadText(const std::string& text, const std::string& name = "test.gltf", const LoadLimits& limits = {}) {
    const auto* data = reinterpret_cast<const unsigned char*>(text.data());
    return tessera::test::loadAndRecord(name, data, text.size(), limits);
}
Scene loadBytes(const std::vector<uint8_t>& bytes, const std::string& name = "test.glb") {
    return tessera::test::loadAndRecord(name, bytes.data(), bytes.size());
}

// The SceneError message of f, or "<no error>".
std::string errorOf(const std::function<void()>& f) {
    try {
        f();
    } catch (const SceneError& e) {
        return e.what();
    }
    return "<no error>";
}

// Checks that message is an error containing every part.
void expect(const std::string& message, std::initializer_list<std::string> parts) {
    INFO(message);
    CHECK(message != "<no error>");
    for (const std::string& p : parts) CHECK_THAT(message, Catch::Contains(p));
}

// A fresh directory under the system temp dir, removed afterwards.
struct TempDir {
    fs::path path;
    TempDir() {
        std::random_device rd;
        path = fs::temp_directory_path() / ("tessera-gltf-test-" + std::to_string(rd()) + std::to_string(rd()));
        fs::create_directories(path);
    }
    ~TempDir() {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
    fs::path write(const std::string& name, const std::string& text) const {
        std::ofstream(path / name, std::ios::binary) << text;
        return path / name;
    }
    fs::path write(const std::string& name, const std::vector<uint8_t>& bytes) const {
        std::ofstream(path / name, std::ios::binary)
            .write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
        return path / name;
    }
};

float srgb(int v) {
    const double c = v / 255.0;
    return float(c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4));
}

using tessera::test::checkVec;

glm::dvec3 apply(const glm::mat4& m, glm::vec3 p) { return glm::dvec3(glm::dmat4(m) * glm::dvec4(glm::dvec3(p), 1.0)); }

}  // namespace

TEST_CASE("minimal triangle: geometry, identity instance, glTF default material", "[gltf]") {
    const Scene s = loadText(triangleDoc().gltf(), "tri.gltf");
    CHECK(s.name == "tri.gltf");
    REQUIRE(s.geometries.size() == 1);
    REQUIRE(s.instances.size() == 1);
    CHECK(s.warnings.empty());
    const Geometry& g = s.geometries[0];
    REQUIRE(g.positions.size() == 3);
    CHECK(g.positions[1] == glm::vec3(1, 0, 0));
    CHECK(g.normals.empty());  // flat face normals
    CHECK(g.uvs.empty());
    CHECK(g.indices.empty());
    CHECK(s.instances[0].worldFromModel == glm::mat4(1.0f));
    // No material: glTF's default (baseColor 1, roughness 1) through the Phong table.
    REQUIRE(s.materials.size() == 1);
    const Material& m = s.materials[s.instances[0].material];
    CHECK(m.diffuse == glm::vec3(1.0f));
    CHECK(m.ambient == glm::vec3(1.0f));
    CHECK(m.specular == glm::vec3(0.0f));  // (1 - 1) * 0.5
    CHECK(m.shininess == 1.0f);            // 2/1 - 2 = 0, clamped to 1
    CHECK(m.emissive == glm::vec3(0.0f));
    CHECK_FALSE(m.doubleSided);
    CHECK(m.baseColorTexture.index == -1);
    CHECK_FALSE(s.camera.has_value());
    CHECK(s.lights.empty());
}

TEST_CASE("normals, TEXCOORD_0 and u8/u16/u32 indices", "[gltf]") {
    const std::vector<uint32_t> quadIndices = {0, 1, 2, 0, 2, 3};
    for (int type : {kUByte, kUShort, kUInt}) {
        DYNAMIC_SECTION("componentType " << type) {
            Doc d;
            int idx = -1;
            if (type == kUByte) idx = d.indices(std::vector<uint8_t>(quadIndices.begin(), quadIndices.end()), type);
            if (type == kUShort) idx = d.indices(std::vector<uint16_t>(quadIndices.begin(), quadIndices.end()), type);
            if (type == kUInt) idx = d.indices(quadIndices, type);
            const std::vector<glm::vec3> normals(4, glm::vec3(0, 0, 1));
            const std::vector<glm::vec2> uvs = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
            d.mesh({{"attributes",
                     {{"POSITION", d.vec3(kQuad)}, {"NORMAL", d.vec3(normals)}, {"TEXCOORD_0", d.vec2(uvs)}}},
                    {"indices", idx}});
            d.scene({d.node({{"mesh", 0}})});
            const Scene s = loadText(d.gltf());
            REQUIRE(s.geometries.size() == 1);
            const Geometry& g = s.geometries[0];
            CHECK(g.indices == quadIndices);
            CHECK(g.normals == normals);
            CHECK(g.uvs == uvs);
            const auto draws = sceneDraws(s);
            REQUIRE(draws.size() == 1);
            CHECK(triangleCount(draws[0].mesh) == 2);
        }
    }
}

TEST_CASE("normalized integer TEXCOORD_0 and interleaved (strided) attributes", "[gltf]") {
    Doc d;
    // Interleaved: position (12 bytes) + pad (4) per vertex, stride 16.
    std::vector<uint8_t> inter;
    for (const auto& p : kTriangle) {
        const float f[4] = {p.x, p.y, p.z, 99.0f};
        inter.insert(inter.end(), reinterpret_cast<const uint8_t*>(f), reinterpret_cast<const uint8_t*>(f) + 16);
    }
    const int pos = d.accessor(d.view(inter, 16), kFloat, 3, "VEC3");
    const std::vector<uint8_t> uv8 = {0, 0, 0, 0, 255, 0, 0, 0, 0, 51, 0, 0};  // u8 normalized VEC2, stride 4 (padded)
    const int uv = d.accessor(d.view(uv8, 4), kUByte, 3, "VEC2");
    d.j["accessors"][uv]["normalized"] = true;
    d.mesh({{"attributes", {{"POSITION", pos}, {"TEXCOORD_0", uv}}}});
    d.scene({d.node({{"mesh", 0}})});
    const Scene s = loadText(d.gltf());
    const Geometry& g = s.geometries.at(0);
    CHECK(g.positions == kTriangle);
    REQUIRE(g.uvs.size() == 3);
    CHECK(g.uvs[0] == glm::vec2(0, 0));
    CHECK(g.uvs[1] == glm::vec2(1, 0));
    CHECK(g.uvs[2].y == Approx(0.2f));
}

TEST_CASE("non-triangle primitives are skipped with a warning", "[gltf]") {
    Doc d;
    const int pos = d.vec3(kTriangle);
    d.mesh(json::array({{{"attributes", {{"POSITION", pos}}}, {"mode", 1}},     // LINES
                        {{"attributes", {{"POSITION", pos}}}, {"mode", 4}},     // TRIANGLES
                        {{"attributes", {{"POSITION", pos}}}, {"mode", 0}}}));  // POINTS
    d.scene({d.node({{"mesh", 0}})});
    const Scene s = loadText(d.gltf(), "modes.gltf");
    CHECK(s.geometries.size() == 1);
    CHECK(s.instances.size() == 1);
    REQUIRE(s.warnings.size() == 2);
    CHECK_THAT(s.warnings[0],
               Catch::Contains("modes.gltf") && Catch::Contains("/meshes/0/primitives/0") && Catch::Contains("LINES"));
    CHECK_THAT(s.warnings[1], Catch::Contains("/meshes/0/primitives/2") && Catch::Contains("POINTS"));

    // A second node instancing the same mesh: one more instance, no new geometry or warning.
    d.node({{"mesh", 0}, {"translation", {0, 0, 1}}});
    d.j["scenes"][0]["nodes"] = {0, 1};
    const Scene t = loadText(d.gltf(), "modes.gltf");
    CHECK(t.geometries.size() == 1);
    REQUIRE(t.instances.size() == 2);
    CHECK(t.instances[1].geometry == 0);
    CHECK(t.warnings.size() == 2);
}

TEST_CASE("one geometry per glTF primitive, one instance per node", "[gltf]") {
    Doc d;
    d.mesh({{"attributes", {{"POSITION", d.vec3(kTriangle)}}}});
    const int a = d.node({{"mesh", 0}, {"translation", {10, 0, 0}}});
    const int b = d.node({{"mesh", 0}, {"translation", {0, 20, 0}}});
    d.scene({a, b});
    const Scene s = loadText(d.gltf());
    CHECK(s.geometries.size() == 1);
    REQUIRE(s.instances.size() == 2);
    CHECK(s.instances[0].geometry == 0);
    CHECK(s.instances[1].geometry == 0);
    checkVec(apply(s.instances[0].worldFromModel, {1, 0, 0}), {11, 0, 0});
    checkVec(apply(s.instances[1].worldFromModel, {1, 0, 0}), {1, 20, 0});
}

TEST_CASE("nested TRS and matrix transforms place meshes, lights and the camera", "[gltf]") {
    Doc d;
    d.mesh({{"attributes", {{"POSITION", d.vec3(kTriangle)}}}});
    const int spot = d.light({{"type", "spot"}, {"spot", json::object()}});
    const int cam = d.camera({{"type", "perspective"}, {"perspective", {{"yfov", 0.5}, {"znear", 0.25}}}});
    d.camera({{"type", "perspective"}, {"perspective", {{"yfov", 1.0}, {"znear", 1.0}, {"zfar", 100.0}}}});
    // node 0: T (1,2,3), R = 90 deg about Z, S = 2: x -> (1,2,3) + 2 * (-x.y, x.x, x.z)
    d.node({{"translation", {1, 2, 3}},
            {"rotation", {0, 0, kSqrtHalf, kSqrtHalf}},
            {"scale", {2, 2, 2}},
            {"children", {1, 3}}});
    // node 1: matrix = translate (0,0,5) * rotate 90 deg about X: x -> (x.x, -x.z, x.y) + (0,0,5)
    d.node({{"matrix", {1, 0, 0, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 0, 5, 1}}, {"mesh", 0}, {"children", {2}}});
    // node 2: translation (1,0,0), carries the spot light
    d.node({{"translation", {1, 0, 0}}, {"extensions", {{"KHR_lights_punctual", {{"light", spot}}}}}});
    // node 3: the first camera node in depth-first order
    d.node({{"translation", {0, 0, 10}}, {"camera", cam}});
    // node 4: a later root with another camera, ignored
    d.node({{"camera", 1}});
    d.scene({0, 4});
    const Scene s = loadText(d.gltf());

    REQUIRE(s.instances.size() == 1);
    const glm::mat4& m = s.instances[0].worldFromModel;
    // By hand: p -> node0(node1(p)).
    checkVec(apply(m, {0, 0, 0}), {1, 2, 13});
    checkVec(apply(m, {1, 0, 0}), {1, 4, 13});
    checkVec(apply(m, {0, 1, 0}), {1, 2, 15});
    checkVec(apply(m, {0, 0, 1}), {3, 2, 13});

    REQUIRE(s.lights.size() == 1);
    const Light& l = s.lights[0];
    CHECK(l.type == LightType::Spot);
    checkVec(l.position, {1, 4, 13});
    // (0,0,-1) -> node1: (0,1,0) -> node0: 2 * (-1,0,0) -> normalized (-1,0,0)
    checkVec(l.direction, {-1, 0, 0});

    REQUIRE(s.camera.has_value());
    const Camera& c = *s.camera;
    CHECK(c.yfov == 0.5);
    CHECK(c.znear == 0.25);
    CHECK(std::isinf(c.zfar));  // zfar absent
    checkVec(cameraPosition(c), {1, 2, 23});
    // View space: forward (0,0,-1) is world Rz(0,0,-1) = (0,0,-1); up (0,1,0) is world Rz(0,1,0) = (-1,0,0).
    const glm::dmat4 v = viewFromWorld(c);  // camera.cpp ignores the node's scale of 2
    checkVec(glm::dvec3(v * glm::dvec4(1, 2, 22, 1)), {0, 0, -1});
    checkVec(glm::dvec3(v * glm::dvec4(0, 2, 23, 1)), {0, 1, 0});
    // Right = forward x up = (0,0,-1) x (-1,0,0) = (0,1,0).
    checkVec(glm::dvec3(v * glm::dvec4(1, 3, 23, 1)), {1, 0, 0});
}

TEST_CASE("light direction includes non-uniform scale", "[gltf]") {
    Doc d;
    const int sun = d.light({{"type", "directional"}});
    const double s = std::sin(std::numbers::pi / 8), c = std::cos(std::numbers::pi / 8);  // 45 deg about Y
    d.node({{"scale", {3, 1, 1}}, {"children", {1}}});
    d.node({{"rotation", {0, s, 0, c}},
            {"translation", {0, 0, 2}},
            {"extensions", {{"KHR_lights_punctual", {{"light", sun}}}}}});
    d.scene({0});
    const Scene sc = loadText(d.gltf());
    REQUIRE(sc.lights.size() == 1);
    // (0,0,-1) rotated 45 deg about Y: (-sin45, 0, -cos45); scaled by (3,1,1): proportional to (-3, 0, -1).
    checkVec(sc.lights[0].direction, glm::dvec3(-3, 0, -1) / std::sqrt(10.0));
    checkVec(sc.lights[0].position, {0, 0, 2});
}

TEST_CASE("material Phong table: defaults from PBR factors and extras.phong overrides", "[gltf]") {
    Doc d;
    d.material({{"pbrMetallicRoughness", {{"baseColorFactor", {0.5, 0.25, 0.125, 1}}, {"roughnessFactor", 0.5}}},
                {"emissiveFactor", {0.1, 0.2, 0.3}},
                {"doubleSided", true}});                                    // 0
    d.material({{"pbrMetallicRoughness", {{"roughnessFactor", 0.0}}}});     // 1
    d.material({{"extras", {{"phong", {{"diffuse", {0.1, 0.2, 0.3}}}}}}});  // 2
    d.material({{"pbrMetallicRoughness", {{"baseColorFactor", {0.9, 0.9, 0.9, 1}}}},
                {"extras",
                 {{"phong",
                   {{"ambient", {0.01, 0.02, 0.03}},
                    {"diffuse", {0.4, 0.5, 0.6}},
                    {"specular", {0.7, 0.8, 0.9}},
                    {"shininess", 64}}}}}});                             // 3
    d.material({{"extras", {{"phong", {{"shininess", -5.0}}}}}});        // 4
    d.material({{"pbrMetallicRoughness", {{"roughnessFactor", 0.9}}}});  // 5
    const int pos = d.vec3(kTriangle);
    json prims = json::array();
    for (int i = 0; i < 6; ++i) prims.push_back({{"attributes", {{"POSITION", pos}}}, {"material", i}});
    d.mesh(prims);
    d.scene({d.node({{"mesh", 0}})});
    const Scene s = loadText(d.gltf());
    REQUIRE(s.materials.size() == 6);  // no default material needed
    REQUIRE(s.instances.size() == 6);
    for (uint32_t i = 0; i < 6; ++i) CHECK(s.instances[i].material == i);

    const Material& m0 = s.materials[0];
    checkVec(m0.diffuse, {0.5, 0.25, 0.125});
    checkVec(m0.ambient, {0.5, 0.25, 0.125});
    checkVec(m0.specular, {0.25, 0.25, 0.25});  // (1 - 0.5) * 0.5
    CHECK(m0.shininess == Approx(30.0f));       // a = 0.25: 2/0.0625 - 2
    checkVec(m0.emissive, {0.1, 0.2, 0.3});
    CHECK(m0.doubleSided);

    CHECK(s.materials[1].specular == glm::vec3(0.5f));  // (1 - 0) * 0.5
    CHECK(s.materials[1].shininess == 2048.0f);         // 2/1e-4 - 2, clamped

    checkVec(s.materials[2].diffuse, {0.1, 0.2, 0.3});
    checkVec(s.materials[2].ambient, {0.1, 0.2, 0.3});  // the resolved (overridden) diffuse
    CHECK(s.materials[2].specular == glm::vec3(0.0f));  // default roughness 1
    CHECK(s.materials[2].shininess == 1.0f);

    checkVec(s.materials[3].ambient, {0.01, 0.02, 0.03});
    checkVec(s.materials[3].diffuse, {0.4, 0.5, 0.6});
    checkVec(s.materials[3].specular, {0.7, 0.8, 0.9});
    CHECK(s.materials[3].shininess == 64.0f);

    CHECK(s.materials[4].shininess == 0.0f);  // negative is read as 0

    const double a = 0.81;  // 0.9^2
    CHECK(s.materials[5].shininess == Approx(2.0 / (a * a) - 2.0));
    checkVec(s.materials[5].specular, glm::dvec3(0.05));

    const auto draws = sceneDraws(s);
    REQUIRE(draws.size() == 6);
    CHECK(draws[0].cull == CullMode::None);  // doubleSided
    CHECK(draws[1].cull == CullMode::Back);
    CHECK(draws[3].material == 3);
}

TEST_CASE("primitives without a material share one appended default material", "[gltf]") {
    Doc d;
    d.material({{"pbrMetallicRoughness", {{"baseColorFactor", {0.2, 0.2, 0.2, 1}}}}});
    const int pos = d.vec3(kTriangle);
    d.mesh(json::array({{{"attributes", {{"POSITION", pos}}}},
                        {{"attributes", {{"POSITION", pos}}}, {"material", 0}},
                        {{"attributes", {{"POSITION", pos}}}}}));
    d.scene({d.node({{"mesh", 0}})});
    const Scene s = loadText(d.gltf());
    REQUIRE(s.materials.size() == 2);
    CHECK(s.instances.at(0).material == 1);
    CHECK(s.instances.at(1).material == 0);
    CHECK(s.instances.at(2).material == 1);
    CHECK(s.materials[1].diffuse == glm::vec3(1.0f));
}

TEST_CASE("light defaults and extras.phong overrides (KHR_lights_punctual)", "[gltf]") {
    Doc d;
    const int point = d.light({{"type", "point"}, {"color", {1.0, 0.5, 0.25}}, {"intensity", 2.0}});
    const int spot =
        d.light({{"type", "spot"}, {"range", 10.0}, {"spot", {{"innerConeAngle", 0.25}, {"outerConeAngle", 0.5}}}});
    const int spotDefault = d.light({{"type", "spot"}, {"spot", json::object()}});
    const int sun = d.light({{"type", "directional"}, {"intensity", 3.0}});
    const int custom = d.light({{"type", "point"},
                                {"extras",
                                 {{"phong",
                                   {{"ambient", {0.1, 0.2, 0.3}},
                                    {"diffuse", {0.4, 0.5, 0.6}},
                                    {"specular", {0.7, 0.8, 0.9}},
                                    {"attenuation", {0.5, 0.25, 0.125}},
                                    {"shadows", true}}}}}});
    std::vector<int> nodes;
    for (int l : {point, spot, spotDefault, sun, custom})
        nodes.push_back(d.node({{"extensions", {{"KHR_lights_punctual", {{"light", l}}}}}}));
    d.scene(nodes);
    const Scene s = loadText(d.gltf());
    REQUIRE(s.lights.size() == 5);

    const Light& p = s.lights[0];
    CHECK(p.type == LightType::Point);
    checkVec(p.ambient, {0.2, 0.1, 0.05});  // 0.1 * color * intensity
    checkVec(p.diffuse, {2.0, 1.0, 0.5});
    checkVec(p.specular, {2.0, 1.0, 0.5});
    CHECK(p.constant == 1.0f);
    CHECK(p.linear == 0.0f);
    CHECK(p.quadratic == 1.0f);
    CHECK(p.range == 0.0f);
    checkVec(p.direction, {0, 0, -1});

    CHECK(!p.castsShadows);  // shadows are opt-in, per light
    CHECK(s.lights[4].castsShadows);

    const Light& sp = s.lights[1];
    CHECK(sp.type == LightType::Spot);
    CHECK(sp.range == 10.0f);
    CHECK(sp.innerConeAngle == 0.25f);
    CHECK(sp.outerConeAngle == 0.5f);
    checkVec(sp.diffuse, {1, 1, 1});  // color absent: white, intensity 1
    checkVec(sp.ambient, {0.1, 0.1, 0.1});
    CHECK(sp.quadratic == 1.0f);

    CHECK(s.lights[2].innerConeAngle == 0.0f);
    CHECK(s.lights[2].outerConeAngle == Approx(std::numbers::pi / 4));

    CHECK(s.lights[3].type == LightType::Directional);
    checkVec(s.lights[3].diffuse, {3, 3, 3});
    checkVec(s.lights[3].ambient, {0.3, 0.3, 0.3});

    const Light& c = s.lights[4];
    checkVec(c.ambient, {0.1, 0.2, 0.3});
    checkVec(c.diffuse, {0.4, 0.5, 0.6});
    checkVec(c.specular, {0.7, 0.8, 0.9});
    CHECK(c.constant == 0.5f);
    CHECK(c.linear == 0.25f);
    CHECK(c.quadratic == 0.125f);
}

namespace {

// A triangle lit by one light (the spot light of `light`) on a second node.
Doc litTriangle(const json& light) {
    Doc d = triangleDoc();
    const int l = d.light(light);
    d.j["scenes"][0]["nodes"].push_back(d.node({{"extensions", {{"KHR_lights_punctual", {{"light", l}}}}}}));
    return d;
}

struct SchemaCase {
    const char* rule;
    std::function<void(Doc&)> edit;  // makes triangleDoc() break the rule
    const char* pointer;             // what the message names, after "schema.gltf: "
    const char* what;                // and part of what it says
};

}  // namespace

// glTF 2.0's schema, for what the loader reads: every rule gets a file that breaks it and nothing else.
// The first eight are the files a careless exporter writes that tinygltf 2.7.0 alone renders as valid.
TEST_CASE("files that break the glTF schema are refused with the JSON pointer of what breaks it", "[gltf]") {
    const std::vector<SchemaCase> cases = {
        {"asset.version major 2", [](Doc& d) { d.j["asset"]["version"] = "3.0"; }, "/asset/version", "not glTF 2.x"},
        {"an index is an integer", [](Doc& d) { d.j["nodes"][0]["mesh"] = 0.5; }, "/nodes/0/mesh", "not an index"},
        {"an attribute is an accessor index, not a string",
         [](Doc& d) { d.j["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = "0"; },
         "/meshes/0/primitives/0/attributes/POSITION", "not an index"},
        {"an integer is written without a fraction (tinygltf would read 0.0 as absent)",
         [](Doc& d) { d.j["nodes"][0]["mesh"] = 0.0; }, "/nodes/0/mesh", "is 0.0, not an index"},
        {"an index is not negative", [](Doc& d) { d.j["accessors"][0]["bufferView"] = -1; },
         "/accessors/0/bufferView", "negative"},
        {"a mesh has primitives", [](Doc& d) { d.j["meshes"][0]["primitives"] = json::array(); },
         "/meshes/0/primitives", "empty array (glTF requires at least 1)"},
        {"a light's type is known",
         [](Doc& d) { d = litTriangle({{"type", "area"}}); },
         "/extensions/KHR_lights_punctual/lights/0/type", "\"area\" is not one of directional, point, spot"},
        {"outerConeAngle > 0",
         [](Doc& d) { d = litTriangle({{"type", "spot"}, {"spot", {{"outerConeAngle", -0.5}}}}); },
         "/extensions/KHR_lights_punctual/lights/0/spot/outerConeAngle", "outside (0.0, 1.5707963267948966]"},
        {"innerConeAngle < outerConeAngle",
         [](Doc& d) { d = litTriangle({{"type", "spot"}, {"spot", {{"innerConeAngle", 0.6}, {"outerConeAngle", 0.5}}}}); },
         "/extensions/KHR_lights_punctual/lights/0/spot", "innerConeAngle 0.6 is not less than outerConeAngle 0.5"},
        // The rest of KHR_lights_punctual.
        {"innerConeAngle >= 0",
         [](Doc& d) { d = litTriangle({{"type", "spot"}, {"spot", {{"innerConeAngle", -0.1}}}}); },
         "/extensions/KHR_lights_punctual/lights/0/spot/innerConeAngle", "outside [0.0, 1.5707963267948966]"},
        {"innerConeAngle < the default outerConeAngle (pi/4)",
         [](Doc& d) { d = litTriangle({{"type", "spot"}, {"spot", {{"innerConeAngle", 0.8}}}}); },
         "/extensions/KHR_lights_punctual/lights/0/spot", "is not less than outerConeAngle 0.785"},
        {"outerConeAngle <= pi/2 (found by fuzz/fuzz_render: float(8.9e93) is inf)",
         [](Doc& d) { d = litTriangle({{"type", "spot"}, {"spot", {{"outerConeAngle", 8.9e93}}}}); },
         "/extensions/KHR_lights_punctual/lights/0/spot/outerConeAngle", "8.9e+93 is outside"},
        {"a spot light has a spot member", [](Doc& d) { d = litTriangle({{"type", "spot"}}); },
         "/extensions/KHR_lights_punctual/lights/0", "'spot' is missing"},
        {"range > 0", [](Doc& d) { d = litTriangle({{"type", "point"}, {"range", 0}}); },
         "/extensions/KHR_lights_punctual/lights/0/range", "outside (0.0, inf]"},
        {"intensity >= 0", [](Doc& d) { d = litTriangle({{"type", "point"}, {"intensity", -1}}); },
         "/extensions/KHR_lights_punctual/lights/0/intensity", "outside [0.0, inf]"},
        {"color >= 0", [](Doc& d) { d = litTriangle({{"type", "point"}, {"color", {1, -0.5, 1}}}); },
         "/extensions/KHR_lights_punctual/lights/0/color/1", "outside [0.0, inf]"},
        {"color has 3 components", [](Doc& d) { d = litTriangle({{"type", "point"}, {"color", {1, 1}}}); },
         "/extensions/KHR_lights_punctual/lights/0/color", "has 2 elements, not 3"},
        {"a node's light exists",
         [](Doc& d) {
             d = litTriangle({{"type", "point"}});
             d.j["nodes"][1]["extensions"]["KHR_lights_punctual"]["light"] = 1;
         },
         "/nodes/1/extensions/KHR_lights_punctual/light", "1 does not exist in /extensions/KHR_lights_punctual/lights"},
        {"the extension has a lights array",
         [](Doc& d) {
             d.use("KHR_lights_punctual");
             d.j["extensions"]["KHR_lights_punctual"] = json::object();
         },
         "/extensions/KHR_lights_punctual", "no 'lights' array"},
        // The document.
        {"asset is required", [](Doc& d) { d.j.erase("asset"); }, "/", "'asset' is missing"},
        {"asset.version is major.minor", [](Doc& d) { d.j["asset"]["version"] = "2"; }, "/asset/version",
         "not a version of the form major.minor"},
        {"asset.minVersion no newer than 2.0", [](Doc& d) { d.j["asset"]["minVersion"] = "2.1"; },
         "/asset/minVersion", "newer than glTF 2.0"},
        {"a required extension is also used",
         [](Doc& d) { d.j["extensionsRequired"] = {"KHR_mesh_quantization"}; }, "/extensionsRequired/0",
         "not in /extensionsUsed"},
        {"top-level arrays are not empty", [](Doc& d) { d.j["materials"] = json::array(); }, "/materials",
         "empty array"},
        {"array elements are objects", [](Doc& d) { d.j["nodes"].push_back(7); }, "/nodes/1", "not an object"},
        {"a scene lists its nodes once", [](Doc& d) { d.j["scenes"][0]["nodes"] = {0, 0}; }, "/scenes/0/nodes/1",
         "0 is listed twice"},
        {"scene.nodes is not empty", [](Doc& d) { d.j["scenes"][0]["nodes"] = json::array(); }, "/scenes/0/nodes",
         "empty array"},
        {"node.children is not empty", [](Doc& d) { d.j["nodes"][0]["children"] = json::array(); },
         "/nodes/0/children", "empty array"},
        {"the default scene exists", [](Doc& d) { d.j["scene"] = 1; }, "/scene", "1 does not exist in /scenes"},
        // Enums.
        {"primitive mode", [](Doc& d) { d.j["meshes"][0]["primitives"][0]["mode"] = 7; },
         "/meshes/0/primitives/0/mode", "7 is not one of 0 (POINTS)"},
        {"componentType", [](Doc& d) { d.j["accessors"][0]["componentType"] = 5124; }, "/accessors/0/componentType",
         "5124 is not one of"},
        {"accessor type", [](Doc& d) { d.j["accessors"][0]["type"] = "VEC5"; }, "/accessors/0/type",
         "\"VEC5\" is not one of SCALAR"},
        {"alphaMode",
         [](Doc& d) {
             d.j["meshes"][0]["primitives"][0]["material"] = d.material({{"alphaMode", "ADD"}});
         },
         "/materials/0/alphaMode", "\"ADD\" is not one of OPAQUE, MASK, BLEND"},
        {"sampler magFilter", [](Doc& d) { d.j["samplers"] = json::array({{{"magFilter", 9984}}}); },
         "/samplers/0/magFilter", "9984 is not one of 9728 (NEAREST), 9729 (LINEAR)"},
        {"sampler minFilter", [](Doc& d) { d.j["samplers"] = json::array({{{"minFilter", 1}}}); },
         "/samplers/0/minFilter", "1 is not one of"},
        {"sampler wrap", [](Doc& d) { d.j["samplers"] = json::array({{{"wrapT", 0}}}); }, "/samplers/0/wrapT",
         "0 is not one of 33071 (CLAMP_TO_EDGE)"},
        // JSON types and required members.
        {"booleans are booleans",
         [](Doc& d) { d.j["meshes"][0]["primitives"][0]["material"] = d.material({{"doubleSided", "yes"}}); },
         "/materials/0/doubleSided", "not true or false"},
        {"accessor.count is required", [](Doc& d) { d.j["accessors"][0].erase("count"); }, "/accessors/0",
         "'count' is missing"},
        {"accessor.count >= 1", [](Doc& d) { d.j["accessors"][0]["count"] = 0; }, "/accessors/0/count",
         "0 is outside [1, "},
        {"primitive.attributes is required", [](Doc& d) { d.j["meshes"][0]["primitives"][0].erase("attributes"); },
         "/meshes/0/primitives/0", "'attributes' is missing"},
        {"bufferView.byteLength >= 1", [](Doc& d) { d.j["bufferViews"][0]["byteLength"] = 0; },
         "/bufferViews/0/byteLength", "0 is outside [1, "},
        {"node.matrix has 16 numbers", [](Doc& d) { d.j["nodes"][0]["matrix"] = {1, 0, 0}; }, "/nodes/0/matrix",
         "has 3 elements, not 16"},
        {"rotation components in [-1, 1]", [](Doc& d) { d.j["nodes"][0]["rotation"] = {0, 0, 2, 1}; },
         "/nodes/0/rotation/2", "2 is outside [-1.0, 1.0]"},
        {"baseColorFactor in [0, 1]",
         [](Doc& d) {
             d.j["meshes"][0]["primitives"][0]["material"] =
                 d.material({{"pbrMetallicRoughness", {{"baseColorFactor", {1, 1, 2, 1}}}}});
         },
         "/materials/0/pbrMetallicRoughness/baseColorFactor/2", "2 is outside [0.0, 1.0]"},
        {"a camera's type names its member",
         [](Doc& d) { d.j["cameras"] = json::array({{{"type", "perspective"}}}); }, "/cameras/0",
         "'perspective' is missing"},
        {"perspective.yfov > 0",
         [](Doc& d) {
             d.j["cameras"] = json::array({{{"type", "perspective"}, {"perspective", {{"yfov", 0}, {"znear", 0.1}}}}});
         },
         "/cameras/0/perspective/yfov", "outside (0.0, inf]"},
        {"an image has a uri or a bufferView", [](Doc& d) { d.j["images"] = json::array({json::object()}); },
         "/images/0", "exactly one of 'uri' and 'bufferView'"},
        {"a texture's image exists", [](Doc& d) { d.j["textures"] = json::array({{{"source", 0}}}); },
         "/textures/0/source", "0 does not exist in /images (there are none)"},
        {"a texture reference has an index",
         [](Doc& d) {
             d.j["meshes"][0]["primitives"][0]["material"] = d.material({{"emissiveTexture", json::object()}});
         },
         "/materials/0/emissiveTexture", "'index' is missing"},
        // What tinygltf keeps in an int.
        {"texCoord fits an int (tinygltf would read 4294967297 as 1)",
         [](Doc& d) {
             d.j["meshes"][0]["primitives"][0]["material"] =
                 d.material({{"emissiveTexture", {{"index", 0}, {"texCoord", 4294967297ull}}}});
             d.j["images"] = json::array({{{"uri", "a.png"}}});
             d.j["textures"] = json::array({{{"source", 0}}});
         },
         "/materials/0/emissiveTexture/texCoord", "4294967297 is outside [0, 2147483647]"},
        // Extensions and the data's layout.
        {"an extension object is declared in extensionsUsed",
         [](Doc& d) { d.j["nodes"][0]["extensions"]["EXT_mesh_gpu_instancing"] = json::object(); },
         "/nodes/0/extensions/EXT_mesh_gpu_instancing", "is not declared in /extensionsUsed"},
        {"a node matrix does not shear",
         [](Doc& d) { d.j["nodes"][0]["matrix"] = {1, 0, 0, 0, 1, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}; },
         "/nodes/0/matrix", "columns 0 and 1 are not orthogonal"},
        {"a node matrix has no zero column",
         [](Doc& d) { d.j["nodes"][0]["matrix"] = {1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}; },
         "/nodes/0/matrix", "column 1 is zero"},
        {"a node matrix is affine",
         [](Doc& d) { d.j["nodes"][0]["matrix"] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 2}; },
         "/nodes/0/matrix", "last row is not (0, 0, 0, 1)"},
        {"a node has a matrix or TRS, not both",
         [](Doc& d) {
             d.j["nodes"][0]["matrix"] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
             d.j["nodes"][0]["scale"] = {1, 1, 1};
         },
         "/nodes/0", "has both a matrix and a scale"},
        {"a rotation is a unit quaternion", [](Doc& d) { d.j["nodes"][0]["rotation"] = {0, 0, 0, 0.9}; },
         "/nodes/0/rotation", "is not a unit quaternion (length 0.9)"},
        {"an image's mimeType",
         [](Doc& d) { d.j["images"] = json::array({{{"uri", "a.png"}, {"mimeType", "image/gif"}}}); },
         "/images/0/mimeType", "\"image/gif\" is not one of image/jpeg, image/png, image/bmp"},
        {"attribute names", [](Doc& d) { d.j["meshes"][0]["primitives"][0]["attributes"]["NORMAM"] = 0; },
         "/meshes/0/primitives/0/attributes/NORMAM", "is not a glTF attribute name"},
        {"an accessor's byteOffset needs a bufferView",
         [](Doc& d) {
             d.j["accessors"][0].erase("bufferView");
             d.j["accessors"][0]["byteOffset"] = 0;
         },
         "/accessors/0/byteOffset", "is given without a bufferView"},
        {"an accessor is aligned to its components", [](Doc& d) { d.j["bufferViews"][0]["byteOffset"] = 2; },
         "/accessors/0", "starts at byte 2 of its buffer, not a multiple of its 4-byte components"},
        {"image data is not vertex data",
         [](Doc& d) { d.j["images"] = json::array({{{"bufferView", 0}, {"mimeType", "image/png"}}}); },
         "/meshes/0/primitives/0/attributes/POSITION",
         "reads /bufferViews/0 as vertex data, which /images/0/bufferView reads as image data"},
        {"a bufferView's target is its use",
         [](Doc& d) { d.j["bufferViews"][0]["target"] = 34963; }, "/meshes/0/primitives/0/attributes/POSITION",
         "reads /bufferViews/0 as vertex data, but its target says index data"},
        {"a node matrix is within float range",
         [](Doc& d) { d.j["nodes"][0]["matrix"] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, -1e300, 0, 1}; },
         "/nodes/0/matrix/13", "is beyond float range"},
        {"two attributes sharing a bufferView need a byteStride",
         [](Doc& d) {
             d.j["accessors"].push_back(d.j["accessors"][0]);
             d.j["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = 1;
         },
         "/meshes/0/primitives/0/attributes/NORMAL", "/bufferViews/0 is shared by 2 accessors"},
        {"sparse.count <= count",
         [](Doc& d) {
             const int indices = d.view({0, 0, 0, 0});
             d.j["accessors"][0]["sparse"] = {{"count", 4294967297ull},
                                              {"indices", {{"bufferView", indices}, {"componentType", 5121}}},
                                              {"values", {{"bufferView", 0}}}};
         },
         "/accessors/0/sparse/count", "4294967297 is more than the accessor's count 3"},
        {"lights per scene are capped",
         [](Doc& d) {
             d = litTriangle({{"type", "directional"}});
             for (int i = 0; i < 65536; ++i) d.j["extensions"]["KHR_lights_punctual"]["lights"].push_back({{"type", "point"}});
         },
         "/extensions/KHR_lights_punctual/lights", "65537 lights, more than the limit of 65536"},
        {"lights carried by nodes are capped",
         [](Doc& d) {
             d = litTriangle({{"type", "directional"}});
             for (int i = 0; i < 65536; ++i)
                 d.j["scenes"][0]["nodes"].push_back(d.node({{"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}}));
         },
         "/nodes/65537", "the scene's nodes carry more than 65536 lights"},
    };
    for (const SchemaCase& c : cases) {
        DYNAMIC_SECTION(c.rule) {
            Doc d = triangleDoc();
            c.edit(d);
            expect(errorOf([&] { loadText(d.gltf(), "schema.gltf"); }),
                   {std::string("schema.gltf: ") + c.pointer + ": ", c.what});
        }
    }
}

TEST_CASE("a light whose position is finite in double but not in float is refused", "[gltf]") {
    // Found by fuzz/fuzz_render: the position was checked in double, then stored as float(4e40) = inf.
    Doc d = litTriangle({{"type", "point"}});
    d.j["nodes"][1]["translation"] = {0, 0, 4e40};
    expect(errorOf([&] { loadText(d.gltf(), "far.gltf"); }), {"far.gltf: /nodes/1: ", "light position is not finite in float"});
    // Every number within float range, the product not: a parent's scale times its child's translation.
    d = litTriangle({{"type", "point"}});
    d.j["nodes"][1]["translation"] = {0, 0, 1e30};
    d.j["scenes"][0]["nodes"] = {0, d.node({{"scale", {1e30, 1e30, 1e30}}, {"children", {1}}})};
    expect(errorOf([&] { loadText(d.gltf(), "far.gltf"); }), {"far.gltf: /nodes/1: ", "light position is not finite in float"});
}

TEST_CASE("files at the edges of the schema's ranges load", "[gltf]") {
    SECTION("asset.version 2.1 with minVersion 2.0") {
        Doc d = triangleDoc();
        d.j["asset"] = {{"version", "2.1"}, {"minVersion", "2.0"}};
        CHECK(loadText(d.gltf()).instances.size() == 1);
    }
    SECTION("a spot cone of innerConeAngle 0 and outerConeAngle pi/2") {
        const Scene s = loadText(
            litTriangle({{"type", "spot"}, {"spot", {{"innerConeAngle", 0}, {"outerConeAngle", std::numbers::pi / 2}}}})
                .gltf());
        REQUIRE(s.lights.size() == 1);
        CHECK(s.lights[0].outerConeAngle == float(std::numbers::pi / 2));
    }
    SECTION("light colours above 1, a tiny range, zero intensity") {
        const Scene s = loadText(litTriangle({{"type", "point"}, {"color", {4, 2, 1}}, {"range", 1e-30}, {"intensity", 0}}).gltf());
        REQUIRE(s.lights.size() == 1);
        CHECK(s.lights[0].range == 1e-30f);
        CHECK(s.lights[0].diffuse == glm::vec3(0.0f));
    }
}

TEST_CASE("default scene selection", "[gltf]") {
    Doc d;
    d.mesh({{"attributes", {{"POSITION", d.vec3(kTriangle)}}}});
    d.node({{"mesh", 0}, {"translation", {1, 0, 0}}});
    d.node({{"mesh", 0}, {"translation", {2, 0, 0}}});
    d.node({{"mesh", 0}, {"translation", {3, 0, 0}}, {"children", {1}}});
    SECTION("scene property") {
        d.j["scenes"] = json::array({{{"nodes", {0}}}, {{"nodes", {2}}}});
        d.j["scene"] = 1;
        const Scene s = loadText(d.gltf());
        REQUIRE(s.instances.size() == 2);  // node 2 and its child node 1
        checkVec(apply(s.instances[0].worldFromModel, {0, 0, 0}), {3, 0, 0});
        checkVec(apply(s.instances[1].worldFromModel, {0, 0, 0}), {5, 0, 0});
    }
    SECTION("no scene property: scene 0") {
        d.j["scenes"] = json::array({{{"nodes", {0}}}, {{"nodes", {2}}}});
        const Scene s = loadText(d.gltf());
        REQUIRE(s.instances.size() == 1);
        checkVec(apply(s.instances[0].worldFromModel, {0, 0, 0}), {1, 0, 0});
    }
    SECTION("no scenes: all root nodes") {
        const Scene s = loadText(d.gltf());
        CHECK(s.instances.size() == 3);
    }
}

TEST_CASE("sparse accessors override the base data", "[gltf]") {
    Doc d;
    const int pos = d.vec3(kTriangle);
    const int iv = d.view(bytesOf(std::vector<uint16_t>{2, 0}));  // padded to 4 bytes
    const int vv = d.view(bytesOf(std::vector<glm::vec3>{{5, 5, 5}}));
    d.j["accessors"][pos]["sparse"] = {
        {"count", 1}, {"indices", {{"bufferView", iv}, {"componentType", kUShort}}}, {"values", {{"bufferView", vv}}}};
    d.mesh({{"attributes", {{"POSITION", pos}}}});
    d.scene({d.node({{"mesh", 0}})});
    const Scene s = loadText(d.gltf());
    const Geometry& g = s.geometries.at(0);
    CHECK(g.positions[0] == glm::vec3(0, 0, 0));
    CHECK(g.positions[1] == glm::vec3(1, 0, 0));
    CHECK(g.positions[2] == glm::vec3(5, 5, 5));
}

TEST_CASE("base colour texture: sRGB decode, mip chain, sampler", "[gltf]") {
    // 3x2 image, top row first: odd width exercises the area-weighted box filter.
    const std::vector<std::array<uint8_t, 3>> pixels = {{0, 0, 0},    {128, 64, 255}, {255, 255, 255},
                                                        {10, 20, 30}, {40, 50, 60},   {200, 100, 0}};
    const std::vector<uint8_t> image = bmp(3, 2, pixels);
    Doc d;
    d.j["images"] = json::array({{{"uri", "data:image/bmp;base64," + base64(image)}}});
    d.j["samplers"] = json::array({{{"wrapS", 33071}, {"wrapT", 33648}, {"magFilter", 9728}, {"minFilter", 9985}}});
    d.j["textures"] = json::array({{{"source", 0}, {"sampler", 0}}, {{"source", 0}}});
    d.material({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}});
    d.material({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 1}}}}}});
    d.material({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}});  // shares texture 0
    const int pos = d.vec3(kTriangle);
    d.mesh(json::array({{{"attributes", {{"POSITION", pos}}}, {"material", 0}},
                        {{"attributes", {{"POSITION", pos}}}, {"material", 1}}}));
    d.scene({d.node({{"mesh", 0}})});
    const Scene s = loadText(d.gltf());
    REQUIRE(s.textures.size() == 2);
    CHECK(s.materials[0].baseColorTexture.index == 0);
    CHECK(s.materials[1].baseColorTexture.index == 1);
    CHECK(s.materials[2].baseColorTexture.index == 0);

    const Texture& t = s.textures[0];
    CHECK(t.wrapS == Wrap::ClampToEdge);
    CHECK(t.wrapT == Wrap::MirroredRepeat);
    CHECK(t.magFilter == Filter::Nearest);
    CHECK(t.minFilter == Filter::Linear);  // LINEAR_MIPMAP_NEAREST
    CHECK(t.mipmaps);
    CHECK(t.mipFilter == Filter::Nearest);
    REQUIRE(t.levels.size() == 2);  // 3x2 -> 1x1
    const auto& l0 = t.levels[0];
    REQUIRE(l0.width == 3);
    REQUIRE(l0.height == 2);
    for (size_t i = 0; i < pixels.size(); ++i) {
        INFO("texel " << i);
        CHECK(l0.texels[i].x == Approx(srgb(pixels[i][0])).margin(1e-6));
        CHECK(l0.texels[i].y == Approx(srgb(pixels[i][1])).margin(1e-6));
        CHECK(l0.texels[i].z == Approx(srgb(pixels[i][2])).margin(1e-6));
        CHECK(l0.texels[i].w == 1.0f);
    }
    CHECK(l0.texels[1].x == Approx(0.2158605f).margin(1e-6));  // sRGB 128
    // The 1x1 level is the mean of all six linear texels.
    const auto& l1 = t.levels[1];
    REQUIRE(l1.width == 1);
    REQUIRE(l1.height == 1);
    for (int c = 0; c < 3; ++c) {
        double mean = 0;
        for (const auto& p : pixels) mean += srgb(p[size_t(c)]) / 6.0;
        CHECK(l1.texels[0][c] == Approx(mean).margin(1e-6));
    }

    const Texture& u = s.textures[1];  // no sampler: trilinear + repeat
    CHECK(u.wrapS == Wrap::Repeat);
    CHECK(u.wrapT == Wrap::Repeat);
    CHECK(u.magFilter == Filter::Linear);
    CHECK(u.minFilter == Filter::Linear);
    CHECK(u.mipmaps);
    CHECK(u.mipFilter == Filter::Linear);
}

TEST_CASE("mip chain of a 4x4 texture from a bufferView image, minFilter without mipmaps", "[gltf]") {
    std::vector<std::array<uint8_t, 3>> pixels;
    for (int i = 0; i < 16; ++i) pixels.push_back({uint8_t(i * 16), uint8_t(255 - i * 16), uint8_t(i % 2 ? 255 : 0)});
    Doc d;
    const int view = d.view(bmp(4, 4, pixels));
    d.j["images"] = json::array({{{"bufferView", view}, {"mimeType", "image/bmp"}}});
    d.j["samplers"] = json::array({{{"minFilter", 9728}}});
    d.j["textures"] = json::array({{{"source", 0}, {"sampler", 0}}});
    d.material({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}});
    d.mesh({{"attributes", {{"POSITION", d.vec3(kTriangle)}}}, {"material", 0}});
    d.scene({d.node({{"mesh", 0}})});
    for (bool binary : {false, true}) {
        DYNAMIC_SECTION((binary ? "GLB" : "glTF")) {
            const Scene s = binary ? loadBytes(d.glb()) : loadText(d.gltf());
            REQUIRE(s.textures.size() == 1);
            const Texture& t = s.textures[0];
            CHECK(t.minFilter == Filter::Nearest);
            CHECK_FALSE(t.mipmaps);
            REQUIRE(t.levels.size() == 3);
            CHECK(t.levels[1].width == 2);
            CHECK(t.levels[2].width == 1);
            // Level 1 texel (1, 0) averages level-0 texels (2,0), (3,0), (2,1), (3,1).
            for (int c = 0; c < 3; ++c) {
                const double want = (srgb(pixels[2][size_t(c)]) + srgb(pixels[3][size_t(c)]) +
                                     srgb(pixels[6][size_t(c)]) + srgb(pixels[7][size_t(c)])) /
                                    4;
                CHECK(t.levels[1].texels[1][c] == Approx(want).margin(1e-6));
            }
        }
    }
}

TEST_CASE("GLB and external files load like embedded glTF", "[gltf]") {
    Doc d;
    const std::vector<uint16_t> idx = {0, 1, 2};
    d.mesh({{"attributes", {{"POSITION", d.vec3(kTriangle)}}}, {"indices", d.indices(idx, kUShort)}, {"material", 0}});
    d.material({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}});
    d.j["textures"] = json::array({{{"source", 0}}});
    d.scene({d.node({{"mesh", 0}, {"translation", {0, 0, -3}}})});
    const std::vector<uint8_t> image = bmp(1, 1, {{255, 0, 0}});

    auto check = [&](const Scene& s) {
        REQUIRE(s.geometries.size() == 1);
        CHECK(s.geometries[0].positions == kTriangle);
        CHECK(s.geometries[0].indices == std::vector<uint32_t>{0, 1, 2});
        checkVec(apply(s.instances.at(0).worldFromModel, {0, 0, 0}), {0, 0, -3});
        REQUIRE(s.textures.size() == 1);
        CHECK(s.textures[0].levels.size() == 1);
        CHECK(s.textures[0].levels[0].texels[0] == glm::vec4(1, 0, 0, 1));
    };
    TempDir dir;
    SECTION("external .bin and image files") {
        Doc e = d;
        e.j["images"] = json::array({{{"uri", "tex%20ture.bmp"}}});  // percent-encoded space
        json doc = e.j;
        doc["buffers"] = json::array({{{"byteLength", e.bin.size()}, {"uri", "sub/data.bin"}}});
        fs::create_directories(dir.path / "sub");
        dir.write("sub/data.bin", e.bin);
        dir.write("tex ture.bmp", image);
        check(loadGltf(dir.write("scene.gltf", doc.dump()).string()));
    }
    SECTION("GLB file with an embedded image") {
        Doc e = d;
        e.j["images"] = json::array({{{"uri", "data:image/bmp;base64," + base64(image)}}});
        check(loadGltf(dir.write("scene.glb", e.glb()).string()));
    }
}

TEST_CASE("invalid files throw SceneError naming the file and the object", "[gltf]") {
    SECTION("missing file") {
        TempDir dir;
        const std::string path = (dir.path / "nope.gltf").string();
        expect(errorOf([&] { (void)loadGltf(path); }), {"nope.gltf", "not found"});
    }
    SECTION("bad JSON") {
        expect(errorOf([] { loadText("{\"asset\": {\"version\": \"2.0\"", "bad.gltf"); }), {"bad.gltf", "JSON"});
        expect(errorOf([] { loadText("", "empty.gltf"); }), {"empty.gltf"});
        expect(errorOf([] { loadText("[1, 2]", "array.gltf"); }), {"array.gltf"});
    }
    SECTION("deeply nested JSON") {
        std::string deep = "{\"asset\":{\"version\":\"2.0\"},\"extras\":";
        for (int i = 0; i < 100000; ++i) deep += '[';
        for (int i = 0; i < 100000; ++i) deep += ']';
        deep += "}";
        expect(errorOf([&] { loadText(deep, "deep.gltf"); }), {"deep.gltf", "nesting"});
    }
    SECTION("accessor beyond its bufferView") {
        Doc d = triangleDoc();
        d.j["accessors"][0]["count"] = 4;  // 48 bytes in a 36-byte view
        expect(errorOf([&] { loadText(d.gltf(), "acc.gltf"); }),
               {"acc.gltf: /accessors/0: ", "4 elements (bytes 0 to 48) exceed /bufferViews/0's 36 bytes"});
        d.j["accessors"][0]["count"] = 3;
        d.j["accessors"][0]["byteOffset"] = 4;  // 4 + 36 > 36
        expect(errorOf([&] { loadText(d.gltf(), "acc.gltf"); }), {"acc.gltf: /accessors/0: ", "exceed"});
        d.j["accessors"][0]["byteOffset"] = 18446744073709551612ull;  // wraps a naive sum
        expect(errorOf([&] { loadText(d.gltf(), "acc.gltf"); }), {"acc.gltf"});
        d.j["accessors"][0]["byteOffset"] = 0;
        d.j["accessors"][0]["count"] = 4611686018427387904ull;  // 2^62: stride * (count - 1) wraps
        expect(errorOf([&] { loadText(d.gltf(), "acc.gltf"); }), {"acc.gltf", "/accessors/0"});
    }
    SECTION("bufferView beyond its buffer") {
        Doc d = triangleDoc();
        d.j["bufferViews"][0]["byteLength"] = 40;
        expect(errorOf([&] { loadText(d.gltf(), "view.gltf"); }), {"view.gltf: /bufferViews/0: ", "exceed /buffers/0's byteLength 36"});
        d.j["bufferViews"][0]["byteLength"] = 36;
        d.j["bufferViews"][0]["byteOffset"] = 18446744073709551600ull;
        expect(errorOf([&] { loadText(d.gltf(), "view.gltf"); }), {"view.gltf"});
    }
    SECTION("bad byteStride") {
        Doc d = triangleDoc();
        d.j["bufferViews"][0]["byteStride"] = 2;
        expect(errorOf([&] { loadText(d.gltf(), "stride.gltf"); }), {"stride.gltf: /bufferViews/0/byteStride: ", "2 is outside [4, 252]"});
        d.j["bufferViews"][0]["byteStride"] = 8;  // smaller than a VEC3 float
        expect(errorOf([&] { loadText(d.gltf(), "stride.gltf"); }), {"stride.gltf", "/accessors/0", "byteStride"});
    }
    SECTION("wrong accessor type or component type") {
        Doc d = triangleDoc();
        d.j["accessors"][0]["type"] = "VEC2";
        expect(errorOf([&] { loadText(d.gltf(), "type.gltf"); }), {"type.gltf", "/accessors/0", "POSITION"});
        d.j["accessors"][0]["type"] = "VEC3";
        d.j["accessors"][0]["componentType"] = 5124;  // INT is not a glTF 2.0 component type
        expect(errorOf([&] { loadText(d.gltf(), "type.gltf"); }), {"type.gltf", "/accessors/0", "componentType"});
    }
    SECTION("NORMAL or TEXCOORD_0 with another element count than POSITION") {
        Doc d;
        d.mesh({{"attributes", {{"POSITION", d.vec3(kTriangle)}, {"NORMAL", d.vec3({{0, 0, 1}, {0, 0, 1}})}}}});
        d.scene({d.node({{"mesh", 0}})});
        expect(errorOf([&] { loadText(d.gltf(), "normals.gltf"); }),
               {"normals.gltf", "NORMAL has 2 elements, POSITION has 3"});
        Doc e;
        e.mesh({{"attributes",
                 {{"POSITION", e.vec3(kTriangle)}, {"TEXCOORD_0", e.vec2({{0, 0}, {1, 0}, {1, 1}, {0, 1}})}}}});
        e.scene({e.node({{"mesh", 0}})});
        expect(errorOf([&] { loadText(e.gltf(), "uvs.gltf"); }),
               {"uvs.gltf", "TEXCOORD_0 has 4 elements, POSITION has 3"});
    }
    SECTION("index out of range") {
        Doc d;
        d.mesh({{"attributes", {{"POSITION", d.vec3(kTriangle)}}},
                {"indices", d.indices(std::vector<uint16_t>{0, 1, 3}, kUShort)}});
        d.scene({d.node({{"mesh", 0}})});
        expect(errorOf([&] { loadText(d.gltf(), "index.gltf"); }),
               {"index.gltf", "/meshes/0/primitives/0", "/accessors/1", "index 3"});
    }
    SECTION("NaN and Inf attributes") {
        for (float bad : {std::nanf(""), INFINITY}) {
            for (const char* attribute : {"POSITION", "NORMAL", "TEXCOORD_0"}) {
                Doc d;
                std::vector<glm::vec3> v = kTriangle;
                const int pos = d.vec3(v);
                json attrs = {{"POSITION", pos}};
                const std::string name = attribute;
                if (name == "POSITION") {
                    v[1].y = bad;
                    attrs["POSITION"] = d.vec3(v);
                } else if (name == "NORMAL") {
                    attrs["NORMAL"] = d.vec3({{0, 0, 1}, {0, bad, 1}, {0, 0, 1}});
                } else {
                    attrs["TEXCOORD_0"] = d.vec2({{0, 0}, {bad, 0}, {0, 0}});
                }
                d.mesh({{"attributes", attrs}});
                d.scene({d.node({{"mesh", 0}})});
                expect(errorOf([&] { loadText(d.gltf(), "nan.gltf"); }),
                       {"nan.gltf", attribute, "/accessors/1", "element 1"});
            }
        }
    }
    SECTION("missing POSITION and dangling references") {
        Doc d = triangleDoc();
        d.j["meshes"][0]["primitives"][0]["attributes"] = {{"NORMAL", 0}};
        expect(errorOf([&] { loadText(d.gltf(), "ref.gltf"); }), {"ref.gltf", "/meshes/0/primitives/0", "POSITION"});
        d = triangleDoc();
        d.j["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 7;
        expect(errorOf([&] { loadText(d.gltf(), "ref.gltf"); }), {"ref.gltf", "/meshes/0/primitives/0", "7"});
        d = triangleDoc();
        d.j["nodes"][0]["mesh"] = 3;
        expect(errorOf([&] { loadText(d.gltf(), "ref.gltf"); }), {"ref.gltf", "/nodes/0/mesh", "3 does not exist in /meshes"});
        d = triangleDoc();
        d.j["nodes"][0]["children"] = {5};
        expect(errorOf([&] { loadText(d.gltf(), "ref.gltf"); }), {"ref.gltf", "/nodes/0", "children"});
        d = triangleDoc();
        d.j["scenes"][0]["nodes"] = {2};
        expect(errorOf([&] { loadText(d.gltf(), "ref.gltf"); }), {"ref.gltf", "/scenes/0"});
        d = triangleDoc();
        d.j["scene"] = 4;
        expect(errorOf([&] { loadText(d.gltf(), "ref.gltf"); }), {"ref.gltf", "/scene", "4 does not exist in /scenes"});
        d = triangleDoc();
        d.j["meshes"][0]["primitives"][0]["material"] = 2;
        expect(errorOf([&] { loadText(d.gltf(), "ref.gltf"); }), {"ref.gltf", "/meshes/0/primitives/0/material", "2 does not exist"});
        d = triangleDoc();
        d.j["nodes"][0]["extensions"]["KHR_lights_punctual"]["light"] = 0;
        expect(errorOf([&] { loadText(d.gltf(), "ref.gltf"); }), {"ref.gltf", "/nodes/0/extensions/KHR_lights_punctual/light", "0 does not exist"});
        d = triangleDoc();
        d.j["nodes"][0]["camera"] = 0;
        expect(errorOf([&] { loadText(d.gltf(), "ref.gltf"); }), {"ref.gltf", "/nodes/0/camera", "0 does not exist"});
    }
    SECTION("node cycles and nodes with two parents") {
        Doc d = triangleDoc();
        d.j["nodes"][0]["children"] = {0};
        expect(errorOf([&] { loadText(d.gltf(), "cycle.gltf"); }), {"cycle.gltf", "/nodes/0", "cycle"});
        d.j["nodes"][0]["children"] = {1};
        d.j["nodes"].push_back({{"children", {0}}});
        expect(errorOf([&] { loadText(d.gltf(), "cycle.gltf"); }), {"cycle.gltf", "/nodes/", "cycle"});
        d = triangleDoc();
        d.j["nodes"][0]["children"] = {2};
        d.j["nodes"].push_back({{"children", {2}}});
        d.j["nodes"].push_back(json::object());
        expect(errorOf([&] { loadText(d.gltf(), "parents.gltf"); }), {"parents.gltf", "/nodes/2", "two parents"});
        d = triangleDoc();
        d.j["scenes"][0]["nodes"] = {0, 0};
        expect(errorOf([&] { loadText(d.gltf(), "twice.gltf"); }), {"twice.gltf", "/scenes/0/nodes/1", "listed twice"});
    }
    SECTION("bad transforms") {
        Doc d = triangleDoc();
        d.j["nodes"][0]["matrix"] = {1, 0, 0};
        expect(errorOf([&] { loadText(d.gltf(), "tf.gltf"); }), {"tf.gltf", "/nodes/0", "matrix"});
        d = triangleDoc();
        d.j["nodes"][0]["rotation"] = {0, 0, 0, 0};
        expect(errorOf([&] { loadText(d.gltf(), "tf.gltf"); }), {"tf.gltf", "/nodes/0", "rotation"});
    }
    SECTION("URIs outside the scene's folder are refused") {
        TempDir dir;
        fs::create_directories(dir.path / "scene");
        dir.write("secret.bin", std::vector<uint8_t>(36, 0));
        Doc d = triangleDoc();
        for (const char* uri : {"../secret.bin", "sub/../../secret.bin", "%2e%2e/secret.bin", "..\\secret.bin"}) {
            json doc = d.j;
            doc["buffers"] = json::array({{{"byteLength", 36}, {"uri", uri}}});
            const std::string path = dir.write("scene/dots.gltf", doc.dump()).string();
            expect(errorOf([&] { (void)loadGltf(path); }), {"dots.gltf", "/buffers/0", ".."});
        }
        for (const char* uri : {"/etc/passwd", "file:///etc/passwd", "http://example.com/a.bin"}) {
            json doc = d.j;
            doc["buffers"] = json::array({{{"byteLength", 36}, {"uri", uri}}});
            const std::string path = dir.write("scene/abs.gltf", doc.dump()).string();
            expect(errorOf([&] { (void)loadGltf(path); }), {"abs.gltf", "/buffers/0"});
        }
        // In memory without a folder: no file access at all.
        json doc = d.j;
        doc["buffers"] = json::array({{{"byteLength", 36}, {"uri", "data.bin"}}});
        expect(errorOf([&] { loadText(doc.dump(), "mem.gltf"); }), {"mem.gltf", "/buffers/0"});
    }
    SECTION("CVE-2022-3008: no shell expansion of image URIs") {
        TempDir dir;
        const std::string poc = "{\"images\":[{\"uri\":\"a`echo iamhere > poc`\"}],\"asset\":{\"version\":\"2.0\"}}";
        const std::string path = dir.write("poc.gltf", poc).string();
        const auto cwd = fs::current_path();
        fs::current_path(dir.path);
        const std::string message = errorOf([&] { (void)loadGltf(path); });
        fs::current_path(cwd);
        CHECK(message == "<no error>");  // no texture reads the image, so it need not exist
        CHECK_FALSE(fs::exists(dir.path / "poc"));
    }
    SECTION("missing external buffer and image files") {
        TempDir dir;
        Doc d = triangleDoc();
        json doc = d.j;
        doc["buffers"] = json::array({{{"byteLength", 36}, {"uri", "missing.bin"}}});
        const std::string path = dir.write("miss.gltf", doc.dump()).string();
        expect(errorOf([&] { (void)loadGltf(path); }), {"miss.gltf", "/buffers/0", "missing.bin"});
        // An image is required only where the contract reads it: a base colour texture's, not a
        // metallic-roughness texture's (nor an image no texture uses).
        Doc e = triangleDoc();
        e.j["images"] = json::array({{{"uri", "missing.png"}}});
        e.j["textures"] = json::array({{{"source", 0}}});
        e.j["materials"] = json::array({{{"pbrMetallicRoughness", {{"metallicRoughnessTexture", {{"index", 0}}}}}}});
        e.j["meshes"][0]["primitives"][0]["material"] = 0;
        const std::string path2 = dir.write("miss2.gltf", e.gltf()).string();
        CHECK(errorOf([&] { (void)loadGltf(path2); }) == "<no error>");
        const Scene loaded = loadGltf(path2);  // tinygltf's own warning is passed on, with the file's name
        REQUIRE(loaded.warnings.size() >= 1);
        CHECK_THAT(loaded.warnings[0], Catch::Contains("miss2.gltf") && Catch::Contains("missing.png"));
        e.j["materials"][0]["pbrMetallicRoughness"] = {{"baseColorTexture", {{"index", 0}}}};
        const std::string path3 = dir.write("miss3.gltf", e.gltf()).string();
        expect(errorOf([&] { (void)loadGltf(path3); }), {"miss3.gltf", "/images/0", "missing.png"});
    }
    SECTION("data URI shorter than byteLength") {
        Doc d = triangleDoc();
        json doc = d.j;
        doc["buffers"] =
            json::array({{{"byteLength", 1ull << 40}, {"uri", "data:application/octet-stream;base64,AAAA"}}});
        expect(errorOf([&] { loadText(doc.dump(), "uri.gltf"); }), {"uri.gltf", "/buffers/0", "byteLength"});
    }
    SECTION("image bufferView out of range") {
        Doc d = triangleDoc();
        d.j["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", 32}, {"byteLength", 1000}});
        d.j["images"] = json::array({{{"bufferView", 1}, {"mimeType", "image/png"}}});
        d.j["textures"] = json::array({{{"source", 0}}});
        d.material({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}});
        d.j["meshes"][0]["primitives"][0]["material"] = 0;
        expect(errorOf([&] { loadText(d.gltf(), "img.gltf"); }), {"img.gltf: /bufferViews/1: ", "exceed /buffers/0"});
    }
    SECTION("undecodable image") {
        Doc d = triangleDoc();
        d.j["images"] = json::array({{{"uri", "data:image/png;base64," + base64({1, 2, 3, 4, 5, 6, 7, 8})}}});
        d.j["textures"] = json::array({{{"source", 0}}});
        d.material({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}});
        expect(errorOf([&] { loadText(d.gltf(), "img.gltf"); }), {"img.gltf", "/images/0", "decode"});
    }
    SECTION("PNG whose first IDAT chunk is empty") {  // stb_image 2.27 would memcpy to a null pointer
        std::vector<uint8_t> image = png(1, 1, 6, 8, {1, 2, 3, 4});
        std::vector<uint8_t> empty = {0, 0, 0, 0, 'I', 'D', 'A', 'T'};
        const uint32_t crc = ~crc32(empty.data() + 4, 4);
        for (int s = 24; s >= 0; s -= 8) empty.push_back(uint8_t(crc >> s));
        image.insert(image.begin() + 8 + 25, empty.begin(), empty.end());  // after the signature and IHDR
        Doc d = triangleDoc();
        d.j["images"] = json::array({{{"uri", "data:image/png;base64," + base64(image)}}});
        d.j["textures"] = json::array({{{"source", 0}}});
        d.material({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}});
        expect(errorOf([&] { loadText(d.gltf(), "idat.gltf"); }), {"idat.gltf", "/images/0", "IDAT"});
    }
    SECTION("bad material and light extras") {
        Doc d = triangleDoc();
        d.material({{"extras", {{"phong", {{"diffuse", {1, 2}}}}}}});
        expect(errorOf([&] { loadText(d.gltf(), "ex.gltf"); }), {"ex.gltf", "/materials/0", "diffuse"});
        d = triangleDoc();
        d.light({{"type", "point"}, {"extras", {{"phong", {{"attenuation", "x"}}}}}});
        d.j["nodes"][0]["extensions"]["KHR_lights_punctual"]["light"] = 0;
        expect(errorOf([&] { loadText(d.gltf(), "ex.gltf"); }), {"ex.gltf", "/lights/0", "attenuation"});
        d = triangleDoc();
        d.light({{"type", "spot"}, {"spot", json::object()}, {"extras", {{"phong", {{"shadows", 1}}}}}});
        d.j["nodes"][0]["extensions"]["KHR_lights_punctual"]["light"] = 0;
        expect(errorOf([&] { loadText(d.gltf(), "ex.gltf"); }), {"ex.gltf", "/lights/0", "shadows", "boolean"});
    }
    SECTION("unsupported required extension") {
        Doc d = triangleDoc();
        d.use("KHR_draco_mesh_compression", true);
        expect(errorOf([&] { loadText(d.gltf(), "ext.gltf"); }),
               {"ext.gltf: /extensionsRequired: ", "KHR_draco_mesh_compression", "not supported"});
    }
    SECTION("malformed GLB containers") {
        const std::vector<uint8_t> good = triangleDoc().glb();
        std::vector<uint8_t> bad = good;
        bad[4] = 1;  // version 1
        expect(errorOf([&] { loadBytes(bad, "v1.glb"); }), {"v1.glb", "GLB"});
        bad = good;
        bad[8] = 0xff, bad[9] = 0xff, bad[10] = 0xff, bad[11] = 0x7f;  // length > file
        expect(errorOf([&] { loadBytes(bad, "len.glb"); }), {"len.glb", "GLB"});
        bad = good;
        bad[12] = 0xf0, bad[13] = 0xff, bad[14] = 0xff, bad[15] = 0xff;  // JSON chunk length wraps 20 + length
        expect(errorOf([&] { loadBytes(bad, "chunk.glb"); }), {"chunk.glb", "GLB"});
        bad.assign(good.begin(), good.begin() + 16);
        expect(errorOf([&] { loadBytes(bad, "short.glb"); }), {"short.glb", "GLB"});
    }
}

TEST_CASE("cameras: zfar, orthographic cameras skipped", "[gltf]") {
    Doc d = triangleDoc();
    d.camera({{"type", "orthographic"}, {"orthographic", {{"xmag", 1}, {"ymag", 1}, {"znear", 0.1}, {"zfar", 10}}}});
    d.camera({{"type", "perspective"}, {"perspective", {{"yfov", 0.7}, {"znear", 0.5}, {"zfar", 50}}}});
    d.j["nodes"][0]["camera"] = 0;
    d.node({{"camera", 1}, {"translation", {0, 0, 4}}});
    d.j["scenes"][0]["nodes"] = {0, 1};
    const Scene s = loadText(d.gltf());
    REQUIRE(s.camera.has_value());
    CHECK(s.camera->zfar == 50.0);
    CHECK(s.camera->znear == 0.5);
    CHECK(s.camera->yfov == 0.7);
    checkVec(cameraPosition(*s.camera), {0, 0, 4});
    CHECK(s.warnings.size() == 1);
    CHECK(sceneCamera(s, 2.0).yfov == 0.7);  // the scene's camera wins over the default
}

TEST_CASE("corrupted files never crash: truncations and byte flips", "[gltf]") {
    Doc d;
    d.material({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}},
                {"extras", {{"phong", {{"shininess", 8}}}}}});
    d.j["images"] = json::array({{{"bufferView", d.view(bmp(2, 2, {{1, 2, 3}, {4, 5, 6}, {7, 8, 9}, {10, 11, 12}}))},
                                  {"mimeType", "image/bmp"}}});
    d.j["textures"] = json::array({{{"source", 0}}});
    const int l = d.light({{"type", "spot"}, {"spot", json::object()}});
    d.mesh({{"attributes", {{"POSITION", d.vec3(kQuad)}, {"NORMAL", d.vec3(std::vector<glm::vec3>(4, {0, 0, 1}))}}},
            {"indices", d.indices(std::vector<uint8_t>{0, 1, 2, 0, 2, 3}, kUByte)},
            {"material", 0}});
    d.node({{"mesh", 0}, {"children", {1}}});
    d.node({{"extensions", {{"KHR_lights_punctual", {{"light", l}}}}}, {"translation", {1, 2, 3}}});
    d.scene({0});
    const std::vector<uint8_t> glb = d.glb();
    REQUIRE_NOTHROW(loadBytes(glb));

    size_t loaded = 0, rejected = 0;
    auto attempt = [&](const std::vector<uint8_t>& bytes) {
        try {
            loadBytes(bytes, "fuzz.glb");
            ++loaded;
        } catch (const SceneError& e) {
            ++rejected;
            CHECK_THAT(e.what(), Catch::StartsWith("fuzz.glb: "));
        }
        // Any other exception escapes and fails the test.
    };
    for (size_t n = 0; n < glb.size(); n += 3) attempt(std::vector<uint8_t>(glb.begin(), glb.begin() + long(n)));
    std::mt19937 rng(1234);
    for (int trial = 0; trial < 3000; ++trial) {
        std::vector<uint8_t> bytes = glb;
        const int flips = 1 + int(rng() % 3);
        for (int k = 0; k < flips; ++k) {
            const size_t at = rng() % bytes.size();
            static const uint8_t values[] = {'0', '9', '-', '"', '}', ']', ',', 0x00, 0xff, 0x7f};
            bytes[at] = (rng() % 2) ? values[rng() % sizeof(values)] : uint8_t(rng());
        }
        attempt(bytes);
    }
    CHECK(rejected > 0);
    CHECK(loaded > 0);
}

TEST_CASE("every number of a valid document replaced by extreme values never crashes", "[gltf]") {
    Doc d;
    d.material({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}, {"roughnessFactor", 0.5}}},
                {"extras", {{"phong", {{"shininess", 8}, {"diffuse", {1, 1, 1}}}}}}});
    d.j["images"] = json::array({{{"bufferView", d.view(bmp(2, 2, {{1, 2, 3}, {4, 5, 6}, {7, 8, 9}, {10, 11, 12}}))},
                                  {"mimeType", "image/bmp"}}});
    d.j["samplers"] = json::array({{{"wrapS", 33071}, {"minFilter", 9987}}});
    d.j["textures"] = json::array({{{"source", 0}, {"sampler", 0}}});
    const int l = d.light({{"type", "spot"}, {"range", 5}, {"spot", {{"outerConeAngle", 0.5}}}});
    const int cam = d.camera({{"type", "perspective"}, {"perspective", {{"yfov", 0.5}, {"znear", 0.1}, {"zfar", 10}}}});
    const int pos = d.vec3(kQuad);
    const int sparseIdx = d.view(bytesOf(std::vector<uint8_t>{1, 0, 0, 0}));
    const int sparseVal = d.view(bytesOf(std::vector<glm::vec3>{{2, 2, 2}}));
    d.j["accessors"][pos]["sparse"] = {{"count", 1},
                                       {"indices", {{"bufferView", sparseIdx}, {"componentType", kUByte}}},
                                       {"values", {{"bufferView", sparseVal}}}};
    d.mesh({{"attributes", {{"POSITION", pos}, {"TEXCOORD_0", d.vec2({{0, 0}, {1, 0}, {1, 1}, {0, 1}})}}},
            {"indices", d.indices(std::vector<uint32_t>{0, 1, 2, 0, 2, 3}, kUInt)},
            {"material", 0}});
    d.node({{"mesh", 0}, {"children", {1, 2}}, {"rotation", {0, 0, 0, 1}}});
    d.node({{"extensions", {{"KHR_lights_punctual", {{"light", l}}}}}, {"translation", {1, 2, 3}}});
    d.node({{"camera", cam}, {"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}}});
    d.scene({0});
    REQUIRE_NOTHROW(loadText(d.gltf()));

    const json values[] = {
        -1,  0,      1,    3, 255, 4294967295u, 4294967297ull, 9223372036854775807ll, 18446744073709551615ull,
        0.5, -1e300, 1e300};
    std::vector<json::json_pointer> numbers;
    std::function<void(const json&, const json::json_pointer&)> walk = [&](const json& v, const json::json_pointer& p) {
        if (v.is_number()) numbers.push_back(p);
        if (v.is_object())
            for (auto it = v.begin(); it != v.end(); ++it) walk(*it, p / it.key());
        if (v.is_array())
            for (size_t i = 0; i < v.size(); ++i) walk(v[i], p / i);
    };
    Doc withBuffer = d;
    withBuffer.j["buffers"] =
        json::array({{{"byteLength", d.bin.size()}, {"uri", "data:application/octet-stream;base64," + base64(d.bin)}}});
    walk(withBuffer.j, json::json_pointer());
    REQUIRE(numbers.size() > 50);
    size_t rejected = 0;
    for (const auto& p : numbers)
        for (const json& v : values) {
            json doc = withBuffer.j;
            doc[p] = v;
            const std::string text = doc.dump();
            try {
                loadText(text, "num.gltf");
            } catch (const SceneError& e) {
                ++rejected;
                CHECK_THAT(e.what(), Catch::StartsWith("num.gltf: "));
            }
        }
    CHECK(rejected > 0);
}

TEST_CASE("the default limits are the documented ones", "[gltf]") {
    const LoadLimits limits;
    CHECK(limits.triangles == 33554432u);       // 2^25 instanced triangles
    CHECK(limits.vertices == 33554432u);        // 2^25 instanced vertices
    CHECK(limits.textureBytes == 2147483648u);  // 2 GiB of decoded base colour textures
    CHECK(limits.documentBytes == 134217728u);  // 128 MiB of the document as tinygltf holds it
}

TEST_CASE("a document that tinygltf would hold in more than LoadLimits::documentBytes is refused before it is parsed",
          "[gltf]") {
    // tinygltf keeps 456 bytes per node however short its JSON: 1M empty nodes are 3 MB of text and
    // about 500 MiB parsed (measured: 836 MB peak before this limit, 152 MB with it, 131 MB at rest).
    auto emptyNodes = [](size_t n) {
        std::string text = R"({"asset":{"version":"2.0"},"nodes":[)";
        for (size_t i = 0; i < n; ++i) text += i ? ",{}" : "{}";
        return text + "]}";
    };
    expect(errorOf([&] { loadText(emptyNodes(1000000), "nodes.gltf"); }),
           {"nodes.gltf: /nodes: 1000000 objects, ", "once parsed, over the limit of 128.0 MiB (LoadLimits::documentBytes)"});
    // Free-form extras cost a tinygltf::Value (152 bytes) per value.
    std::string extras = R"({"asset":{"version":"2.0"},"nodes":[{"extras":[)";
    for (int i = 0; i < 1000000; ++i) extras += i ? ",0" : "0";
    expect(errorOf([&] { loadText(extras + "]}]}", "extras.gltf"); }), {"extras.gltf: /nodes: 1 object, "});
    // The limit is the caller's: 2000 nodes take about 1 MB.
    LoadLimits limits;
    limits.documentBytes = 1 << 20;
    CHECK(loadText(emptyNodes(1000), "nodes.gltf", limits).instances.empty());
    expect(errorOf([&] { loadText(emptyNodes(3000), "nodes.gltf", limits); }), {"nodes.gltf: /nodes: 3000 objects, "});
}

TEST_CASE("a scene instancing too many triangles or vertices is refused before decoding", "[gltf]") {
    // An accessor without a bufferView is 2^20 zero vertices (the most the loader allows) from a
    // few bytes of JSON: instancing it is cheap in the file and expensive in the renderer.
    constexpr uint64_t kVertices = uint64_t(1) << 20;
    auto instanced = [&](int nodes, bool indexed) {
        Doc d;
        json prim = {{"attributes", {{"POSITION", d.accessor(-1, kFloat, kVertices, "VEC3")}}}};
        if (indexed) prim["indices"] = d.indices(std::vector<uint8_t>{0, 1, 2}, kUByte);
        d.mesh(prim);
        std::vector<int> roots;
        for (int i = 0; i < nodes; ++i) roots.push_back(d.node({{"mesh", 0}}));
        d.scene(roots);
        return d.gltf();
    };
    SECTION("triangles") {
        // Non-indexed: 349525 triangles per node. Node k brings the total to (k + 1) * 349525,
        // which first exceeds 2^25 = 33554432 at k = 96.
        expect(errorOf([&] { loadText(instanced(100, false), "many.gltf"); }),
               {"many.gltf: /nodes/96: ", "scene instances 34952500 triangles", "limit of 33554432"});
    }
    SECTION("vertices") {
        // One triangle per node, but every node transforms 2^20 vertices: 33 nodes are 34603008.
        expect(errorOf([&] { loadText(instanced(33, true), "verts.gltf"); }),
               {"verts.gltf: /nodes/32: ", "scene instances 34603008 vertices", "limit of 33554432"});
        const Scene s = loadText(instanced(32, true), "verts.gltf");  // exactly 2^25: at the limit, not over
        CHECK(s.instances.size() == 32);
        CHECK(s.geometries.size() == 1);  // the mesh is decoded once, whatever the number of nodes
    }
    SECTION("child nodes count, nodes outside the scene do not") {
        Doc d = triangleDoc();  // nodes[0]: one triangle
        std::vector<int> children;
        for (int i = 0; i < 4; ++i) children.push_back(d.node({{"mesh", 0}}));
        const int parent = d.node({{"mesh", 0}, {"children", children}});  // nodes[5]
        d.node({{"mesh", 0}});                                             // nodes[6], in no scene
        d.scene({0, parent});
        // Depth first from the roots: nodes 0, 5, 1, 2, 3, 4; the sixth triangle is node 4's.
        expect(errorOf([&] { loadText(d.gltf(), "tree.gltf", {.triangles = 5}); }),
               {"tree.gltf: /nodes/4: ", "scene instances 6 triangles", "limit of 5"});
        CHECK(loadText(d.gltf(), "tree.gltf", {.triangles = 6}).instances.size() == 6);
    }
}

TEST_CASE("decoded textures are held to a budget, checked from the image header before decoding", "[gltf]") {
    // A 4x4 texture is stored as 16 + 4 + 1 texels (its mip chain) of 16 bytes (linear float RGBA).
    constexpr uint64_t k4x4 = 16 * (16 + 4 + 1);
    auto textured = [](const std::string& mime, const std::vector<uint8_t>& image, int textures) {
        Doc d = triangleDoc();
        d.j["images"] = json::array({{{"uri", "data:" + mime + ";base64," + base64(image)}}});
        for (int t = 0; t < textures; ++t) {
            d.j["textures"].push_back({{"source", 0}});
            d.material({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", t}}}}}});
        }
        return d.gltf();
    };
    const std::vector<uint8_t> image = bmp(4, 4, std::vector<std::array<uint8_t, 3>>(16, {10, 20, 30}));

    SECTION("every texture counts, also two that share one image") {
        CHECK(loadText(textured("image/bmp", image, 2), "tex.gltf", {.textureBytes = 2 * k4x4}).textures.size() == 2);
        expect(errorOf([&] { loadText(textured("image/bmp", image, 2), "tex.gltf", {.textureBytes = 2 * k4x4 - 1}); }),
               {"tex.gltf: /images/0: ", "4x4", "672 bytes", "limit of 671 bytes"});
    }
    SECTION("a PNG header is charged before its data is decoded") {
        // The signature and IHDR of a 256x256 RGBA PNG, and no image data: decoding would fail, so
        // an error about the budget shows that it was checked first. 256x256 and its mip chain are
        // (4 * 256^2 - 1) / 3 = 87381 texels, 1398096 bytes = 1.3 MiB.
        std::vector<uint8_t> header = png(1, 1, 6, 8, {1, 2, 3, 4});
        header[18] = 1, header[19] = 0, header[22] = 1, header[23] = 0;  // width and height 256, big-endian
        header.resize(8 + 4 + 4 + 13 + 4);
        expect(errorOf([&] { loadText(textured("image/png", header, 1), "png.gltf", {.textureBytes = 1 << 20}); }),
               {"png.gltf: /images/0: ", "256x256", "1.3 MiB", "limit of 1.0 MiB"});
        expect(errorOf([&] { loadText(textured("image/png", header, 1), "png.gltf"); }),
               {"png.gltf: /images/0: ", "decode"});
    }
    SECTION("a texture too large by itself is refused from its JPEG or BMP header") {
        std::vector<uint8_t> jpeg = jpeg4x4();
        for (size_t i = 0; i + 8 < jpeg.size(); ++i)
            if (jpeg[i] == 0xFF && jpeg[i + 1] == 0xC0) {  // SOF0: length, precision, height, width (big-endian)
                jpeg[i + 5] = 0, jpeg[i + 6] = 1, jpeg[i + 7] = 0x9C, jpeg[i + 8] = 0x40;  // 40000 x 1
                break;
            }
        expect(errorOf([&] { loadText(textured("image/jpeg", jpeg, 1), "jpg.gltf"); }),
               {"jpg.gltf: /images/0: ", "image 40000x1 is too large", "32768 per side"});
        std::vector<uint8_t> wide = image;
        wide[18] = 0x40, wide[19] = 0x9C, wide[22] = 1;  // BITMAPINFOHEADER: width 40000, height 1 (little-endian)
        wide.resize(5000);  // the one bit per texel that an uncompressed BMP needs at least
        expect(errorOf([&] { loadText(textured("image/bmp", wide, 1), "bmp.gltf"); }),
               {"bmp.gltf: /images/0: ", "image 40000x1 is too large"});
    }
}
