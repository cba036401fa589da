// Real-world glTF materials as docs/scene-and-lighting.md ("Real-world assets") defines them, each
// rendered from a small document and checked at pixel centres against the contract's equations
// evaluated here in double: base colour x texture x COLOR_0, both UV sets, KHR_texture_transform,
// emissive textures and strength, occlusion, unlit and specular-glossiness materials, quantized
// attributes, and which images and extensions a file may leave out or require.
#include <catch2/catch.hpp>

#include <cmath>
#include <functional>
#include <numbers>
#include <random>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtx/quaternion.hpp>

#include "support/gltf_builder.h"
#include "scenes/scene_builders.h"
#include "support/scenes.h"
#include "tessera/gltf.h"
#include "tessera/image.h"
#include "tessera/phong.h"

using namespace tessera;
using namespace tessera::test;
using namespace tessera::gltf_builder;

namespace {

constexpr int kSize = 8;  // image and texture: 8 x 8, one texel per pixel

double srgbDecode(double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); }

// An 8x8 RGBA8 image of distinct values, as bytes (row 0 first) and as [0, 1] values.
struct Image {
    std::vector<uint8_t> bytes;
    glm::dvec4 at(int x, int y) const {
        const uint8_t* p = &bytes[size_t(y * kSize + x) * 4];
        return glm::dvec4(p[0], p[1], p[2], p[3]) / 255.0;
    }
};
Image randomImage(uint32_t seed) {
    std::mt19937 rng(seed);
    Image img;
    for (int i = 0; i < kSize * kSize * 4; ++i) img.bytes.push_back(uint8_t(rng() % 256));
    return img;
}

// A document with a camera at the origin looking down -Z (yfov 90 degrees) and a quad at z = -4 that
// fills the 8x8 image: pixel (x, y) sees world point (x + 0.5 - 4, 4 - y - 0.5, -4), where
// TEXCOORD_0 = ((x + 0.5) / 8, (y + 0.5) / 8). The quad's primitive takes `attributes` on top.
struct QuadScene {
    Doc d;
    json primitive;
    std::vector<std::pair<json, json>> moreQuads;  // (primitive, material), drawn after the first quad
    json node = json::object();                    // more members of the first quad's node (a transform)
    explicit QuadScene(double z = -4) {
        primitive = quad(z);
        d.camera({{"type", "perspective"}, {"perspective", {{"yfov", std::numbers::pi / 2}, {"znear", 0.5}}}});
    }
    // A quad at depth z that exactly fills the view, TEXCOORD_0 as above; or, with left > -1, only the
    // part of the view right of image x = (1 + left) * 4.
    json quad(double z, double left = -1) {
        const float h = float(-z), l = float(left * -z);
        const std::vector<glm::vec3> p = {{l, h, z}, {l, -h, z}, {h, -h, z}, {h, h, z}};
        const std::vector<glm::vec3> n(4, glm::vec3(0, 0, 1));
        const std::vector<glm::vec2> uv = {{0, 0}, {0, 1}, {1, 1}, {1, 0}};
        return {{"attributes", {{"POSITION", d.vec3(p)}, {"NORMAL", d.vec3(n)}, {"TEXCOORD_0", d.vec2(uv)}}},
                {"indices", d.indices(std::vector<uint16_t>{0, 1, 2, 0, 2, 3}, kUShort)}};
    }
    void addQuad(double z, const json& material, double left = -1) { moreQuads.emplace_back(quad(z, left), material); }
    // Adds image and texture (nearest filtering: each pixel reads its own texel); returns the texture.
    int texture(const Image& img) {
        d.j["samplers"] = json::array({{{"magFilter", 9728}, {"minFilter", 9728}}});
        const int view = d.view(png(kSize, kSize, 6, 8, img.bytes));
        d.j["images"].push_back({{"bufferView", view}, {"mimeType", "image/png"}});
        d.j["textures"].push_back({{"source", int(d.j["images"].size()) - 1}, {"sampler", 0}});
        return int(d.j["textures"].size()) - 1;
    }
    // A directional light along -Z onto the quad (N.L = 1), with the given ambient, diffuse, specular.
    void light(glm::dvec3 ambient, glm::dvec3 diffuse, glm::dvec3 specular) {
        const int l = d.light({{"type", "directional"},
                               {"extras",
                                {{"phong",
                                  {{"ambient", {ambient.x, ambient.y, ambient.z}},
                                   {"diffuse", {diffuse.x, diffuse.y, diffuse.z}},
                                   {"specular", {specular.x, specular.y, specular.z}}}}}}});
        lightNodes.push_back(d.node({{"extensions", {{"KHR_lights_punctual", {{"light", l}}}}}}));
    }
    Scene load(const json& material) {
        Doc doc = d;
        json prim = primitive;
        prim["material"] = doc.material(material);
        doc.mesh(prim);
        json quadNode = node;
        quadNode["mesh"] = 0;
        std::vector<int> roots = {doc.node({{"camera", 0}}), doc.node(quadNode)};
        for (auto [quadPrimitive, material] : moreQuads) {
            quadPrimitive["material"] = doc.material(material);
            roots.push_back(doc.node({{"mesh", doc.mesh(quadPrimitive)}}));
        }
        roots.insert(roots.end(), lightNodes.begin(), lightNodes.end());
        doc.scene(roots);
        const std::string text = doc.gltf();
        return loadGltfFromMemory("quad.gltf", reinterpret_cast<const unsigned char*>(text.data()), text.size(), "");
    }
    std::vector<int> lightNodes;
};

