// Posing a scene (src/io/pose.cpp, scene.h's poseScene): glTF animations, morph targets and skins, in
// documents built here. Every expected value is worked out by hand from glTF 2.0's definitions (Appendix C's
// interpolation, the morph and skinning equations), never taken from saved output.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <numbers>
#include <string>
#include <type_traits>
#include <vector>

#include <nlohmann/json.hpp>

#include "support/gltf_builder.h"
#include "support/gltf_corpus.h"
#include "support/scenes.h"
#include "support/vec_checks.h"
#include "tessera/gltf.h"
#include "tessera/phong.h"
#include "tessera/scene.h"

using namespace tessera;
using namespace tessera::gltf_builder;

namespace {

const float kS45 = float(std::sqrt(0.5));  // sin 45° = cos 45°

// Loaded as the glTF tests load, so that the validator oracle sees these documents too (support/gltf_corpus.h).
Scene load(const Doc& d, const std::string& name = "pose.gltf") {
    const std::string text = d.gltf();
    return tessera::test::loadAndRecord(name, reinterpret_cast<const unsigned char*>(text.data()), text.size());
}

std::string errorOf(const Doc& d) {
    try {
        (void)load(d, "pose.gltf");
    } catch (const SceneError& e) {
        return e.what();
    }
    return "<no error>";
}

using tessera::test::checkVec;

glm::vec3 translationOf(const Scene& s, size_t instance) { return glm::vec3(s.instances[instance].worldFromModel[3]); }
glm::vec3 xAxisOf(const Scene& s, size_t instance) { return glm::vec3(s.instances[instance].worldFromModel[0]); }
const Geometry& drawn(const Scene& s, size_t instance) { return s.geometries[s.instances[instance].geometry]; }

// One triangle mesh (meshes[0]) drawn by `nodes` nodes (nodes[i], instance i), nothing else.
Doc triangles(int nodes) {
    Doc d;
    d.mesh({{"attributes", {{"POSITION", d.vec3(kTriangle)}}}});
    std::vector<int> roots;
    for (int i = 0; i < nodes; ++i) roots.push_back(d.node({{"mesh", 0}}));
    d.scene(roots);
    return d;
}

}  // namespace

TEST_CASE("animation samplers: LINEAR, slerp, STEP and CUBICSPLINE against hand-computed values", "[pose][gltf-corpus]") {
    Doc d = triangles(5);
    // nodes[0]: LINEAR translation keyed at t = 1 and 3.
    d.channel(0, 0, "translation", d.times({1, 3}), d.vec3({{0, 0, 0}, {4, 2, 0}}));
    // nodes[1]: LINEAR rotation from the identity to 90° about Z: slerp.
    d.channel(0, 1, "rotation", d.times({0, 1}), d.vec4({{0, 0, 0, 1}, {0, 0, kS45, kS45}}));
    // nodes[2]: STEP scale 1, 2, 3 at t = 0, 1, 2.
    d.channel(0, 2, "scale", d.times({0, 1, 2}), d.vec3({{1, 1, 1}, {2, 2, 2}, {3, 3, 3}}), "STEP");
    // nodes[3]: CUBICSPLINE translation; per key in-tangent a, value v, out-tangent b.
    d.channel(0, 3, "translation", d.times({0, 2}),
              d.vec3({{9, 9, 9}, {0, 0, 0}, {1, 0, 0}, {0, 2, 0}, {1, 1, 0}, {9, 9, 9}}), "CUBICSPLINE");
    // nodes[4]: CUBICSPLINE rotation with zero tangents, identity to 90° about Z.
    d.channel(0, 4, "rotation", d.times({0, 2}),
              d.vec4({{0, 0, 0, 0}, {0, 0, 0, 1}, {0, 0, 0, 0}, {0, 0, 0, 0}, {0, 0, kS45, kS45}, {0, 0, 0, 0}}),
              "CUBICSPLINE");
    Scene s = load(d);
    CHECK(s.warnings.empty());
    REQUIRE(s.rig.animations.size() == 1);
    CHECK(s.rig.animations[0].start == 0);
    CHECK(s.rig.animations[0].end == 3);
    REQUIRE(s.instances.size() == 5);

    SECTION("LINEAR translation, clamped to its first and last keys outside them") {
        for (const auto& [t, want] : std::vector<std::pair<double, glm::dvec3>>{
                 {0.0, {0, 0, 0}}, {1.0, {0, 0, 0}}, {1.5, {1, 0.5, 0}}, {2.0, {2, 1, 0}}, {3.0, {4, 2, 0}}, {9.0, {4, 2, 0}}}) {
            INFO("t = " << t);
            poseScene(s, t);
            checkVec(translationOf(s, 0), want);
        }
    }
    SECTION("LINEAR rotation is a slerp: a quarter of the way is 22.5°, not the normalized lerp's 21.6°") {
        poseScene(s, 0.25);
        const double a = std::numbers::pi / 8;
        checkVec(xAxisOf(s, 1), {std::cos(a), std::sin(a), 0});
        poseScene(s, 1.0);
        checkVec(xAxisOf(s, 1), {0, 1, 0});
    }
    SECTION("STEP holds each key until the next") {
        for (const auto& [t, want] : std::vector<std::pair<double, double>>{{0.0, 1}, {0.999, 1}, {1.0, 2}, {1.5, 2}, {2.5, 3}}) {
            INFO("t = " << t);
            poseScene(s, t);
            CHECK(s.instances[2].worldFromModel[0][0] == float(want));
        }
    }
    SECTION("CUBICSPLINE translation: the Hermite form with tangents scaled by the key interval (2 s)") {
        // t = 1: s = 0.5, h00 = 0.5, h10 = 0.125, h01 = 0.5, h11 = -0.125:
        // 0.5 v0 + 2 * 0.125 b0 + 0.5 v1 + 2 * -0.125 a1 = (0.25, 0, 0) + (0.5, 0.5, 0) + (0, -0.5, 0).
        poseScene(s, 1.0);
        checkVec(translationOf(s, 3), {0.75, 0, 0});
        // t = 0.5: s = 0.25, h00 = 0.84375, h10 = 0.140625, h01 = 0.15625, h11 = -0.046875:
        // (0.28125, 0, 0) + (0.15625, 0.15625, 0) + (0, -0.1875, 0).
        poseScene(s, 0.5);
        checkVec(translationOf(s, 3), {0.4375, -0.03125, 0});
        poseScene(s, 5.0);  // after the last key: its value, not its tangents
        checkVec(translationOf(s, 3), {1, 1, 0});
    }
    SECTION("CUBICSPLINE rotation is normalized: halfway between 0° and 90° with zero tangents is 45°") {
        // 0.5 * (0, 0, 0, 1) + 0.5 * (0, 0, s, s) has length 0.92; normalized it is the rotation by 45°.
        poseScene(s, 1.0);
        checkVec(xAxisOf(s, 4), {kS45, kS45, 0});
    }
}

