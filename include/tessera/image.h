// Image files (OpenImageIO) and image comparison.
#pragma once
#include <cstdint>
#include <stdexcept>
#include <string>

#include "tessera/framebuffer.h"

namespace tessera {

struct ImageError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// How writeImage stores colour: Linear (the contract's default: RGBA8 as it is, RGBA32F as float), or Srgb:
// an RGBA32F target's colour clamped and sRGB-encoded to 8 bits (encodeSrgb8; alpha stays linear), for
// 8-bit formats, tagged as sRGB in the file.
enum class ImageEncoding : uint8_t { Linear, Srgb };

// Writes fb to path in the format of its extension (PNG, JPEG, TIFF, EXR, BMP, WebP, GIF, ...). Written to
// a temporary file in the same folder and renamed over path, so a failure never leaves a broken file in
// place of an old one; a path that is a symbolic link is written through it (its target is replaced in
// the target's folder, the link stays). Throws ImageError (also for Srgb with an RGBA8 target, whose colour is already
// quantized).
// An EXR (Linear) also holds fb's enabled AOVs, as 32-bit channels after R, G, B, A, named as OpenImageIO and
// OpenEXR name them: Z, depth.ndc, N.X N.Y N.Z, P.X P.Y P.Z, and the unsigned instance, primitive and material;
// other formats hold the colour only.
void writeImage(const std::string& path, const Framebuffer& fb, ImageEncoding encoding = ImageEncoding::Linear);

// Writes the AOVs `aovs` (Aov bits) of fb, those it has enabled, alone to an EXR file, with writeImage's
// channel names and its replacing of the file. Throws ImageError (also when none of them is enabled).
void writeAovImage(const std::string& path, const Framebuffer& fb, uint32_t aovs);

// Whether writeImage(path, ...) can succeed, checked without writing: a format OpenImageIO writes for
// its extension, an existing folder, and no existing file its owner made read-only (which writeImage's
// rename would replace). Throws ImageError naming path and the reason.
void checkImageOutput(const std::string& path);

// Reads an image into an RGBA8 framebuffer. Throws ImageError.
[[nodiscard]] Framebuffer readImage(const std::string& path);

// RGB difference of two 8-bit images of the same size, in 8-bit units.
struct ImageDifference {
    double maxAbs = 0;          // largest channel difference
    double rmse = 0;            // root mean square over all channels
    double psnr = 0;            // 20 log10(255 / rmse), inf for identical images
    double fractionAbove1 = 0;  // fraction of pixels with a channel differing by more than 1
};
[[nodiscard]] ImageDifference compareImages(const Framebuffer& a, const Framebuffer& b);

}  // namespace tessera
