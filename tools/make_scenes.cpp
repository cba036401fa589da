// tessera-make-scenes: writes the shipped scenes (tools/scenes/scene_builders.h) as glTF files.
//
//   tessera-make-scenes [--large] [--only NAME]... [--check] OUTDIR
//
// Without --only it writes every scene that is committed in scenes/; --large adds the ones that are
// generated into the build tree instead (mesh_1m). --check re-reads each written file with tinygltf
// and validates what the project's scenes promise: triangle primitives with POSITION, NORMAL and
// indices in range, unit normals that agree with the winding, lights referenced by nodes, a
// perspective camera node.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "scenes/scene_builders.h"

namespace {

namespace fs = std::filesystem;
using tessera::demo::SceneInfo;

struct Counts {
    size_t triangles = 0, lights = 0;
};

// Typed view of an accessor's elements (any byteStride).
template <typename T>
T element(const tinygltf::Model& model, const tinygltf::Accessor& accessor, size_t i, size_t component) {
    const tinygltf::BufferView& view = model.bufferViews.at(size_t(accessor.bufferView));
    const size_t components = size_t(tinygltf::GetNumComponentsInType(uint32_t(accessor.type)));
    const size_t stride = view.byteStride ? view.byteStride : components * sizeof(T);
    const size_t offset = view.byteOffset + accessor.byteOffset + i * stride + component * sizeof(T);
    T value;
    std::memcpy(&value, model.buffers.at(size_t(view.buffer)).data.data() + offset, sizeof(T));
    return value;
}

struct Float3 {
    double x, y, z;
};

std::vector<Float3> readVec3(const tinygltf::Model& model, int index, std::vector<std::string>& errors,
                             const char* what) {
    const tinygltf::Accessor& accessor = model.accessors.at(size_t(index));
    if (accessor.type != TINYGLTF_TYPE_VEC3 || accessor.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT) {
        errors.push_back(std::string(what) + " is not a float VEC3");
        return {};
    }
    std::vector<Float3> values(accessor.count);
    for (size_t i = 0; i < accessor.count; ++i)
        values[i] = {element<float>(model, accessor, i, 0), element<float>(model, accessor, i, 1),
                     element<float>(model, accessor, i, 2)};
    return values;
}

std::vector<uint32_t> readIndices(const tinygltf::Model& model, int index, std::vector<std::string>& errors) {
    const tinygltf::Accessor& accessor = model.accessors.at(size_t(index));
    std::vector<uint32_t> values(accessor.count);
    for (size_t i = 0; i < accessor.count; ++i) switch (accessor.componentType) {
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
                values[i] = element<uint8_t>(model, accessor, i, 0);
                break;
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
                values[i] = element<uint16_t>(model, accessor, i, 0);
                break;
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
                values[i] = element<uint32_t>(model, accessor, i, 0);
                break;
            default:
                errors.push_back("indices have component type " + std::to_string(accessor.componentType));
                return {};
        }
    return values;
}

// Validates one primitive; adds its triangle count.
void checkPrimitive(const tinygltf::Model& model, const tinygltf::Primitive& primitive, const std::string& where,
                    std::vector<std::string>& errors) {
    if (primitive.mode != TINYGLTF_MODE_TRIANGLES && primitive.mode != -1) errors.push_back(where + ": not TRIANGLES");
    const auto position = primitive.attributes.find("POSITION"), normal = primitive.attributes.find("NORMAL");
    if (position == primitive.attributes.end() || normal == primitive.attributes.end() || primitive.indices < 0) {
        errors.push_back(where + ": needs POSITION, NORMAL and indices");
        return;
    }
    if (primitive.material < 0 || size_t(primitive.material) >= model.materials.size())
        errors.push_back(where + ": no material");
    const std::vector<Float3> positions = readVec3(model, position->second, errors, "POSITION");
    const std::vector<Float3> normals = readVec3(model, normal->second, errors, "NORMAL");
    const std::vector<uint32_t> indices = readIndices(model, primitive.indices, errors);
    if (positions.size() != normals.size()) errors.push_back(where + ": POSITION and NORMAL counts differ");
    if (indices.size() % 3 != 0) errors.push_back(where + ": index count is not a multiple of 3");

    // POSITION min/max must be present and match the data.
    const tinygltf::Accessor& pa = model.accessors.at(size_t(position->second));
    if (pa.minValues.size() != 3 || pa.maxValues.size() != 3) {
        errors.push_back(where + ": POSITION lacks min/max");
    } else {
        double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
        for (const Float3& p : positions) {
            const double c[3] = {p.x, p.y, p.z};
            for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], c[k]), hi[k] = std::max(hi[k], c[k]);
        }
        for (int k = 0; k < 3; ++k)
            if (lo[k] != pa.minValues[size_t(k)] || hi[k] != pa.maxValues[size_t(k)])
                errors.push_back(where + ": POSITION min/max do not match the data");
    }
    size_t badNormals = 0;
    for (const Float3& n : normals)
        if (std::abs(std::sqrt(n.x * n.x + n.y * n.y + n.z * n.z) - 1) > 1e-4) ++badNormals;
    if (badNormals) errors.push_back(where + ": " + std::to_string(badNormals) + " normals are not unit length");

    // Each triangle must be non-degenerate and wound counter-clockwise seen from its normals' side.
    size_t outOfRange = 0, degenerate = 0, inverted = 0;
    for (size_t t = 0; t + 2 < indices.size(); t += 3) {
        const uint32_t i[3] = {indices[t], indices[t + 1], indices[t + 2]};
        if (i[0] >= positions.size() || i[1] >= positions.size() || i[2] >= positions.size() ||
            positions.size() != normals.size()) {
            ++outOfRange;
            continue;
        }
        const Float3 a = positions[i[0]], b = positions[i[1]], c = positions[i[2]];
        const Float3 e1{b.x - a.x, b.y - a.y, b.z - a.z}, e2{c.x - a.x, c.y - a.y, c.z - a.z};
        const Float3 f{e1.y * e2.z - e1.z * e2.y, e1.z * e2.x - e1.x * e2.z, e1.x * e2.y - e1.y * e2.x};
        const double area2 = std::sqrt(f.x * f.x + f.y * f.y + f.z * f.z);
        if (!(area2 > 1e-12)) {
            ++degenerate;
            continue;
        }
        Float3 n{0, 0, 0};
        for (uint32_t k : i) n = {n.x + normals[k].x, n.y + normals[k].y, n.z + normals[k].z};
        if (f.x * n.x + f.y * n.y + f.z * n.z <= 0) ++inverted;
    }
    if (outOfRange) errors.push_back(where + ": " + std::to_string(outOfRange) + " triangles index out of range");
    if (degenerate) errors.push_back(where + ": " + std::to_string(degenerate) + " degenerate triangles");
    if (inverted) errors.push_back(where + ": " + std::to_string(inverted) + " triangles wound against their normals");
}