TEST_CASE("without a time nodes keep their own TRS, and the animation index picks the animation", "[pose][gltf-corpus]") {
    Doc d = triangles(1);
    d.j["nodes"][0]["translation"] = {7, 0, 0};
    d.channel(0, 0, "translation", d.times({0, 2}), d.vec3({{0, 0, 0}, {4, 2, 0}}));
    d.channel(1, 0, "translation", d.times({0}), d.vec3({{0, 0, 5}}));  // one key: it holds at every time
    Scene s = load(d);
    checkVec(translationOf(s, 0), {7, 0, 0});
    poseScene(s, 1.0);
    checkVec(translationOf(s, 0), {2, 1, 0});
    poseScene(s);
    checkVec(translationOf(s, 0), {7, 0, 0});
    poseScene(s, 1.0, 1);
    checkVec(translationOf(s, 0), {0, 0, 5});
    CHECK_THROWS_AS(poseScene(s, 1.0, 2), std::invalid_argument);
    CHECK_THROWS_AS(poseScene(s, std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
    CHECK_THROWS_AS(poseScene(s, std::numeric_limits<double>::infinity()), std::invalid_argument);
}

TEST_CASE("a scene without animations, skins or morph targets has no rig and is not touched by a pose", "[pose]") {
    Scene s = load(triangles(1));
    CHECK(s.rig.empty());
    CHECK(s.rig.animations.empty());
    const glm::mat4 before = s.instances[0].worldFromModel;
    poseScene(s);
    CHECK(s.instances[0].worldFromModel == before);
    CHECK_THROWS_AS(poseScene(s, 0.0), std::invalid_argument);  // no animation 0
}

TEST_CASE("morph targets: the weighted sum of the targets' displacements, by mesh, node and animated weights",
          "[pose][gltf-corpus]") {
    Doc d;
    const std::vector<glm::vec3> normals = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
    const std::vector<glm::vec3> dp0 = {{1, 0, 0}, {0, 0, 0}, {0, 1, 0}}, dn0 = {{0, 1, 0}, {0, 0, 0}, {1, 0, 0}};
    const std::vector<glm::vec3> dp1 = {{0, 0, 2}, {0, 0, 2}, {0, 0, 2}};
    const int pos = d.vec3(kTriangle), nor = d.vec3(normals);
    const int t0p = d.vec3(dp0), t0n = d.vec3(dn0), t1p = d.vec3(dp1);
    d.j["meshes"].push_back({{"primitives", {{{"attributes", {{"POSITION", pos}, {"NORMAL", nor}}},
                                              {"targets", {{{"POSITION", t0p}, {"NORMAL", t0n}}, {{"POSITION", t1p}}}}}}},
                             {"weights", {0.5, 0.25}}});
    d.scene({d.node({{"mesh", 0}}), d.node({{"mesh", 0}, {"weights", {0, 1}}})});
    d.channel(0, 0, "weights", d.times({0, 2}), d.scalars({0, 0, 1, 0.5}));
    Scene s = load(d);
    CHECK(s.warnings.empty());  // no "morph targets are ignored"

    // base + w0 * target0 + w1 * target1, per vertex.
    const auto expectMorph = [&](size_t instance, double w0, double w1) {
        INFO("instance " << instance << ", weights " << w0 << ", " << w1);
        const Geometry& g = drawn(s, instance);
        for (size_t i = 0; i < 3; ++i) {
            checkVec(g.positions[i], glm::dvec3(kTriangle[i]) + w0 * glm::dvec3(dp0[i]) + w1 * glm::dvec3(dp1[i]));
            checkVec(g.normals[i], glm::dvec3(normals[i]) + w0 * glm::dvec3(dn0[i]));
        }
    };
    expectMorph(0, 0.5, 0.25);  // mesh.weights
    expectMorph(1, 0, 1);       // node.weights override them
    poseScene(s, 1.0);          // animated: halfway from (0, 0) to (1, 0.5)
    expectMorph(0, 0.5, 0.25);
    expectMorph(1, 0, 1);  // not animated: keeps its own
    poseScene(s, 2.0);
    expectMorph(0, 1, 0.5);
    poseScene(s, 2.0);  // posing again starts from the bind pose, it does not accumulate
    expectMorph(0, 1, 0.5);
    poseScene(s);
    expectMorph(0, 0.5, 0.25);
    // The file's geometry stays as it was.
    CHECK(s.geometries[s.rig.deformers[0].bind].positions == kTriangle);
}

namespace {

// A strip of two quads along +X at y = 3 and 4, skinned to two joints: joints[0] at (0, 3, 0), the
// root, and joints[1] at (1, 3, 0), its child. x = 0 follows joint 0, x = 2 joint 1, x = 1 half each.
// The mesh node is moved and turned, which glTF says a skinned mesh ignores.
// Vertex 2x + y' is (x, 3 + y'); normals (0, 0, 1).
struct Strip {
    Doc d;
    int joint0 = 0, joint1 = 0, meshNode = 0;
};

Strip strip(const std::vector<glm::vec4>& weights = {{1, 0, 0, 0}, {1, 0, 0, 0}, {0.5, 0.5, 0, 0}, {0.5, 0.5, 0, 0}, {0, 1, 0, 0}, {0, 1, 0, 0}},
            const std::vector<glm::u8vec4>& joints = std::vector<glm::u8vec4>(6, glm::u8vec4(0, 1, 0, 0))) {
    Strip st;
    Doc& d = st.d;
    std::vector<glm::vec3> positions;
    for (int x = 0; x < 3; ++x)
        for (int y = 0; y < 2; ++y) positions.push_back({x, 3 + y, 0});
    const int pos = d.vec3(positions), nor = d.vec3(std::vector<glm::vec3>(6, {0, 0, 1}));
    const int idx = d.indices(std::vector<uint16_t>{0, 2, 3, 0, 3, 1, 2, 4, 5, 2, 5, 3}, kUShort);
    const int jnt = d.accessor(d.view(bytesOf(joints)), kUByte, joints.size(), "VEC4");
    const int wgt = d.vec4(weights);
    d.mesh({{"attributes", {{"POSITION", pos}, {"NORMAL", nor}, {"JOINTS_0", jnt}, {"WEIGHTS_0", wgt}}}, {"indices", idx}});
    st.joint1 = d.node({{"translation", {1, 0, 0}}});
    st.joint0 = d.node({{"translation", {0, 3, 0}}, {"children", {st.joint1}}});
    // inverse(bind world): translate back by (0, 3, 0) and (1, 3, 0).
    glm::mat4 ibm0(1.0f), ibm1(1.0f);
    ibm0[3] = {0, -3, 0, 1};
    ibm1[3] = {-1, -3, 0, 1};
    d.j["skins"] = json::array({{{"joints", {st.joint0, st.joint1}}, {"inverseBindMatrices", d.mat4s({ibm0, ibm1})}}});
    st.meshNode = d.node({{"mesh", 0}, {"skin", 0}, {"translation", {10, 0, 0}}, {"rotation", {0, kS45, 0, kS45}}});
    d.scene({st.meshNode, st.joint0});
    return st;
}

}  // namespace

TEST_CASE("linear blend skinning of a two-bone strip against its analytic pose", "[pose][gltf-corpus]") {
    Strip st = strip();
    // Animation 0 turns joint 1 by 90° about Z, animation 1 by 90° about Y (one key each).
    st.d.channel(0, st.joint1, "rotation", st.d.times({0}), st.d.vec4({{0, 0, kS45, kS45}}));
    st.d.channel(1, st.joint1, "rotation", st.d.times({0}), st.d.vec4({{0, kS45, 0, kS45}}));
    Scene s = load(st.d);
    CHECK(s.warnings.empty());  // no "skins are ignored"
    REQUIRE(s.instances.size() == 1);
    const Geometry& g = drawn(s, 0);
    const auto position = [](int x, int y) { return glm::dvec3(x, 3 + y, 0); };

    SECTION("at rest (no time) the bind pose: the joints' world matrices undo their inverse bind matrices") {
        CHECK(s.instances[0].worldFromModel == glm::mat4(1.0f));  // the mesh node's own transform is ignored
        for (int x = 0; x < 3; ++x)
            for (int y = 0; y < 2; ++y) checkVec(g.positions[size_t(2 * x + y)], position(x, y));
    }
    SECTION("joint 1 turned 90° about Z: x = 2 turns about (1, 3), x = 1 is the mean of both joints' images") {
        poseScene(s, 0.0, 0);
        // joint 1 maps p to (1, 3) + Rz(p - (1, 3)), Rz(a, b) = (-b, a); joint 0 leaves p.
        checkVec(g.positions[0], {0, 3, 0});
        checkVec(g.positions[1], {0, 4, 0});
        checkVec(g.positions[2], {1, 3, 0});    // on the joint: both images are (1, 3)
        checkVec(g.positions[3], {0.5, 3.5, 0});  // (1, 4) and (0, 3), half each
        checkVec(g.positions[4], {1, 4, 0});    // (1, 0) relative -> (0, 1)
        checkVec(g.positions[5], {0, 4, 0});    // (1, 1) relative -> (-1, 1)
        for (const glm::vec3& n : g.normals) checkVec(glm::normalize(n), {0, 0, 1});
    }
    SECTION("joint 1 turned 90° about Y: normals by the inverse transpose of the blended matrix") {
        poseScene(s, 0.0, 1);
        // Ry(a, b, c) = (c, b, -a) relative to (1, 3, 0).
        checkVec(g.positions[4], {1, 3, -1});
        checkVec(g.positions[5], {1, 4, -1});
        checkVec(g.positions[3], {1, 4, 0});  // on the axis: both joints leave it
        // x = 2: Ry (0, 0, 1) = (1, 0, 0). x = 1: (I + Ry) / 2 is Ry(45°) scaled by sqrt(1/2) in XZ, so its
        // inverse transpose turns (0, 0, 1) by 45°: (sqrt 1/2, 0, sqrt 1/2). A plain blend of the normals agrees
        // here; the inverse transpose is the rule (docs/scene-and-lighting.md).
        checkVec(glm::normalize(g.normals[0]), {0, 0, 1});
        checkVec(glm::normalize(g.normals[2]), {kS45, 0, kS45});
        checkVec(glm::normalize(g.normals[4]), {1, 0, 0});
    }
}

TEST_CASE("a primitive of a skinned node without JOINTS_0 is drawn by the node's own transform", "[pose][gltf-corpus]") {
    Strip st = strip();
    st.d.j["meshes"][0]["primitives"].push_back({{"attributes", {{"POSITION", 0}}}});
    const Scene s = load(st.d);
    REQUIRE(s.instances.size() == 2);
    CHECK(s.instances[0].worldFromModel == glm::mat4(1.0f));  // skinned: into world space by its joints
    checkVec(translationOf(s, 1), {10, 0, 0});                 // not: the mesh node's T * R
    checkVec(xAxisOf(s, 1), {0, 0, -1});
    CHECK(s.rig.deformers.size() == 1);
}

TEST_CASE("skin weights that do not sum to 1 are scaled to, with a warning", "[pose][gltf-corpus]") {
    // Vertex 3 (1, 4) weighs 0.5 and 0.25: scaled to 2/3 and 1/3 of its images (1, 4) and (0, 3) under a
    // 90° turn of joint 1 about Z (the case above).
    Strip st = strip({{1, 0, 0, 0}, {1, 0, 0, 0}, {0.5, 0.5, 0, 0}, {0.5, 0.25, 0, 0}, {0, 1, 0, 0}, {0, 1, 0, 0}});
    st.d.channel(0, st.joint1, "rotation", st.d.times({0}), st.d.vec4({{0, 0, kS45, kS45}}));
    Scene s = load(st.d);
    REQUIRE(s.warnings.size() == 1);
    CHECK_THAT(s.warnings[0], Catch::Contains("/meshes/0/primitives/0: WEIGHTS_0 of 1 vertices do not sum to 1; scaled to"));
    poseScene(s, 0.0);
    checkVec(drawn(s, 0).positions[3], glm::dvec3(1, 4, 0) * (2.0 / 3) + glm::dvec3(0, 3, 0) / 3.0);
}

TEST_CASE("a posed triangle covers the pixels of its hand-posed static copy", "[pose][render][gltf-corpus]") {
    // The animated file: a triangle whose second corner a morph target moves by (1, 0, 0), with the node's
    // translation animated from (0, 0, 0) to (2, 2, 0) and the weight from 0 to 1 over two seconds.
    const auto withCamera = [](Doc& d) {
        const int cam = d.camera({{"type", "perspective"}, {"perspective", {{"yfov", 0.8}, {"znear", 0.1}}}});
        d.j["scenes"][0]["nodes"].push_back(d.node({{"camera", cam}, {"translation", {1.5, 1.5, 6}}}));
    };
    Doc animated;
    animated.j["meshes"].push_back(
        {{"primitives",
          {{{"attributes", {{"POSITION", animated.vec3(kTriangle)}}},
            {"targets", {{{"POSITION", animated.vec3({{0, 0, 0}, {1, 0, 0}, {0, 0, 0}})}}}}}}}});
    animated.scene({animated.node({{"mesh", 0}})});
    animated.channel(0, 0, "translation", animated.times({0, 2}), animated.vec3({{0, 0, 0}, {2, 2, 0}}));
    animated.channel(0, 0, "weights", animated.times({0, 2}), animated.scalars({0, 1}));
    withCamera(animated);
    // At t = 1: translation (1, 1, 0), weight 0.5, so the corners are (1, 1), (2.5, 1) and (1, 2), as the static file has them.
    Doc posed;
    posed.mesh({{"attributes", {{"POSITION", posed.vec3({{1, 1, 0}, {2.5, 1, 0}, {1, 2, 0}})}}}});
    posed.scene({posed.node({{"mesh", 0}})});
    withCamera(posed);

    Scene a = load(animated), b = load(posed, "posed.gltf");
    REQUIRE(a.camera);
    REQUIRE(b.camera);
    const auto render = [](const Scene& s) {
        return tessera::test::renderImage(s, *s.camera, 96, 72, {}, ColorFormat::RGBA32F);
    };
    const auto coverage = [](const Framebuffer& fb) {
        std::vector<bool> mask;
        for (int y = 0; y < fb.height; ++y)
            for (int x = 0; x < fb.width; ++x) mask.push_back(tessera::test::depthWritten(fb, x, y));
        return mask;
    };
    const Framebuffer want = render(b);
    const std::vector<bool> wantMask = coverage(want);
    CHECK(std::count(wantMask.begin(), wantMask.end(), true) > 100);
    CHECK(coverage(render(a)) != wantMask);  // at rest it is elsewhere: the comparison can fail
    poseScene(a, 1.0);
    const Framebuffer got = render(a);
    CHECK(coverage(got) == wantMask);
    CHECK(got.rgba32f == want.rgba32f);
}

// A Renderer keeps a light's shadow map while what it shows is unchanged; a pose rewrites the casters' vertices in
// place, under the same spans, so the map must be rendered again, as a fresh Renderer would.
TEST_CASE("a kept shadow map is rendered again after a pose moves its casters", "[pose][render][shadow][gltf-corpus]") {
    Doc d;
    const std::vector<glm::vec3> floor = {{-3, -3, 0}, {3, -3, 0}, {3, 3, 0}, {-3, -3, 0}, {3, 3, 0}, {-3, 3, 0}};
    d.mesh({{"attributes", {{"POSITION", d.vec3(floor)}}}});
    // The caster, 2 above the floor; its morph target moves it 2 to the left.
    const std::vector<glm::vec3> caster = {{0, 0, 2}, {1, 0, 2}, {0, 1, 2}}, moved(3, glm::vec3(-2, 0, 0));
    d.j["meshes"].push_back({{"primitives", {{{"attributes", {{"POSITION", d.vec3(caster)}}},
                                              {"targets", {{{"POSITION", d.vec3(moved)}}}}}}}});
    const int spot = d.light({{"type", "spot"},
                              {"intensity", 4},
                              {"spot", {{"outerConeAngle", 1.0}}},
                              {"extras", {{"phong", {{"shadows", true}}}}}});
    const int cam = d.camera({{"type", "perspective"}, {"perspective", {{"yfov", 0.9}, {"znear", 0.1}}}});
    d.scene({d.node({{"mesh", 0}}), d.node({{"mesh", 1}}),
             d.node({{"extensions", {{"KHR_lights_punctual", {{"light", spot}}}}}, {"translation", {0.3, 0.3, 5}}}),
             d.node({{"camera", cam}, {"translation", {0, 0, 8}}})});
    d.channel(0, 1, "weights", d.times({0, 2}), d.scalars({0, 1}));
    Scene s = load(d);
    REQUIRE(s.camera);
    const auto render = [&](Renderer& renderer) {
        Framebuffer fb;
        REQUIRE(resizeFramebuffer(fb, 64, 64, ColorFormat::RGBA32F));
        renderPhong(renderer, s, sceneDraws(s), *s.camera, PhongOptions{}, fb);
        return fb.rgba32f;
    };
    Renderer kept(1);
    const auto atRest = render(kept);
    poseScene(s, 2.0);
    const auto afterPose = render(kept);
    Renderer fresh(1);
    const auto wanted = render(fresh);
    CHECK(wanted != atRest);  // the shadow moved: the comparison below can fail
    CHECK(afterPose == wanted);
}

namespace {

struct ErrorCase {
    const char* rule;
    std::function<Doc()> make;  // a document that breaks the rule and nothing else
    const char* pointer;        // what the message names, after "pose.gltf: "
    const char* what;           // and part of what it says
};

// nodes[0] draws a triangle; animations[0] moves it by one LINEAR sampler (input accessors[1], output [2]).
Doc animatedDoc() {
    Doc d = triangles(1);
    const int input = d.times({0, 1}), output = d.vec3({{0, 0, 0}, {1, 0, 0}});
    d.channel(0, 0, "translation", input, output);
    return d;
}
Doc animatedWith(const std::function<void(Doc&)>& edit) {
    Doc d = animatedDoc();
    edit(d);
    return d;
}
// One LINEAR or CUBICSPLINE sampler of `path` on nodes[0] with these times and output values.
template <class V>
Doc sampled(const char* path, std::vector<float> times, const std::vector<V>& values, const char* interpolation = "LINEAR") {
    Doc d = triangles(1);
    int output = 0;
    if constexpr (std::is_same_v<V, glm::vec4>)
        output = d.vec4(values);
    else
        output = d.vec3(values);
    d.channel(0, 0, path, d.accessor(d.view(bytesOf(times)), kFloat, times.size(), "SCALAR"), output, interpolation);
    return d;
}
Doc stripWith(const std::function<void(Doc&)>& edit) {
    Strip st = strip();
    edit(st.d);
    return st.d;
}
// A triangle with two morph targets of POSITION (accessors 1 and 2).
Doc morphDoc() {
    Doc d;
    const int pos = d.vec3(kTriangle), t0 = d.vec3({{1, 0, 0}, {0, 0, 0}, {0, 0, 0}}), t1 = d.vec3({{0, 1, 0}, {0, 0, 0}, {0, 0, 0}});
    d.mesh({{"attributes", {{"POSITION", pos}}}, {"targets", {{{"POSITION", t0}}, {{"POSITION", t1}}}}});
    d.scene({d.node({{"mesh", 0}})});
    return d;
}
Doc morphWith(const std::function<void(Doc&)>& edit) {
    Doc d = morphDoc();
    edit(d);
    return d;
}

}  // namespace

// Each rule the loader adds for animations, skins and morph targets gets a file that breaks it, refused
// with the JSON pointer of what breaks it (the Khronos validator refuses each of them too: the oracle test).
TEST_CASE("animations, skins and morph targets that break glTF's rules are refused with their pointer", "[pose][gltf-corpus]") {
    const std::vector<ErrorCase> cases = {
        // Animations.
        {"a sampler's input is SCALAR floats",
         [] { return animatedWith([](Doc& d) { d.j["accessors"][1]["componentType"] = kUShort; }); },
         "/animations/0/samplers/0/input", "is SCALAR of componentType 5123, not SCALAR of floats"},
        {"times increase strictly", [] { return sampled("translation", {0.5f, 0.5f}, std::vector<glm::vec3>(2)); },
         "/animations/0/samplers/0/input", "time 1 (0.500000) is not greater than the one before"},
        {"times are not negative", [] { return sampled("translation", {-1.0f, 1.0f}, std::vector<glm::vec3>(2)); },
         "/animations/0/samplers/0/input", "time 0 is negative"},
        {"LINEAR output has one value per key",
         [] { return animatedWith([](Doc& d) { d.j["accessors"][2]["count"] = 1; }); },
         "/animations/0/samplers/0/output", "has 1 elements, not 2 for 2 keys of translation"},
        {"CUBICSPLINE output has three values per key",
         [] { return animatedWith([](Doc& d) { d.j["animations"][0]["samplers"][0]["interpolation"] = "CUBICSPLINE"; }); },
         "/animations/0/samplers/0/output", "has 2 elements, not 6"},
        {"CUBICSPLINE has two keys or more",
         [] { return sampled("translation", {0.0f}, std::vector<glm::vec3>(3), "CUBICSPLINE"); },
         "/animations/0/samplers/0/input", "CUBICSPLINE needs at least 2"},
        {"translation output is VEC3 floats",
         [] { return animatedWith([](Doc& d) { d.j["accessors"][2]["componentType"] = kShort; }); },
         "/animations/0/samplers/0/output", "is VEC3 of componentType 5122, not VEC3 of floats"},
        {"rotation output is of unit quaternions",
         [] { return sampled("rotation", {0.0f, 1.0f}, std::vector<glm::vec4>{{0, 0, 0, 2}, {0, 0, 0, 1}}); },
         "/animations/0/samplers/0/output", "rotation 0 is not a unit quaternion (length 2"},
        {"animation data has no byteStride",
         [] { return animatedWith([](Doc& d) { d.j["bufferViews"][1]["byteStride"] = 4; }); },
         "/animations/0/samplers/0/input", "has a byteStride"},
        {"the target path is one of glTF's",
         [] { return animatedWith([](Doc& d) { d.j["animations"][0]["channels"][0]["target"]["path"] = "color"; }); },
         "/animations/0/channels/0/target/path", "\"color\" is not one of translation, rotation, scale, weights"},
        {"the target node exists",
         [] { return animatedWith([](Doc& d) { d.j["animations"][0]["channels"][0]["target"]["node"] = 5; }); },
         "/animations/0/channels/0/target/node", "5 does not exist in /nodes"},
        {"the weights path needs morph targets",
         [] { return animatedWith([](Doc& d) { d.j["animations"][0]["channels"][0]["target"]["path"] = "weights"; }); },
         "/animations/0/channels/0/target", "animates the weights of a node whose mesh has no morph targets"},
        {"a node with a matrix is not animated",
         [] {
             return animatedWith([](Doc& d) { d.j["nodes"][0]["matrix"] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}; });
         },
         "/animations/0/channels/0/target", "animates the translation of a node that has a matrix"},
        {"two channels do not animate one target",
         [] {
             return animatedWith([](Doc& d) { d.j["animations"][0]["channels"].push_back(d.j["animations"][0]["channels"][0]); });
         },
         "/animations/0/channels/1/target", "has the same node and path as /animations/0/channels/0"},
        // Skins.
        {"joints are nodes", [] { return stripWith([](Doc& d) { d.j["skins"][0]["joints"][1] = 9; }); },
         "/skins/0/joints/1", "9 does not exist in /nodes"},
        {"inverse bind matrices are MAT4 floats",
         [] {
             return stripWith([](Doc& d) { d.j["accessors"][size_t(d.j["skins"][0]["inverseBindMatrices"])]["componentType"] = kUShort; });
         },
         "/skins/0/inverseBindMatrices", "is MAT4 of componentType 5123, not MAT4 of floats"},
        {"one inverse bind matrix per joint or more",
         [] { return stripWith([](Doc& d) { d.j["accessors"][size_t(d.j["skins"][0]["inverseBindMatrices"])]["count"] = 1; }); },
         "/skins/0/inverseBindMatrices", "has 1 matrices for 2 joints"},
        {"JOINTS_0 is VEC4 of unsigned integers, not normalized",
         [] { return stripWith([](Doc& d) { d.j["accessors"][3]["normalized"] = true; }); },
         "/meshes/0/primitives/0/attributes/JOINTS_0", "(normalized), not VEC4 of unsigned bytes or shorts"},
        {"WEIGHTS_0 is VEC4 of floats or normalized unsigned integers",
         [] { return stripWith([](Doc& d) { d.j["accessors"][4]["componentType"] = kUByte; }); },
         "/meshes/0/primitives/0/attributes/WEIGHTS_0", "is VEC4 of componentType 5121, not VEC4 of floats or of normalized"},
        {"JOINTS_0 comes with WEIGHTS_0",
         [] { return stripWith([](Doc& d) { d.j["meshes"][0]["primitives"][0]["attributes"].erase("WEIGHTS_0"); }); },
         "/meshes/0/primitives/0/attributes/JOINTS_0", "has no WEIGHTS_0 beside it"},
        {"a skinned node's mesh has JOINTS_0",
         [] {
             return stripWith([](Doc& d) {
                 for (const char* name : {"JOINTS_0", "WEIGHTS_0"}) d.j["meshes"][0]["primitives"][0]["attributes"].erase(name);
             });
         },
         "/nodes/2/skin", "is given, but /meshes/0 has no JOINTS_0 (no primitive is skinned)"},
        {"a skin is on a node with a mesh", [] { return stripWith([](Doc& d) { d.j["nodes"][0]["skin"] = 0; }); },
         "/nodes/0/skin", "is given for a node without a mesh"},
        {"a vertex has a non-zero weight (all-zero weights place it nowhere)",
         [] { return strip({{1, 0, 0, 0}, {0, 0, 0, 0}, {0.5, 0.5, 0, 0}, {0.5, 0.5, 0, 0}, {0, 1, 0, 0}, {0, 1, 0, 0}}).d; },
         "/meshes/0/primitives/0", "WEIGHTS_0 element 1 has no non-zero weight"},
        {"weights are not negative",
         [] { return strip({{1.5, -0.5, 0, 0}, {1, 0, 0, 0}, {0.5, 0.5, 0, 0}, {0.5, 0.5, 0, 0}, {0, 1, 0, 0}, {0, 1, 0, 0}}).d; },
         "/meshes/0/primitives/0", "WEIGHTS_0 element 0 has a negative weight"},
        {"joints are the skin's",
         [] { return strip({{1, 0, 0, 0}, {1, 0, 0, 0}, {0.5, 0.5, 0, 0}, {0.5, 0.5, 0, 0}, {0, 1, 0, 0}, {0, 1, 0, 0}},
                           std::vector<glm::u8vec4>(6, glm::u8vec4(0, 2, 0, 0))).d; },
         "/nodes/2", "JOINTS_0 element 0 names joint 2, but /skins/0 has 2"},
        {"inverse bind matrices end in (0, 0, 0, 1)",
         [] {
             return stripWith([](Doc& d) {
                 glm::mat4 bad(1.0f);
                 bad[0][3] = 1;
                 d.j["skins"][0]["inverseBindMatrices"] = d.mat4s({bad, glm::mat4(1.0f)});
             });
         },
         "/skins/0", "inverseBindMatrices element 0 has a last row other than (0, 0, 0, 1)"},
        // Morph targets.
        {"a target has as many elements as its attribute",
         [] { return morphWith([](Doc& d) { d.j["accessors"][1]["count"] = 2; }); },
         "/meshes/0/primitives/0/targets/0/POSITION", "has 2 elements, the primitive's POSITION has 3"},
        {"a target's attribute is one the primitive has",
         [] { return morphWith([](Doc& d) { d.j["meshes"][0]["primitives"][0]["targets"][0]["NORMAL"] = 1; }); },
         "/meshes/0/primitives/0/targets/0/NORMAL", "is a morph target of NORMAL, which the primitive does not have"},
        {"mesh weights, one per target",
         [] { return morphWith([](Doc& d) { d.j["meshes"][0]["weights"] = {1}; }); }, "/meshes/0/weights",
         "has 1 weights for 2 morph targets"},
        {"node weights, one per target",
         [] { return morphWith([](Doc& d) { d.j["nodes"][0]["weights"] = {1, 0, 0}; }); }, "/nodes/0/weights",
         "has 3 weights for 2 morph targets"},
        {"every primitive has as many targets",
         [] { return morphWith([](Doc& d) { d.j["meshes"][0]["primitives"].push_back({{"attributes", {{"POSITION", 0}}}}); }); },
         "/meshes/0/primitives/1", "has 0 morph targets, /meshes/0/primitives/0 has 2"},
    };
    for (const ErrorCase& c : cases) {
        DYNAMIC_SECTION(c.rule) {
            const std::string message = errorOf(c.make());
            INFO(message);
            CHECK_THAT(message, Catch::Contains(std::string("pose.gltf: ") + c.pointer + ": ") && Catch::Contains(c.what));
        }
    }
    // The documents they break load.
    CHECK(!load(animatedDoc()).rig.empty());
    CHECK(!load(strip().d).rig.empty());
    CHECK(!load(morphDoc()).rig.empty());
}
