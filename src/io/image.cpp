#include "tessera/image.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <vector>
#include <memory>
#include <unistd.h>

namespace tessera {

namespace {

// The framebuffer's pixels, not copied: set_pixels would copy them on OIIO's thread pool, which
// hands work over through atomics inside the (uninstrumented) OIIO library, so ThreadSanitizer
// cannot see them and reports races. The buffer is only read.
OIIO::ImageBuf wrap(const Framebuffer& fb) {
    const bool is8 = fb.format == ColorFormat::RGBA8;
    const OIIO::ImageSpec spec(fb.width, fb.height, 4, is8 ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::FLOAT);
    const void* pixels = is8 ? static_cast<const void*>(fb.rgba8.data()) : fb.rgba32f.data();
    return OIIO::ImageBuf(spec, const_cast<void*>(pixels));
}

// The file an output path names: a symbolic link's target, dangling or not (the image is written through
// the link, so that the link stays and its target is replaced), else the path itself.
std::filesystem::path outputFile(const std::string& path) {
    namespace fs = std::filesystem;
    fs::path file(path);
    std::error_code ec;
    for (int hop = 0; hop < 40 && fs::is_symlink(file, ec); ++hop) {  // 40: Linux's limit on a chain of links
        const fs::path target = fs::read_symlink(file, ec);
        if (ec) break;
        file = (target.is_absolute() ? target : file.parent_path() / target).lexically_normal();
    }
    return file;
}

}  // namespace

void checkImageOutput(const std::string& path) {
    namespace fs = std::filesystem;
    const fs::path target = outputFile(path);
    std::error_code ec;
    const fs::file_status status = fs::status(target, ec);
    const bool exists = !ec && fs::exists(status);
    if (exists && fs::is_directory(status)) throw ImageError(path + ": is a folder");
    if (!OIIO::ImageOutput::create(path)) {
        OIIO::geterror();  // (clears OIIO's message: the reason given here is the user's)
        throw ImageError(path + ": no image format is known for this extension (use .png, .jpg, .tif, .exr, ...)");
    }
    const fs::path folder = target.parent_path().empty() ? fs::path(".") : target.parent_path();
    if (!fs::is_directory(folder, ec)) throw ImageError(path + ": the folder '" + folder.string() + "' does not exist");
    if (::access(folder.c_str(), W_OK) != 0)
        throw ImageError(path + ": the folder '" + folder.string() + "' is not writable");
    if (exists && (status.permissions() & fs::perms::owner_write) == fs::perms::none)
        throw ImageError(path + ": the file is read-only; it is not replaced");
}

namespace {

// One 32-bit channel of an EXR: its name, type, and its values, row-major.
struct Channel {
    const char* name;
    OIIO::TypeDesc type;
    const void* values;
};

// The channels of fb's AOVs among `aovs`, in Aov bit order, named as OpenImageIO and OpenEXR name them.
std::vector<Channel> aovChannels(const Framebuffer& fb, uint32_t aovs) {
    const AovBuffers& a = fb.aovs;
    aovs &= a.enabled;
    std::vector<Channel> channels;
    const OIIO::TypeDesc f = OIIO::TypeDesc::FLOAT, u = OIIO::TypeDesc::UINT32;
    static constexpr const char* kNormal[] = {"N.X", "N.Y", "N.Z"};
    static constexpr const char* kPosition[] = {"P.X", "P.Y", "P.Z"};
    if (aovs & kAovDepth) channels.push_back({"Z", f, a.depth.data()});
    if (aovs & kAovNdcDepth) channels.push_back({"depth.ndc", f, a.ndcDepth.data()});
    const size_t plane = size_t(fb.width) * size_t(fb.height);
    for (size_t k = 0; k < 3 && (aovs & kAovNormal); ++k) channels.push_back({kNormal[k], f, a.normal.data() + k * plane});
    for (size_t k = 0; k < 3 && (aovs & kAovPosition); ++k)
        channels.push_back({kPosition[k], f, a.position.data() + k * plane});
    if (aovs & kAovInstance) channels.push_back({"instance", u, a.instance.data()});
    if (aovs & kAovPrimitive) channels.push_back({"primitive", u, a.primitive.data()});
    if (aovs & kAovMaterial) channels.push_back({"material", u, a.material.data()});
    return channels;
}

// Writes spec's image from pixels (OIIO's write_image arguments) to a temporary file beside path's target and
// renames it over the target, so that a failure never leaves a broken file in place of an old one.
void writeFile(const std::string& path, OIIO::ImageOutput& out, const OIIO::ImageSpec& spec, OIIO::TypeDesc format,
               const void* pixels, size_t pixelBytes) {
    namespace fs = std::filesystem;
    const fs::path target = outputFile(path);
    std::string name = ".";  // appended piece by piece: GCC 12 warns falsely (-Wrestrict) on "literal" + std::string&&
    name.append(target.filename().string()).append(".tmp").append(std::to_string(::getpid()));
    const fs::path temp = target.parent_path() / name;
    const std::string tempName = temp.string();
    bool ok = out.open(tempName, spec);
    if (ok) {
        ok = out.write_image(format, pixels, OIIO::stride_t(pixelBytes));
        ok = out.close() && ok;
    }
    if (!ok) {
        const std::string why = out.geterror();
        std::error_code ignored;
        fs::remove(temp, ignored);
        throw ImageError(path + ": " + (why.empty() ? "cannot write" : why));
    }
    std::error_code ec;
    fs::rename(temp, target, ec);
    if (ec) {
        fs::remove(temp, ec);
        throw ImageError(path + ": cannot replace the file: " + ec.message());
    }
}

// The writer of path's format.
std::unique_ptr<OIIO::ImageOutput> createOutput(const std::string& path) {
    auto out = OIIO::ImageOutput::create(path);
    if (!out) throw ImageError(path + ": cannot write this image format (" + OIIO::geterror() + ")");
    return out;
}

// Writes channels (RGBA first when colour) with out to the EXR file path: each pixel's values interleaved as
// 32-bit words.
void writeChannels(const std::string& path, OIIO::ImageOutput& out, const Framebuffer& fb, bool colour,
                   const std::vector<Channel>& aovs) {
    const size_t pixels = size_t(fb.width) * size_t(fb.height);
    const size_t n = (colour ? 4 : 0) + aovs.size();
    std::vector<uint32_t> words(pixels * n);
    OIIO::ImageSpec spec(fb.width, fb.height, int(n), OIIO::TypeDesc::FLOAT);
    spec.channelnames.clear();
    spec.alpha_channel = colour ? 3 : -1;
    if (colour) {
        for (const char* c : {"R", "G", "B", "A"}) {
            spec.channelnames.push_back(c);
            spec.channelformats.push_back(OIIO::TypeDesc::FLOAT);
        }
        for (size_t p = 0; p < pixels * 4; ++p) {
            const float v = fb.format == ColorFormat::RGBA8 ? float(fb.rgba8[p]) / 255.0f : fb.rgba32f[p];
            std::memcpy(&words[p / 4 * n + p % 4], &v, 4);
        }
    }
    for (size_t c = 0, first = colour ? 4 : 0; c < aovs.size(); ++c) {
        spec.channelnames.push_back(aovs[c].name);
        spec.channelformats.push_back(aovs[c].type);
        const auto* values = static_cast<const uint32_t*>(aovs[c].values);  // (floats copied as their bits)
        for (size_t p = 0; p < pixels; ++p) words[p * n + first + c] = values[p];
    }
    spec.attribute("oiio:ColorSpace", "linear");
    writeFile(path, out, spec, OIIO::TypeDesc::UNKNOWN, words.data(), n * 4);
}

}  // namespace

void writeImage(const std::string& path, const Framebuffer& fb, ImageEncoding encoding) {
    const bool srgb = encoding == ImageEncoding::Srgb;
    if (srgb && fb.format != ColorFormat::RGBA32F)
        throw ImageError(path + ": sRGB output needs the linear float target (RGBA32F), not an 8-bit one");
    const auto out = createOutput(path);
    if (fb.aovs.enabled && !srgb && std::string(out->format_name()) == "openexr")
        return writeChannels(path, *out, fb, true, aovChannels(fb, kAovAll));
    std::vector<uint8_t> encoded;  // Srgb: the 8-bit image
    if (srgb) {
        encoded.resize(fb.rgba32f.size());
        for (size_t i = 0; i < encoded.size(); ++i)
            encoded[i] = i % 4 == 3 ? encodeUnorm8(fb.rgba32f[i]) : encodeSrgb8(fb.rgba32f[i]);
    }
    const bool is8 = fb.format == ColorFormat::RGBA8 || srgb;
    OIIO::ImageSpec spec(fb.width, fb.height, 4, is8 ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::FLOAT);
    spec.attribute("oiio:ColorSpace", srgb ? "sRGB" : "linear");  // the contract's default output is linear
    if (!out->supports("alpha")) spec.nchannels = 3;
    const void* pixels = srgb  ? static_cast<const void*>(encoded.data())
                         : is8 ? static_cast<const void*>(fb.rgba8.data())
                               : fb.rgba32f.data();
    writeFile(path, *out, spec, is8 ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::FLOAT, pixels, (is8 ? 1 : 4) * 4);
}

void writeAovImage(const std::string& path, const Framebuffer& fb, uint32_t aovs) {
    const std::vector<Channel> channels = aovChannels(fb, aovs);
    if (channels.empty()) throw ImageError(path + ": none of the AOVs asked for is enabled in the framebuffer");
    writeChannels(path, *createOutput(path), fb, false, channels);
}

Framebuffer readImage(const std::string& path) {
    OIIO::ImageBuf in(path);
    if (!in.read(0, 0, true, OIIO::TypeDesc::UINT8)) throw ImageError(path + ": " + in.geterror());
    Framebuffer fb;
    const OIIO::ImageSpec& spec = in.spec();
    if (!resizeFramebuffer(fb, spec.width, spec.height, ColorFormat::RGBA8))
        throw ImageError(path + ": unsupported image size");
    std::fill(fb.rgba8.begin(), fb.rgba8.end(), uint8_t(255));
    const int channels = std::min(spec.nchannels, 4);
    in.get_pixels(OIIO::ROI(0, spec.width, 0, spec.height, 0, 1, 0, channels), OIIO::TypeDesc::UINT8, fb.rgba8.data(),
                  4);
    return fb;
}

ImageDifference compareImages(const Framebuffer& a, const Framebuffer& b) {
    if (a.width != b.width || a.height != b.height) throw ImageError("compareImages: images differ in size");
    const OIIO::ImageBuf ia = wrap(a), ib = wrap(b);
    const OIIO::ROI rgb(0, a.width, 0, a.height, 0, 1, 0, 3);
    // failthresh 1.5/255: a pixel "fails" when a channel differs by more than one 8-bit unit.
    // One thread, for the same reason as in wrap(); a frame compares in milliseconds.
    const auto r = OIIO::ImageBufAlgo::compare(ia, ib, 1.5f / 255.0f, 1e9f, rgb, /*nthreads=*/1);
    ImageDifference d;
    d.maxAbs = r.maxerror * 255.0;
    d.rmse = r.rms_error * 255.0;
    d.psnr = d.rmse > 0 ? 20.0 * std::log10(255.0 / d.rmse) : std::numeric_limits<double>::infinity();
    d.fractionAbove1 = double(r.nfail) / (double(a.width) * a.height);
    return d;
}

}  // namespace tessera
