#include "tessera/framebuffer.h"

#include <cmath>

namespace tessera {

bool resizeFramebuffer(Framebuffer& fb, int width, int height, ColorFormat format, DepthOutput depth) {
    if (width < 1 || height < 1 || width > kMaxFramebufferSize || height > kMaxFramebufferSize) return false;
    const size_t pixels = size_t(width) * size_t(height);
    fb.width = width;
    fb.height = height;
    fb.format = format;
    fb.rgba8.resize(format == ColorFormat::RGBA8 ? pixels * 4 : 0);
    fb.rgba32f.resize(format == ColorFormat::RGBA32F ? pixels * 4 : 0);
    if (depth == DepthOutput::Keep)
        fb.depth.resize(pixels);
    else
        CacheLineVector<float>().swap(fb.depth);  // released, not only emptied
    return true;
}

uint8_t encodeSrgb8(float value) {
    const double c = value > 0.0f ? (value < 1.0f ? double(value) : 1.0) : 0.0;
    const double encoded = c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055;
    return uint8_t(encoded * 255.0 + 0.5);
}

}  // namespace tessera
