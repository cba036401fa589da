// Vertex stage and camera conventions: model -> world -> clip, normals, mirroring, projection.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>

#include <glm/gtc/matrix_transform.hpp>

#include "support/reference_raster.h"
#include "support/test_scene.h"
#include "tessera/camera.h"
#include "tessera/detail/vertex.h"

using namespace tessera;

namespace {

// |a - b| within `ulps` float roundings of the magnitude `scale`.
bool closeFloat(double a, double b, double scale, double ulps = 2) { return std::abs(a - b) <= ulps * 0x1p-24 * scale; }

}  // namespace

TEST_CASE("reversedZPerspective maps znear to depth 1 and zfar (or infinity) to depth 0", "[vertex][camera]") {
    const double yfov = 1.1, aspect = 1.5;
    const double f = 1.0 / std::tan(yfov / 2);
    for (double znear : {1e-4, 0.1, 2.0}) {
        for (double zfar : {10.0, 1e6, double(kInfinity)}) {
            INFO("znear " << znear << " zfar " << zfar);
            const glm::dmat4 m = reversedZPerspective(yfov, aspect, znear, zfar);
            auto depthAt = [&](double viewZ) {
                const glm::dvec4 c = m * glm::dvec4(0.3, -0.2, viewZ, 1.0);
                return c.z / c.w;
            };
            CHECK(depthAt(-znear) == Approx(1.0).epsilon(1e-12));
            if (std::isinf(zfar)) {
                CHECK(depthAt(-1e300) == Approx(0.0).margin(1e-290));
                CHECK(depthAt(-2 * znear) == Approx(0.5).epsilon(1e-12));
            } else {
                CHECK(depthAt(-zfar) == Approx(0.0).margin(1e-12));
                // Monotonic decreasing with distance, and 1/w-linear: depth = A + B / w.
                const double mid = std::sqrt(znear * zfar);
                const double expected = (znear / (zfar - znear)) * (zfar / mid - 1.0);
                CHECK(depthAt(-mid) == Approx(expected).epsilon(1e-12));
            }
            // w = -z_view; x and y scale by f/aspect and f.
            const glm::dvec4 c = m * glm::dvec4(0.3, -0.2, -3.0, 1.0);
            CHECK(c.w == Approx(3.0));
            CHECK(c.x == Approx(0.3 * f / aspect));
            CHECK(c.y == Approx(-0.2 * f));
            // Nearer points have larger depth.
            CHECK(depthAt(-znear * 1.001) > depthAt(-znear * 1.002));
        }
    }
}

TEST_CASE("lookAt builds an orthonormal right-handed pose looking at the target", "[vertex][camera]") {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-10, 10);
    for (int i = 0; i < 200; ++i) {
        const glm::dvec3 eye(u(rng), u(rng), u(rng)), target(u(rng), u(rng), u(rng));
        const glm::dvec3 up =
            i % 10 == 0 ? glm::normalize(target - eye) : glm::dvec3(0, 1, 0);  // also up parallel to view
        const Camera c = lookAt(eye, target, up, 0.8, 0.1, 100.0);
        const glm::dvec3 x(c.worldFromView[0]), y(c.worldFromView[1]), z(c.worldFromView[2]);
        CHECK(glm::length(x) == Approx(1.0));
        CHECK(glm::length(y) == Approx(1.0));
        CHECK(glm::dot(x, y) == Approx(0.0).margin(1e-12));
        CHECK(glm::dot(glm::cross(x, y), z) == Approx(1.0));  // right-handed
        // The camera looks down -Z: the target is straight ahead.
        const glm::dvec3 ahead = -z;
        CHECK(glm::dot(ahead, glm::normalize(target - eye)) == Approx(1.0));
        CHECK(cameraPosition(c) == eye);
        if (i % 10 != 0) CHECK(glm::dot(y, glm::dvec3(0, 1, 0)) >= -1e-12);  // up stays up
        // The target projects to the image centre with positive w.
        const glm::dvec4 clip = clipFromWorld(c, 1.3) * glm::dvec4(target, 1.0);
        CHECK(clip.w == Approx(glm::length(target - eye)));
        CHECK(clip.x == Approx(0.0).margin(1e-9));
        CHECK(clip.y == Approx(0.0).margin(1e-9));
    }
}

