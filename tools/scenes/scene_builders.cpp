// Builders of the shipped scenes (see scene_builders.h).
//
// The layout scenes follow the classic shadow-mapping demo (Sascha Willems' Vulkan "shadowmapping",
// LearnOpenGL's shadow-mapping chapter): coloured boxes on a floor under one light. glTF is y-up and
// right-handed; a camera or light node looks down its local -Z.
#include "scenes/scene_builders.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <functional>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

namespace tessera::demo {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kAspect = 16.0 / 9.0;  // the image the cameras are framed for

// Small double-precision vector math, so that the files do not depend on float rounding order.
struct Vec3 {
    double x = 0, y = 0, z = 0;
};
Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
Vec3 operator-(Vec3 a) { return {-a.x, -a.y, -a.z}; }
Vec3 operator*(Vec3 a, double s) { return {a.x * s, a.y * s, a.z * s}; }
double dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
Vec3 cross(Vec3 a, Vec3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
double length(Vec3 a) { return std::sqrt(dot(a, a)); }
Vec3 normalize(Vec3 a) { return a * (1.0 / length(a)); }

// A unit quaternion, glTF order (x, y, z, w).
struct Quat {
    double x = 0, y = 0, z = 0, w = 1;
};

Quat rotationY(double radians) { return {0, std::sin(radians / 2), 0, std::cos(radians / 2)}; }

// The rotation that turns local -Z into forward, keeping local +Y as close to up as possible
// (the orientation of a camera or light node). Matrix to quaternion after Shepperd.
Quat lookRotation(Vec3 forward, Vec3 up = {0, 1, 0}) {
    const Vec3 back = -normalize(forward);
    Vec3 right = cross(up, back);
    if (length(right) < 1e-9) right = cross(Vec3{0, 0, -1}, back);  // forward parallel to up
    right = normalize(right);
    const Vec3 upOrtho = cross(back, right);
    // Columns of the rotation matrix: right, upOrtho, back.
    const double m00 = right.x, m01 = upOrtho.x, m02 = back.x;
    const double m10 = right.y, m11 = upOrtho.y, m12 = back.y;
    const double m20 = right.z, m21 = upOrtho.z, m22 = back.z;
    const double trace = m00 + m11 + m22;
    Quat q;
    if (trace > 0) {
        const double s = std::sqrt(trace + 1.0) * 2;
        q = {(m21 - m12) / s, (m02 - m20) / s, (m10 - m01) / s, 0.25 * s};
    } else if (m00 > m11 && m00 > m22) {
        const double s = std::sqrt(1.0 + m00 - m11 - m22) * 2;
        q = {0.25 * s, (m01 + m10) / s, (m02 + m20) / s, (m21 - m12) / s};
    } else if (m11 > m22) {
        const double s = std::sqrt(1.0 + m11 - m00 - m22) * 2;
        q = {(m01 + m10) / s, 0.25 * s, (m12 + m21) / s, (m02 - m20) / s};
    } else {
        const double s = std::sqrt(1.0 + m22 - m00 - m11) * 2;
        q = {(m02 + m20) / s, (m12 + m21) / s, 0.25 * s, (m10 - m01) / s};
    }
    return q;
}

// Fixed-seed generator (splitmix64), so that regenerated files are bit-identical.
class Random {
public:
    explicit Random(uint64_t seed) : state_(seed) {}
    uint64_t next() {
        uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return z ^ (z >> 31);
    }
    double uniform(double lo, double hi) { return lo + (hi - lo) * double(next() >> 11) * 0x1.0p-53; }
    // Rounded to 1e-4, which keeps the files readable.
    double rounded(double lo, double hi) { return std::round(uniform(lo, hi) * 1e4) / 1e4; }

private:
    uint64_t state_;
};

// h in [0, 1), s and v in [0, 1].
Vec3 hsv(double h, double s, double v) {
    const double h6 = (h - std::floor(h)) * 6.0;
    const int sector = int(h6) % 6;
    const double f = h6 - std::floor(h6);
    const double p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
    switch (sector) {
        case 0:
            return {v, t, p};
        case 1:
            return {q, v, p};
        case 2:
            return {p, v, t};
        case 3:
            return {p, q, v};
        case 4:
            return {t, p, v};
        default:
            return {v, p, q};
    }
}

// ---- Geometry ---------------------------------------------------------------------------------

// Indexed triangles with per-vertex normals; counter-clockwise seen from the side the normals face.
struct MeshData {
    std::vector<float> positions;  // xyz
    std::vector<float> normals;    // xyz, unit
    std::vector<uint32_t> indices;

    uint32_t vertexCount() const { return uint32_t(positions.size() / 3); }
    void addVertex(Vec3 p, Vec3 n) {
        positions.insert(positions.end(), {float(p.x), float(p.y), float(p.z)});
        normals.insert(normals.end(), {float(n.x), float(n.y), float(n.z)});
    }
    void addTriangle(uint32_t a, uint32_t b, uint32_t c) { indices.insert(indices.end(), {a, b, c}); }
};

// A flat parallelogram origin + [0,1]u + [0,1]v split into nu x nv cells; it faces cross(u, v).
void addPatch(MeshData& mesh, Vec3 origin, Vec3 u, Vec3 v, int nu, int nv) {
    const Vec3 normal = normalize(cross(u, v));
    const uint32_t base = mesh.vertexCount();
    for (int j = 0; j <= nv; ++j)
        for (int i = 0; i <= nu; ++i) mesh.addVertex(origin + u * (double(i) / nu) + v * (double(j) / nv), normal);
    const uint32_t row = uint32_t(nu + 1);
    for (int j = 0; j < nv; ++j)
        for (int i = 0; i < nu; ++i) {
            const uint32_t a = base + uint32_t(j) * row + uint32_t(i);  // (i, j); a + 1 is (i + 1, j)
            mesh.addTriangle(a, a + 1, a + row + 1);
            mesh.addTriangle(a, a + row + 1, a + row);
        }
}

// A floor of halfSize around the origin in the y = 0 plane, facing +Y.
MeshData makeFloor(double halfSize, int cells) {
    MeshData mesh;
    addPatch(mesh, {-halfSize, 0, -halfSize}, {0, 0, 2 * halfSize}, {2 * halfSize, 0, 0}, cells, cells);
    return mesh;
}

// A box centred on the origin, each face split into cells x cells quads (flat normals).
MeshData makeCuboid(Vec3 half, int cells) {
    MeshData mesh;
    const Vec3 sx{2 * half.x, 0, 0}, sy{0, 2 * half.y, 0}, sz{0, 0, 2 * half.z};
    // (u, v) per face with cross(u, v) pointing outwards.
    const std::pair<Vec3, Vec3> faces[6] = {{sy, sz}, {sz, sy}, {sz, sx}, {sx, sz}, {sx, sy}, {sy, sx}};
    for (const auto& [u, v] : faces) {
        const Vec3 n = normalize(cross(u, v));
        const Vec3 centre{n.x * half.x, n.y * half.y, n.z * half.z};
        addPatch(mesh, centre - u * 0.5 - v * 0.5, u, v, cells, cells);
    }
    return mesh;
}

// A UV sphere centred on the origin: 2 * segments * (rings - 1) triangles (no degenerate pole ones).
MeshData makeSphere(double radius, int segments, int rings) {
    MeshData mesh;
    for (int r = 0; r <= rings; ++r) {
        const double theta = kPi * r / rings;  // 0 at the north (+Y) pole
        for (int s = 0; s <= segments; ++s) {
            const double phi = 2 * kPi * s / segments;
            const Vec3 n{std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi)};
            mesh.addVertex(n * radius, n);
        }
    }
    const uint32_t row = uint32_t(segments + 1);
    for (int r = 0; r < rings; ++r)
        for (int s = 0; s < segments; ++s) {
            const uint32_t a = uint32_t(r) * row + uint32_t(s), b = a + row, c = b + 1, d = a + 1;
            if (r != rings - 1) mesh.addTriangle(a, c, b);
            if (r != 0) mesh.addTriangle(a, d, c);
        }
    return mesh;
}

// Per-vertex normals as the area-weighted sum of the adjacent face normals.
void computeSmoothNormals(MeshData& mesh) {
    std::vector<Vec3> sum(mesh.vertexCount());
    auto position = [&](uint32_t i) {
        return Vec3{mesh.positions[3 * i], mesh.positions[3 * i + 1], mesh.positions[3 * i + 2]};
    };
    for (size_t t = 0; t < mesh.indices.size(); t += 3) {
        const uint32_t a = mesh.indices[t], b = mesh.indices[t + 1], c = mesh.indices[t + 2];
        const Vec3 n = cross(position(b) - position(a), position(c) - position(a));  // |n| = 2 * area
        sum[a] = sum[a] + n;
        sum[b] = sum[b] + n;
        sum[c] = sum[c] + n;
    }
    for (size_t i = 0; i < sum.size(); ++i) {
        const Vec3 n = normalize(sum[i]);
        mesh.normals[3 * i] = float(n.x);
        mesh.normals[3 * i + 1] = float(n.y);
        mesh.normals[3 * i + 2] = float(n.z);
    }
}

// A bumpy (p, q) torus knot in the z = 0 plane, segments along the knot by sides around the tube,
// closed in both directions: 2 * segments * sides triangles. Centre line as in three.js's
// TorusKnotGeometry: radius 2 + cos(q t) around the z axis, extent about +-3.5.
MeshData makeTorusKnot(int segments, int sides, int p, int q, double tube) {
    auto centre = [&](double t) {
        const double r = 2 + std::cos(q * t);
        return Vec3{r * std::cos(p * t), r * std::sin(p * t), -std::sin(q * t)};
    };
    MeshData mesh;
    mesh.positions.reserve(size_t(segments) * sides * 3);
    mesh.normals.reserve(size_t(segments) * sides * 3);
    std::vector<Vec3> ring(sides);
    for (int i = 0; i < segments; ++i) {
        const double t = 2 * kPi * i / segments;
        const Vec3 p1 = centre(t), p2 = centre(t + 0.01);
        const Vec3 tangent = p2 - p1;
        const Vec3 binormal = normalize(cross(tangent, p2 + p1));
        const Vec3 normal = normalize(cross(binormal, tangent));
        for (int j = 0; j < sides; ++j) {
            const double v = 2 * kPi * j / sides;
            // Integer frequencies keep the bumps periodic in both directions.
            const double radius =
                tube * (1 + 0.14 * std::sin(48 * t) * std::sin(5 * v) + 0.04 * std::sin(150 * t + 3 * v));
            mesh.addVertex(p1 + normal * (-std::cos(v) * radius) + binormal * (std::sin(v) * radius), {0, 0, 0});
        }
    }
    // Quad (i, j)-(i+1, j+1), with the winding chosen so that faces point away from the centre line.
    auto index = [&](int i, int j) { return uint32_t((i % segments) * sides + (j % sides)); };
    const Vec3 a0{mesh.positions[0], mesh.positions[1], mesh.positions[2]};
    auto at = [&](uint32_t k) {
        return Vec3{mesh.positions[3 * k], mesh.positions[3 * k + 1], mesh.positions[3 * k + 2]};
    };
    const Vec3 face0 = cross(at(index(1, 0)) - a0, at(index(0, 1)) - a0);
    const bool outward = dot(face0, a0 - centre(0)) > 0;
    mesh.indices.reserve(size_t(segments) * sides * 6);
    for (int i = 0; i < segments; ++i)
        for (int j = 0; j < sides; ++j) {
            const uint32_t a = index(i, j), b = index(i + 1, j), c = index(i + 1, j + 1), d = index(i, j + 1);
            if (outward) {
                mesh.addTriangle(a, b, d);
                mesh.addTriangle(b, c, d);
            } else {
                mesh.addTriangle(a, d, b);
                mesh.addTriangle(b, d, c);
            }
        }
    computeSmoothNormals(mesh);
    return mesh;
}

// ---- glTF assembly ----------------------------------------------------------------------------

tinygltf::Value number(double value) { return tinygltf::Value(value); }
tinygltf::Value vec3Value(Vec3 v) {
    return tinygltf::Value(tinygltf::Value::Array{number(v.x), number(v.y), number(v.z)});
}
tinygltf::Value object(tinygltf::Value::Object members) { return tinygltf::Value(std::move(members)); }

struct LightSpec {
    std::string name;
    std::string type;  // "directional", "point" or "spot"
    Vec3 color{1, 1, 1};
    double intensity = 1;
    double range = 0;  // 0 = unbounded
    double innerConeAngle = 0, outerConeAngle = kPi / 4;
    Vec3 position{};                    // point, spot
    Vec3 direction{0, 0, -1};           // directional, spot
    std::optional<Vec3> attenuation{};  // extras.phong.attenuation [constant, linear, quadratic]
};

// Builds a model with one buffer (embedded when serialized) and one scene whose root nodes are
// added in call order.
class ModelBuilder {
public:
    struct GeometryRef {
        int position = -1, normal = -1, indices = -1;
    };

