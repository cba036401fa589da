#include "shading/phong_shader.h"

#include <bit>
#include <chrono>
#include <stdexcept>

#include "tessera/cpu.h"
#include "simd/kernels.h"

namespace tessera {

namespace {

float maxComponent(const glm::vec3& v) { return std::max({v.x, v.y, v.z}); }

// Distance beyond which a light without range contributes less than epsilon per channel
// (for material coefficients <= 1): the smallest d with c + l*d + q*d^2 >= peak / epsilon.
float reachFor(const Light& light, float epsilon) {
    if (light.type == LightType::Directional) return kInfinity;
    if (light.range > 0) return light.range;
    if (!(epsilon > 0)) return kInfinity;
    const double peak =
        double(maxComponent(light.ambient)) + maxComponent(light.diffuse) + maxComponent(light.specular);
    const double need = peak / epsilon - light.constant;  // l*d + q*d^2 >= need
    if (need <= 0) return 0.0f;
    if (light.quadratic > 0) {
        const double l = light.linear, q = light.quadratic;
        return float((-l + std::sqrt(l * l + 4 * q * need)) / (2 * q));
    }
    if (light.linear > 0) return float(need / light.linear);
    return kInfinity;
}

template <class T>
T wrapCoordinate(T u, Wrap wrap) {
    if (!(u == u)) u = T(0);  // NaN
    switch (wrap) {
        case Wrap::Repeat:
            return u - std::floor(u);
        case Wrap::MirroredRepeat: {
            const T m = u - T(2) * std::floor(u / T(2));  // [0, 2)
            return m < T(1) ? m : T(2) - m;
        }
        case Wrap::ClampToEdge:
            break;
    }
    return std::clamp(u, T(0), T(1));
}

// Callers pass indices of coordinates already reduced by wrapCoordinate, in [-1, size]: those wrap
// without a division (the remainders cost more than the rest of a bilinear fetch).
int wrapIndex(int i, int size, Wrap wrap) {
    switch (wrap) {
        case Wrap::Repeat:
            if (i >= -size && i < 2 * size) return i < 0 ? i + size : i >= size ? i - size : i;
            return ((i % size) + size) % size;
        case Wrap::MirroredRepeat: {
            if (i >= -size && i < 2 * size) return i < 0 ? -1 - i : i >= size ? 2 * size - 1 - i : i;
            const int period = 2 * size, k = ((i % period) + period) % period;
            return k < size ? k : period - 1 - k;
        }
        case Wrap::ClampToEdge:
            break;
    }
    return std::clamp(i, 0, size - 1);
}

template <class T>
glm::vec<4, T> fetchLevel(const Texture& texture, int level, T u, T v, Filter filter) {
    const Texture::Level& l = texture.levels[size_t(level)];
    // u, v are reduced to [0, 1] (or [0, 2) mirrored to [0, 1]) so texel indices stay small.
    const T x = wrapCoordinate(u, texture.wrapS) * T(l.width), y = wrapCoordinate(v, texture.wrapT) * T(l.height);
    auto texel = [&](int i, int j) {
        const glm::vec4& t = l.texels[size_t(wrapIndex(j, l.height, texture.wrapT)) * size_t(l.width) +
                                      size_t(wrapIndex(i, l.width, texture.wrapS))];
        return glm::vec<4, T>(t);
    };
    if (filter == Filter::Nearest) return texel(int(std::floor(x)), int(std::floor(y)));
    const T fx = x - T(0.5), fy = y - T(0.5);
    const T x0 = std::floor(fx), y0 = std::floor(fy);
    const T ax = fx - x0, ay = fy - y0;
    // The two columns and rows, each wrapped once.
    const size_t i0 = size_t(wrapIndex(int(x0), l.width, texture.wrapS)),
                 i1 = size_t(wrapIndex(int(x0) + 1, l.width, texture.wrapS));
    const glm::vec4* row0 = &l.texels[size_t(wrapIndex(int(y0), l.height, texture.wrapT)) * size_t(l.width)];
    const glm::vec4* row1 = &l.texels[size_t(wrapIndex(int(y0) + 1, l.height, texture.wrapT)) * size_t(l.width)];
    using V4 = glm::vec<4, T>;
    return (V4(row0[i0]) * (T(1) - ax) + V4(row0[i1]) * ax) * (T(1) - ay) +
           (V4(row1[i0]) * (T(1) - ax) + V4(row1[i1]) * ax) * ay;
}

}  // namespace

template <class T>
glm::vec<4, T> sampleTexture(const Texture& texture, T u, T v, T dudx, T dvdx, T dudy, T dvdy) {
    if (texture.levels.empty()) return glm::vec<4, T>(T(1));
    const T w = T(texture.levels[0].width), h = T(texture.levels[0].height);
    const T rx = std::sqrt(dudx * dudx * w * w + dvdx * dvdx * h * h);
    const T ry = std::sqrt(dudy * dudy * w * w + dvdy * dvdy * h * h);
    const T rho = std::max(rx, ry);
    const T lod = rho > T(0) ? std::log2(rho) : -std::numeric_limits<T>::infinity();  // NaN rho -> magnify
    if (!(lod > T(0))) return fetchLevel(texture, 0, u, v, texture.magFilter);
    if (!texture.mipmaps) return fetchLevel(texture, 0, u, v, texture.minFilter);
    const int last = int(texture.levels.size()) - 1;
    const T level = std::min(lod, T(last));
    if (texture.mipFilter == Filter::Nearest) {
        const int nearest = std::min(int(std::ceil(level + T(0.5))) - 1, last);  // GL's rounding
        return fetchLevel(texture, std::max(nearest, 0), u, v, texture.minFilter);
    }
    const int lower = int(std::floor(level)), upper = std::min(lower + 1, last);
    const T blend = level - T(lower);
    return fetchLevel(texture, lower, u, v, texture.minFilter) * (T(1) - blend) +
           fetchLevel(texture, upper, u, v, texture.minFilter) * blend;
}
template glm::vec<4, float> sampleTexture<float>(const Texture&, float, float, float, float, float, float);
template glm::vec<4, double> sampleTexture<double>(const Texture&, double, double, double, double, double, double);

void preparePhongFrame(const Scene& scene, std::span<const Light> lights, const Camera& camera, int width, int height,
                       float cullEpsilon, PhongFrame& frame) {
    frame.lights.clear();
    frame.fragmentLights = 0;
    frame.scene = &scene;
    frame.eye = cameraPosition(camera);
    frame.worldFromClip = glm::inverse(clipFromWorld(camera, double(width) / height));
    frame.width = width;
    frame.height = height;
    frame.cullEpsilon = cullEpsilon;
    for (LightType type : {LightType::Directional, LightType::Point, LightType::Spot}) {
        if (type == LightType::Point) frame.firstPoint = uint32_t(frame.lights.size());
        if (type == LightType::Spot) frame.firstSpot = uint32_t(frame.lights.size());
        for (uint32_t source = 0; source < lights.size(); ++source) {
            const Light& light = lights[source];
            if (light.type != type) continue;
            PhongLight p{};
            p.type = type;
            p.source = source;
            const glm::vec3 axis = safeNormalize(glm::dvec3(light.direction));
            for (int c = 0; c < 3; ++c) {
                p.position[c] = light.position[c];
                p.toLight[c] = -axis[c];
                p.spotAxis[c] = axis[c];
                p.ambient[c] = light.ambient[c];
                p.diffuse[c] = light.diffuse[c];
                p.specular[c] = light.specular[c];
            }
            p.constant = light.constant;
            p.linear = light.linear;
            p.quadratic = light.quadratic;
            p.invRange = light.range > 0 ? 1.0f / light.range : 0.0f;
            const double cosInner = std::cos(double(light.innerConeAngle)),
                         cosOuter = std::cos(double(light.outerConeAngle));
            p.cosOuter = float(cosOuter);
            p.spotScale = float(1.0 / std::max(0.001, cosInner - cosOuter));
            p.reach = reachFor(light, cullEpsilon);
            frame.lights.push_back(p);
        }
    }
}

namespace {

// True if the spot light's spot factor is 0 at every point of the box [lo, hi]: the box's bounding
// sphere lies outside the cone, with a margin of 1e-4 in cos(angle) for the fast path's float cd (its
// error is a few 1e-7). Compared in double; NaN or a degenerate light give false.
bool coneMissesBox(const PhongLight& light, const glm::dvec3& lo, const glm::dvec3& hi) {
    constexpr double kCosMargin = 1e-4;
    const glm::dvec3 axis(light.spotAxis[0], light.spotAxis[1], light.spotAxis[2]);
    const glm::dvec3 v = 0.5 * (lo + hi) - glm::dvec3(light.position[0], light.position[1], light.position[2]);
    const double radius = 0.5 * glm::length(hi - lo), distance = glm::length(v);
    // The light outside the sphere (so no point of the box is at the light, where L = N), a unit axis,
    // and a cone of at most 90 degrees (where a fragment at overflowing distance, L = 0, is unlit too).
    if (!(distance > radius && std::abs(glm::length(axis) - 1.0) < 1e-6 && light.cosOuter >= 0.0f)) return false;
    const double cosCentre = std::clamp(glm::dot(v, axis) / distance, -1.0, 1.0);
    const double sinCentre = std::sqrt(1.0 - cosCentre * cosCentre);
    const double sinHalf = radius / distance, cosHalf = std::sqrt(1.0 - sinHalf * sinHalf);
    // The sphere's point nearest the axis is (centre's angle - sphere's angular radius) off it.
    if (!(cosCentre < cosHalf)) return false;  // that angle is <= 0: the sphere holds the axis
    const double cosNearest = cosCentre * cosHalf + sinCentre * sinHalf;
    return cosNearest < double(light.cosOuter) - kCosMargin;
}

}  // namespace

void cullLightsForTile(const PhongFrame& frame, const TileInfo& tile, TileCulling culling, PhongTileLights& out) {
    out.lights.clear();
    const uint32_t count = uint32_t(frame.lights.size());
    const bool cull = culling != TileCulling::Off;
    glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
    if (cull) {
        // World-space bounds of the tile's frustum between its nearest and farthest visible depth.
        for (int corner = 0; corner < 8; ++corner) {
            const double x = (corner & 1) ? tile.x1 : tile.x0, y = (corner & 2) ? tile.y1 : tile.y0;
            const double depth = (corner & 4) ? tile.nearDepth : tile.farDepth;
            const glm::dvec4 clip(2.0 * x / frame.width - 1.0, 1.0 - 2.0 * y / frame.height, depth, 1.0);
            const glm::dvec4 world = frame.worldFromClip * clip;
            const glm::dvec3 p = glm::dvec3(world) / world.w;
            lo = glm::min(lo, p);
            hi = glm::max(hi, p);
        }
        // Slack for the float interpolation of positions and depth.
        const glm::dvec3 slack = 1e-4 * (hi - lo) + 1e-6 * glm::max(glm::abs(lo), glm::abs(hi));
        lo -= slack;
        hi += slack;
    }
    thread_local std::vector<uint32_t> unlit;
    unlit.clear();
    for (uint32_t i = 0; i < count; ++i) {
        if (i == frame.firstPoint) out.pointBegin = uint32_t(out.lights.size());
        if (i == frame.firstSpot) out.spotBegin = uint32_t(out.lights.size());
        const PhongLight& light = frame.lights[i];
        if (cull && light.reach < kInfinity) {
            const glm::dvec3 p(light.position[0], light.position[1], light.position[2]);
            const glm::dvec3 nearest = glm::clamp(p, lo, hi);
            const double reach = light.reach;
            if (!(glm::dot(p - nearest, p - nearest) <= reach * reach)) continue;
        }
        if (culling == TileCulling::ReachAndCones && light.type == LightType::Spot && coneMissesBox(light, lo, hi)) {
            unlit.push_back(i);
            continue;
        }
        out.lights.push_back(i);
    }
    if (frame.firstPoint >= count) out.pointBegin = uint32_t(out.lights.size());
    if (frame.firstSpot >= count) out.spotBegin = uint32_t(out.lights.size());
    out.unlitBegin = uint32_t(out.lights.size());
    out.lights.insert(out.lights.end(), unlit.begin(), unlit.end());
    frame.fragmentLights.fetch_add(uint64_t(tile.visiblePixels) * out.lights.size(), std::memory_order_relaxed);
}

const char* phongIsaName() { return isaName(selectedIsa()); }

namespace {

// A spot light's perspective map (shadow.h) covers its cone whatever the camera sees: the camera only
// decides whether the map is needed. Such a map, once rendered, serves every view (a --views sequence).
bool cameraFreeMap(const Light& light) {
    return light.type == LightType::Spot && light.outerConeAngle <= kMaxPerspectiveCone;
}

// What a light's shadow map is rendered from: the light, the map's size, the view (unless cameraFreeMap),
// and per draw its spans, transform and material (its alpha mode; a MASK one's cutoff, alpha factor and
// base colour texture).
std::vector<uint64_t> shadowKey(const Scene& scene, std::span<const Draw> draws, const Light& light, int size,
                                const Camera& camera, double aspect) {
    std::vector<uint64_t> key;
    const auto add = [&](double v) { key.push_back(std::bit_cast<uint64_t>(v)); };
    const auto addSpan = [&](auto span) {
        key.push_back(uint64_t(reinterpret_cast<uintptr_t>(span.data())));
        key.push_back(span.size());
    };
    key.push_back(uint64_t(light.type));
    for (int c = 0; c < 3; ++c) add(light.position[c]), add(light.direction[c]);
    add(light.range), add(light.innerConeAngle), add(light.outerConeAngle);
    key.push_back(uint64_t(size));
    key.push_back(scene.rig.poses);  // a pose rewrites vertices under the same spans
    if (!cameraFreeMap(light)) {
        for (int c = 0; c < 4; ++c)
            for (int r = 0; r < 4; ++r) add(camera.worldFromView[c][r]);
        add(camera.yfov), add(camera.znear), add(camera.zfar), add(aspect);
    }
    for (const Draw& d : draws) {
        addSpan(d.mesh.positions), addSpan(d.mesh.indices), addSpan(d.mesh.uvs), addSpan(d.mesh.uvs1);
        addSpan(d.mesh.colors);
        for (int c = 0; c < 4; ++c)
            for (int r = 0; r < 4; ++r) add(d.worldFromModel[c][r]);
        key.push_back(d.material);
        if (d.material < scene.materials.size()) {
            const Material& m = scene.materials[d.material];
            key.push_back(uint64_t(m.alphaMode));
            if (m.alphaMode == AlphaMode::Mask) {  // what its alpha test reads (a texture's texels are not compared)
                add(m.alphaCutoff), add(m.baseColor.w);
                const TextureRef& t = m.baseColorTexture;
                key.push_back(uint64_t(int64_t(t.index))), key.push_back(t.texCoord);
                for (int c = 0; c < 3; ++c) add(t.transform[c][0]), add(t.transform[c][1]);
            }
        }
    }
    return key;
}

// Sets the shadow of each light of frame that casts one (options.shadows): a map on the fast path (kept from
// an earlier frame where shadowKey is unchanged), rays for the reference.
void prepareShadows(Renderer& renderer, const Scene& scene, std::span<const Draw> draws, std::span<const Light> lights,
                    const Camera& camera, double aspect, const PhongOptions& options, PhongFrame& frame,
                    ShadowRays& rays, RenderStats& stats) {
    const auto casts = [&](const Light& l) {
        return options.shadows == Shadows::All || (options.shadows == Shadows::PerLight && l.castsShadows);
    };
    if (std::none_of(lights.begin(), lights.end(), casts)) return;
    const auto start = std::chrono::steady_clock::now();
    if (options.reference) {
        buildShadowRays(scene, draws, rays);
        for (PhongLight& p : frame.lights)
            if (casts(lights[p.source])) p.shadowRays = &rays;
    } else {
        RendererState& r = renderer.state();
        r.shadowMaps.resize(lights.size());
        r.shadowKeys.resize(lights.size());
        for (PhongLight& p : frame.lights) {
            const Light& light = lights[p.source];
            if (!casts(light)) continue;
            ShadowMap& map = r.shadowMaps[p.source];
            std::vector<uint64_t> key = shadowKey(scene, draws, light, options.shadowMapSize, camera, aspect);
            // (A camera-free map that a view found not needed is looked at again for the next view.)
            if (options.keepShadowMaps && key == r.shadowKeys[p.source] && (map.rendered || !cameraFreeMap(light))) {
                stats.shadowMapsKept += map.rendered != 0;
            } else {
                r.shadowKeys[p.source].clear();  // (until the map is whole)
                renderShadowMap(renderer, scene, draws, light, camera, aspect, options.shadowMapSize, map);
                r.shadowKeys[p.source] = std::move(key);
                stats.shadowMapsRendered += map.rendered != 0;
            }
            if (map.rendered) p.shadowMap = &map;
        }
    }
    stats.shadowMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

PhongStats renderPhong(Renderer& renderer, const Scene& scene, std::span<const Draw> draws, const Camera& camera,
                       const PhongOptions& options, Framebuffer& target) {
    const std::vector<Light> lights = frameLights(scene, camera, options.lights);
    PhongFrame frame;
    preparePhongFrame(scene, lights, camera, target.width, target.height, options.cullEpsilon, frame);
    ShadowRays rays;
    RenderStats shadowStats;
    prepareShadows(renderer, scene, draws, lights, camera, double(target.width) / target.height, options, frame, rays,
                   shadowStats);
    // The textured shader when anything varies over a material: a texture, or COLOR_0.
    bool textured = false;
    for (const Material& m : scene.materials) textured |= m.baseColorTexture.index >= 0 || hasSurfaceMaps(m);
    for (const Draw& d : draws) textured |= !d.mesh.colors.empty();
    if (options.reference) {
        // Double precision everywhere; culling only where it is exact (range) or what epsilon allows.
        auto run = [&]<bool kTextured>() {
            PhongShader<double, kTextured, true, PowMode::Libm, RsqrtMode::Exact> shader;
            shader.frame = &frame;
            shader.cullLights = options.cullLights;
            render(renderer, camera, draws, shader, target);
        };
        if (textured)
            run.template operator()<true>();
        else
            run.template operator()<false>();
    } else {
        kernels().renderPhong(renderer, frame, draws, camera, options, textured, target);
    }
    RenderStats& stats = renderer.state().stats;
    stats.shadowMs = shadowStats.shadowMs;
    stats.shadowMapsRendered = shadowStats.shadowMapsRendered;
    stats.shadowMapsKept = shadowStats.shadowMapsKept;
    return {frame.fragmentLights.load()};
}

}  // namespace tessera
