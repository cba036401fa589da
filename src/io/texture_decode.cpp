// Image decoding for textures: PNG, JPEG and BMP headers checked before stb_image (through tinygltf)
// decodes, texels converted to linear float, and the mip chain built by an area-weighted box filter.
#include <array>
#include <cmath>
#include <cstring>
#include <limits>

#include "io/gltf_internal.h"

namespace tessera::gltf {

namespace {

constexpr uint64_t kMaxTextureTexels = uint64_t(1) << 26;  // 8192 x 8192
constexpr int kMaxTextureSide = 1 << 15;

float srgbToLinear(float c) { return c <= 0.04045f ? c / 12.92f : float(std::pow((double(c) + 0.055) / 1.055, 2.4)); }

// JPEG checks before stb_image decodes (both found by fuzz/fuzz_load). Walks the markers as
// stb_image does (padding skipped between segments, stuffed bytes and restart markers inside
// scans) and refuses, returning the message ("" when there is nothing to refuse):
//  - a DHT table whose 16 code counts add up to more than 256: stb_image 2.27 (Debian 12's libstb)
//    does not check it and writes past its 257-entry size and 256-entry value tables (2.28 does);
//  - a frame with more texels than its bytes can encode: stb_image decodes missing entropy-coded
//    data as zeros, so a few hundred bytes could ask for an 8192x8192 texture (1.3 GB of mip chain).
//    Even a progressive greyscale scan spends at least 1 bit per 8x8 block (512 texels per byte).
// It also sets width and height from the frame header, when there is one.
constexpr uint64_t kMaxJpegTexelsPerByte = 1024;
std::string checkJpeg(const unsigned char* bytes, size_t size, uint64_t& width, uint64_t& height) {
    size_t pos = 0;
    while (pos < size && bytes[pos] == 0xFF) ++pos;
    if (pos == 0 || pos >= size || bytes[pos] != 0xD8) return "";  // not a JPEG (stb_image checks SOI first)
    ++pos;
    auto at = [&](size_t i) -> unsigned { return i < size ? bytes[i] : 0u; };  // stb_image reads 0 past the end
    while (pos < size) {
        if (bytes[pos] != 0xFF) {
            ++pos;  // padding between segments, or entropy-coded data (FF 00 is a stuffed byte)
            continue;
        }
        while (pos < size && bytes[pos] == 0xFF) ++pos;
        if (pos >= size) break;
        const unsigned marker = bytes[pos++];
        if (marker == 0xD9) break;                                                             // EOI
        if (marker == 0x00 || marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7)) continue;  // stuffing, TEM, RSTn
        const size_t length = size_t(at(pos)) << 8 | at(pos + 1);
        if (marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC) {  // SOFn
            const uint64_t h = uint64_t(at(pos + 3)) << 8 | at(pos + 4), w = uint64_t(at(pos + 5)) << 8 | at(pos + 6);
            width = w, height = h;
            if (w * h > kMaxJpegTexelsPerByte * uint64_t(size))
                return "JPEG frame " + std::to_string(w) + "x" + std::to_string(h) + " has more texels than its " +
                       std::to_string(size) + " bytes can encode";
        }
        if (marker == 0xC4) {
            long remaining = long(length) - 2;
            size_t table = pos + 2;
            while (remaining > 0) {
                unsigned n = 0;
                for (size_t i = 0; i < 16; ++i) n += at(table + 1 + i);
                if (n > 256) return "JPEG Huffman table with " + std::to_string(n) + " codes (at most 256)";
                table += 17 + n;
                remaining -= long(17 + n);
            }
        }
        pos += std::max<size_t>(length, 2);  // after SOS, its entropy-coded data is walked byte by byte
    }
    return "";
}

// Area-weighted box filter taps of one axis: destination texel i covers source [i*s, (i+1)*s).
struct Tap {
    int index;
    float weight;
};
std::vector<std::vector<Tap>> boxTaps(int src, int dst) {
    std::vector<std::vector<Tap>> taps(static_cast<size_t>(dst));
    const double scale = double(src) / dst;
    for (int i = 0; i < dst; ++i) {
        const double lo = i * scale, hi = (i + 1) * scale;
        for (int k = int(std::floor(lo)); k < src && k < hi; ++k) {
            const double w = std::min<double>(hi, k + 1) - std::max<double>(lo, k);
            if (w > 1e-12) taps[size_t(i)].push_back({k, float(w / scale)});
        }
    }
    return taps;
}

Texture::Level downsample(const Texture::Level& src) {
    Texture::Level dst;
    dst.width = std::max(1, src.width / 2);
    dst.height = std::max(1, src.height / 2);
    const auto tx = boxTaps(src.width, dst.width), ty = boxTaps(src.height, dst.height);
    std::vector<glm::vec4> rows(size_t(dst.width) * size_t(src.height));
    for (int y = 0; y < src.height; ++y)
        for (int x = 0; x < dst.width; ++x) {
            glm::vec4 sum(0.0f);
            for (const Tap& t : tx[size_t(x)])
                sum += t.weight * src.texels[size_t(y) * size_t(src.width) + size_t(t.index)];
            rows[size_t(y) * size_t(dst.width) + size_t(x)] = sum;
        }
    dst.texels.resize(size_t(dst.width) * size_t(dst.height));
    for (int y = 0; y < dst.height; ++y)
        for (int x = 0; x < dst.width; ++x) {
            glm::vec4 sum(0.0f);
            for (const Tap& t : ty[size_t(y)]) sum += t.weight * rows[size_t(t.index) * size_t(dst.width) + size_t(x)];
            dst.texels[size_t(y) * size_t(dst.width) + size_t(x)] = sum;
        }
    return dst;
}

// Texels of a w x h level 0 and its mip chain, halved as downsample() halves them.
uint64_t mipChainTexels(uint64_t w, uint64_t h) {
    uint64_t sum = w * h;
    while (w > 1 || h > 1) {
        w = std::max<uint64_t>(1, w / 2), h = std::max<uint64_t>(1, h / 2);
        sum += w * h;
    }
    return sum;
}

// Refuses a w x h texture that is too large by itself, or that would take the scene's decoded
// textures past budget.limitBytes.
void checkTextureSize(const std::string& file, const std::string& object, uint64_t w, uint64_t h,
                      const TextureBudget& budget) {
    const std::string size = std::to_string(w) + "x" + std::to_string(h);
    if (w > uint64_t(kMaxTextureSide) || h > uint64_t(kMaxTextureSide) || w * h > kMaxTextureTexels)
        fail(file, object,
             "image " + size + " is too large (at most " + std::to_string(kMaxTextureTexels) + " texels, " +
                 std::to_string(kMaxTextureSide) + " per side)");
    const double total = budget.usedBytes + double(sizeof(glm::vec4) * mipChainTexels(w, h));
    if (total > double(budget.limitBytes))
        fail(file, object,
             "image " + size + " takes the scene's textures to " + sizeText(total) +
                 " decoded (16 B per texel, mip chains included), more than the limit of " +
                 sizeText(double(budget.limitBytes)));
}

}  // namespace