    explicit ModelBuilder(const std::string& sceneName) {
        model_.asset.version = "2.0";
        model_.asset.generator = "tessera-make-scenes (src/demo_scene.cpp)";
        model_.buffers.emplace_back();
        tinygltf::Scene scene;
        scene.name = sceneName;
        model_.scenes.push_back(std::move(scene));
        model_.defaultScene = 0;
    }

    // Accessors for POSITION, NORMAL and the indices (u16 when the vertices allow it, else u32).
    GeometryRef addGeometry(const MeshData& mesh) {
        GeometryRef ref;
        const size_t vertices = mesh.vertexCount();
        std::vector<double> lo(3, INFINITY), hi(3, -INFINITY);
        for (size_t i = 0; i < mesh.positions.size(); ++i) {
            lo[i % 3] = std::min(lo[i % 3], double(mesh.positions[i]));
            hi[i % 3] = std::max(hi[i % 3], double(mesh.positions[i]));
        }
        ref.position =
            addAccessor(mesh.positions.data(), mesh.positions.size() * sizeof(float), TINYGLTF_TARGET_ARRAY_BUFFER,
                        TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, vertices, lo, hi);
        ref.normal = addAccessor(mesh.normals.data(), mesh.normals.size() * sizeof(float), TINYGLTF_TARGET_ARRAY_BUFFER,
                                 TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, vertices, {}, {});
        if (vertices <= 0xFFFF) {
            const std::vector<uint16_t> small(mesh.indices.begin(), mesh.indices.end());
            ref.indices =
                addAccessor(small.data(), small.size() * sizeof(uint16_t), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER,
                            TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_SCALAR, small.size(), {}, {});
        } else {
            ref.indices = addAccessor(mesh.indices.data(), mesh.indices.size() * sizeof(uint32_t),
                                      TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT,
                                      TINYGLTF_TYPE_SCALAR, mesh.indices.size(), {}, {});
        }
        return ref;
    }

