// Framebuffer stage: the render target a frame is resolved into.
// Row 0 is the top row; pixel (x, y) has its centre at (x + 0.5, y + 0.5).
// Depth is reversed-Z float32: 1 at the near plane, 0 at the far plane (or at infinity).
#pragma once
#include <cstddef>
#include <cstdint>
#include <new>
#include <string_view>
#include <vector>

namespace tessera {

enum class ColorFormat : uint8_t {
    RGBA8,    // clamp(c, 0, 1), round to nearest, linear (no sRGB encoding)
    RGBA32F,  // unclamped linear colour
};

// Whether a frame's depth is written out to Framebuffer::depth (visibility is resolved per tile either
// way); an image-only caller saves a fifth (RGBA32F) to a half (RGBA8) of the framebuffer's memory traffic.
enum class DepthOutput : uint8_t { Keep, Discard };

// Storage on 64-byte cache-line boundaries. A framebuffer row then starts on a line whenever its size
// is a multiple of 64 bytes (16 RGBA8 pixels, as at 1920 wide), so that two threads resolving
// neighbouring tiles never write one line: malloc's 16-byte offset made them share two per tile row.
template <class T>
struct CacheLineAllocator {
    using value_type = T;
    static constexpr std::align_val_t kAlignment{64};
    CacheLineAllocator() = default;
    template <class U>
    CacheLineAllocator(const CacheLineAllocator<U>&) noexcept {}
    T* allocate(size_t n) { return static_cast<T*>(::operator new(n * sizeof(T), kAlignment)); }
    // Unsized: clang declares the sized aligned delete only with -fsized-deallocation.
    void deallocate(T* p, size_t) noexcept { ::operator delete(p, kAlignment); }
    template <class U>
    bool operator==(const CacheLineAllocator<U>&) const noexcept {
        return true;
    }
};
template <class T>
using CacheLineVector = std::vector<T, CacheLineAllocator<T>>;

// Extra images (AOVs) a frame writes beside its colour, from the visibility it resolved anyway
// (docs/scene-and-lighting.md, "AOVs"). Bits of AovBuffers::enabled.
enum Aov : uint32_t {
    kAovDepth = 1,       // view-space distance along -Z
    kAovNdcDepth = 2,    // reversed-Z z/w
    kAovNormal = 4,      // world-space unit shading normal
    kAovPosition = 8,    // world-space position
    kAovInstance = 16,   // Draw::instance
    kAovPrimitive = 32,  // triangle index within the draw
    kAovMaterial = 64,   // Draw::materialId
    kAovAll = 127,
};
inline constexpr uint32_t kAovNoId = 0xFFFFFFFFu;            // the ids where nothing is visible
inline constexpr uint32_t kAovDefaultMaterial = 0xFFFFFFFEu;  // glTF's default material's id (sceneDraws)

// Row-major like the colour, width*height values each (normal and position: three such planes, x, y, z); the
// buffers of AOVs not enabled are empty, and a frame without AOVs does no AOV work. Only OPAQUE and MASK
// surfaces write AOVs. Where nothing is visible: depth +inf, ndcDepth 0, normal and position 0, ids kAovNoId.
struct AovBuffers {
    uint32_t enabled = 0;  // Aov bits
    CacheLineVector<float> depth, ndcDepth, normal, position;
    CacheLineVector<uint32_t> instance, primitive, material;
};

struct Framebuffer {
    int width = 0, height = 0;
    ColorFormat format = ColorFormat::RGBA8;
    CacheLineVector<uint8_t> rgba8;  // width*height*4, used when format == RGBA8
    CacheLineVector<float> rgba32f;  // width*height*4, used when format == RGBA32F
    CacheLineVector<float> depth;    // width*height, reversed-Z; empty with DepthOutput::Discard
    AovBuffers aovs;                 // opt-in (resizeAovs)
};

// Largest width or height accepted: keeps the fixed-point guard band inside int32 (see setup.h).
inline constexpr int kMaxFramebufferSize = 8192;

// Allocates (or reuses) storage for width x height; returns false for sizes outside [1, kMaxFramebufferSize].
[[nodiscard]] bool resizeFramebuffer(Framebuffer& fb, int width, int height, ColorFormat format,
                       DepthOutput depth = DepthOutput::Keep);

// Enables the AOVs `aovs` (Aov bits; 0 = none) for fb's size and releases the others' storage;
// resizeFramebuffer keeps the enabled ones sized.
void resizeAovs(Framebuffer& fb, uint32_t aovs);

// The AOV named `name` (depth, depth.ndc, normal, position, instance, primitive, material), or 0.
[[nodiscard]] uint32_t aovNamed(std::string_view name);
[[nodiscard]] const char* aovName(Aov aov);  // aov: one bit

// 8-bit encoding of one linear channel: clamp to [0, 1] (NaN -> 0), round to nearest. In double,
// the product with 255 is exact, so adding 1/2 and truncating rounds correctly (in float,
// values just below k + 1/2 rounded up).
[[nodiscard]] inline uint8_t encodeUnorm8(float value) {
    const float clamped = value > 0.0f ? (value < 1.0f ? value : 1.0f) : 0.0f;
    return uint8_t(double(clamped) * 255.0 + 0.5);
}

// 8-bit sRGB encoding of one linear channel (IEC 61966-2-1): clamp to [0, 1] (NaN -> 0), then the piecewise
// curve 12.92 c below 0.0031308, 1.055 c^(1/2.4) - 0.055 above, in double, then round to nearest. (writeImage's
// ImageEncoding::Srgb; the framebuffer itself stays linear, as docs/scene-and-lighting.md fixes it.)
[[nodiscard]] uint8_t encodeSrgb8(float value);

}  // namespace tessera
