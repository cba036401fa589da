// glTF buffers and accessors, read with every range, stride, alignment and value checked (a file is untrusted).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <type_traits>

#include "io/gltf_internal.h"

namespace tessera::gltf {

// The bytes of bufferViews[index], checked against its buffer.
std::pair<const unsigned char*, size_t> bufferViewBytes(const Document& doc, int index, const std::string& user) {
    if (index < 0 || size_t(index) >= doc.model.bufferViews.size())
        fail(doc.file, user, "bufferView " + std::to_string(index) + " does not exist");
    const tinygltf::BufferView& view = doc.model.bufferViews[size_t(index)];
    const std::string object = user + ": " + at("bufferViews", size_t(index));
    if (view.buffer < 0 || size_t(view.buffer) >= doc.model.buffers.size())
        fail(doc.file, object, "buffer " + std::to_string(view.buffer) + " does not exist");
    const auto& data = doc.model.buffers[size_t(view.buffer)].data;
    if (view.byteLength == 0) fail(doc.file, object, "byteLength is 0");
    if (view.byteOffset > data.size() || view.byteLength > data.size() - view.byteOffset)
        fail(doc.file, object,
             "byteOffset + byteLength (" + std::to_string(view.byteOffset) + " + " + std::to_string(view.byteLength) +
                 ") exceeds " + at("buffers", size_t(view.buffer)) + " (" + std::to_string(data.size()) + " bytes)");
    return {data.data() + view.byteOffset, view.byteLength};
}

int componentSize(int type) {
    switch (type) {
        case TINYGLTF_COMPONENT_TYPE_BYTE:
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
            return 1;
        case TINYGLTF_COMPONENT_TYPE_SHORT:
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
            return 2;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
        case TINYGLTF_COMPONENT_TYPE_FLOAT:
            return 4;
    }
    return 0;  // INT and DOUBLE are not glTF 2.0 component types
}

double readComponent(const unsigned char* p, int type, bool normalized) {
    switch (type) {
        case TINYGLTF_COMPONENT_TYPE_BYTE: {
            int8_t v;
            std::memcpy(&v, p, 1);
            return normalized ? std::max(v / 127.0, -1.0) : v;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
            return normalized ? p[0] / 255.0 : p[0];
        case TINYGLTF_COMPONENT_TYPE_SHORT: {
            int16_t v;
            std::memcpy(&v, p, 2);
            return normalized ? std::max(v / 32767.0, -1.0) : v;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
            uint16_t v;
            std::memcpy(&v, p, 2);
            return normalized ? v / 65535.0 : v;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
            uint32_t v;
            std::memcpy(&v, p, 4);
            return v;
        }
        default: {
            float v;
            std::memcpy(&v, p, 4);
            return v;
        }
    }
}

const char* typeName(int type) {
    switch (type) {
        case TINYGLTF_TYPE_SCALAR:
            return "SCALAR";
        case TINYGLTF_TYPE_VEC2:
            return "VEC2";
        case TINYGLTF_TYPE_VEC3:
            return "VEC3";
        case TINYGLTF_TYPE_VEC4:
            return "VEC4";
    }
    return "a matrix type";
}

// Checks that `count` elements of `elementSize` bytes at `offset` with `stride` fit in `length` bytes.
void checkRange(const Document& doc, uint64_t offset, uint64_t stride, uint64_t count, uint64_t elementSize,
                uint64_t length, const std::string& object, const std::string& view) {
    const bool fits = offset <= length && elementSize <= length - offset &&
                      (count == 0 || (count - 1) <= (length - offset - elementSize) / std::max<uint64_t>(stride, 1));
    if (!fits)
        fail(doc.file, object,
             "byteOffset + stride * (count - 1) + element size (" + std::to_string(offset) + " + " +
                 std::to_string(stride) + " * " + std::to_string(count ? count - 1 : 0) + " + " +
                 std::to_string(elementSize) + ") exceeds " + view + " (" + std::to_string(length) + " bytes)");
}

// Reads accessors[index], used by `user` as `role`, into V: uint32_t for indices (exact), else float.
template <class V>
AccessorData<V> readAccessor(const Document& doc, int index, int expectedType, const std::string& user,
                             const char* role) {
    constexpr bool isIndex = std::is_same_v<V, uint32_t>;
    if (index < 0 || size_t(index) >= doc.model.accessors.size())
        fail(doc.file, user, std::string(role) + ": accessor " + std::to_string(index) + " does not exist");
    const tinygltf::Accessor& a = doc.model.accessors[size_t(index)];
    const std::string object = user + ": " + role + ": " + at("accessors", size_t(index));
    if (a.type != expectedType)
        fail(doc.file, object,
             std::string("type is ") + typeName(a.type) + ", " + role + " needs " + typeName(expectedType));
    const int csize = componentSize(a.componentType);
    const bool allowed = isIndex ? (a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
                                    a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ||
                                    a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
                                 : (csize > 0 && a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT);
    if (!allowed)
        fail(doc.file, object, "componentType " + std::to_string(a.componentType) + " is not allowed for " + role);
    if (a.count == 0) fail(doc.file, object, "count is 0");
    if (a.count > kMaxAccessorElements || (a.bufferView < 0 && a.count > kMaxUnbackedElements))
        fail(doc.file, object, "count " + std::to_string(a.count) + " is too large");
    const int n = tinygltf::GetNumComponentsInType(uint32_t(a.type));
    const uint64_t elementSize = uint64_t(csize) * uint64_t(n);

    AccessorData<V> out;
    out.count = a.count;
    out.components = n;
    const unsigned char* base = nullptr;
    uint64_t stride = elementSize;
    if (a.bufferView >= 0) {  // range-checked before anything is allocated for count
        const auto [bytes, length] = bufferViewBytes(doc, a.bufferView, object);
        const tinygltf::BufferView& view = doc.model.bufferViews[size_t(a.bufferView)];
        if (view.byteStride != 0) {
            if (view.byteStride < 4 || view.byteStride > 252 || view.byteStride % uint64_t(csize) != 0)
                fail(doc.file, at("bufferViews", size_t(a.bufferView)),
                     "byteStride " + std::to_string(view.byteStride) +
                         " is not in [4, 252] or not a multiple of the component size");
            if (view.byteStride < elementSize)
                fail(doc.file, object,
                     "byteStride " + std::to_string(view.byteStride) + " of " +
                         at("bufferViews", size_t(a.bufferView)) + " is smaller than the element size " +
                         std::to_string(elementSize));
            stride = view.byteStride;
        }
        if (a.byteOffset % uint64_t(csize) != 0 || (view.byteOffset + a.byteOffset) % uint64_t(csize) != 0)
            fail(doc.file, object, "byteOffset is not aligned to the component size");
        checkRange(doc, a.byteOffset, stride, a.count, elementSize, length, object,
                   at("bufferViews", size_t(a.bufferView)));
        base = bytes + a.byteOffset;
    }
    out.values.assign(a.count * size_t(n), V(0));  // no bufferView: zeros (then sparse)
    if (base) {
        for (size_t i = 0; i < a.count; ++i)
            for (int c = 0; c < n; ++c)
                out.values[i * size_t(n) + size_t(c)] =
                    V(readComponent(base + i * stride + size_t(c) * size_t(csize), a.componentType, a.normalized));
    }

    if (a.sparse.isSparse) {
        const auto& sp = a.sparse;
        const std::string sparse = object + "/sparse";
        if (sp.count < 1 || uint64_t(sp.count) > a.count)
            fail(doc.file, sparse,
                 "count " + std::to_string(sp.count) + " is not in [1, " + std::to_string(a.count) + "]");
        const int icType = sp.indices.componentType;
        if (icType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && icType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
            icType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
            fail(doc.file, sparse,
                 "indices.componentType " + std::to_string(icType) + " is not an unsigned integer type");
        if (sp.indices.byteOffset < 0 || sp.values.byteOffset < 0) fail(doc.file, sparse, "negative byteOffset");
        const int isize = componentSize(icType);
        const auto [ibytes, ilength] = bufferViewBytes(doc, sp.indices.bufferView, sparse + "/indices");
        checkRange(doc, uint64_t(sp.indices.byteOffset), uint64_t(isize), uint64_t(sp.count), uint64_t(isize), ilength,
                   sparse + "/indices", at("bufferViews", size_t(sp.indices.bufferView)));
        const auto [vbytes, vlength] = bufferViewBytes(doc, sp.values.bufferView, sparse + "/values");
        checkRange(doc, uint64_t(sp.values.byteOffset), elementSize, uint64_t(sp.count), elementSize, vlength,
                   sparse + "/values", at("bufferViews", size_t(sp.values.bufferView)));
        double previous = -1;
        for (int k = 0; k < sp.count; ++k) {
            const double target =
                readComponent(ibytes + size_t(sp.indices.byteOffset) + size_t(k) * size_t(isize), icType, false);
            if (target >= double(a.count) || target <= previous)
                fail(doc.file, sparse,
                     "index " + std::to_string(uint64_t(target)) + " at " + std::to_string(k) +
                         " is out of range or not strictly increasing");
            previous = target;
            for (int c = 0; c < n; ++c)
                out.values[size_t(target) * size_t(n) + size_t(c)] = V(readComponent(
                    vbytes + size_t(sp.values.byteOffset) + size_t(k) * elementSize + size_t(c) * size_t(csize),
                    a.componentType, a.normalized));
        }
    }

    if (a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT)
        for (size_t i = 0; i < out.values.size(); ++i)
            if (!std::isfinite(out.values[i]))
                fail(doc.file, object, "element " + std::to_string(i / size_t(n)) + " has a NaN or infinite component");
    return out;
}

template AccessorData<float> readAccessor<float>(const Document&, int, int, const std::string&, const char*);
template AccessorData<uint32_t> readAccessor<uint32_t>(const Document&, int, int, const std::string&, const char*);

}  // namespace tessera::gltf
