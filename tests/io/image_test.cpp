// Image files (src/io/image.cpp): what writeImage leaves on disk, read back by readImage.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "tessera/framebuffer.h"
#include "tessera/image.h"

using namespace tessera;
namespace fs = std::filesystem;

namespace {

fs::path freshDir() {
    std::random_device rd;
    const fs::path dir = fs::temp_directory_path() / ("tessera-image-test-" + std::to_string(rd()) + std::to_string(rd()));
    fs::create_directories(dir);
    return dir;
}

Framebuffer grey(int width, int height, uint8_t value) {
    Framebuffer fb;
    REQUIRE(resizeFramebuffer(fb, width, height, ColorFormat::RGBA8));
    std::fill(fb.rgba8.begin(), fb.rgba8.end(), value);
    return fb;
}

size_t filesIn(const fs::path& dir) {
    size_t n = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
    return n;
}

}  // namespace

TEST_CASE("writeImage writes through a symbolic link: the link stays and its target is replaced", "[image]") {
    const fs::path dir = freshDir();
    const fs::path images = dir / "images";
    fs::create_directories(images);
    const fs::path target = images / "frame.png", link = dir / "latest.png";
    writeImage(target.string(), grey(4, 3, 10));
    fs::create_symlink(target, link);

    writeImage(link.string(), grey(4, 3, 200));
    CHECK(fs::is_symlink(link));
    CHECK(fs::read_symlink(link) == target);
    const Framebuffer back = readImage(target.string());
    CHECK(back.width == 4);
    CHECK(back.rgba8[0] == 200);
    CHECK(filesIn(dir) == 2);     // the link and the folder: no temporary file left beside the link
    CHECK(filesIn(images) == 1);  // nor beside the target

    SECTION("a dangling link gets its target created") {
        fs::remove(target);
        writeImage(link.string(), grey(2, 2, 7));
        CHECK(fs::is_symlink(link));
        CHECK(readImage(target.string()).rgba8[0] == 7);
    }
    std::error_code ec;
    fs::remove_all(dir, ec);
}

TEST_CASE("checkImageOutput judges a link by its target", "[image]") {
    const fs::path dir = freshDir();
    const fs::path target = dir / "keep.png", link = dir / "link.png";
    writeImage(target.string(), grey(2, 2, 1));
    fs::create_symlink(target, link);
    CHECK_NOTHROW(checkImageOutput(link.string()));
    fs::permissions(target, fs::perms::owner_read);
    CHECK_THROWS_AS(checkImageOutput(link.string()), ImageError);  // the file the write would replace is read-only
    fs::permissions(target, fs::perms::owner_all);
    std::error_code ec;
    fs::remove_all(dir, ec);
}
