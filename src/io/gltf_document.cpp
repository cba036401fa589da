// The glTF document before the loader reads it: GLB layout, JSON depth, URIs and strides checked on the
// raw text, then parsed by tinygltf with filesystem callbacks confined to the scene's folder.
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "io/gltf_internal.h"

namespace tessera::gltf {

namespace fs = std::filesystem;
using Json = nlohmann::json;

std::string clip(std::string_view s, size_t max) {
    std::string out(s.substr(0, max));
    if (s.size() > max) out += "...";
    for (char& c : out)
        if (static_cast<unsigned char>(c) < 0x20) c = ' ';
    return out;
}

[[noreturn]] void fail(const std::string& file, const std::string& object, const std::string& what) {
    throw SceneError(file + ": " + (object.empty() ? "" : object + ": ") + what);
}

std::string at(const char* array, size_t index) { return std::string("/") + array + "/" + std::to_string(index); }

// A total for messages: exact below 2^53 (totals are summed in double so that they cannot wrap).
std::string amount(double v) {
    if (v < 9007199254740992.0) return std::to_string(uint64_t(v));
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", v);
    return buf;
}

std::string sizeText(double bytes) {
    char buf[48];
    if (bytes >= double(1 << 30))
        std::snprintf(buf, sizeof buf, "%.2f GiB", bytes / double(1 << 30));
    else if (bytes >= double(1 << 20))
        std::snprintf(buf, sizeof buf, "%.1f MiB", bytes / double(1 << 20));
    else
        std::snprintf(buf, sizeof buf, "%.0f bytes", bytes);
    return buf;
}

namespace {

constexpr int kMaxJsonDepth = 64;  // glTF itself needs ~6; extras get the rest
constexpr uint64_t kMaxExternalFileBytes = uint64_t(1) << 32;

// The JSON text of a GLB container (header and chunk layout checked), or the whole input.
std::string_view jsonText(const std::string& file, const unsigned char* data, size_t size, bool& binary) {
    binary = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
    if (!binary) return {reinterpret_cast<const char*>(data), size};
    auto u32 = [&](size_t offset) {
        return uint32_t(data[offset]) | uint32_t(data[offset + 1]) << 8 | uint32_t(data[offset + 2]) << 16 |
               uint32_t(data[offset + 3]) << 24;
    };
    if (size < 20) fail(file, "GLB header", "the file is too short (" + std::to_string(size) + " bytes)");
    if (u32(4) != 2) fail(file, "GLB header", "version " + std::to_string(u32(4)) + " is not 2");
    const uint64_t length = u32(8);
    if (length > size) fail(file, "GLB header", "length " + std::to_string(length) + " exceeds the file size");
    const uint64_t jsonLength = u32(12);
    if (u32(16) != 0x4E4F534Au) fail(file, "GLB chunk 0", "the first chunk is not JSON");
    if (jsonLength == 0 || 20 + jsonLength > length) fail(file, "GLB chunk 0", "length exceeds the file");
    if (jsonLength % 4 != 0) fail(file, "GLB chunk 0", "length is not a multiple of 4");
    const uint64_t binStart = 20 + jsonLength;
    if (binStart < length) {
        if (binStart + 8 > length) fail(file, "GLB chunk 1", "truncated chunk header");
        const uint64_t binLength = u32(size_t(binStart));
        if (u32(size_t(binStart) + 4) != 0x004E4942u) fail(file, "GLB chunk 1", "the second chunk is not BIN");
        if (binStart + 8 + binLength > length) fail(file, "GLB chunk 1", "length exceeds the file");
        if (binLength % 4 != 0) fail(file, "GLB chunk 1", "length is not a multiple of 4");
    }
    std::string_view text(reinterpret_cast<const char*>(data) + 20, size_t(jsonLength));
    while (!text.empty() && text.back() == '\0') text.remove_suffix(1);  // padded with NULs instead of spaces
    return text;
}

// Caps nesting depth before any recursive parser (tinygltf's extras reader is one) sees the text.
void checkJsonDepth(const std::string& file, std::string_view text) {
    int depth = 0;
    bool inString = false;
    for (size_t i = 0; i < text.size(); ++i) {
        const char c = text[i];
        if (inString) {
            if (c == '\\')
                ++i;
            else if (c == '"')
                inString = false;
        } else if (c == '"') {
            inString = true;
        } else if (c == '{' || c == '[') {
            if (++depth > kMaxJsonDepth)
                fail(file, "",
                     "JSON nesting deeper than " + std::to_string(kMaxJsonDepth) + " levels (at byte " +
                         std::to_string(i) + ")");
        } else if (c == '}' || c == ']') {
            --depth;
        }
    }
}

// What tinygltf 2.7.0 will hold once it has parsed the text, estimated on the raw JSON with a SAX pass (no
// DOM): its struct per glTF object (a Node is 456 bytes however empty its JSON "{}" is), a 152-byte
// tinygltf::Value per value under extras and extensions, and its own JSON DOM of the text. Refused
// above limitBytes before anything is built, naming the array that costs most.
class ParsedSize : public nlohmann::json_sax<Json> {
public:
    double total = 0;
    std::map<std::string, double> perArray;  // by top-level member
    std::map<std::string, uint64_t> objectsPerArray;