TEST_CASE("clipFromWorld agrees with an independent projection and ignores the pose scale", "[vertex][camera]") {
    Camera c = lookAt({1, 2, 3}, {-2, 0.5, -4}, {0, 1, 0}, 0.9, 0.05, 500.0);
    Camera scaled = c;
    for (int k = 0; k < 3; ++k) scaled.worldFromView[k] *= 3.5;
    const glm::dmat4 ref = test::refClipFromWorld(c, 1.25);
    for (const Camera* cam : {&c, &scaled}) {
        const glm::dmat4 m = clipFromWorld(*cam, 1.25);
        for (int col = 0; col < 4; ++col)
            for (int row = 0; row < 4; ++row) CHECK(m[col][row] == Approx(ref[col][row]).margin(1e-12));
        const glm::dvec4 eyeInView = viewFromWorld(*cam) * glm::dvec4(1, 2, 3, 1);
        CHECK(glm::length(glm::dvec3(eyeInView)) == Approx(0.0).margin(1e-12));
        CHECK(eyeInView.w == Approx(1.0));
    }
}

TEST_CASE("the vertex stage transforms positions to world and clip space in double", "[vertex]") {
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(-100, 100);
    std::vector<glm::vec3> positions(257);
    for (auto& p : positions) p = {u(rng), u(rng), u(rng)};
    positions[0] = {1e7f, -1e7f, 3e6f};
    positions[1] = {1e-30f, 0, -1e-30f};
    Draw draw;
    draw.mesh.positions = positions;
    draw.worldFromModel =
        glm::translate(glm::rotate(glm::scale(glm::mat4(1.0f), glm::vec3(2, 0.5f, 3)), 0.7f, glm::vec3(0.2f, 1, 0.1f)),
                       glm::vec3(4, -5, 6));
    const Camera cam = lookAt({30, 40, 50}, {0, 0, 0}, {0, 1, 0}, 1.0, 0.1, kInfinity);
    const glm::dmat4 clipFromWorldM = test::refClipFromWorld(cam, 1.5);
    VertexOutput out;
    prepareVertexOutput(draw, true, clipFromWorldM, ClipVolume{}, out);
    REQUIRE(worldPositions(draw, out).size() == positions.size());
    CHECK(out.normal.empty());  // no normals in the mesh
    CHECK_FALSE(out.mirrored);
    // In two ranges, as the render does.
    runVertexStage(draw, 0, 100, out);
    runVertexStage(draw, 100, positions.size(), out);
    const glm::dmat4 model(draw.worldFromModel);
    for (size_t i = 0; i < positions.size(); ++i) {
        const glm::dvec4 world = model * glm::dvec4(glm::dvec3(positions[i]), 1.0);
        const glm::dvec4 clip = clipFromWorldM * world;
        const double ws = std::max({std::abs(world.x), std::abs(world.y), std::abs(world.z)});
        const double cs = std::max({std::abs(clip.x), std::abs(clip.y), std::abs(clip.z), std::abs(clip.w)});
        const glm::vec4 c = clipPosition(out, positions[i]);
        for (int k = 0; k < 3; ++k) REQUIRE(closeFloat(worldPositions(draw, out)[i][k], world[k], ws));
        for (int k = 0; k < 4; ++k) REQUIRE(closeFloat(c[k], clip[k], cs));
        REQUIRE(clipPosition(out, positions[i]) == c);  // recomputed where needed: the same bits every time
    }
}

TEST_CASE("a draw without a transform uses its positions as world positions, without a copy", "[vertex]") {
    const std::vector<glm::vec3> positions = {{1, 2, 3}, {-4, 5e6f, -6e-30f}, {0, 0, 0}};
    Draw draw;
    draw.mesh.positions = positions;
    VertexOutput out;
    prepareVertexOutput(draw, false, glm::dmat4(1.0), ClipVolume{}, out);
    runVertexStage(draw, 0, positions.size(), out);
    CHECK(worldPositions(draw, out).data() == positions.data());
    CHECK(worldPositions(draw, out).size() == positions.size());
    CHECK(out.world.empty());
    // A transform again: a copy, transformed (the same output reused).
    draw.worldFromModel = glm::translate(glm::mat4(1.0f), glm::vec3(1, 0, 0));
    prepareVertexOutput(draw, false, glm::dmat4(1.0), ClipVolume{}, out);
    runVertexStage(draw, 0, positions.size(), out);
    REQUIRE(worldPositions(draw, out).size() == positions.size());
    CHECK(worldPositions(draw, out).data() == out.world.data());
    CHECK(worldPositions(draw, out)[0] == glm::vec3(2, 2, 3));
}

