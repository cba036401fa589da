// The shadow pass (tessera/shadow.h): fits a light's map to what the camera sees, then runs the
// rasterizer's front end and raster stage from the light, with no varyings and no shading, and keeps
// each texel's nearest depth, biased.
#include "tessera/shadow.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>

#include "tessera/detail/render.h"
#include "tessera/detail/shadow.h"
#include "shading/phong_shader.h"  // alphaTestLanes: MASK fragments cast where alpha >= alphaCutoff

namespace tessera {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// The filter's taps lie within one texel of the lookup point in x and in y: a caster pushed back by its
// depth slope over one texel (|dz/dx| + |dz/dy|) cannot shadow its own plane.
constexpr double kSlopeBiasTexels = 1.0;
// Float rounding of the lookup's z, with room to spare: relative (perspective z is proportional to 1 / a),
// or of the depth range (orthographic z is affine in a, across [0, 1]).
constexpr float kRoundingBias = 1.0f / 65536;
constexpr double kNearFraction = 1e-4;  // a perspective map's near plane, as a fraction of the casters' farthest

struct Box {
    glm::dvec3 lo{kInf}, hi{-kInf};
    bool empty() const { return !(lo.x <= hi.x && lo.y <= hi.y && lo.z <= hi.z); }
    void add(const glm::dvec3& p) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    glm::dvec3 corner(int k) const { return {(k & 1) ? hi.x : lo.x, (k & 2) ? hi.y : lo.y, (k & 4) ? hi.z : lo.z}; }
};

// A draw's world box: its model-space box's corners, transformed.
Box drawBox(const Draw& d) {
    glm::vec3 lo(std::numeric_limits<float>::infinity()), hi(-lo);
    for (const glm::vec3& p : d.mesh.positions)
        if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) lo = glm::min(lo, p), hi = glm::max(hi, p);
    Box box;
    if (!(lo.x <= hi.x)) return box;
    const Box model{glm::dvec3(lo), glm::dvec3(hi)};
    const glm::dmat4 m(d.worldFromModel);
    for (int k = 0; k < 8; ++k) {
        const glm::dvec3 w(m * glm::dvec4(model.corner(k), 1.0));
        if (std::isfinite(w.x) && std::isfinite(w.y) && std::isfinite(w.z)) box.add(w);
    }
    return box;
}

// Whether box lies wholly outside the pyramid a face sees from origin (a > 0, |s|, |t| <= a / scale): behind
// the face or beyond one of its sides.
bool outsidePyramid(const Box& box, const glm::dvec3& origin, const ShadowFace& face) {
    const glm::dvec3 axis(face.axis), right(face.right), up(face.up);
    const double tanHalf = 1.0 / double(face.scale);
    bool behind = true;
    for (int k = 0; k < 8 && behind; ++k) behind = glm::dot(axis, box.corner(k) - origin) <= 0;
    if (behind) return true;
    for (const glm::dvec3& side : {right, -right, up, -up}) {
        bool all = true;
        for (int k = 0; k < 8 && all; ++k) {
            const glm::dvec3 r = box.corner(k) - origin;
            all = glm::dot(side, r) > tanHalf * glm::dot(axis, r);
        }
        if (all) return true;
    }
    return false;
}

// Whether any point of box is within distance of p.
bool within(const Box& box, const glm::dvec3& p, double distance) {
    const glm::dvec3 nearest = glm::clamp(p, box.lo, box.hi);
    return glm::dot(p - nearest, p - nearest) <= distance * distance;
}

// What the camera can see of the scene: the box of its frustum (up to the scene's farthest depth) and the scene's.
Box visibleBounds(const Box& scene, const Camera& camera, double aspect) {
    if (scene.empty()) return scene;
    const glm::dmat4 view = viewFromWorld(camera);
    double farthest = 0;
    for (int k = 0; k < 8; ++k) farthest = std::max(farthest, -(view * glm::dvec4(scene.corner(k), 1.0)).z);
    const double near = camera.znear, far = std::min(camera.zfar, farthest);
    if (!(far > near)) return {};
    const double tanY = std::tan(camera.yfov / 2), tanX = tanY * aspect;
    const glm::dmat4 world = glm::inverse(view);
    Box frustum;
    for (int k = 0; k < 8; ++k) {
        const double d = (k & 4) ? far : near;
        frustum.add(glm::dvec3(world * glm::dvec4((k & 1 ? 1 : -1) * d * tanX, (k & 2 ? 1 : -1) * d * tanY, -d, 1.0)));
    }
    Box visible{glm::max(frustum.lo, scene.lo), glm::min(frustum.hi, scene.hi)};
    return visible.empty() ? Box{} : visible;
}