// Re-reads path and validates it; returns the problems found (empty = fine).
std::vector<std::string> checkFile(const fs::path& path, Counts& counts) {
    std::vector<std::string> errors;
    tinygltf::TinyGLTF loader;
    tinygltf::Model model;
    std::string err, warn;
    const bool ok = path.extension() == ".glb" ? loader.LoadBinaryFromFile(&model, &err, &warn, path.string())
                                               : loader.LoadASCIIFromFile(&model, &err, &warn, path.string());
    if (!ok) return {"tinygltf: " + err};
    if (!warn.empty()) errors.push_back("tinygltf warning: " + warn);
    if (model.asset.version != "2.0") errors.push_back("asset.version is not 2.0");
    if (model.defaultScene < 0 || size_t(model.defaultScene) >= model.scenes.size()) return {"no default scene"};

    // Only root nodes are used by the builders; children are checked all the same.
    std::vector<int> stack(model.scenes[size_t(model.defaultScene)].nodes.rbegin(),
                           model.scenes[size_t(model.defaultScene)].nodes.rend());
    std::vector<int> lightUses(model.lights.size(), 0);
    bool camera = false;
    while (!stack.empty()) {
        const int index = stack.back();
        stack.pop_back();
        const tinygltf::Node& node = model.nodes.at(size_t(index));
        const std::string where = "nodes[" + std::to_string(index) + "]";
        if (node.mesh >= 0) {
            const tinygltf::Mesh& mesh = model.meshes.at(size_t(node.mesh));
            for (size_t p = 0; p < mesh.primitives.size(); ++p)
                checkPrimitive(model, mesh.primitives[p],
                               where + " mesh " + mesh.name + " primitives[" + std::to_string(p) + "]", errors);
        }
        if (node.camera >= 0 && model.cameras.at(size_t(node.camera)).type == "perspective") camera = true;
        if (const auto ext = node.extensions.find("KHR_lights_punctual"); ext != node.extensions.end()) {
            const tinygltf::Value& light = ext->second.Get("light");
            if (!light.IsInt() || light.Get<int>() < 0 || size_t(light.Get<int>()) >= model.lights.size())
                errors.push_back(where + ": bad KHR_lights_punctual.light");
            else
                ++lightUses[size_t(light.Get<int>())];
        }
        for (auto child = node.children.rbegin(); child != node.children.rend(); ++child) stack.push_back(*child);
    }
    if (!camera) errors.push_back("no perspective camera node");
    for (size_t i = 0; i < lightUses.size(); ++i)
        if (lightUses[i] != 1)
            errors.push_back("lights[" + std::to_string(i) + "] is used by " + std::to_string(lightUses[i]) + " nodes");
    if (!model.lights.empty()) {
        bool declared = false;
        for (const std::string& e : model.extensionsUsed) declared |= e == "KHR_lights_punctual";
        if (!declared) errors.push_back("KHR_lights_punctual missing from extensionsUsed");
    }
    counts.triangles = tessera::demo::countTriangles(model);
    counts.lights = model.lights.size();
    return errors;
}

