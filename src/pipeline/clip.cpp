#include "tessera/detail/clip.h"

namespace tessera {
namespace {

// Signed distance to plane `plane` (>= 0 inside), in homogeneous units.
double planeDistance(const glm::dvec4& p, int plane, const ClipVolume& v) {
    switch (plane) {
        case 0:
            return p.w - p.z;  // near: depth z/w <= 1
        case 1:
            return p.z;  // far: depth z/w >= 0
        case 2:
            return p.x + v.guardX * p.w;
        case 3:
            return v.guardX * p.w - p.x;
        case 4:
            return p.y + v.guardY * p.w;
        default:
            return v.guardY * p.w - p.y;
    }
}

}  // namespace

uint32_t outcode(const glm::dvec4& p, const ClipVolume& volume) {
    uint32_t code = 0;
    for (int plane = 0; plane < 6; ++plane) {
        if (plane == 1 && !volume.farPlane) continue;
        // !(d >= 0) also catches NaN: such a vertex is treated as outside everything.
        if (!(planeDistance(p, plane, volume) >= 0)) code |= 1u << plane;
    }
    return code;
}

int clipTriangle(const ClipVertex in[3], const ClipVolume& volume, ClipVertex out[kMaxClipVertices]) {
    ClipVertex buffer[2][kMaxClipVertices];
    int count = 3;
    for (int k = 0; k < 3; ++k) buffer[0][k] = in[k];
    int src = 0;
    for (int plane = 0; plane < 6 && count > 0; ++plane) {
        if (plane == 1 && !volume.farPlane) continue;
        const ClipVertex* poly = buffer[src];
        ClipVertex* next = buffer[src ^ 1];
        double d[kMaxClipVertices];
        bool anyOut = false;
        for (int k = 0; k < count; ++k) {
            d[k] = planeDistance(poly[k].position, plane, volume);
            anyOut |= !(d[k] >= 0);
        }
        if (!anyOut) continue;
        int n = 0;
        for (int k = 0; k < count; ++k) {
            const int k1 = (k + 1) % count;
            const bool inK = d[k] >= 0, inK1 = d[k1] >= 0;
            if (inK) next[n++] = poly[k];
            if (inK != inK1) {
                // Always from the inside end to the outside end: shared edges give identical points.
                const ClipVertex& a = inK ? poly[k] : poly[k1];
                const ClipVertex& b = inK ? poly[k1] : poly[k];
                const double da = inK ? d[k] : d[k1], db = inK ? d[k1] : d[k];
                const double t = da / (da - db);
                ClipVertex& v = next[n++];
                v.position = a.position + t * (b.position - a.position);
                v.b1 = a.b1 + t * (b.b1 - a.b1);
                v.b2 = a.b2 + t * (b.b2 - a.b2);
            }
        }
        count = n;
        src ^= 1;
    }
    for (int k = 0; k < count; ++k) out[k] = buffer[src][k];
    return count >= 3 ? count : 0;
}

}  // namespace tessera
