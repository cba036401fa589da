#include "tessera/framebuffer.h"

#include <cmath>

namespace tessera {

namespace {

// Sized to n values where on, else released (not only emptied).
template <class T>
void sizeOrRelease(CacheLineVector<T>& v, bool on, size_t n) {
    if (on)
        v.resize(n);
    else
        CacheLineVector<T>().swap(v);
}

}  // namespace

bool resizeFramebuffer(Framebuffer& fb, int width, int height, ColorFormat format, DepthOutput depth) {
    if (width < 1 || height < 1 || width > kMaxFramebufferSize || height > kMaxFramebufferSize) return false;
    const size_t pixels = size_t(width) * size_t(height);
    fb.width = width;
    fb.height = height;
    fb.format = format;
    fb.rgba8.resize(format == ColorFormat::RGBA8 ? pixels * 4 : 0);
    fb.rgba32f.resize(format == ColorFormat::RGBA32F ? pixels * 4 : 0);
    sizeOrRelease(fb.depth, depth == DepthOutput::Keep, pixels);
    resizeAovs(fb, fb.aovs.enabled);
    return true;
}

namespace {

constexpr struct {
    Aov aov;
    const char* name;
} kAovNames[] = {{kAovDepth, "depth"},         {kAovNdcDepth, "depth.ndc"},   {kAovNormal, "normal"},
                 {kAovPosition, "position"},   {kAovInstance, "instance"},    {kAovPrimitive, "primitive"},
                 {kAovMaterial, "material"}};

}  // namespace

void resizeAovs(Framebuffer& fb, uint32_t aovs) {
    AovBuffers& a = fb.aovs;
    a.enabled = aovs & kAovAll;
    const size_t pixels = size_t(fb.width) * size_t(fb.height);
    sizeOrRelease(a.depth, a.enabled & kAovDepth, pixels);
    sizeOrRelease(a.ndcDepth, a.enabled & kAovNdcDepth, pixels);
    sizeOrRelease(a.normal, a.enabled & kAovNormal, pixels * 3);
    sizeOrRelease(a.position, a.enabled & kAovPosition, pixels * 3);
    sizeOrRelease(a.instance, a.enabled & kAovInstance, pixels);
    sizeOrRelease(a.primitive, a.enabled & kAovPrimitive, pixels);
    sizeOrRelease(a.material, a.enabled & kAovMaterial, pixels);
}

uint32_t aovNamed(std::string_view name) {
    for (const auto& a : kAovNames)
        if (name == a.name) return a.aov;
    return 0;
}

const char* aovName(Aov aov) {
    for (const auto& a : kAovNames)
        if (aov == a.aov) return a.name;
    return "";
}

uint8_t encodeSrgb8(float value) {
    const double c = value > 0.0f ? (value < 1.0f ? double(value) : 1.0) : 0.0;
    const double encoded = c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055;
    return uint8_t(encoded * 255.0 + 0.5);
}

}  // namespace tessera
