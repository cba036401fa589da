// The fragment shader interface: what render<Shader> (render.h) hands a user's shader, and what it writes.
//
// A fragment shader is a functor given as a template parameter and inlined into the tile loop:
//
//   struct MyShader {
//       using Scalar = float;                         // float: fast path; double: reference
//       static constexpr uint32_t kVaryings = kVaryNormal;   // what it reads, nothing else is interpolated
//       void shade(const Fragments<float>& f, ColorBatch& out) const;  // fill the lanes in f.mask
//   };
//
// It may declare `static constexpr bool kOpaque = true;` when the framebuffer's alpha is 1 (the resolve
// then skips encoding alpha). It may route draws by material to an alpha-tested or a blended pass:
//       DrawPass passOf(uint32_t material) const;
//       uint32_t alphaTest(const Fragments<float>& f) const;   // AlphaTested: the lanes of f.mask to keep
// A Blended draw's shade() writes its coverage alpha in rgba[3]. Optionally it keeps per-tile state (for example the
// lights that can reach the tile):
//       struct TileState { ... };
//       void beginTile(const TileInfo& tile, TileState& state) const;
//       void shade(const Fragments<float>& f, const TileState& state, ColorBatch& out) const;
#pragma once
#include <cstdint>

namespace tessera {

inline constexpr int kBlockSize = 4;                         // fragments are shaded in 4x4 blocks
inline constexpr int kBatchLanes = kBlockSize * kBlockSize;  // 16 fragments per batch

enum Varying : uint32_t {
    kVaryPosition = 1,  // world-space position
    kVaryNormal = 2,    // world-space normal (and the face normal)
    kVaryUV = 4,        // TEXCOORD_0 and its screen-space derivatives
    kVaryUV1 = 8,       // TEXCOORD_1 and its derivatives, where the draw has them
    kVaryColor = 16,    // COLOR_0, where the draw has it
    kVaryTangent = 32,  // world-space tangent T' and w * sign(det(model)), where the draw needs them
};

// One triangle visible in a tile, prepared at its first visible block: what interpolation needs, and
// what a fragment shader may read of the triangle (draw, primitive, material, face normal).
template <class T>
struct SlotVaryings {
    // q = 1/w, q1, q2 (trianglePlanes) as {value at the tile's first pixel centre, d/dx, d/dy}.
    double q[3], q1[3], q2[3];
    // Each varying component as {value at vertex 0 of the screen triangle, change to vertex 1, to vertex 2}
    // (the screen triangle is the source triangle, or a piece of it cut by clipping).
    T position[3][3], normal[3][3], uv[2][3], uv1[2][3], color[4][3], tangent[4][3];
    T faceNormal[3];                     // kVaryNormal: unit geometric normal, front side
    uint32_t draw, primitive, material;  // index of the Draw, triangle index within the draw, Draw::material
    uint32_t varyings;                   // the shader's varyings that the draw has (kVaryUV1, kVaryColor may lack)
    bool backFacing;
};

// A batch of up to 16 fragments of one material: the pixels of one 4x4 block, structure of arrays.
// The lanes may come from different triangles (everything but the material and the varyings present
// is per lane).
template <class T>
struct Fragments {
    uint32_t mask = 0;                           // bit i set: lane i is covered and visible
    int x0 = 0, y0 = 0;                          // pixel of lane 0; lane i is pixel (x0 + i % 4, y0 + i / 4)
    uint32_t material = 0;                       // Draw::material of every lane
    uint32_t varyings = 0;                       // the varyings every lane has (SlotVaryings::varyings)
    uint32_t backFacing = 0;                     // bit i set: lane i's triangle is back-facing
    const SlotVaryings<T>* triangles = nullptr;  // the tile's visible triangles, indexed by `triangle`
    alignas(64) uint32_t triangle[kBatchLanes];  // lane i's triangle: triangles[triangle[i]] (lanes in mask only)
    alignas(64) T position[3][kBatchLanes];      // kVaryPosition: world-space position
    alignas(64) T normal[3][kBatchLanes];        // kVaryNormal: interpolated, not normalized
    alignas(64) T uv[2][kBatchLanes];            // kVaryUV
    alignas(64) T duvdx[2][kBatchLanes];         // kVaryUV: d(uv)/dx per pixel
    alignas(64) T duvdy[2][kBatchLanes];
    alignas(64) T uv1[2][kBatchLanes];     // kVaryUV1
    alignas(64) T duv1dx[2][kBatchLanes];  // kVaryUV1: d(uv1)/dx per pixel
    alignas(64) T duv1dy[2][kBatchLanes];
    alignas(64) T color[4][kBatchLanes];    // kVaryColor
    alignas(64) T tangent[4][kBatchLanes];  // kVaryTangent: T' (not normalized) and its handedness w

    // The triangle of lane i, which must be in mask: its draw, primitive and face normal.
    const SlotVaryings<T>& triangleOf(int lane) const { return triangles[triangle[lane]]; }
};

struct alignas(64) ColorBatch {
    float rgba[4][kBatchLanes];
};

// How a draw's fragments reach the framebuffer (PassShader).
enum class DrawPass : uint8_t {
    Opaque,       // depth-tested and written
    AlphaTested,  // as Opaque, for the fragments the shader's alphaTest keeps; the others hide nothing
    Blended,      // after every other draw, in draw order: depth-tested against them, writing no depth;
                  // dst = src.rgb * a + dst * (1 - a), with src and a clamped to [0, 1]
};

// The pixel rectangle of a tile and the depth range of what is visible in it.
struct TileInfo {
    int x0, y0, x1, y1;         // pixels [x0, x1) x [y0, y1)
    float nearDepth, farDepth;  // reversed-Z: nearDepth >= farDepth; both 0 when nothing is visible
    int visiblePixels;          // pixels with a visible fragment
    bool empty;
};

}  // namespace tessera