// Renders scene (reference and fast path, float output) and checks every pixel against want(x, y).
void checkPixels(const Scene& scene, const std::function<glm::dvec3(int, int)>& want,
                 LightSource lights = LightSource::Auto) {
    REQUIRE(scene.camera);
    for (bool reference : {true, false}) {
        PhongOptions options;
        options.reference = reference;
        options.lights = lights;
        const Framebuffer fb = renderImage(scene, *scene.camera, kSize, kSize, options, ColorFormat::RGBA32F);
        const double tolerance = reference ? 1e-5 : 2e-4;
        for (int y = 0; y < kSize; ++y)
            for (int x = 0; x < kSize; ++x) {
                const glm::dvec3 expected = want(x, y), got = pixelRGB32F(fb, x, y);  // (float output: unclamped)
                INFO((reference ? "reference" : "fast")
                     << " pixel (" << x << ", " << y << "): got " << got.x << " " << got.y << " " << got.z
                     << ", expected " << expected.x << " " << expected.y << " " << expected.z);
                CHECK(glm::all(glm::lessThanEqual(glm::abs(got - expected), glm::dvec3(tolerance))));
            }
    }
}

glm::dvec3 srgbRgb(const glm::dvec4& t) { return {srgbDecode(t.x), srgbDecode(t.y), srgbDecode(t.z)}; }

// The world point pixel (x, y) sees.
glm::dvec3 pointAt(int x, int y) { return {x + 0.5 - 4, 4 - y - 0.5, -4}; }

}  // namespace

TEST_CASE("Base colour = baseColorFactor x texel (sRGB-decoded) x COLOR_0, lighting diffuse and ambient",
          "[materials]") {
    QuadScene q;
    const Image img = randomImage(1);
    const int tex = q.texture(img);
    // COLOR_0 affine in position, so that any interpolation over the quad gives exactly this function.
    auto colour = [](glm::dvec3 p) { return glm::dvec4(0.5 + p.x / 10, 0.6 - p.y / 10, 0.3 + p.x / 20, 1); };
    std::vector<glm::vec4> colours;
    for (glm::dvec3 p : {glm::dvec3(-4, 4, -4), {-4, -4, -4}, {4, -4, -4}, {4, 4, -4}}) colours.push_back(colour(p));
    q.primitive["attributes"]["COLOR_0"] = q.d.accessor(q.d.view(bytesOf(colours)), kFloat, 4, "VEC4");
    q.light({0.25, 0.25, 0.25}, {0.5, 0.5, 0.5}, {0, 0, 0});
    const glm::dvec3 factor(0.9, 0.7, 0.5);
    const Scene scene =
        q.load({{"pbrMetallicRoughness",
                 {{"baseColorFactor", {factor.x, factor.y, factor.z, 1}}, {"baseColorTexture", {{"index", tex}}}}}});
    checkPixels(scene, [&](int x, int y) {
        const glm::dvec3 base = factor * srgbRgb(img.at(x, y)) * glm::dvec3(colour(pointAt(x, y)));
        return base * 0.25 + base * 0.5;  // Ma La + Md Ld (N.L = 1), Ma = Md = base
    });
}