    // A Phong material: diffuse (and ambient) from baseColorFactor, specular and shininess in
    // extras.phong. The PBR factors are set to match roughly for viewers that ignore the extras.
    int addMaterial(const std::string& name, Vec3 color, double specular, double shininess) {
        tinygltf::Material material;
        material.name = name;
        material.pbrMetallicRoughness.baseColorFactor = {color.x, color.y, color.z, 1.0};
        material.pbrMetallicRoughness.metallicFactor = 0.0;
        material.pbrMetallicRoughness.roughnessFactor = 0.5;
        material.extras = object({{"phong", object({{"specular", vec3Value({specular, specular, specular})},
                                                    {"shininess", number(shininess)}})}});
        model_.materials.push_back(std::move(material));
        return int(model_.materials.size()) - 1;
    }

    int addMesh(const std::string& name, GeometryRef geometry, int material) {
        tinygltf::Primitive primitive;
        primitive.attributes["POSITION"] = geometry.position;
        primitive.attributes["NORMAL"] = geometry.normal;
        primitive.indices = geometry.indices;
        primitive.material = material;
        primitive.mode = TINYGLTF_MODE_TRIANGLES;
        tinygltf::Mesh mesh;
        mesh.name = name;
        mesh.primitives.push_back(std::move(primitive));
        model_.meshes.push_back(std::move(mesh));
        return int(model_.meshes.size()) - 1;
    }

    int addMeshNode(const std::string& name, int mesh, Vec3 translation, std::optional<Quat> rotation = {}) {
        tinygltf::Node node;
        node.name = name;
        node.mesh = mesh;
        setTransform(node, translation, rotation);
        return addRootNode(std::move(node));
    }

    // The light (KHR_lights_punctual) and its node.
    void addLight(const LightSpec& spec) {
        tinygltf::Light light;
        light.name = spec.name;
        light.type = spec.type;
        light.color = {spec.color.x, spec.color.y, spec.color.z};
        light.intensity = spec.intensity;
        light.range = spec.range;
        if (spec.type == "spot") {
            light.spot.innerConeAngle = spec.innerConeAngle;
            light.spot.outerConeAngle = spec.outerConeAngle;
        }
        if (spec.attenuation)
            light.extras = object({{"phong", object({{"attenuation", vec3Value(*spec.attenuation)}})}});
        model_.lights.push_back(std::move(light));  // tinygltf writes these as KHR_lights_punctual

        tinygltf::Node node;
        node.name = spec.name;
        // tinygltf 2.7.0 has no Node::light: the node reference is written as the raw extension.
        node.extensions["KHR_lights_punctual"] = object({{"light", tinygltf::Value(int(model_.lights.size()) - 1)}});
        const bool positioned = spec.type != "directional", oriented = spec.type != "point";
        setTransform(node, positioned ? spec.position : Vec3{},
                     oriented ? std::optional(lookRotation(spec.direction)) : std::nullopt);
        addRootNode(std::move(node));
    }

    // A perspective camera node at eye looking at target (+Y up), framed for a 16:9 image.
    void addCamera(const std::string& name, Vec3 eye, Vec3 target, double yfov, double znear, double zfar) {
        tinygltf::Camera camera;
        camera.name = name;
        camera.type = "perspective";
        camera.perspective.yfov = yfov;
        camera.perspective.znear = znear;
        camera.perspective.zfar = zfar;
        camera.perspective.aspectRatio = kAspect;
        model_.cameras.push_back(std::move(camera));
        tinygltf::Node node;
        node.name = name;
        node.camera = int(model_.cameras.size()) - 1;
        setTransform(node, eye, lookRotation(target - eye));
        addRootNode(std::move(node));
    }

    tinygltf::Model finish() {
        if (!model_.lights.empty()) model_.extensionsUsed = {"KHR_lights_punctual"};
        return std::move(model_);
    }

private:
    static void setTransform(tinygltf::Node& node, Vec3 translation, std::optional<Quat> rotation) {
        if (translation.x != 0 || translation.y != 0 || translation.z != 0)
            node.translation = {translation.x, translation.y, translation.z};
        if (rotation)
            node.rotation = {rotation->x + 0.0, rotation->y + 0.0, rotation->z + 0.0, rotation->w + 0.0};  // no -0
    }