std::string withThousands(size_t n) {
    std::string digits = std::to_string(n), out;
    for (size_t i = 0; i < digits.size(); ++i) {
        if (i && (digits.size() - i) % 3 == 0) out += ',';
        out += digits[i];
    }
    return out;
}

int usage(const char* argv0, int status) {
    std::fprintf(status ? stderr : stdout,
                 "usage: %s [--large] [--only NAME]... [--check] [--list] OUTDIR\n"
                 "Writes the shipped scenes into OUTDIR (default: those committed in scenes/).\n"
                 "  --large      also the large scenes, generated into the build tree instead of committed\n"
                 "  --only NAME  only this scene (repeatable)\n"
                 "  --check      re-read every written file with tinygltf and validate it\n"
                 "  --list       list the scenes and exit\n",
                 argv0);
    return status;
}

}  // namespace

int main(int argc, char** argv) {
    bool large = false, check = false, list = false;
    std::set<std::string> only;
    std::string outDir;
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        if (arg == "--large")
            large = true;
        else if (arg == "--check")
            check = true;
        else if (arg == "--list")
            list = true;
        else if (arg == "--only" && i + 1 < argc) {
            if (!tessera::demo::findScene(argv[++i])) {
                std::fprintf(stderr, "%s: unknown scene '%s' (see --list)\n", argv[0], argv[i]);
                return 2;
            }
            only.insert(argv[i]);
        } else if (arg == "-h" || arg == "--help")
            return usage(argv[0], 0);
        else if (!arg.empty() && arg[0] != '-' && outDir.empty())
            outDir = arg;
        else
            return usage(argv[0], 2);
    }
    if (list) {
        for (const SceneInfo& info : tessera::demo::sceneCatalog())
            std::printf("%-22s %s%s\n", tessera::demo::sceneFileName(info).c_str(),
                        std::string(info.description).c_str(), info.large ? " [large: build tree only]" : "");
        return 0;
    }
    if (outDir.empty()) return usage(argv[0], 2);

    std::error_code ec;
    fs::create_directories(outDir, ec);
    if (ec) {
        std::fprintf(stderr, "%s: cannot create %s: %s\n", argv[0], outDir.c_str(), ec.message().c_str());
        return 1;
    }
    int failures = 0;
    for (const SceneInfo& info : tessera::demo::sceneCatalog()) {
        if (only.empty() ? (info.large && !large) : !only.count(std::string(info.name))) continue;
        const fs::path path = fs::path(outDir) / tessera::demo::sceneFileName(info);
        const tinygltf::Model model = info.build();
        const std::string data = tessera::demo::serializeModel(model, info.binary);
        {
            std::ofstream out(path, std::ios::binary);
            out.write(data.data(), std::streamsize(data.size()));
            if (!out) {
                std::fprintf(stderr, "%s: cannot write %s\n", argv[0], path.c_str());
                return 1;
            }
        }
        Counts counts{tessera::demo::countTriangles(model), model.lights.size()};
        std::string status;
        if (check) {
            Counts read;
            std::vector<std::string> errors = checkFile(path, read);
            if (read.triangles != counts.triangles || read.lights != counts.lights)
                errors.push_back("read back " + std::to_string(read.triangles) + " triangles and " +
                                 std::to_string(read.lights) + " lights");
            for (const std::string& e : errors) std::fprintf(stderr, "%s: %s\n", path.c_str(), e.c_str());
            failures += !errors.empty();
            status = errors.empty() ? ", checked" : ", CHECK FAILED";
        }
        std::printf("%s: %s triangles, %zu light%s, %.1f KB%s\n", path.c_str(), withThousands(counts.triangles).c_str(),
                    counts.lights, counts.lights == 1 ? "" : "s", double(data.size()) / 1024, status.c_str());
        std::fflush(stdout);
    }
    return failures ? 1 : 0;
}