TEST_CASE("COLOR_0 as normalized unsigned bytes (VEC3: alpha 1) multiplies an explicit extras.phong diffuse",
          "[materials]") {
    QuadScene q;
    const std::vector<uint8_t> rgb = {255, 0, 0, 0, 0, 255, 0, 0, 0, 0, 255, 0, 255, 255, 255, 0};  // VEC3, stride 4
    q.primitive["attributes"]["COLOR_0"] = q.d.accessor(q.d.view(rgb, 4), kUByte, 4, "VEC3", {{"normalized", true}});
    q.light({0, 0, 0}, {1, 1, 1}, {0, 0, 0});
    const Scene scene = q.load({{"extras", {{"phong", {{"diffuse", {0.5, 0.5, 0.5}}}}}}});
    REQUIRE(scene.geometries[0].colors.size() == 4);
    CHECK(scene.geometries[0].colors[1] == glm::vec4(0, 1, 0, 1));
    // Triangles (0, 1, 2) and (0, 2, 3): barycentrics of the pixel's point in the triangle it lies in.
    const glm::dvec3 c[4] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}};
    const glm::dvec2 v[4] = {{-4, 4}, {-4, -4}, {4, -4}, {4, 4}};
    checkPixels(scene, [&](int x, int y) {
        const glm::dvec2 p(pointAt(x, y));
        const bool lower = p.x - v[0].x < v[0].y - p.y;  // below the diagonal from vertex 0 to vertex 2
        const int a = 0, b = lower ? 1 : 2, e = lower ? 2 : 3;
        auto area = [](glm::dvec2 p0, glm::dvec2 p1, glm::dvec2 p2) {
            return (p1.x - p0.x) * (p2.y - p0.y) - (p2.x - p0.x) * (p1.y - p0.y);
        };
        const double total = area(v[a], v[b], v[e]);
        const double la = area(p, v[b], v[e]) / total, lb = area(v[a], p, v[e]) / total, le = 1 - la - lb;
        return 0.5 * (la * c[a] + lb * c[b] + le * c[e]);
    });
}

TEST_CASE("Textures read TEXCOORD_1 through KHR_texture_transform: uv' = T R S uv", "[materials]") {
    QuadScene q;
    const Image img = randomImage(2);
    const int tex = q.texture(img);
    // TEXCOORD_1 = TEXCOORD_0 mirrored in u; the transform rotates it by 90 degrees and offsets it by 2 texels.
    const std::vector<glm::vec2> uv1 = {{1, 0}, {1, 1}, {0, 1}, {0, 0}};
    q.primitive["attributes"]["TEXCOORD_1"] = q.d.vec2(uv1);
    q.light({0, 0, 0}, {1, 1, 1}, {0, 0, 0});
    const double rotation = std::numbers::pi / 2;
    const Scene scene =
        q.load({{"pbrMetallicRoughness",
                 {{"baseColorTexture",
                   {{"index", tex},
                    {"texCoord", 1},
                    {"extensions", {{"KHR_texture_transform", {{"offset", {0.25, 0}}, {"rotation", rotation}}}}}}}}}});
    REQUIRE(scene.materials[0].baseColorTexture.texCoord == 1);
    checkPixels(scene, [&](int x, int y) {
        const double u = 1 - (x + 0.5) / kSize, v = (y + 0.5) / kSize;  // TEXCOORD_1 at the pixel centre
        const double c = std::cos(rotation), s = std::sin(rotation);
        const double u2 = c * u + s * v + 0.25, v2 = -s * u + c * v;  // R acting on the column (u, v), then T
        const int tx = int(std::floor(u2 * kSize)) & (kSize - 1), ty = int(std::floor(v2 * kSize)) & (kSize - 1);
        return srgbRgb(img.at(tx, ty));
    });
}