    int addRootNode(tinygltf::Node node) {
        model_.nodes.push_back(std::move(node));
        const int index = int(model_.nodes.size()) - 1;
        model_.scenes[0].nodes.push_back(index);
        return index;
    }

    // One tightly packed buffer view per accessor, 4-byte aligned in the buffer.
    int addAccessor(const void* data, size_t bytes, int target, int componentType, int type, size_t count,
                    std::vector<double> minValues, std::vector<double> maxValues) {
        std::vector<unsigned char>& buffer = model_.buffers[0].data;
        const size_t offset = buffer.size();
        buffer.resize(offset + ((bytes + 3) & ~size_t(3)), 0);
        std::memcpy(buffer.data() + offset, data, bytes);

        tinygltf::BufferView view;
        view.buffer = 0;
        view.byteOffset = offset;
        view.byteLength = bytes;
        view.target = target;
        model_.bufferViews.push_back(std::move(view));

        tinygltf::Accessor accessor;
        accessor.bufferView = int(model_.bufferViews.size()) - 1;
        accessor.componentType = componentType;
        accessor.type = type;
        accessor.count = count;
        accessor.minValues = std::move(minValues);
        accessor.maxValues = std::move(maxValues);
        model_.accessors.push_back(std::move(accessor));
        return int(model_.accessors.size()) - 1;
    }

    tinygltf::Model model_;
};

// ---- The scenes -------------------------------------------------------------------------------

// The layout shared by demo_spot, demo_point and demo_directional.
constexpr Vec3 kLayoutLightPosition{-7, 14, 7};
constexpr Vec3 kLayoutLightTarget{0.5, 0, 0};

struct CuboidSpec {
    const char* name;
    Vec3 half;          // half extents
    double x, z;        // floor position of the centre
    double yawDegrees;  // rotation about +Y
    Vec3 color;
};

constexpr CuboidSpec kCuboids[] = {
    {"red", {1.0, 1.0, 1.0}, -3.0, -2.0, 20, {0.9, 0.1, 0.1}},
    {"green", {0.75, 2.0, 0.75}, 2.5, -3.0, -15, {0.1, 0.8, 0.15}},
    {"blue", {1.5, 0.6, 1.0}, 3.5, 2.0, 35, {0.1, 0.25, 0.9}},
    {"yellow", {0.8, 0.8, 0.8}, -1.5, 3.0, 60, {0.95, 0.85, 0.1}},
    {"magenta", {0.5, 1.4, 1.8}, -6.0, 1.5, -30, {0.85, 0.15, 0.8}},
    {"orange", {0.6, 0.45, 0.6}, 0.5, 0.3, 10, {1.0, 0.5, 0.05}},
};

}  // namespace

tinygltf::Model buildLayoutScene(LayoutLight light) {
    const char* names[] = {"demo_spot", "demo_point", "demo_directional"};
    ModelBuilder builder(names[int(light)]);

    const int floorMaterial = builder.addMaterial("floor", {0.7, 0.7, 0.7}, 0.3, 32);
    builder.addMeshNode("floor", builder.addMesh("floor", builder.addGeometry(makeFloor(10, 40)), floorMaterial), {});
    for (const CuboidSpec& c : kCuboids) {
        const int material = builder.addMaterial(c.name, c.color, 0.5, 48);
        const int mesh =
            builder.addMesh(std::string(c.name) + "_cuboid", builder.addGeometry(makeCuboid(c.half, 8)), material);
        builder.addMeshNode(std::string(c.name) + "_cuboid", mesh, {c.x, c.half.y, c.z},
                            rotationY(c.yawDegrees * kPi / 180));
    }

    LightSpec spec;
    switch (light) {
        case LayoutLight::Spot:
            spec = {.name = "spot",
                    .type = "spot",
                    .intensity = 2.0,
                    .innerConeAngle = 0.3,
                    .outerConeAngle = 0.6,
                    .position = kLayoutLightPosition,
                    .direction = kLayoutLightTarget - kLayoutLightPosition,
                    .attenuation = Vec3{1, 0.02, 0.002}};
            break;
        case LayoutLight::Point:
            // Beside the blue cuboid, a little above its top.
            spec = {.name = "point",
                    .type = "point",
                    .intensity = 1.6,
                    .position = {1.6, 2.6, 3.9},
                    .attenuation = Vec3{1, 0.07, 0.017}};
            break;
        case LayoutLight::Directional:
            spec = {.name = "sun",
                    .type = "directional",
                    .intensity = 1.0,
                    .direction = kLayoutLightTarget - kLayoutLightPosition};
            break;
    }
    builder.addLight(spec);
    builder.addCamera("camera", {0, 11, 15}, {0, 0, 0.5}, 0.75, 0.1, 100);
    return builder.finish();
}

tinygltf::Model buildSpheresScene(int lightCount) {
    ModelBuilder builder("spheres_" + std::to_string(lightCount));
    constexpr int kGrid = 8;
    constexpr double kSpacing = 3.0, kRadius = 1.0;
    const double extent = (kGrid - 1) * kSpacing / 2;  // centre of the outermost spheres

    const int floorMaterial = builder.addMaterial("floor", {0.6, 0.6, 0.6}, 0.2, 16);
    builder.addMeshNode("floor",
                        builder.addMesh("floor", builder.addGeometry(makeFloor(extent + 3, 36)), floorMaterial), {});

    // One sphere geometry shared by a mesh per tint; the coloured lights do most of the colouring.
    const ModelBuilder::GeometryRef sphere = builder.addGeometry(makeSphere(kRadius, 40, 20));
    const Vec3 tints[] = {{0.9, 0.9, 0.9}, {0.9, 0.75, 0.6}, {0.6, 0.8, 0.9}, {0.75, 0.9, 0.65}};
    int meshes[4];
    for (int t = 0; t < 4; ++t) {
        const std::string name = "sphere_" + std::to_string(t);
        meshes[t] = builder.addMesh(name, sphere, builder.addMaterial(name, tints[t], 0.5, 32));
    }
    for (int row = 0; row < kGrid; ++row)
        for (int column = 0; column < kGrid; ++column) {
            const std::string name = "sphere_" + std::to_string(row) + "_" + std::to_string(column);
            builder.addMeshNode(name, meshes[(row + column) % 4],
                                {-extent + column * kSpacing, kRadius, -extent + row * kSpacing});
        }

    // More lights: shorter range and dimmer, so that a point sees about the same total light.
    const bool dense = lightCount > 64;
    const double range = dense ? 3.5 : 5.0, intensity = dense ? 0.8 : 2.0;
    Random random(0x7E55E7A000000000ull + uint64_t(lightCount));
    for (int i = 0; i < lightCount; ++i) {
        LightSpec spec{.name = "point_" + std::to_string(i), .type = "point"};
        const double x = random.rounded(-extent - 1, extent + 1), z = random.rounded(-extent - 1, extent + 1);
        const double y = random.rounded(1.5, 3.2);
        const Vec3 color = hsv(random.uniform(0, 1), random.uniform(0.5, 1.0), 1.0);
        spec.color = {std::round(color.x * 1e4) / 1e4, std::round(color.y * 1e4) / 1e4,
                      std::round(color.z * 1e4) / 1e4};
        spec.intensity = std::round(intensity * random.uniform(0.75, 1.25) * 1e4) / 1e4;
        spec.range = range;
        spec.position = {x, y, z};
        spec.attenuation = Vec3{1, 0.2, 0.2};
        builder.addLight(spec);
    }
    builder.addCamera("camera", {0, 17, 23}, {0, 0, 1}, 0.75, 0.1, 100);
    return builder.finish();
}

