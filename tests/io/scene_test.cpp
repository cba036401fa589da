// Scene helpers: bounds, the contract's default camera and the draw list, checked against values
// worked out by hand from docs/scene-and-lighting.md.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <numbers>
#include <string>

#include "tessera/gltf.h"
#include "tessera/scene.h"
#include "tessera/detail/vertex.h"  // triangleCount

using namespace tessera;

namespace {

glm::mat4 translate(float x, float y, float z) {
    glm::mat4 m(1.0f);
    m[3] = glm::vec4(x, y, z, 1);
    return m;
}

Scene twoPointScene(glm::vec3 a, glm::vec3 b) {
    Scene s;
    Geometry g;
    g.positions = {a, b, a};
    s.geometries.push_back(g);
    s.materials.push_back(Material{});
    s.instances.push_back(Instance{0, 0, glm::mat4(1.0f)});
    return s;
}

bool finite(const Camera& c) {
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j)
            if (!std::isfinite(c.worldFromView[i][j])) return false;
    return std::isfinite(c.yfov) && std::isfinite(c.znear) && std::isfinite(c.zfar) && c.znear > 0 && c.zfar > c.znear;
}

}  // namespace

TEST_CASE("sceneBounds covers every instance's world-space vertices", "[scene]") {
    Scene s;
    Geometry g;
    g.positions = {{0, 0, 0}, {1, 2, 3}, {0, 0, 0}};
    s.geometries.push_back(g);
    s.instances.push_back(Instance{0, 0, glm::mat4(1.0f)});
    glm::mat4 m = translate(10, 0, 0);
    m[0][0] = m[1][1] = m[2][2] = 2;  // scale 2, then translate
    s.instances.push_back(Instance{0, 0, m});
    glm::mat4 r(1.0f);  // 90 deg about Z: (x, y, z) -> (-y, x, z)
    r[0] = glm::vec4(0, 1, 0, 0);
    r[1] = glm::vec4(-1, 0, 0, 0);
    s.instances.push_back(Instance{0, 0, r});
    const Bounds b = sceneBounds(s);
    // Points: (0,0,0), (1,2,3); (10,0,0), (12,4,6); (0,0,0), (-2,1,3)
    CHECK(b.min == glm::dvec3(-2, 0, 0));
    CHECK(b.max == glm::dvec3(12, 4, 6));

    const Bounds empty = sceneBounds(Scene{});
    CHECK(empty.min.x > empty.max.x);
}

TEST_CASE("default camera frames the bounding sphere from +Z", "[scene]") {
    const Scene s = twoPointScene({-1, -1, -1}, {1, 1, 1});
    const double r = std::sqrt(3.0), pi = std::numbers::pi;
    for (double aspect : {16.0 / 9.0, 1.0, 0.5}) {
        DYNAMIC_SECTION("aspect " << aspect) {
            const Camera c = sceneCamera(s, aspect);
            const double half = std::min(pi / 8, std::atan(std::tan(pi / 8) * aspect));
            const double dist = r / std::sin(half);
            CHECK(c.yfov == Approx(pi / 4));
            CHECK(c.znear == Approx((dist - r) / 2));
            CHECK(c.zfar == Approx(2 * (dist + r)));
            const glm::dvec3 eye = cameraPosition(c);
            CHECK(eye.x == Approx(0).margin(1e-12));
            CHECK(eye.y == Approx(0).margin(1e-12));
            CHECK(eye.z == Approx(dist));
            // Looks down -Z with +Y up: the view rotation is the identity.
            for (int i = 0; i < 3; ++i)
                for (int j = 0; j < 3; ++j) CHECK(c.worldFromView[i][j] == Approx(i == j ? 1.0 : 0.0).margin(1e-12));
            // Every corner of the box is inside the view frustum.
            const glm::dmat4 clip = clipFromWorld(c, aspect);
            for (int k = 0; k < 8; ++k) {
                const glm::dvec4 p = clip * glm::dvec4(k & 1 ? 1 : -1, k & 2 ? 1 : -1, k & 4 ? 1 : -1, 1);
                INFO("corner " << k);
                CHECK(std::abs(p.x) <= p.w * (1 + 1e-12));
                CHECK(std::abs(p.y) <= p.w * (1 + 1e-12));
                CHECK(p.z >= 0);
                CHECK(p.z <= p.w);
            }
        }
    }
}

TEST_CASE("default camera is finite for empty and degenerate scenes", "[scene]") {
    CHECK(finite(sceneCamera(Scene{}, 16.0 / 9.0)));
    CHECK(finite(sceneCamera(twoPointScene({2, 3, 4}, {2, 3, 4}), 1.0)));
    const Camera far = sceneCamera(twoPointScene({1e6f, 1e6f, 1e6f}, {1e6f, 1e6f, 1e6f}), 1.0);
    CHECK(finite(far));
    CHECK(cameraPosition(far).z > 1e6);
    CHECK(finite(sceneCamera(twoPointScene({1e6f, 0, 0}, {1e6f, 0, 1e-30f}), 1.0)));
    CHECK(finite(sceneCamera(twoPointScene({0, 0, 0}, {1, 1, 1}), 0.0)));  // bad aspect
}

TEST_CASE("sceneCamera returns the scene's camera when there is one", "[scene]") {
    Scene s = twoPointScene({0, 0, 0}, {1, 1, 1});
    Camera c;
    c.yfov = 0.3;
    c.znear = 2;
    c.zfar = 7;
    c.worldFromView[3] = glm::dvec4(5, 6, 7, 1);
    s.camera = c;
    const Camera got = sceneCamera(s, 1.5);
    CHECK(got.yfov == 0.3);
    CHECK(got.znear == 2);
    CHECK(got.zfar == 7);
    CHECK(got.worldFromView == c.worldFromView);
}