TEST_CASE("Emissive = emissiveFactor x emissiveTexture (sRGB-decoded) x emissiveStrength, added unlit", "[materials]") {
    QuadScene q;
    const Image img = randomImage(3);
    const int tex = q.texture(img);
    const Scene scene = q.load({{"pbrMetallicRoughness", {{"baseColorFactor", {0, 0, 0, 1}}}},
                                {"emissiveFactor", {0.5, 0.25, 1}},
                                {"emissiveTexture", {{"index", tex}}},
                                {"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", 2}}}}}});
    checkPixels(
        scene, [&](int x, int y) { return glm::dvec3(1, 0.5, 2) * srgbRgb(img.at(x, y)); }, LightSource::Scene);
}

TEST_CASE("Occlusion (linear red channel) scales the ambient term only: ao = 1 + strength (r - 1)", "[materials]") {
    QuadScene q;
    const Image img = randomImage(4);
    const int tex = q.texture(img);
    q.light({0.5, 0.5, 0.5}, {0.25, 0.25, 0.25}, {0, 0, 0});
    const Scene scene = q.load({{"pbrMetallicRoughness", {{"baseColorFactor", {1, 0.5, 0.25, 1}}}},
                                {"occlusionTexture", {{"index", tex}, {"strength", 0.75}}}});
    checkPixels(scene, [&](int x, int y) {
        const double ao = 1 + 0.75 * (img.at(x, y).x - 1);  // not sRGB-decoded: occlusion is data
        return glm::dvec3(1, 0.5, 0.25) * (0.5 * ao + 0.25);
    });
}

TEST_CASE("KHR_materials_unlit: the colour is the base colour, lights and emissive ignored", "[materials]") {
    QuadScene q;
    const Image img = randomImage(5);
    const int tex = q.texture(img);
    q.light({1, 1, 1}, {1, 1, 1}, {1, 1, 1});
    const Scene scene = q.load(
        {{"pbrMetallicRoughness", {{"baseColorFactor", {0.5, 1, 0.75, 1}}, {"baseColorTexture", {{"index", tex}}}}},
         {"emissiveFactor", {1, 1, 1}},
         {"extensions", {{"KHR_materials_unlit", json::object()}}}});
    checkPixels(scene, [&](int x, int y) { return glm::dvec3(0.5, 1, 0.75) * srgbRgb(img.at(x, y)); });
}

TEST_CASE("KHR_materials_pbrSpecularGlossiness: diffuse texture, specular and shininess from its texture",
          "[materials]") {
    QuadScene q;
    const Image diffuse = randomImage(6), sg = randomImage(7);
    const int dt = q.texture(diffuse), st = q.texture(sg);
    q.light({0, 0, 0}, {0.5, 0.5, 0.5}, {1, 1, 1});
    const Scene scene = q.load({{"extensions",
                                 {{"KHR_materials_pbrSpecularGlossiness",
                                   {{"diffuseFactor", {0.8, 0.6, 0.4, 1}},
                                    {"diffuseTexture", {{"index", dt}}},
                                    {"specularFactor", {0.5, 0.25, 1}},
                                    {"glossinessFactor", 0.9},
                                    {"specularGlossinessTexture", {{"index", st}}}}}}}});
    REQUIRE(scene.materials[0].shininessFromTexture);
    checkPixels(scene, [&](int x, int y) {
        const glm::dvec3 md = glm::dvec3(0.8, 0.6, 0.4) * srgbRgb(diffuse.at(x, y));
        const glm::dvec4 t = sg.at(x, y);
        const glm::dvec3 ms = glm::dvec3(0.5, 0.25, 1) * srgbRgb(t);  // rgb sRGB, alpha linear
        const double r = 1 - 0.9 * t.w, a = r * r;
        const double shininess = std::clamp(2 / std::max(a * a, 1e-4) - 2, 1.0, 2048.0);
        // N = L = (0, 0, 1): R = N; V points from the surface point to the camera at the origin.
        const glm::dvec3 view = glm::normalize(-pointAt(x, y));
        return md * 0.5 + ms * std::pow(view.z, shininess);
    });
}