    bool null() override { return value(0); }
    bool boolean(bool) override { return value(0); }
    bool number_integer(number_integer_t) override { return value(8); }
    bool number_unsigned(number_unsigned_t) override { return value(8); }
    bool number_float(number_float_t, const string_t&) override { return value(8); }
    bool string(string_t& s) override { return value(double(s.size())); }
    bool binary(binary_t&) override { return value(0); }
    bool key(string_t& k) override {
        key_ = k;
        add(kMapNode);
        return true;
    }
    bool start_object(std::size_t) override { return open(true); }
    bool end_object() override { return close(); }
    bool start_array(std::size_t) override { return open(false); }
    bool end_array() override { return close(); }
    bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) override { return false; }

private:
    enum class Role { Root, TopArray, Element, Free, Other };
    struct Frame {
        Role role;
        std::string name;  // TopArray and Element: the top-level array ("meshes"); nested arrays: "meshes/primitives"
        bool object;
    };
    static constexpr double kDomValue = 16, kMapNode = 64, kValue = sizeof(tinygltf::Value);
    std::vector<Frame> stack_;
    std::string key_;
    std::string top_;  // the top-level member being read

    void add(double bytes) {
        total += bytes;
        if (!top_.empty()) perArray[top_] += bytes;
    }
    bool free() const { return !stack_.empty() && stack_.back().role == Role::Free; }
    bool value(double bytes) {
        add(kDomValue + bytes + (free() ? kValue : 0));
        return true;
    }
    static double structSize(const std::string& array) {
        static const std::map<std::string, double> sizes = {
            {"accessors", sizeof(tinygltf::Accessor)},   {"animations", sizeof(tinygltf::Animation)},
            {"buffers", sizeof(tinygltf::Buffer)},       {"bufferViews", sizeof(tinygltf::BufferView)},
            {"cameras", sizeof(tinygltf::Camera)},       {"images", sizeof(tinygltf::Image)},
            {"materials", sizeof(tinygltf::Material)},   {"meshes", sizeof(tinygltf::Mesh)},
            {"nodes", sizeof(tinygltf::Node)},           {"samplers", sizeof(tinygltf::Sampler)},
            {"scenes", sizeof(tinygltf::Scene)},         {"skins", sizeof(tinygltf::Skin)},
            {"textures", sizeof(tinygltf::Texture)},     {"meshes/primitives", sizeof(tinygltf::Primitive)},
            {"animations/channels", sizeof(tinygltf::AnimationChannel)},
            {"animations/samplers", sizeof(tinygltf::AnimationSampler)},
            {"extensions/KHR_lights_punctual/lights", sizeof(tinygltf::Light)}};
        const auto it = sizes.find(array);
        return it == sizes.end() ? 0 : it->second;
    }
    bool open(bool object) {
        const std::string k = std::exchange(key_, std::string());
        Frame f{Role::Other, "", object};
        if (stack_.empty()) {
            f.role = Role::Root;
        } else {
            const Frame& parent = stack_.back();
            if (parent.role == Role::Root) top_ = k;
            if (parent.role == Role::Free || k == "extras" ||
                (k == "extensions" && !(parent.role == Role::Root && object))) {
                f.role = Role::Free;  // free-form: tinygltf::Value trees
            } else if (!object && (parent.role == Role::Root || parent.role == Role::Element)) {
                f.role = Role::TopArray, f.name = parent.role == Role::Root ? k : parent.name + "/" + k;
            } else if (object && parent.role == Role::TopArray) {
                f.role = Role::Element, f.name = parent.name;
                ++objectsPerArray[parent.name];
            } else if (parent.role == Role::Root && k == "extensions") {
                f.role = Role::Element, f.name = "extensions";  // the root's: KHR_lights_punctual's lights below
            } else if (parent.role == Role::Element && parent.name.rfind("extensions", 0) == 0 && object) {
                f.role = Role::Element, f.name = parent.name + "/" + k;
            }
        }
        add(kDomValue + (object ? kMapNode : 0) + (f.role == Role::Free ? kValue : 0) +
            (f.role == Role::Element ? structSize(f.name) : 0));
        stack_.push_back(f);
        return true;
    }
    bool close() {
        stack_.pop_back();
        if (stack_.size() == 1) top_.clear();
        return true;
    }
};

void checkParsedSize(const std::string& file, std::string_view text, uint64_t limitBytes) {
    ParsedSize size;
    Json::sax_parse(text.begin(), text.end(), &size);  // a syntax error stops it; the DOM parse reports it
    if (size.total <= double(limitBytes)) return;
    const auto worst = std::max_element(size.perArray.begin(), size.perArray.end(),
                                        [](const auto& a, const auto& b) { return a.second < b.second; });
    const std::string document = "the document would take " + sizeText(size.total) + " once parsed, over the limit of " +
                                 sizeText(double(limitBytes)) + " (LoadLimits::documentBytes)";
    if (worst == size.perArray.end()) fail(file, "", document);
    const auto objects = size.objectsPerArray.find(worst->first);
    const std::string count = objects == size.objectsPerArray.end()
                                  ? std::string()
                                  : std::to_string(objects->second) + (objects->second == 1 ? " object, " : " objects, ");
    fail(file, "/" + worst->first, count + sizeText(worst->second) + " of it: " + document);
}

std::string percentDecode(const std::string& s) {
    auto hex = [](char c) -> int {
        if (c >= '0' && c <= '9') return c - '0';
        if (c >= 'a' && c <= 'f') return c - 'a' + 10;
        if (c >= 'A' && c <= 'F') return c - 'A' + 10;
        return -1;
    };
    std::string out;
    for (size_t i = 0; i < s.size(); ++i) {
        if (s[i] == '%' && i + 2 < s.size() && hex(s[i + 1]) >= 0 && hex(s[i + 2]) >= 0) {
            out += char(hex(s[i + 1]) * 16 + hex(s[i + 2]));
            i += 2;
        } else if (s[i] == '+') {
            out += ' ';  // as tinygltf's decoder does
        } else {
            out += s[i];
        }
    }
    return out;
}

// Checks buffers[].uri and images[].uri on the raw JSON: data URIs are sized, file URIs must stay in the folder.
void checkDocument(const std::string& file, const Json& root, const std::string& baseDir) {
    auto check = [&](const char* array, bool isBuffer) {
        const auto it = root.find(array);
        if (it == root.end() || !it->is_array()) return;
        for (size_t i = 0; i < it->size(); ++i) {
            const Json& object = (*it)[i];
            if (!object.is_object()) continue;  // tinygltf reports it
            if (const auto lengthIt = object.find("byteLength");
                isBuffer && lengthIt != object.end() && lengthIt->is_number() && !(lengthIt->get<double>() >= 1))
                fail(file, at(array, i), "byteLength " + clip(lengthIt->dump()) + " is not at least 1");
            const auto uriIt = object.find("uri");
            if (uriIt == object.end()) continue;
            const std::string name = at(array, i);
            if (!uriIt->is_string()) fail(file, name, "uri is not a string");
            const std::string& uri = uriIt->get_ref<const std::string&>();
            if (uri.rfind("data:", 0) == 0) {
                const size_t comma = uri.find(',');
                if (comma == std::string::npos || comma < 12 || uri.compare(comma - 7, 7, ";base64") != 0)
                    fail(file, name, "data URI is not base64");
                if (isBuffer) {
                    const auto lengthIt = object.find("byteLength");
                    if (lengthIt != object.end() && lengthIt->is_number_unsigned()) {
                        const uint64_t payload = (uint64_t(uri.size() - comma - 1) * 3 + 3) / 4;  // upper bound
                        const uint64_t byteLength = lengthIt->get<uint64_t>();
                        if (byteLength > payload)
                            fail(file, name,
                                 "byteLength " + std::to_string(byteLength) + " exceeds the data URI's payload");
                    }
                }
                continue;
            }
            const std::string decoded = percentDecode(uri);
            if (decoded.empty()) fail(file, name, "uri is empty");
            const size_t colon = decoded.find(':'), slash = decoded.find_first_of("/\\");
            if (colon != std::string::npos && (slash == std::string::npos || colon < slash))
                fail(file, name, "uri '" + clip(uri) + "' has a scheme; only relative paths and data: URIs are read");
            if (decoded[0] == '/' || decoded[0] == '\\' || decoded.find('\0') != std::string::npos)
                fail(file, name,
                     "uri '" + clip(uri) + "' is an absolute path; only files in the scene's folder are read");
            size_t start = 0;
            while (start <= decoded.size()) {
                size_t end = decoded.find_first_of("/\\", start);
                if (end == std::string::npos) end = decoded.size();
                if (decoded.compare(start, end - start, "..") == 0)
                    fail(file, name, "uri '" + clip(uri) + "' leaves the scene's folder ('..')");
                start = end + 1;
            }
            // An image file need not exist until the loader decodes it: only the images that
            // docs/scene-and-lighting.md reads are required (gltf.cpp, decodeImage).
            if (!isBuffer) continue;
            if (baseDir.empty())
                fail(file, name,
                     "uri '" + clip(uri) + "' names an external file, but no folder was given to read it from");
            std::error_code ec;
            if (!fs::is_regular_file(fs::path(baseDir) / decoded, ec))
                fail(file, name, "file '" + clip(uri) + "' not found in " + baseDir);
        }
    };
    check("buffers", true);
    check("images", false);
}

// Filesystem callbacks: no shell expansion, nothing outside the scene's folder.

struct FsContext {
    fs::path base;  // absolute, lexically normal, no trailing separator; empty = no file access
};

bool insideBase(const FsContext& ctx, const std::string& path) {
    if (ctx.base.empty()) return false;
    std::error_code ec;
    const fs::path p = fs::absolute(fs::path(path), ec).lexically_normal();
    if (ec) return false;
    auto b = ctx.base.begin(), pi = p.begin();
    for (; b != ctx.base.end(); ++b, ++pi)
        if (pi == p.end() || *pi != *b) return false;
    return pi != p.end();
}

bool fsFileExists(const std::string& path, void* user) {
    const auto& ctx = *static_cast<const FsContext*>(user);
    std::error_code ec;
    return insideBase(ctx, path) && fs::is_regular_file(path, ec);
}

std::string fsExpandFilePath(const std::string& path, void*) { return path; }

bool fsReadWholeFile(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
    const auto& ctx = *static_cast<const FsContext*>(user);
    if (!insideBase(ctx, path)) {
        if (err) *err += "refused to read '" + clip(path) + "' outside the scene's folder\n";
        return false;
    }
    std::ifstream in(path, std::ios::binary | std::ios::ate);
    if (!in) {
        if (err) *err += "cannot open '" + clip(path) + "'\n";
        return false;
    }
    const std::streamoff size = in.tellg();
    if (size < 0 || uint64_t(size) > kMaxExternalFileBytes) {
        if (err) *err += "'" + clip(path) + "' is too large\n";
        return false;
    }
    out->resize(size_t(size));
    in.seekg(0);
    if (size > 0 && !in.read(reinterpret_cast<char*>(out->data()), size)) {
        if (err) *err += "cannot read '" + clip(path) + "'\n";
        return false;
    }
    return true;
}

bool fsWriteWholeFile(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
    if (err) *err += "the loader never writes files\n";
    return false;
}

// Image "loader": keeps the encoded bytes for a later, checked decode. Images in a bufferView are
// not touched at all here: tinygltf 2.7.0 hands them over without a range check.
bool deferImage(tinygltf::Image* image, const int, std::string*, std::string*, int, int, const unsigned char* bytes,
                int size, void*) {
    if (image->bufferView >= 0) return true;
    if (bytes && size > 0) image->image.assign(bytes, bytes + size);
    image->as_is = true;
    return true;
}

}  // namespace