tinygltf::Model buildMeshScene(int segments, int sides) {
    ModelBuilder builder("mesh_" + std::to_string(2 * segments * sides));
    const int material = builder.addMaterial("bronze", {0.8, 0.55, 0.3}, 0.6, 64);
    builder.addMeshNode(
        "knot", builder.addMesh("knot", builder.addGeometry(makeTorusKnot(segments, sides, 2, 3, 0.45)), material), {});

    builder.addLight({.name = "sun", .type = "directional", .intensity = 0.35, .direction = {-0.5, -0.6, -0.6}});
    builder.addLight({.name = "warm_point",
                      .type = "point",
                      .color = {1.0, 0.85, 0.7},
                      .intensity = 1.2,
                      .position = {4, 3, 4},
                      .attenuation = Vec3{1, 0.05, 0.02}});
    builder.addLight({.name = "cool_point",
                      .type = "point",
                      .color = {0.6, 0.75, 1.0},
                      .intensity = 1.0,
                      .position = {-4, -2.5, 3},
                      .attenuation = Vec3{1, 0.05, 0.02}});
    builder.addLight({.name = "spot",
                      .type = "spot",
                      .intensity = 1.0,
                      .innerConeAngle = 0.25,
                      .outerConeAngle = 0.5,
                      .position = {0, 6, 5},
                      .direction = Vec3{0, 0, 0} - Vec3{0, 6, 5},
                      .attenuation = Vec3{1, 0.02, 0.01}});
    builder.addCamera("camera", {0, 1, 10.5}, {0, 0, 0}, 0.75, 0.1, 100);
    return builder.finish();
}

tinygltf::Model buildOverdrawScene(int quadCount) {
    ModelBuilder builder("overdraw_" + std::to_string(quadCount));
    constexpr double kYfov = 0.7, kCameraZ = 8.0, kGap = 0.2;
    Random random(0x0DD4A3ull + uint64_t(quadCount));
    // Quad 0 is the farthest: node order is back to front, so every quad passes the depth test.
    for (int i = 0; i < quadCount; ++i) {
        const double z = -(quadCount - 1 - i) * kGap;
        const double halfHeight = 0.9 * (kCameraZ - z) * std::tan(kYfov / 2);  // 90% of the image height
        const double halfWidth = halfHeight * kAspect;
        const Vec3 offset{random.rounded(-0.04, 0.04) * halfWidth, random.rounded(-0.04, 0.04) * halfHeight, 0};
        MeshData quad;
        addPatch(quad, offset - Vec3{halfWidth, halfHeight, 0}, {2 * halfWidth, 0, 0}, {0, 2 * halfHeight, 0}, 1, 1);
        const std::string name = "quad_" + std::to_string(i);
        const int material = builder.addMaterial(name, hsv(double(i) / quadCount, 0.6, 0.9), 0.3, 16);
        builder.addMeshNode(name, builder.addMesh(name, builder.addGeometry(quad), material), {0, 0, z});
    }
    builder.addLight({.name = "sun", .type = "directional", .intensity = 0.25, .direction = {-0.3, -0.4, -1}});
    builder.addLight({.name = "warm_point",
                      .type = "point",
                      .color = {1.0, 0.8, 0.6},
                      .intensity = 1.0,
                      .position = {-4, 2.5, 2.5},
                      .attenuation = Vec3{1, 0.09, 0.032}});
    builder.addLight({.name = "cool_point",
                      .type = "point",
                      .color = {0.6, 0.8, 1.0},
                      .intensity = 1.0,
                      .position = {4, -2, 3},
                      .attenuation = Vec3{1, 0.09, 0.032}});
    builder.addLight({.name = "spot",
                      .type = "spot",
                      .intensity = 0.6,
                      .innerConeAngle = 0.2,
                      .outerConeAngle = 0.45,
                      .position = {0, 0, 7.5},
                      .direction = {0, 0, -1},
                      .attenuation = Vec3{1, 0.02, 0.002}});
    builder.addCamera("camera", {0, 0, kCameraZ}, {0, 0, 0}, kYfov, 0.1, 100);
    return builder.finish();
}

// ---- The scenes that make each approximation of the fast path visible (tessera report, issue 27) ----

namespace {

// A row of spheres (one shared geometry) on a floor, each with its own material.
void addSphereRow(ModelBuilder& builder, const std::string& prefix, int count, double spacing, double radius,
                  const std::function<int(int)>& material, double z = 0) {
    const ModelBuilder::GeometryRef sphere = builder.addGeometry(makeSphere(radius, 48, 24));
    for (int i = 0; i < count; ++i) {
        const std::string name = prefix + std::to_string(i);
        builder.addMeshNode(name, builder.addMesh(name, sphere, material(i)),
                            {(i - (count - 1) / 2.0) * spacing, radius, z});
    }
}

}  // namespace