TEST_CASE("KHR_mesh_quantization: normalized short positions and byte normals", "[materials]") {
    QuadScene q;
    // POSITION as normalized shorts scaled by the node (4 x the unit square), NORMAL as normalized bytes.
    const std::vector<int16_t> p = {-32767, 32767,  -32767, 0, -32767, -32767, -32767, 0,
                                    32767,  -32767, -32767, 0, 32767,  32767,  -32767, 0};
    const std::vector<int8_t> n = {0, 0, 127, 0, 0, 0, 127, 0, 0, 0, 127, 0, 0, 0, 127, 0};
    q.primitive["attributes"]["POSITION"] = q.d.accessor(
        q.d.view(bytesOf(p), 8), kShort, 4, "VEC3", {{"normalized", true}, {"min", {-1, -1, -1}}, {"max", {1, 1, -1}}});
    q.primitive["attributes"]["NORMAL"] =
        q.d.accessor(q.d.view(bytesOf(n), 4), kByte, 4, "VEC3", {{"normalized", true}});
    q.d.use("KHR_mesh_quantization", true);
    q.light({0, 0, 0}, {1, 1, 1}, {0, 0, 0});
    Scene scene = q.load({{"pbrMetallicRoughness", {{"baseColorFactor", {0.5, 0.25, 1, 1}}}}});
    REQUIRE(scene.instances.size() == 1);
    scene.instances[0].worldFromModel = glm::scale(glm::mat4(1.0f), glm::vec3(4.0f));
    checkPixels(scene, [&](int, int) { return glm::dvec3(0.5, 0.25, 1); });
}

TEST_CASE("Only the images the contract reads are required; unsupported required extensions are refused",
          "[materials][gltf]") {
    QuadScene q;
    q.d.j["images"] = json::array({{{"uri", "nowhere/missing.png"}}});
    q.d.j["textures"] = json::array({{{"source", 0}}});
    auto errorOf = [&](const json& material) -> std::string {
        try {
            q.load(material);
        } catch (const SceneError& e) {
            return e.what();
        }
        return "";
    };
    // (Data URIs only: the document is loaded from memory without a folder, so a file URI cannot be read.)
    CHECK_THAT(errorOf({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}),
               Catch::Contains("/images/0"));
    CHECK_THAT(errorOf({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}, {"texCoord", 2}}}}}}),
               Catch::Contains("texCoord 2"));
    q.d.j["images"] = json::array({{{"bufferView", q.d.view({1, 2, 3, 4})}, {"mimeType", "image/png"}}});
    CHECK(errorOf({{"pbrMetallicRoughness", {{"metallicRoughnessTexture", {{"index", 0}}}}}}).empty());
    q.d.use("KHR_materials_unlit", true);
    q.d.use("KHR_materials_volume", true);
    CHECK_THAT(errorOf(json::object()), Catch::Contains("KHR_materials_volume"));
}

namespace {
json unlitColour(glm::dvec4 c) {
    return {{"pbrMetallicRoughness", {{"baseColorFactor", {c.x, c.y, c.z, c.w}}}},
            {"extensions", {{"KHR_materials_unlit", json::object()}}}};
}
}  // namespace

TEST_CASE("alphaMode MASK: fragments with alpha below alphaCutoff neither shade nor hide what lies behind",
          "[materials]") {
    QuadScene q;
    Image img = randomImage(8);
    const int tex = q.texture(img);
    q.addQuad(-6, unlitColour({0, 1, 0, 1}));  // behind, drawn after: it shows through the holes
    const double cutoff = 0.4;
    json cutout = unlitColour({1, 1, 1, 0.8});
    cutout["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", tex}};
    cutout["alphaMode"] = "MASK";
    cutout["alphaCutoff"] = cutoff;
    const Scene scene = q.load(cutout);
    int holes = 0;
    for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize; ++x) holes += 0.8 * img.at(x, y).w < cutoff;
    REQUIRE(holes > 10);  // both kinds of pixel are there to see
    REQUIRE(holes < 54);
    checkPixels(scene, [&](int x, int y) {
        const glm::dvec4 t = img.at(x, y);
        return 0.8 * t.w >= cutoff ? srgbRgb(t) : glm::dvec3(0, 1, 0);  // alpha = factor x texel alpha
    });
}