void parseDocument(const std::string& name, const unsigned char* data, size_t size, const std::string& baseDir,
                   uint64_t documentBytes, std::vector<unsigned char>* file, tinygltf::Model& model,
                   std::vector<std::string>& warnings) {
    if (!data || size == 0) fail(name, "", "the file is empty");
    if (size > std::numeric_limits<unsigned int>::max()) fail(name, "", "the file is larger than 4 GiB");
    bool binary = false;
    const std::string_view text = jsonText(name, data, size, binary);
    checkJsonDepth(name, text);
    checkParsedSize(name, text, documentBytes);
    Json root;
    try {
        root = Json::parse(text.begin(), text.end());
    } catch (const Json::exception& e) {  // "[json.exception.parse_error.101] parse error at line 1, ..."
        std::string_view what = e.what();
        if (const size_t end = what.find("] "); end != std::string_view::npos) what.remove_prefix(end + 2);
        const bool located = what.rfind("parse error at ", 0) == 0;
        if (located) what.remove_prefix(12);
        fail(name, "", std::string(located ? "invalid JSON " : "invalid JSON: ") + clip(what, 200));
    }
    if (!root.is_object()) fail(name, "", "the JSON document is not an object");

    FsContext ctx;
    std::string base;
    if (!baseDir.empty()) {
        std::error_code ec;
        ctx.base = fs::absolute(fs::path(baseDir), ec).lexically_normal();
        if (ec) fail(name, "", "cannot resolve the folder '" + clip(baseDir) + "'");
        if (!ctx.base.has_filename() && ctx.base.has_parent_path() && ctx.base != ctx.base.root_path())
            ctx.base = ctx.base.parent_path();
        base = ctx.base.string();
    }
    checkSchema(name, root);
    checkDocument(name, root, base);
    root = Json();  // released before tinygltf builds its own

    tinygltf::TinyGLTF gltf;
    gltf.SetFsCallbacks(
        tinygltf::FsCallbacks{&fsFileExists, &fsExpandFilePath, &fsReadWholeFile, &fsWriteWholeFile, &ctx});
    gltf.SetImageLoader(&deferImage, nullptr);
    std::string err, warn;
    bool ok = false;
    try {  // tinygltf 2.7.0 can throw, e.g. std::out_of_range for a GLB buffer of byteLength 0 (fuzz_render)
        ok = binary ? gltf.LoadBinaryFromMemory(&model, &err, &warn, data, unsigned(size), base)
                    : gltf.LoadASCIIFromString(&model, &err, &warn, reinterpret_cast<const char*>(data), unsigned(size),
                                               base);
    } catch (const std::exception& e) {
        fail(name, "", std::string("glTF parse error: ") + clip(e.what(), 200));
    }
    if (file) std::vector<unsigned char>().swap(*file);
    auto lines = [](const std::string& s) {
        std::vector<std::string> out;
        std::istringstream in(s);
        for (std::string line; std::getline(in, line);)
            if (!line.empty()) out.push_back(clip(line, 300));
        return out;
    };
    if (!ok) {
        std::string message;
        for (const std::string& line : lines(err)) message += (message.empty() ? "" : "; ") + line;
        fail(name, "", "glTF parse error: " + (message.empty() ? std::string("unknown") : message));
    }
    for (const std::string& line : lines(err + warn)) warnings.push_back(name + ": " + line);
}

}  // namespace tessera::gltf
