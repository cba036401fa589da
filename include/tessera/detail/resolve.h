// Framebuffer stage: writes a shaded tile (visibility + colours) into the render target. Inline, as it
// runs per pixel and is compiled with the shader's instruction set (render.h).
#pragma once
#include <algorithm>
#include <array>
#include <bit>
#include <cstring>
#if defined(__SSE2__)
#include <immintrin.h>
#endif

#include "tessera/detail/bin.h"
#include "tessera/detail/isa.h"
#include "tessera/detail/raster.h"
#include "tessera/detail/simd.h"
#include "tessera/framebuffer.h"
#include "tessera/shader.h"

namespace tessera {
inline namespace TESSERA_ISA_NAMESPACE {

// Copies the rows of a packed 4x4 block (4 pixels per row) to the framebuffer at dst: with a constant
// size (inlined) when the block is whole, as most are.
template <class Pixel>
TESSERA_INLINE void copyBlockRows(Pixel* dst, size_t pitch, const Pixel* block, int rows, int columns) {
    if (columns == kBlockSize) {
        for (int r = 0; r < rows; ++r) std::memcpy(dst + r * pitch, block + r * kBlockSize, kBlockSize * sizeof(Pixel));
    } else {
        for (int r = 0; r < rows; ++r)
            std::memcpy(dst + r * pitch, block + r * kBlockSize, size_t(columns) * sizeof(Pixel));
    }
}

// 16 bytes to dst (16-byte aligned) with a streaming store, which writes around the caches: a
// framebuffer line whose 64 bytes are all streamed in a row is never read for ownership.
TESSERA_INLINE void streamStore16(void* dst, const void* src) {
#if defined(__SSE2__)
    _mm_stream_si128(static_cast<__m128i*>(dst),
                     _mm_loadu_si128(static_cast<const __m128i*>(src)));  // (src: any alignment)
#else
    std::memcpy(dst, src, 16);
#endif
}
// Streaming stores are weakly ordered: this one makes them visible before whatever follows (the
// scheduler's handing back of the tile).
TESSERA_INLINE void streamFence() {
#if defined(__SSE2__)
    _mm_sfence();
#endif
}

// Writes a shaded tile into the framebuffer (background (0, 0, 0, 1) where nothing is visible).
// Inline: it runs per pixel, so it is compiled with the shader's instruction set. kOpaque: the shader
// writes alpha 1 everywhere (OpaqueShader), so 8-bit alpha is 255 without encoding it.
template <bool kOpaque = false>
inline void resolveTile(const TileGrid& grid, const TileInfo& info, const TileVisibility& vis, const ColorBatch* colors,
                        Framebuffer& target) {
    static constexpr float kBackground[4] = {0, 0, 0, 1};
    static_assert(std::endian::native == std::endian::little, "RGBA8 pixels are packed as little-endian uint32");
    static constexpr uint32_t kBackground8 = 0xff000000u;  // (0, 0, 0, 255)
    const size_t pitch = size_t(grid.width);
    uint32_t* const rgba8 = reinterpret_cast<uint32_t*>(target.rgba8.data());
    float* const rgba32f = target.rgba32f.data();
    const bool keepDepth = !target.depth.empty();
    // An RGBA8 tile whose rows are whole 64-byte lines (16 pixels) is written with streaming stores, a row
    // at a time: the framebuffer is written once per frame and is larger than the caches, so ordinary
    // stores would first read each line, and evict what the next tiles need. Rows are whole lines when
    // the pitch is: the framebuffer starts on a line (CacheLineAllocator) and tiles on multiples of 16 pixels.
    constexpr size_t kLinePixels = 64 / sizeof(uint32_t);
    static_assert(kTileSize % kLinePixels == 0);
    const bool stream = target.format == ColorFormat::RGBA8 && pitch % kLinePixels == 0;
    if (info.empty) {
        static const auto kRow8 = [] {
            std::array<uint32_t, kTileSize> row;
            row.fill(kBackground8);
            return row;
        }();
        static const auto kRow32f = [] {
            std::array<float, 4 * kTileSize> row;
            for (size_t p = 0; p < row.size(); ++p) row[p] = kBackground[p % 4];
            return row;
        }();
        const size_t n = size_t(info.x1 - info.x0);
        for (int y = info.y0; y < info.y1; ++y) {
            const size_t first = size_t(y) * pitch + size_t(info.x0);
            if (keepDepth) std::fill_n(target.depth.data() + first, n, 0.0f);
            if (stream) {
                for (size_t p = 0; p < n; p += 4) streamStore16(rgba8 + first + p, kRow8.data() + p);
            } else if (target.format == ColorFormat::RGBA8) {
                std::memcpy(rgba8 + first, kRow8.data(), n * sizeof(uint32_t));
            } else {
                std::memcpy(rgba32f + first * 4, kRow32f.data(), n * 4 * sizeof(float));
            }
        }
        if (stream) streamFence();
        return;
    }
    // One 4x4 block at a time; a block row is 4 pixels contiguous in the framebuffer.
    alignas(64) uint32_t packedRow[kBlocksPerTileRow][kBatchLanes];  // a block row's pixels, when streaming
    for (int y0 = info.y0; y0 < info.y1; y0 += kBlockSize) {
        // The next block row's framebuffer lines, for writing: the stores would otherwise wait for each
        // line's read for ownership.
        if (target.format == ColorFormat::RGBA8 && !stream) {
            for (int y = y0 + kBlockSize; y < std::min(y0 + 2 * kBlockSize, info.y1); ++y) {
                const char* row = reinterpret_cast<const char*>(rgba8 + size_t(y) * pitch + size_t(info.x0));
                for (int b = 0; b < (info.x1 - info.x0) * 4; b += 64) __builtin_prefetch(row + b, 1);
            }
        }
        for (int x0 = info.x0; x0 < info.x1; x0 += kBlockSize) {
            const int block = ((y0 - info.y0) >> 2) * kBlocksPerTileRow + ((x0 - info.x0) >> 2);
            const int columns = std::min(kBlockSize, info.x1 - x0), rows = std::min(kBlockSize, info.y1 - y0);
            const size_t first = size_t(y0) * pitch + size_t(x0);
            const ColorBatch& c = colors[block];
            const uint32_t* ids = vis.triangle + block * kBatchLanes;
            if (keepDepth)
                copyBlockRows(target.depth.data() + first, pitch, vis.depth + block * kBatchLanes, rows,
                              columns);  // 0 where nothing is visible
            if (target.format == ColorFormat::RGBA8) {
                alignas(64) uint32_t blockPixels[kBatchLanes];
                uint32_t* const packed = stream ? packedRow[(x0 - info.x0) >> 2] : blockPixels;
                for (int base = 0; base < kBatchLanes; base += kSimdLanes) {
                    const VInt visible = loadInts(ids + base) != int32_t(kNoTriangle);
                    VInt rgba = kOpaque ? VInt{} + int32_t(0xff000000u) : VInt{};
                    for (int k = 0; k < (kOpaque ? 3 : 4); ++k)
                        rgba |= encodeUnorm8(loadFloats(c.rgba[k] + base)) << (8 * k);
                    // Empty lanes hold whatever the shader left there (encodeUnorm8 takes any float, NaN too).
                    storeInts(packed + base, visible ? rgba : VInt{} + int32_t(kBackground8));
                }
                if (!stream) copyBlockRows(rgba8 + first, pitch, packed, rows, columns);
            } else {
                for (int r = 0; r < rows; ++r) {
                    float* dst = rgba32f + (first + size_t(r) * pitch) * 4;
                    for (int p = 0; p < columns; ++p) {
                        const int lane = r * kBlockSize + p;
                        for (int k = 0; k < 4; ++k)
                            dst[p * 4 + k] = ids[lane] != kNoTriangle ? c.rgba[k][lane] : kBackground[k];
                    }
                }
            }
        }
        if (stream) {  // each framebuffer row: its lines in order, each line's 4 block rows in a row
            const int rows = std::min(kBlockSize, info.y1 - y0), blocks = (info.x1 - info.x0) / kBlockSize;
            for (int r = 0; r < rows; ++r) {
                uint32_t* dst = rgba8 + size_t(y0 + r) * pitch + size_t(info.x0);
                for (int b = 0; b < blocks; ++b) streamStore16(dst + b * kBlockSize, packedRow[b] + r * kBlockSize);
            }
        }
    }
    if (stream) streamFence();
}

}  // namespace TESSERA_ISA_NAMESPACE
}  // namespace tessera