TEST_CASE("alphaMode BLEND: drawn after the opaque surfaces in scene order, src * a + dst * (1 - a)", "[materials]") {
    const glm::dvec3 green(0, 1, 0), red(1, 0, 0), blue(0, 0, 1);
    for (bool redFirst : {true, false}) {
        QuadScene q(-6);  // the opaque background, first in scene order
        json red50 = unlitColour({1, 0, 0, 0.5}), blue25 = unlitColour({0, 0, 1, 0.25});
        red50["alphaMode"] = blue25["alphaMode"] = "BLEND";
        // Red in front of blue; the scene order, not depth, decides which is blended over which.
        if (redFirst) {
            q.addQuad(-4, red50);
            q.addQuad(-5, blue25);
        } else {
            q.addQuad(-5, blue25);
            q.addQuad(-4, red50);
        }
        q.addQuad(-7, unlitColour({1, 1, 1, 1}));  // opaque, behind the background: hidden, whatever its order
        const Scene scene = q.load(unlitColour({0, 1, 0, 1}));
        const glm::dvec3 want =
            redFirst ? 0.25 * blue + 0.75 * (0.5 * red + 0.5 * green) : 0.5 * red + 0.5 * (0.25 * blue + 0.75 * green);
        INFO("red drawn " << (redFirst ? "first" : "second"));
        checkPixels(scene, [&](int, int) { return want; });
        // Deterministic: one thread and two give the same bits.
        Renderer one(1);
        Framebuffer a, b;
        REQUIRE(resizeFramebuffer(a, 37, 29, ColorFormat::RGBA32F));
        REQUIRE(resizeFramebuffer(b, 37, 29, ColorFormat::RGBA32F));
        const std::vector<Draw> draws = sceneDraws(scene);
        renderPhong(one, scene, draws, *scene.camera, {}, a);
        renderPhong(testRenderer(), scene, draws, *scene.camera, {}, b);
        CHECK(a.rgba32f == b.rgba32f);
    }
}

TEST_CASE("alphaMode BLEND over the black background, and hidden by a nearer opaque surface", "[materials]") {
    QuadScene q(-5);
    q.addQuad(-4, unlitColour({0, 0, 1, 1}), 0.0);  // opaque, nearer, on the right half only, drawn after
    json red50 = unlitColour({1, 0, 0, 0.5});
    red50["alphaMode"] = "BLEND";
    const Scene scene = q.load(red50);
    checkPixels(scene, [&](int x, int) { return x < kSize / 2 ? glm::dvec3(0.5, 0, 0) : glm::dvec3(0, 0, 1); });
}