Texture decodeTexture(const std::string& file, const std::string& object, const unsigned char* bytes, size_t size,
                      ColorSpace space, TextureBudget& budget) {
    if (size > uint64_t(std::numeric_limits<int>::max())) fail(file, object, "encoded image too large");
    uint64_t headerW = 0, headerH = 0;  // from the PNG, JPEG or BMP header: sizes are refused before decoding
    static const unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    if (size >= 24 && std::memcmp(bytes, kPng, 8) == 0) {
        auto be32 = [&](size_t o) {
            return uint64_t(bytes[o]) << 24 | uint64_t(bytes[o + 1]) << 16 | uint64_t(bytes[o + 2]) << 8 | bytes[o + 3];
        };
        headerW = be32(16), headerH = be32(20);
        // stb_image 2.27 copies the first IDAT chunk into a buffer that it allocates only for a
        // non-empty chunk: an empty one is a memcpy to null (UBSan; found by fuzz/fuzz_render).
        for (uint64_t pos = 8; pos + 8 <= size; pos += 12 + be32(size_t(pos)))
            if (std::memcmp(bytes + pos + 4, "IDAT", 4) == 0) {
                if (be32(size_t(pos)) == 0) fail(file, object, "the PNG's first IDAT chunk is empty");
                break;
            }
    }
    if (const std::string bad = checkJpeg(bytes, size, headerW, headerH); !bad.empty()) fail(file, object, bad);
    // Only PNG, JPEG (glTF's image formats) and BMP reach stb_image: its other decoders (TGA, PSD,
    // GIF, HDR, PIC, PNM) are not glTF formats, and its TGA decoder turned a 1 KB file into a
    // texture big enough to time out (found by fuzz/fuzz_render). An uncompressed BMP (stb_image
    // reads no RLE BMP) needs at least 1 bit per texel; stb_image would read zeros for the rest.
    const bool isPng = size >= 8 && std::memcmp(bytes, kPng, 8) == 0;
    const bool isBmp = size >= 2 && bytes[0] == 'B' && bytes[1] == 'M';
    size_t ff = 0;
    while (ff < size && bytes[ff] == 0xFF) ++ff;
    const bool isJpeg = ff > 0 && ff < size && bytes[ff] == 0xD8;
    if (!isPng && !isJpeg && !isBmp) fail(file, object, "cannot decode the image (not a PNG, JPEG or BMP file)");
    if (isBmp && size >= 26) {
        auto le = [&](size_t o, int n) {
            uint32_t v = 0;
            for (int k = n - 1; k >= 0; --k) v = v << 8 | bytes[o + size_t(k)];
            return v;
        };
        const bool core = le(14, 4) == 12;  // BITMAPCOREHEADER: 16-bit width and height
        const uint64_t w = core ? le(18, 2) : uint64_t(std::abs(int64_t(int32_t(le(18, 4)))));
        const uint64_t h = core ? le(20, 2) : uint64_t(std::abs(int64_t(int32_t(le(22, 4)))));
        if (w * h > 8 * uint64_t(size))
            fail(file, object,
                 "BMP image " + std::to_string(w) + "x" + std::to_string(h) + " has more texels than its " +
                     std::to_string(size) + " bytes can hold");
        headerW = w, headerH = h;
    }
    checkTextureSize(file, object, headerW, headerH, budget);
    tinygltf::Image decoded;
    std::string err, warn;
    if (!tinygltf::LoadImageData(&decoded, 0, &err, &warn, 0, 0, bytes, int(size), nullptr))
        fail(file, object, "cannot decode the image (" + clip(err.empty() ? "unknown format" : err, 200) + ")");
    const int w = decoded.width, h = decoded.height, comp = decoded.component, bits = decoded.bits;
    if (w < 1 || h < 1) fail(file, object, "image " + std::to_string(w) + "x" + std::to_string(h) + " is empty");
    checkTextureSize(file, object, uint64_t(w), uint64_t(h),
                     budget);  // again: the decoder is the authority on the size
    budget.usedBytes += double(sizeof(glm::vec4) * mipChainTexels(uint64_t(w), uint64_t(h)));
    if (comp < 1 || comp > 4 || (bits != 8 && bits != 16) ||
        decoded.image.size() != size_t(w) * size_t(h) * size_t(comp) * size_t(bits / 8))
        fail(file, object, "unexpected decoded image layout");

    static const auto lut = [] {
        std::array<float, 256> t{};
        for (int i = 0; i < 256; ++i) t[size_t(i)] = srgbToLinear(float(i) / 255.0f);
        return t;
    }();
    Texture tex;
    Texture::Level level;
    level.width = w;
    level.height = h;
    level.texels.resize(size_t(w) * size_t(h));
    const unsigned char* p = decoded.image.data();
    for (size_t t = 0; t < level.texels.size(); ++t) {
        float raw[4];
        float lin[4];
        for (int c = 0; c < comp; ++c) {
            if (bits == 8) {
                const unsigned char v = p[t * size_t(comp) + size_t(c)];
                raw[c] = float(v) / 255.0f;
                lin[c] = lut[v];
            } else {
                uint16_t v;
                std::memcpy(&v, p + (t * size_t(comp) + size_t(c)) * 2, 2);
                raw[c] = float(v) / 65535.0f;
                lin[c] = srgbToLinear(raw[c]);
            }
        }
        glm::vec4& out = level.texels[t];
        const float* rgb = space == ColorSpace::Srgb ? lin : raw;  // alpha stays linear
        if (comp <= 2)
            out = glm::vec4(rgb[0], rgb[0], rgb[0], comp == 2 ? raw[1] : 1.0f);
        else
            out = glm::vec4(rgb[0], rgb[1], rgb[2], comp == 4 ? raw[3] : 1.0f);
    }
    tex.levels.push_back(std::move(level));
    while (tex.levels.back().width > 1 || tex.levels.back().height > 1)
        tex.levels.push_back(downsample(tex.levels.back()));
    return tex;
}

}  // namespace tessera::gltf