tinygltf::Model buildShininessScene() {
    ModelBuilder builder("shininess_sweep");
    // Non-integer exponents, so that every pow variant evaluates its polynomials (an integer shininess up to
    // 256 takes repeated squaring instead), from nearly diffuse to a pin-point highlight.
    constexpr double kShininess[] = {1.5, 3.7, 9.5, 24.5, 64.5, 160.5, 400.5, 1000};
    const int floor = builder.addMaterial("floor", {0.35, 0.35, 0.38}, 0.25, 7.5);
    builder.addMeshNode("floor", builder.addMesh("floor", builder.addGeometry(makeFloor(14, 14)), floor), {});
    addSphereRow(builder, "sphere_", 8, 2.4, 0.95, [&](int i) {
        char name[32];
        std::snprintf(name, sizeof name, "shininess_%g", kShininess[i]);
        return builder.addMaterial(name, hsv(i / 8.0, 0.5, 0.45), 0.9, kShininess[i]);
    });
    builder.addLight({.name = "key", .type = "directional", .intensity = 0.7, .direction = {0.35, -0.6, -0.7}});
    builder.addLight({.name = "front_point",
                      .type = "point",
                      .color = {1.0, 0.95, 0.85},
                      .intensity = 1.2,
                      .range = 30,
                      .position = {-2, 4, 7},
                      .attenuation = Vec3{1, 0.03, 0.01}});
    builder.addCamera("camera", {0, 4.5, 15.5}, {0, 0.6, 0}, 0.75, 0.1, 100);
    return builder.finish();
}

tinygltf::Model buildUnrangedScene() {
    ModelBuilder builder("unranged_lights");
    // Point lights without range over a wide floor, falling off fast: a light far away adds little but is
    // never exactly zero, so only the tolerance epsilon lets culling drop it.
    constexpr double kHalf = 20;
    const int floor = builder.addMaterial("floor", {0.6, 0.6, 0.6}, 0.3, 24);
    builder.addMeshNode("floor", builder.addMesh("floor", builder.addGeometry(makeFloor(kHalf, 40)), floor), {});
    for (const CuboidSpec& c : kCuboids) {
        const int material = builder.addMaterial(c.name, c.color, 0.4, 32);
        const std::string name = std::string(c.name) + "_cuboid";
        builder.addMeshNode(name, builder.addMesh(name, builder.addGeometry(makeCuboid(c.half, 2)), material),
                            {c.x * 2, c.half.y, c.z * 2}, rotationY(c.yawDegrees * kPi / 180));
    }
    Random random(0x0E95110Bull);
    for (int i = 0; i < 16; ++i) {
        LightSpec spec{.name = "point_" + std::to_string(i), .type = "point"};
        spec.position = {random.rounded(-kHalf + 2, kHalf - 2), random.rounded(1.0, 2.5),
                         random.rounded(-kHalf + 2, kHalf - 2)};
        const Vec3 color = hsv(random.uniform(0, 1), random.uniform(0.3, 0.8), 1.0);
        spec.color = {std::round(color.x * 1e4) / 1e4, std::round(color.y * 1e4) / 1e4,
                      std::round(color.z * 1e4) / 1e4};
        spec.intensity = random.rounded(1.5, 3.0);
        spec.attenuation = Vec3{1, 0, 8};
        builder.addLight(spec);
    }
    builder.addCamera("camera", {0, 16, 26}, {0, 0, 1}, 0.75, 0.1, 100);
    return builder.finish();
}

tinygltf::Model buildGrazingScene() {
    ModelBuilder builder("grazing_light");
    // Light skimming the surfaces: N.L close to 0 on the floor and the tops, where a small error in a
    // normalized vector is a large relative error of the diffuse term.
    const int floor = builder.addMaterial("floor", {0.75, 0.75, 0.7}, 0.3, 16);
    builder.addMeshNode("floor", builder.addMesh("floor", builder.addGeometry(makeFloor(10, 20)), floor), {});
    for (const CuboidSpec& c : kCuboids) {
        const int material = builder.addMaterial(c.name, c.color, 0.5, 48);
        const std::string name = std::string(c.name) + "_cuboid";
        builder.addMeshNode(name, builder.addMesh(name, builder.addGeometry(makeCuboid(c.half, 2)), material),
                            {c.x, c.half.y, c.z}, rotationY(c.yawDegrees * kPi / 180));
    }
    const double elevation = 2.0 * kPi / 180;  // the sun 2 degrees above the horizon
    builder.addLight({.name = "low_sun",
                      .type = "directional",
                      .color = {1.0, 0.8, 0.6},
                      .intensity = 1.5,
                      .direction = {-std::cos(elevation) * 0.8, -std::sin(elevation), -std::cos(elevation) * 0.6}});
    builder.addLight({.name = "floor_spot",
                      .type = "spot",
                      .color = {0.7, 0.8, 1.0},
                      .intensity = 2.0,
                      .range = 40,
                      .innerConeAngle = 0.4,
                      .outerConeAngle = 0.8,
                      .position = {9, 0.15, -9},
                      .direction = {-1, -0.01, 1},
                      .attenuation = Vec3{1, 0.02, 0.005}});
    builder.addCamera("camera", {0, 11, 15}, {0, 0, 0.5}, 0.75, 0.1, 100);
    return builder.finish();
}

tinygltf::Model buildOverlapScene() {
    ModelBuilder builder("overlap_lights");
    // Many lights whose ranges all cover the middle of the floor: every pixel there sums 24 terms, and
    // their errors add up.
    const int floor = builder.addMaterial("floor", {0.5, 0.5, 0.5}, 0.3, 16);
    builder.addMeshNode("floor", builder.addMesh("floor", builder.addGeometry(makeFloor(9, 18)), floor), {});
    addSphereRow(builder, "sphere_", 5, 2.8, 1.0, [&](int i) {
        return builder.addMaterial("sphere_" + std::to_string(i), hsv(i / 5.0, 0.3, 0.8), 0.5, 32);
    });
    Random random(0x0BE71A95ull);
    for (int i = 0; i < 24; ++i) {
        LightSpec spec{.name = "point_" + std::to_string(i), .type = "point"};
        const double angle = 2 * kPi * i / 24;
        spec.position = {std::round(6 * std::cos(angle) * 1e4) / 1e4, random.rounded(2.0, 4.0),
                         std::round(4 * std::sin(angle) * 1e4) / 1e4};
        const Vec3 color = hsv(double(i) / 24, 0.6, 1.0);
        spec.color = {std::round(color.x * 1e4) / 1e4, std::round(color.y * 1e4) / 1e4,
                      std::round(color.z * 1e4) / 1e4};
        spec.intensity = random.rounded(0.2, 0.3);
        spec.range = 14;
        spec.attenuation = Vec3{1, 0.05, 0.01};
        builder.addLight(spec);
    }
    builder.addCamera("camera", {0, 7, 12}, {0, 0.5, 0}, 0.75, 0.1, 100);
    return builder.finish();
}