// Whether the light's range and cone can reach a point of box (conservatively: the cone against the box's sphere).
bool reaches(const Light& light, const Box& box) {
    if (box.empty()) return false;
    if (light.type == LightType::Directional) return true;
    const glm::dvec3 p(light.position);
    if (light.range > 0 && !within(box, p, light.range)) return false;
    if (light.type == LightType::Spot) {
        const glm::dvec3 centre = 0.5 * (box.lo + box.hi), v = centre - p;
        const double radius = 0.5 * glm::length(box.hi - box.lo), distance = glm::length(v);
        const glm::dvec3 axis = glm::normalize(glm::dvec3(light.direction));
        if (distance > radius && std::isfinite(distance)) {
            const double angle = std::acos(std::clamp(glm::dot(v, axis) / distance, -1.0, 1.0));
            if (angle - std::asin(radius / distance) > double(light.outerConeAngle) + 1e-6) return false;
        }
    }
    return true;
}

// A unit vector perpendicular to axis.
glm::dvec3 perpendicular(const glm::dvec3& axis) {
    const glm::dvec3 other = std::abs(axis.y) < 0.9 ? glm::dvec3(0, 1, 0) : glm::dvec3(1, 0, 0);
    return glm::normalize(glm::cross(glm::cross(axis, other), axis));
}

ShadowFace makeFace(const glm::dvec3& axis, const glm::dvec3& up, double scale) {
    ShadowFace f;
    f.axis = glm::vec3(axis);
    f.up = glm::vec3(up);
    f.right = glm::vec3(glm::cross(axis, up));
    f.scale = float(scale);
    return f;
}

// The face as a view for the rasterizer (camera.h's clip space), from the map's float values so that the
// lookup's arithmetic sees the same frame: reversed-Z depth z = zScale / a (perspective: an infinite far
// plane) or zOffset - zScale * a (orthographic).
glm::dmat4 faceClipFromWorld(const ShadowMap& map, const ShadowFace& f) {
    const glm::dvec3 right(f.right), up(f.up), back(-glm::dvec3(f.axis)), origin(map.origin);
    glm::dmat4 view(1.0);  // rows right, up, back; translated by -origin
    for (int c = 0; c < 3; ++c) {
        view[c][0] = right[c];
        view[c][1] = up[c];
        view[c][2] = back[c];
    }
    view[3] = glm::dvec4(-glm::dot(right, origin), -glm::dot(up, origin), -glm::dot(back, origin), 1.0);
    glm::dmat4 projection(0.0);
    projection[0][0] = projection[1][1] = double(f.scale);
    if (map.kind == ShadowMapKind::Orthographic) {
        projection[2][2] = double(map.zScale);  // z_view = -a
        projection[3][2] = double(map.zOffset);
        projection[3][3] = 1.0;
    } else {
        projection[2][3] = -1.0;  // w = a
        projection[3][2] = double(map.zScale);
    }
    return projection * view;
}

// The depth pass's shader: which draws cast and how, and MASK's alpha test.
struct Caster {
    using Scalar = float;
    static constexpr uint32_t kVaryings = kVaryUV | kVaryUV1 | kVaryColor;
    const Scene* scene;
    DrawPass passOf(uint32_t material) const {
        return material < scene->materials.size() && scene->materials[material].alphaMode == AlphaMode::Mask
                   ? DrawPass::AlphaTested
                   : DrawPass::Opaque;
    }
    uint32_t alphaTest(const Fragments<float>& f) const { return alphaTestLanes(*scene, f); }
};

struct FaceDepth {
    bool orthographic;
    float* out;  // size x size texels
    int size;
};

// The tile's texels of the map: its visibility's depths (0 where nothing is), already lowered by the
// casters' slopes (FrameView::depthSlopeBias), and by the rounding margin here.
void writeTile(const FaceDepth& face, const TileInfo& info, const TileScratch& scratch) {
    const float scale = face.orthographic ? 1.0f : 1.0f - kRoundingBias;
    const float offset = face.orthographic ? kRoundingBias : 0.0f;
    const int width = info.x1 - info.x0;
    for (int y = info.y0; y < info.y1; ++y) {
        float* row = face.out + size_t(y) * size_t(face.size) + size_t(info.x0);
        if (scratch.triangles.empty()) {  // (the visibility holds an earlier tile's)
            std::fill(row, row + width, 0.0f);
            continue;
        }
        // The row's 4 pixels in each block, 16 apart in block order.
        const float* z = scratch.visibility.depth + tileOffset(0, y - info.y0);
        if (width == kTileSize) {  // (constant trip counts: vectorized)
            for (int b = 0; b < kBlocksPerTileRow; ++b)
                for (int c = 0; c < kBlockSize; ++c) row[b * kBlockSize + c] = z[b * kBatchLanes + c] * scale - offset;
        } else {
            for (int x = 0; x < width; ++x) row[x] = z[(x / kBlockSize) * kBatchLanes + x % kBlockSize] * scale - offset;
        }
    }
}