namespace {

// A constant normal map: every texel is `rgb`. The quad's tangent frame, derived from its positions and
// TEXCOORD_0 (u to the right, v down the image): T' = +X, w = +1 (B = +Y, the map's +Y is up).
struct NormalMapCase {
    QuadScene q;
    glm::dvec3 n;  // the map's normal, (2 texel - 1) with scale 1
    json material;
    NormalMapCase() {
        const uint8_t rgb[3] = {170, 200, 230};
        Image img;
        for (int i = 0; i < kSize * kSize; ++i) img.bytes.insert(img.bytes.end(), {rgb[0], rgb[1], rgb[2], 255});
        n = glm::normalize(glm::dvec3(rgb[0], rgb[1], rgb[2]) * (2.0 / 255) - 1.0);
        material = {{"normalTexture", {{"index", q.texture(img)}}}, {"doubleSided", true}};
        // Diffuse only, from the upper right front: N.L tells the tilt's x and y apart.
        const glm::dvec3 toLight = glm::normalize(glm::dvec3(1, 1, 1));
        const int l = q.d.light(
            {{"type", "directional"}, {"extras", {{"phong", {{"ambient", {0, 0, 0}}, {"specular", {0, 0, 0}}}}}}});
        // The light's node turns (0, 0, -1) into -toLight: a rotation about (1, -1, 0) by acos(1/sqrt(3)).
        const glm::dquat r = glm::rotation(glm::dvec3(0, 0, -1), -toLight);
        q.lightNodes.push_back(
            q.d.node({{"rotation", {r.x, r.y, r.z, r.w}}, {"extensions", {{"KHR_lights_punctual", {{"light", l}}}}}}));
    }
    // Every pixel sees diffuse max(0, N.L) for the world-space normal N.
    void check(const glm::dvec3& normal) {
        const Scene scene = q.load(material);
        const double want = std::max(0.0, glm::dot(normal, glm::normalize(glm::dvec3(1, 1, 1))));
        checkPixels(scene, [&](int, int) { return glm::dvec3(want); });
    }
};

}  // namespace

TEST_CASE("Normal maps: N = normalize(T n.x + B n.y + N0 n.z) in the triangle's own tangent frame", "[materials]") {
    NormalMapCase c;
    c.check(c.n);  // T = +X, B = +Y, N0 = +Z
}

TEST_CASE("Normal maps: TANGENT's xyz through the model matrix and its w", "[materials]") {
    for (float w : {1.0f, -1.0f}) {
        NormalMapCase c;
        const std::vector<glm::vec4> tangents(4, glm::vec4(1, 0, 0, w));
        c.q.primitive["attributes"]["TANGENT"] = c.q.d.accessor(c.q.d.view(bytesOf(tangents)), kFloat, 4, "VEC4");
        INFO("w = " << w);
        c.check({c.n.x, w * c.n.y, c.n.z});  // B = w cross(N0, T) = w (+Y)
    }
}

TEST_CASE("Normal maps on a mirrored instance keep their bumps: B = w sign(det) cross(N0, T)", "[materials]") {
    NormalMapCase c;
    c.q.node = {{"scale", {-1, 1, 1}}};  // the quad onto itself, mirrored in x: T = -X, N0 = +Z, B = +Y
    c.check({-c.n.x, c.n.y, c.n.z});
}

TEST_CASE("Normal maps on the back face of a double-sided material: N0, T and B negated", "[materials]") {
    NormalMapCase c;
    // The quad turned half about Y: its back faces the camera. World T = -X, N0 = -Z, B = cross(N0, T) =
    // +Y; negated for the back face: T = +X, B = -Y, N0 = +Z.
    c.q.primitive["attributes"]["POSITION"] = c.q.d.vec3({{-4, 4, 4}, {-4, -4, 4}, {4, -4, 4}, {4, 4, 4}});  // z = +4
    c.q.node = {{"rotation", {0, 1, 0, 0}}};
    c.check({c.n.x, -c.n.y, c.n.z});
}

TEST_CASE("Every material feature at once: the fast path within one 8-bit unit of the double reference",
          "[materials][slow]") {
    // frame_bench's materials scene: textured, normal- and occlusion-mapped floor, vertex colours, MASK
    // panels and BLEND glass under the camera rig. (An alpha test at a texel exactly at the cutoff may
    // decide differently in float and double: a few pixels may differ by more.)
    const Scene scene = tessera::demo::buildMaterialsScene();
    const Framebuffer ref = renderImage(scene, *scene.camera, 320, 180, referenceOptions(), ColorFormat::RGBA8);
    const Framebuffer fast = renderImage(scene, *scene.camera, 320, 180, PhongOptions{}, ColorFormat::RGBA8);
    const ImageDifference d = compareImages(fast, ref);
    INFO("max " << d.maxAbs << ", above 1 unit: " << d.fractionAbove1 * 100 << " %");
    CHECK(d.fractionAbove1 <= 0.002);
    CHECK(d.rmse <= 0.5);
}