tinygltf::Model buildHdrScene() {
    ModelBuilder builder("hdr_highlights");
    // Radiance far above 1: the 8-bit image clamps the highlights and most of the lit surfaces to full scale,
    // so only the float measure (of an RGBA32F or EXR image) sees the errors there. Non-integer shininess.
    const int floor = builder.addMaterial("floor", {0.5, 0.5, 0.5}, 0.5, 12.5);
    builder.addMeshNode("floor", builder.addMesh("floor", builder.addGeometry(makeFloor(8, 16)), floor), {});
    constexpr double kShininess[] = {5.5, 20.5, 80.5, 300.5};
    addSphereRow(builder, "sphere_", 4, 3.0, 1.1, [&](int i) {
        return builder.addMaterial("sphere_" + std::to_string(i), hsv(i / 4.0, 0.4, 0.7), 1.0, kShininess[i]);
    });
    builder.addLight({.name = "sun", .type = "directional", .intensity = 4.0, .direction = {-0.3, -0.8, -0.5}});
    builder.addLight({.name = "flash",
                      .type = "point",
                      .color = {1.0, 0.9, 0.8},
                      .intensity = 60,
                      .range = 25,
                      .position = {2, 5, 5},
                      .attenuation = Vec3{1, 0.1, 0.5}});
    builder.addCamera("camera", {0, 4, 11}, {0, 0.8, 0}, 0.7, 0.1, 100);
    return builder.finish();
}

namespace {
constexpr SceneInfo kCatalog[] = {
    {"demo_spot", "default scene: floor and six cuboids under one spotlight", false, false,
     [] { return buildLayoutScene(LayoutLight::Spot); }},
    {"demo_point", "the demo layout lit by one point light beside the blue cuboid", false, false,
     [] { return buildLayoutScene(LayoutLight::Point); }},
    {"demo_directional", "the demo layout lit by one directional light", false, false,
     [] { return buildLayoutScene(LayoutLight::Directional); }},
    {"spheres_64", "8x8 spheres on a floor, 64 ranged point lights", false, false,
     [] { return buildSpheresScene(64); }},
    {"spheres_256", "8x8 spheres on a floor, 256 ranged point lights", false, false,
     [] { return buildSpheresScene(256); }},
    {"mesh_1m", "one bumpy torus knot of 1,000,000 triangles, 4 lights of mixed types", true, true,
     [] { return buildMeshScene(2000, 250); }},
    {"overdraw_32", "32 overlapping screen-filling quads drawn back to front, 4 lights", false, false,
     [] { return buildOverdrawScene(32); }},
    {"shininess_sweep", "8 spheres with non-integer shininess 1.5 to 1000 (the pow polynomials)", false, false,
     buildShininessScene},
    {"unranged_lights", "a wide floor under 16 point lights without range (the culling tolerance epsilon)", false,
     false, buildUnrangedScene},
    {"grazing_light", "cuboids on a floor under a sun 2 degrees above the horizon and a skimming spotlight", false,
     false, buildGrazingScene},
    {"overlap_lights", "5 spheres under 24 point lights whose ranges all overlap (errors that add up)", false, false,
     buildOverlapScene},
    {"hdr_highlights", "radiance far above 1: 4 spheres of non-integer shininess under a 60x point light", false,
     false, buildHdrScene},
};
}  // namespace

std::span<const SceneInfo> sceneCatalog() { return kCatalog; }

const SceneInfo* findScene(std::string_view name) {
    for (const SceneInfo& info : kCatalog)
        if (info.name == name) return &info;
    return nullptr;
}

std::string sceneFileName(const SceneInfo& info) { return std::string(info.name) + (info.binary ? ".glb" : ".gltf"); }

std::string serializeModel(const tinygltf::Model& model, bool binary) {
    tinygltf::TinyGLTF writer;
    std::ostringstream out;
    if (!writer.WriteGltfSceneToStream(&model, out, /*prettyPrint=*/!binary, /*writeBinary=*/binary))
        throw std::runtime_error("tinygltf could not serialize the model");
    return std::move(out).str();
}

size_t countTriangles(const tinygltf::Model& model) {
    size_t triangles = 0;
    auto visit = [&](auto&& self, int nodeIndex) -> void {
        const tinygltf::Node& node = model.nodes.at(size_t(nodeIndex));
        if (node.mesh >= 0)
            for (const tinygltf::Primitive& primitive : model.meshes.at(size_t(node.mesh)).primitives) {
                if (primitive.mode != TINYGLTF_MODE_TRIANGLES && primitive.mode != -1) continue;
                const int accessor = primitive.indices >= 0 ? primitive.indices : primitive.attributes.at("POSITION");
                triangles += model.accessors.at(size_t(accessor)).count / 3;
            }
        for (int child : node.children) self(self, child);
    };
    if (model.scenes.empty()) return 0;
    const int scene = model.defaultScene >= 0 ? model.defaultScene : 0;
    for (int root : model.scenes.at(size_t(scene)).nodes) visit(visit, root);
    return triangles;
}