void renderFace(RendererState& r, const Caster& caster, std::span<const Draw> casters, const uint8_t* drawPass,
                const glm::dmat4& clip, const FaceDepth& face) {
    RenderStats stats;
    prepareBins(r, clip, face.orthographic, casters, 0, face.size, face.size, stats);
    FrameView frame = frameView(r.bins, casters);
    frame.depthSlopeBias = float(kSlopeBiasTexels);
    std::vector<std::unique_ptr<Fragments<float>>> fragments(size_t(r.pool.threadCount()));
    if (drawPass)
        for (auto& f : fragments) f = std::make_unique<Fragments<float>>();
    r.pool.parallelForPreferring(r.schedule.firsts, [&](int item, int worker) {
        const int tile = r.schedule.order[size_t(item)];
        DenormalsAreZero ftz;
        TileScratch& scratch = *r.scratch[size_t(worker)];
        const uint64_t t0 = tileTicks();
        TileInfo info = rasterizeTile(r.bins, frame, tile, drawPass, scratch);
        if (scratch.deferred)
            alphaTestTile(frame, r.bins.grid, info, scratch.triangles, scratch.pass.data(), scratch.prepared.data(),
                          scratch.cover, *fragments[size_t(worker)], scratch.visibility, caster);
        writeTile(face, info, scratch);
        r.schedule.cost[size_t(tile)] = float(ticksBetween(t0, tileTicks()));
    });
}

}  // namespace

