// Not API: the shadow-map lookup behind shadowVisibility (tessera/shadow.h), over VFloat lanes, for shaders
// to inline. The map's conventions are written once, in tessera/shadow.h.
#pragma once
#include <limits>

#include "tessera/detail/isa.h"
#include "tessera/detail/simd.h"
#include "tessera/shadow.h"

namespace tessera {
inline namespace TESSERA_ISA_NAMESPACE {

// shadowVisibility for the lanes' points p and unit normals n. A lane whose lookup point is outside the map,
// on a cube face that was not rendered, or not finite gets 1. Out of line: inlined into every variant of the
// light loop it multiplied their code (and the sanitizer build's time); a call costs little beside it.
inline __attribute__((noinline)) VFloat shadowVisibilityLanes(const ShadowMap& map, VFloat px, VFloat py, VFloat pz, VFloat nx, VFloat ny,
                                            VFloat nz) {
    const VFloat zero = splat(0.0f), one = splat(1.0f);
    if (!map.rendered) return one;
    const auto absolute = [](VFloat v) { return vmax(v, -v); };
    const ShadowFace& face0 = map.faces[0];
    VFloat rx = px - map.origin.x, ry = py - map.origin.y, rz = pz - map.origin.z;
    // The normal offset: (kNormalOffset + kGrazingOffset sin(theta)) texel widths where p is (a texel's width
    // grows with depth in a perspective map), theta the angle between n and the direction to the light. A
    // surface lit at a grazing angle spans few texels, which the filter reads across its convex edges.
    constexpr float kNormalOffset = 0.5f, kGrazingOffset = 0.5f;
    VFloat offset = splat(map.texelWidth), cosine;
    if (map.kind == ShadowMapKind::Orthographic) {
        cosine = -(nx * face0.axis.x + ny * face0.axis.y + nz * face0.axis.z);
    } else {
        const VFloat distance = vsqrt(rx * rx + ry * ry + rz * rz);
        cosine = -(nx * rx + ny * ry + nz * rz) / vmax(distance, splat(std::numeric_limits<float>::min()));
        offset = offset * (map.kind == ShadowMapKind::Perspective
                               ? vmax(rx * face0.axis.x + ry * face0.axis.y + rz * face0.axis.z, zero)
                               : vmax(absolute(rx), vmax(absolute(ry), absolute(rz))));
    }
    offset = offset * (kNormalOffset + kGrazingOffset * vsqrt(vmax(1.0f - cosine * cosine, zero)));
    rx = rx + nx * offset, ry = ry + ny * offset, rz = rz + nz * offset;

    // The lookup point in texels (fx, fy), continuous, as ((u + 1) size / 2 - 1/2, (1 - v) size / 2 - 1/2):
    // with k = scale * size / 2 and c = (size - 1) / 2, fx = k s / a + c and fy = c - k t / a
    // (orthographic: without the division), and its reversed-Z depth z.
    const float half = 0.5f * float(map.size), k = face0.scale * half, c = half - 0.5f;
    VFloat fx, fy, z;
    VInt start = VInt{}, valid = VInt{} == 0;
    if (map.kind == ShadowMapKind::Perspective) {
        // Per component: k s + c a and c a - k t, so that one division gives both.
        const glm::vec3 ex = k * face0.right + c * face0.axis, ey = c * face0.axis - k * face0.up;
        const VFloat a = rx * face0.axis.x + ry * face0.axis.y + rz * face0.axis.z;
        const VFloat inverse = 1.0f / select(a > 0.0f, a, one);  // behind the light: outside the map
        fx = (rx * ex.x + ry * ex.y + rz * ex.z) * inverse;
        fy = (rx * ey.x + ry * ey.y + rz * ey.z) * inverse;
        z = map.zScale * inverse;
        valid = a > 0.0f;
    } else if (map.kind == ShadowMapKind::Orthographic) {
        const VFloat a = rx * face0.axis.x + ry * face0.axis.y + rz * face0.axis.z;
        fx = (rx * face0.right.x + ry * face0.right.y + rz * face0.right.z) * k + c;
        fy = c - (rx * face0.up.x + ry * face0.up.y + rz * face0.up.z) * k;
        z = map.zOffset - map.zScale * a;
    } else {
        // The face of the major axis, as tessera/shadow.h orders them: +X -X +Y -Y +Z -Z, with
        // right = cross(axis, up) and up = +Y (X and Z faces) or +Z (Y faces).
        const VFloat ax = absolute(rx), ay = absolute(ry), az = absolute(rz);
        const VInt isX = (ax >= ay) & (ax >= az), isY = ~isX & (ay >= az);
        const VFloat a = select(isX, ax, select(isY, ay, az));
        const VFloat s = select(isX, select(rx >= 0.0f, rz, -rz),
                                select(isY, select(ry >= 0.0f, rx, -rx), select(rz >= 0.0f, -rx, rx)));
        const VFloat t = select(isY, rz, ry);
        const VInt face = isX ? (rx >= 0.0f ? VInt{} : VInt{} + 1)
                              : (isY ? (ry >= 0.0f ? VInt{} + 2 : VInt{} + 3) : (rz >= 0.0f ? VInt{} + 4 : VInt{} + 5));
        valid = (((VInt{} + int32_t(map.rendered)) >> face & 1) != 0) & (a > 0.0f);
        for (int f = 0; f < 6; ++f) start = face == f ? VInt{} + int32_t(map.faceStart[f]) : start;
        const VFloat inverse = 1.0f / select(a > 0.0f, a, one);
        fx = s * inverse * k + c;
        fy = c - t * inverse * k;
        z = map.zScale * inverse;
    }
    // |u|, |v| <= 1: within half a texel beyond the outer texel centres (false for NaN).
    valid = valid & (absolute(fx - c) <= half) & (absolute(fy - c) <= half);
    if (!anyTrue(valid)) return one;

    // The four texels around the lookup point, and its bilinear weights among their centres.
    const float last = float(map.size - 2);
    const VInt x0 = __builtin_convertvector(vmin(vmax(fx, zero), splat(last)), VInt);  // (NaN -> 0)
    const VInt y0 = __builtin_convertvector(vmin(vmax(fy, zero), splat(last)), VInt);
    const VFloat wx = vmin(vmax(fx - __builtin_convertvector(x0, VFloat), zero), one);
    const VFloat wy = vmin(vmax(fy - __builtin_convertvector(y0, VFloat), zero), one);
    const VInt index = valid ? start + y0 * map.size + x0 : VInt{};
    const float* depth = map.depth.data();
    const auto lit = [&](VFloat stored) { return select(z >= stored, one, zero); };
    VFloat d00, d10, d01, d11;
    gatherFloatPairs(depth, index, d00, d10);
    gatherFloatPairs(depth, index + map.size, d01, d11);
    const VFloat l00 = lit(d00), l10 = lit(d10), l01 = lit(d01), l11 = lit(d11);
    const VFloat top = l00 + (l10 - l00) * wx, bottom = l01 + (l11 - l01) * wx;
    return select(valid, top + (bottom - top) * wy, one);
}

}  // namespace TESSERA_ISA_NAMESPACE
}  // namespace tessera