namespace {

// A side x side texture from texel(i, j) -> linear RGBA, with its box-filtered mip chain (as the loader
// builds one: this scene does not go through a file).
template <class Texel>
Texture proceduralTexture(int side, Texel&& texel) {
    Texture t;
    for (int size = side; size >= 1; size /= 2) {
        Texture::Level level;
        level.width = level.height = size;
        level.texels.resize(size_t(size) * size_t(size));
        if (size == side) {
            for (int j = 0; j < size; ++j)
                for (int i = 0; i < size; ++i) level.texels[size_t(j * size + i)] = texel(i, j);
        } else {
            const Texture::Level& up = t.levels.back();
            for (int j = 0; j < size; ++j)
                for (int i = 0; i < size; ++i) {
                    glm::vec4 sum(0.0f);
                    for (int k = 0; k < 4; ++k) sum += up.texels[size_t((2 * j + k / 2) * up.width + 2 * i + k % 2)];
                    level.texels[size_t(j * size + i)] = sum * 0.25f;
                }
        }
        t.levels.push_back(std::move(level));
    }
    return t;
}

Geometry toGeometry(const MeshData& mesh, double uvScale) {
    Geometry g;
    for (uint32_t v = 0; v < mesh.vertexCount(); ++v) {
        const float* p = &mesh.positions[size_t(v) * 3];
        g.positions.emplace_back(p[0], p[1], p[2]);
        g.normals.emplace_back(mesh.normals[size_t(v) * 3], mesh.normals[size_t(v) * 3 + 1],
                               mesh.normals[size_t(v) * 3 + 2]);
        g.uvs.emplace_back(float(p[0] * uvScale), float(p[2] * uvScale));  // planar, from x and z
    }
    g.indices = mesh.indices;
    return g;
}

uint32_t addInstance(Scene& scene, Geometry g, const Material& m, const glm::mat4& worldFromModel) {
    scene.geometries.push_back(std::move(g));
    scene.materials.push_back(m);
    scene.instances.push_back(
        {uint32_t(scene.geometries.size() - 1), uint32_t(scene.materials.size() - 1), worldFromModel});
    return uint32_t(scene.instances.size() - 1);
}

glm::mat4 translation(Vec3 t) {
    glm::mat4 m(1.0f);
    m[3] = glm::vec4(float(t.x), float(t.y), float(t.z), 1.0f);
    return m;
}

}  // namespace

Scene buildMaterialsScene(const MaterialsFeatures& features) {
    Scene scene;
    scene.name = "materials";
    const int kSide = 256;
    // Floor: checker base colour, bumps (a height field sin(x) sin(y) as normals), grid-line occlusion.
    Material floor;
    floor.specular = glm::vec3(0.25f);
    floor.shininess = 32;
    if (features.textures) {
        scene.textures.push_back(proceduralTexture(kSide, [](int i, int j) {
            const bool dark = ((i / 32) + (j / 32)) % 2 != 0;
            return dark ? glm::vec4(0.15f, 0.12f, 0.1f, 1) : glm::vec4(0.8f, 0.75f, 0.6f, 1);
        }));
        floor.baseColorTexture.index = 0;
        if (features.normalMap) {
            scene.textures.push_back(proceduralTexture(kSide, [](int i, int j) {
                const double k = 2 * kPi / 32, a = 0.6;  // slope amplitude
                const Vec3 n =
                    normalize({-a * std::cos(k * i) * std::sin(k * j), a * std::sin(k * i) * std::cos(k * j), 1});
                return glm::vec4(float(n.x * 0.5 + 0.5), float(n.y * 0.5 + 0.5), float(n.z * 0.5 + 0.5), 1);
            }));
            floor.normalTexture.index = int(scene.textures.size()) - 1;
        }
        if (features.occlusion) {
            scene.textures.push_back(proceduralTexture(kSide, [](int i, int j) {
                const float ao = (i % 32 < 2 || j % 32 < 2) ? 0.3f : 1.0f;
                return glm::vec4(ao, ao, ao, 1);
            }));
            floor.occlusionTexture.index = int(scene.textures.size()) - 1;
        }
    }
    addInstance(scene, toGeometry(makeFloor(12, 48), 0.25), floor, glm::mat4(1.0f));

    // Spheres with vertex colours (a hue per vertex from its height and angle).
    Material white;
    white.specular = glm::vec3(0.5f);
    white.shininess = 64;
    for (int k = 0; k < 12; ++k) {
        MeshData sphere = makeSphere(0.8, 48, 24);
        Geometry g = toGeometry(sphere, 1.0);
        if (features.vertexColours)
            for (const glm::vec3& p : g.positions) {
                const Vec3 c = hsv(std::atan2(p.z, p.x) / (2 * kPi) + k / 12.0, 0.7, 0.6 + 0.4 * p.y / 0.8);
                g.colors.emplace_back(float(c.x), float(c.y), float(c.z), 1.0f);
            }
        const double angle = 2 * kPi * k / 12;
        addInstance(scene, std::move(g), white, translation({6 * std::cos(angle), 0.8, 6 * std::sin(angle)}));
    }

    // Cut-out panels (MASK): alpha from a grid of round holes, drawn from both sides.
    Material panel;
    panel.diffuse = panel.ambient = glm::vec3(0.3f, 0.6f, 0.25f);
    panel.doubleSided = true;
    if (features.textures) {
        scene.textures.push_back(proceduralTexture(kSide, [](int i, int j) {
            const double x = (i % 64) - 31.5, y = (j % 64) - 31.5;
            return glm::vec4(1, 1, 1, x * x + y * y < 20.0 * 20.0 ? 0.0f : 1.0f);
        }));
        panel.baseColorTexture.index = int(scene.textures.size()) - 1;
    }
    if (features.mask) panel.alphaMode = AlphaMode::Mask;
    for (int k = 0; k < 4; ++k) {
        MeshData quad;
        addPatch(quad, {-1.5, 0, 0}, {3, 0, 0}, {0, 3, 0}, 4, 4);
        Geometry g = toGeometry(quad, 1.0);
        for (size_t v = 0; v < g.uvs.size(); ++v)  // u along x, v down from the top edge
            g.uvs[v] = glm::vec2((g.positions[v].x + 1.5f) / 3.0f, 1.0f - g.positions[v].y / 3.0f);
        addInstance(scene, std::move(g), panel, translation({-4.5 + 3 * k, 0, -3}));
    }

    // Glass panes (BLEND), in front of everything, drawn last.
    Material glass;
    glass.diffuse = glass.ambient = glm::vec3(0.4f, 0.6f, 0.9f);
    glass.specular = glm::vec3(0.8f);
    glass.shininess = 128;
    glass.baseColor.w = 0.35f;
    if (features.blend) glass.alphaMode = AlphaMode::Blend;
    for (int k = 0; k < 2; ++k) {
        MeshData quad;
        addPatch(quad, {-2.5, 0, 0}, {5, 0, 0}, {0, 3.5, 0}, 4, 4);
        addInstance(scene, toGeometry(quad, 1.0), glass, translation({-2.8 + 5.6 * k, 0, 3.5}));
    }

    scene.camera = lookAt({0, 6.5, 15}, {0, 0.8, 0}, {0, 1, 0}, 0.8, 0.1, 100);
    return scene;
}

}  // namespace tessera::demo