bool renderShadowMap(Renderer& renderer, const Scene& scene, std::span<const Draw> draws, const Light& light,
                     const Camera& camera, double aspect, int size, ShadowMap& map) {
    if (size < kMinShadowMapSize || size > kMaxShadowMapSize)
        throw std::invalid_argument("tessera::renderShadowMap: size " + std::to_string(size) + " is not in [" +
                                    std::to_string(kMinShadowMapSize) + ", " + std::to_string(kMaxShadowMapSize) + "]");
    checkDraws(draws);  // (named as the caller numbers them, before the casters are picked)
    map.size = size;
    map.rendered = 0;
    map.depth.clear();
    const Caster caster{&scene};
    std::vector<Box> boxes(draws.size());
    Box everything;  // (BLEND draws receive shadows too)
    for (size_t d = 0; d < draws.size(); ++d) {
        boxes[d] = drawBox(draws[d]);
        if (!boxes[d].empty()) everything.add(boxes[d].lo), everything.add(boxes[d].hi);
    }
    const Box visible = visibleBounds(everything, camera, aspect);
    if (!reaches(light, visible)) return false;
    // Every draw casts, both faces, but BLEND ones, and (a light with a range) those beyond it, which lie
    // farther from the light than anything it lights; MASK ones through their alpha test.
    const glm::dvec3 position(light.position);
    const bool ranged = light.type != LightType::Directional && light.range > 0;
    std::vector<uint32_t> casting;
    Box bounds;
    for (uint32_t d = 0; d < draws.size(); ++d) {
        const uint32_t material = draws[d].material;
        const bool blend = material < scene.materials.size() && scene.materials[material].alphaMode == AlphaMode::Blend;
        if (blend || boxes[d].empty() || (ranged && !within(boxes[d], position, light.range))) continue;
        casting.push_back(d);
        bounds.add(boxes[d].lo), bounds.add(boxes[d].hi);
    }
    if (casting.empty()) return false;  // nothing casts: lit everywhere
    Box reached = visible;  // what the light can light
    if (ranged) {
        reached.lo = glm::max(reached.lo, position - double(light.range));
        reached.hi = glm::min(reached.hi, position + double(light.range));
    }

    const double margin = double(size) / (size - 2);  // faces one texel wider than what they cover
    uint8_t wanted = 1;
    if (light.type == LightType::Directional) {
        map.kind = ShadowMapKind::Orthographic;
        const glm::dvec3 axis = glm::normalize(glm::dvec3(light.direction)), up = perpendicular(axis);
        const glm::dvec3 right = glm::cross(axis, up);
        Box seen;  // (s, t) of the visible box
        // a of every draw, receivers too: a point beyond the depth range would compare below an empty texel.
        double lowest = kInf, highest = -kInf;
        for (int k = 0; k < 8; ++k) {
            seen.add({glm::dot(right, visible.corner(k)), glm::dot(up, visible.corner(k)), 0});
            lowest = std::min(lowest, glm::dot(axis, everything.corner(k)));
            highest = std::max(highest, glm::dot(axis, everything.corner(k)));
        }
        const double half = std::max(0.5 * std::max(seen.hi.x - seen.lo.x, seen.hi.y - seen.lo.y) * margin,
                                     1e-12 * std::max(1.0, glm::length(visible.hi)));
        const double range = highest - lowest, gap = 1e-3 * range + 1e-6 * std::abs(lowest) + 1e-30;
        map.origin = glm::vec3(right * (0.5 * (seen.lo.x + seen.hi.x)) + up * (0.5 * (seen.lo.y + seen.hi.y)) +
                               axis * (lowest - 2 * gap));
        map.faces[0] = makeFace(axis, up, 1.0 / half);
        const double near = gap, far = range + 3 * gap;
        map.zScale = float(1.0 / (far - near));  // z = (far - a) / (far - near)
        map.zOffset = float(far / (far - near));
        map.texelWidth = float(2 * half / size);
    } else {
        double farthest = 0;
        for (int k = 0; k < 8; ++k) farthest = std::max(farthest, glm::length(bounds.corner(k) - position));
        map.zScale = float(std::max(kNearFraction * farthest, 1e-30));  // z = near / a
        map.origin = light.position;
        const bool cone = light.type == LightType::Spot && light.outerConeAngle <= kMaxPerspectiveCone;
        if (cone) {
            map.kind = ShadowMapKind::Perspective;
            const glm::dvec3 axis = glm::normalize(glm::dvec3(light.direction));
            map.faces[0] = makeFace(axis, perpendicular(axis), 1.0 / (std::tan(double(light.outerConeAngle)) * margin));
            if (outsidePyramid(reached, position, map.faces[0])) return false;  // the cone sees nothing visible
        } else {
            map.kind = ShadowMapKind::Cube;
            const glm::dvec3 X(1, 0, 0), Y(0, 1, 0), Z(0, 0, 1);
            const glm::dvec3 axes[6] = {X, -X, Y, -Y, Z, -Z}, ups[6] = {Y, Y, Z, Z, Y, Y};
            wanted = 0;
            for (int f = 0; f < 6; ++f) {
                map.faces[f] = makeFace(axes[f], ups[f], 1.0 / margin);
                if (!outsidePyramid(reached, position, map.faces[f])) wanted |= uint8_t(1u << f);
            }
        }
        map.texelWidth = float(2 / (double(map.faces[0].scale) * size));
    }

    // Per face, the casters its pyramid holds (all, for an orthographic map); a face with none is left out.
    std::vector<Draw> faceCasters[6];
    std::vector<uint8_t> facePass[6];
    bool masked = false;
    for (int f = 0; f < 6; ++f) {
        if (!(wanted >> f & 1)) continue;
        for (uint32_t d : casting) {
            if (map.kind != ShadowMapKind::Orthographic && outsidePyramid(boxes[d], position, map.faces[f])) continue;
            Draw c = draws[d];
            c.cull = CullMode::None;
            faceCasters[f].push_back(c);
            facePass[f].push_back(uint8_t(caster.passOf(c.material)));
            masked |= facePass[f].back() != uint8_t(DrawPass::Opaque);
        }
        if (faceCasters[f].empty()) wanted &= uint8_t(~(1u << f));
    }
    if (!wanted) return false;

    RendererState& r = renderer.state();
    std::swap(r.schedule, r.depthSchedule);  // the map's tile costs, and the frame's kept for it
    const size_t texels = size_t(size) * size_t(size);
    map.depth.resize(texels * size_t(std::popcount(wanted)));
    try {
        uint32_t start = 0;
        for (int f = 0; f < 6; ++f) {
            if (!(wanted >> f & 1)) continue;
            map.faceStart[f] = start;
            const FaceDepth face{map.kind == ShadowMapKind::Orthographic, map.depth.data() + start, size};
            renderFace(r, caster, faceCasters[f], masked ? facePass[f].data() : nullptr,
                       faceClipFromWorld(map, map.faces[f]), face);
            start += uint32_t(texels);
        }
    } catch (...) {
        std::swap(r.schedule, r.depthSchedule);
        throw;
    }
    std::swap(r.schedule, r.depthSchedule);
    map.rendered = wanted;
    return true;
}

float shadowVisibility(const ShadowMap& map, glm::vec3 p, glm::vec3 n) {
    return shadowVisibilityLanes(map, splat(p.x), splat(p.y), splat(p.z), splat(n.x), splat(n.y), splat(n.z))[0];
}

}  // namespace tessera
