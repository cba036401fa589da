// A Renderer: worker threads and the per-frame storage they reuse, for render<Shader> (render.h) and
// renderPhong (phong.h).
#pragma once
#include <cstdint>

namespace tessera {

// What the last frame did, and where its time went.
struct RenderStats {
    uint64_t triangles = 0;         // source triangles submitted
    uint64_t setupTriangles = 0;    // screen triangles after culling and clipping
    uint64_t skippedTriangles = 0;  // source triangles with an index beyond positions or a non-finite vertex
    uint64_t fragmentsShaded = 0;   // shader lanes run (each visible pixel once)
    double vertexMs = 0;            // wall-clock per front-end stage
    double setupBinMs = 0;          // clip + setup + bin
    double tilesMs = 0;             // raster + shade + framebuffer, wall-clock
    double rasterMs = 0;            // summed over threads
    double shadeMs = 0;             // summed over threads
    double shadowMs = 0;            // shadow maps (renderPhong): depth passes and fitting, wall-clock
    uint32_t shadowMapsRendered = 0, shadowMapsKept = 0;  // this frame's: rendered anew, kept from an earlier frame
};

struct RendererState;  // tessera/detail/render.h

// Worker threads and the per-frame storage they reuse from frame to frame. One frame at a time.
class Renderer {
public:
    explicit Renderer(int threads = 0);  // 0 = all hardware threads
    ~Renderer();
    Renderer(Renderer&&) noexcept;
    Renderer& operator=(Renderer&&) noexcept;

    int threads() const;
    const RenderStats& stats() const;           // of the last frame
    RendererState& state() { return *state_; }  // for the tile loop; not API

private:
    RendererState* state_;  // owned (no <memory> here: this header is on every user's include path)
};

}  // namespace tessera