TEST_CASE("normals go through the normal matrix, are re-normalized, and a zero normal stays zero", "[vertex]") {
    const std::vector<glm::vec3> positions(6, glm::vec3(0));
    const std::vector<glm::vec3> normals = {{1, 0, 0},
                                            {0, 1, 0},
                                            {0, 0, 1},
                                            {0, 0, 0},
                                            {1e-40f, 0, 1e-40f},  // denormal: still a direction
                                            {std::numeric_limits<float>::quiet_NaN(), 0, 1}};
    Draw draw;
    draw.mesh.positions = positions;
    draw.mesh.normals = normals;
    draw.worldFromModel = glm::scale(glm::rotate(glm::mat4(1.0f), 0.4f, glm::vec3(0, 0, 1)), glm::vec3(1, 4, 0.25f));
    VertexOutput out;
    prepareVertexOutput(draw, true, glm::dmat4(1.0), ClipVolume{}, out);
    REQUIRE(out.normal.size() == 6);
    runVertexStage(draw, 0, positions.size(), out);
    const auto& n = out.normal;
    const glm::dmat3 nm = glm::transpose(glm::inverse(glm::dmat3(glm::mat3(draw.worldFromModel))));
    for (int i = 0; i < 3; ++i) {
        const glm::dvec3 expected = glm::normalize(nm * glm::dvec3(normals[size_t(i)]));
        for (int c = 0; c < 3; ++c) CHECK(n[size_t(i)][c] == Approx(expected[c]).margin(1e-6));
        CHECK(glm::length(glm::dvec3(n[size_t(i)])) == Approx(1.0).epsilon(1e-6));
    }
    CHECK(n[3] == glm::vec3(0.0f));
    const glm::dvec3 expectedDenormal = glm::normalize(nm * glm::dvec3(1, 0, 1));
    for (int c = 0; c < 3; ++c) CHECK(n[4][c] == Approx(expectedDenormal[c]).margin(1e-6));
    CHECK(n[5] == glm::vec3(0.0f));

    // Not wanted: no normals are produced.
    VertexOutput none;
    prepareVertexOutput(draw, false, glm::dmat4(1.0), ClipVolume{}, none);
    CHECK(none.normal.empty());
}

TEST_CASE("safeNormalize is scale invariant, exact for denormals and 0 for zero or non-finite input", "[vertex]") {
    const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
    CHECK(safeNormalize({0, 0, 0}) == glm::vec3(0.0f));
    CHECK(safeNormalize({inf, 0, 0}) == glm::vec3(0.0f));
    CHECK(safeNormalize({nan, 1, 0}) == glm::vec3(0.0f));
    CHECK(safeNormalize({0, -5e-324, 0}) == glm::vec3(0, -1, 0));
    CHECK(safeNormalize({1e300, 1e300, 0}).x == Approx(std::sqrt(0.5)));
    const glm::vec3 a = safeNormalize({3e-310, 4e-310, 0});
    CHECK(a.x == Approx(0.6f));
    CHECK(a.y == Approx(0.8f));
}

TEST_CASE("a mirroring model matrix sets the mirrored flag", "[vertex]") {
    const std::vector<glm::vec3> positions(3, glm::vec3(0));
    Draw draw;
    draw.mesh.positions = positions;
    VertexOutput out;
    for (const glm::vec3 s :
         {glm::vec3(1, 1, 1), glm::vec3(-1, 1, 1), glm::vec3(-1, -1, 1), glm::vec3(-2, -3, -0.5f)}) {
        draw.worldFromModel = glm::scale(glm::mat4(1.0f), s);
        prepareVertexOutput(draw, false, glm::dmat4(1.0), ClipVolume{}, out);
        CHECK(out.mirrored == (s.x * s.y * s.z < 0));
    }
}