TEST_CASE("sceneDraws: one draw per instance pointing into the geometry", "[scene]") {
    Scene s;
    Geometry a, b;
    a.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    a.normals = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
    a.uvs = {{0, 0}, {1, 0}, {0, 1}};
    b.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    b.indices = {0, 1, 2, 0, 2, 3};
    s.geometries = {a, b};
    Material single, twoSided;
    twoSided.doubleSided = true;
    s.materials = {single, twoSided};
    s.instances.push_back(Instance{0, 1, translate(1, 2, 3)});
    s.instances.push_back(Instance{1, 0, glm::mat4(1.0f)});
    s.instances.push_back(Instance{0, 0, translate(4, 5, 6)});

    const std::vector<Draw> draws = sceneDraws(s);
    REQUIRE(draws.size() == 3);
    CHECK(draws[0].mesh.positions.data() == s.geometries[0].positions.data());
    CHECK(draws[0].mesh.positions.size() == 3);
    CHECK(draws[0].mesh.normals.data() == s.geometries[0].normals.data());
    CHECK(draws[0].mesh.uvs.size() == 3);
    CHECK(draws[0].mesh.indices.empty());
    CHECK(draws[0].worldFromModel == translate(1, 2, 3));
    CHECK(draws[0].cull == CullMode::None);
    CHECK(draws[0].material == 1);

    CHECK(draws[1].mesh.indices.data() == s.geometries[1].indices.data());
    CHECK(draws[1].mesh.indices.size() == 6);
    CHECK(draws[1].mesh.normals.empty());
    CHECK(draws[1].cull == CullMode::Back);
    CHECK(draws[1].material == 0);
    CHECK(triangleCount(draws[1].mesh) == 2);

    CHECK(draws[2].worldFromModel == translate(4, 5, 6));
    CHECK(draws[2].cull == CullMode::Back);
}

TEST_CASE("a loaded raw-JSON glTF feeds the scene helpers", "[scene]") {
    // Two triangles' worth of positions: (0,0,0), (2,0,0), (0,4,0), as little-endian floats in base64.
    const float p[9] = {0, 0, 0, 2, 0, 0, 0, 4, 0};
    unsigned char bytes[36];
    std::memcpy(bytes, p, 36);
    static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string b64;
    for (int i = 0; i < 36; i += 3) {
        const uint32_t v = uint32_t(bytes[i]) << 16 | uint32_t(bytes[i + 1]) << 8 | bytes[i + 2];
        for (int k = 3; k >= 0; --k) b64 += table[v >> (6 * k) & 63];
    }
    const std::string text = R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],
        "nodes":[{"mesh":0,"translation":[0,0,-10]}],
        "meshes":[{"primitives":[{"attributes":{"POSITION":0},"material":0}]}],
        "materials":[{"doubleSided":true}],
        "accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3"}],
        "bufferViews":[{"buffer":0,"byteLength":36}],
        "buffers":[{"byteLength":36,"uri":"data:application/octet-stream;base64,)" +
                             b64 + R"("}]})";
    const Scene s =
        loadGltfFromMemory("raw.gltf", reinterpret_cast<const unsigned char*>(text.data()), text.size(), "");
    const Bounds b = sceneBounds(s);
    CHECK(b.min == glm::dvec3(0, 0, -10));
    CHECK(b.max == glm::dvec3(2, 4, -10));
    const auto draws = sceneDraws(s);
    REQUIRE(draws.size() == 1);
    CHECK(draws[0].cull == CullMode::None);
    const Camera c = sceneCamera(s, 1.0);
    const double r = std::sqrt(2.0 * 2.0 + 4.0 * 4.0) / 2;
    CHECK(cameraPosition(c).x == Approx(1));
    CHECK(cameraPosition(c).y == Approx(2));
    CHECK(cameraPosition(c).z == Approx(-10 + r / std::sin(std::numbers::pi / 8)));
}

TEST_CASE("frameLights: the scene's lights, or the camera rig turned with the camera when there are none", "[scene]") {
    // A camera looking down +X with +Y up: view +X is world +Z, view +Y world +Y, view -Z world +X.
    const Camera camera = lookAt({1, 2, 3}, {2, 2, 3}, {0, 1, 0}, 0.8, 0.1, kInfinity);
    Scene scene;
    const std::vector<Light> rig = frameLights(scene, camera);
    REQUIRE(rig.size() == 2);
    const glm::dvec3 key = glm::normalize(glm::dvec3(1.0, -0.5, 0.4)),
                     fill = glm::normalize(glm::dvec3(1.0, 0.2, -0.6));
    for (int c = 0; c < 3; ++c) {
        CHECK(rig[0].direction[c] == Approx(key[c]).margin(1e-6));
        CHECK(rig[1].direction[c] == Approx(fill[c]).margin(1e-6));
        CHECK(rig[0].ambient[c] == 0.1f);
        CHECK(rig[0].diffuse[c] == 1.0f);
        CHECK(rig[0].specular[c] == 1.0f);
        CHECK(rig[1].ambient[c] == 0.04f);
        CHECK(rig[1].diffuse[c] == 0.4f);
        CHECK(rig[1].specular[c] == 0.0f);
    }
    CHECK(rig[0].type == LightType::Directional);
    CHECK(rig[1].type == LightType::Directional);
    CHECK(frameLights(scene, camera, LightSource::Scene).empty());
    scene.lights.push_back(Light{});
    CHECK(frameLights(scene, camera).size() == 1);  // a scene with a light keeps its own
    CHECK(frameLights(scene, camera, LightSource::CameraRig).size() == 2);
}
