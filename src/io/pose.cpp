// Posing a scene (scene.h's poseScene), on the CPU once per frame before the pipeline: the animation's
// channels set node transforms and morph weights, world matrices follow the hierarchy, and every deformer
// rewrites its instance's vertices (morph targets, then linear blend skinning). The pipeline then draws
// the result as it draws any scene. A scene without a rig is not touched.
#include "io/pose.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace tessera {
namespace pose {

glm::dmat4 localMatrix(const Node& n) {
    if (n.hasMatrix) return n.matrix;
    const glm::dvec3 t = n.translation, s = n.scale;
    const double x = n.rotation.x, y = n.rotation.y, z = n.rotation.z, w = n.rotation.w;
    glm::dmat4 m(1.0);  // m[column][row] = T * R * S
    m[0] = glm::dvec4(1 - 2 * (y * y + z * z), 2 * (x * y + z * w), 2 * (x * z - y * w), 0) * s.x;
    m[1] = glm::dvec4(2 * (x * y - z * w), 1 - 2 * (x * x + z * z), 2 * (y * z + x * w), 0) * s.y;
    m[2] = glm::dvec4(2 * (x * z + y * w), 2 * (y * z - x * w), 1 - 2 * (x * x + y * y), 0) * s.z;
    m[3] = glm::dvec4(t, 1);
    return m;
}

Placement placeLight(Light& light, const glm::dmat4& world) {
    Placement result;
    const glm::vec3 position(world[3]);  // finite in double, yet maybe not in float (found by fuzz_render)
    result.positionFinite = std::isfinite(position.x) && std::isfinite(position.y) && std::isfinite(position.z);
    if (result.positionFinite) light.position = position;
    const glm::dvec3 dir = -glm::dvec3(world[2]);  // world 3x3 (scale included) * (0, 0, -1)
    const double len = glm::length(dir);
    if (len > 0 && std::isfinite(len)) {
        light.direction = glm::vec3(dir / len);
    } else {
        light.direction = glm::vec3(0, 0, -1);
        result.directionDegenerate = true;
    }
    return result;
}

namespace {

// q / |q| in place; false (q untouched) when q has no direction.
bool normalize4(double* q) {
    const double len = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (!(len > 0) || !std::isfinite(len)) return false;
    for (int c = 0; c < 4; ++c) q[c] /= len;
    return true;
}

}  // namespace

void sample(const AnimationSampler& s, double t, size_t width, bool rotation, double* out) {
    const std::vector<float>& times = s.times;
    const bool cubic = s.interpolation == Interpolation::CubicSpline;
    const size_t stride = cubic ? 3 * width : width;  // floats per key
    const size_t offset = cubic ? width : 0;          // where a key's value starts (after its in-tangent)
    const auto value = [&](size_t key, size_t c) { return double(s.values[key * stride + offset + c]); };
    const auto copyKey = [&](size_t key) {
        for (size_t c = 0; c < width; ++c) out[c] = value(key, c);
    };
    const size_t n = times.size();
    if (n == 1 || !(t > times[0])) return copyKey(0);
    if (t >= times[n - 1]) return copyKey(n - 1);
    // times[k] <= t < times[k + 1]
    const size_t k = size_t(std::upper_bound(times.begin(), times.end(), t,
                                             [](double a, float b) { return a < double(b); }) -
                            times.begin()) - 1;
    const double t0 = times[k], td = double(times[k + 1]) - t0, u = (t - t0) / td;
    switch (s.interpolation) {
        case Interpolation::Step:
            return copyKey(k);
        case Interpolation::Linear:
            if (!rotation) {
                for (size_t c = 0; c < width; ++c) out[c] = value(k, c) + u * (value(k + 1, c) - value(k, c));
                return;
            } else {
                double dot = 0;
                for (size_t c = 0; c < 4; ++c) dot += value(k, c) * value(k + 1, c);
                const double sign = dot < 0 ? -1.0 : 1.0;  // the shorter arc: q and -q are one rotation
                dot *= sign;
                double a = 1 - u, b = u;
                if (dot < 0.9995) {  // else nearly parallel: sin(theta) ~ 0, and lerp is as exact
                    const double theta = std::acos(std::min(dot, 1.0)), st = std::sin(theta);
                    a = std::sin((1 - u) * theta) / st;
                    b = std::sin(u * theta) / st;
                }
                for (size_t c = 0; c < 4; ++c) out[c] = a * value(k, c) + sign * b * value(k + 1, c);
                if (!normalize4(out)) copyKey(k);
                return;
            }
        case Interpolation::CubicSpline: {
            const double u2 = u * u, u3 = u2 * u;
            const double h00 = 2 * u3 - 3 * u2 + 1, h10 = u3 - 2 * u2 + u, h01 = -2 * u3 + 3 * u2, h11 = u3 - u2;
            for (size_t c = 0; c < width; ++c) {
                const double outTangent = s.values[k * stride + 2 * width + c];  // b_k
                const double inTangent = s.values[(k + 1) * stride + c];         // a_k+1
                out[c] = h00 * value(k, c) + td * h10 * outTangent + h01 * value(k + 1, c) + td * h11 * inTangent;
            }
            if (rotation && !normalize4(out)) copyKey(k);  // a zero quaternion: the key before
            return;
        }
    }
}

}  // namespace pose

namespace {

bool finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

bool finite(const glm::mat4& m) {
    for (int c = 0; c < 4; ++c)
        if (!finite(glm::vec3(m[c])) || !std::isfinite(m[c][3])) return false;
    return true;
}

// The matrix of a node whose pose is beyond float range: every vertex at the origin, so it covers no pixel.
glm::mat4 collapsed() {
    glm::mat4 m(0.0f);
    m[3][3] = 1.0f;
    return m;
}

void setNodes(Rig& rig, double time, const Animation& animation) {
    double v[4];
    for (const AnimationChannel& c : animation.channels) {
        Node& n = rig.posed[c.node];
        const AnimationSampler& s = animation.samplers[c.sampler];
        switch (c.path) {
            case AnimationPath::Translation:
                pose::sample(s, time, 3, false, v);
                n.translation = {v[0], v[1], v[2]};
                break;
            case AnimationPath::Rotation:
                pose::sample(s, time, 4, true, v);
                n.rotation = glm::dquat(v[3], v[0], v[1], v[2]);
                break;
            case AnimationPath::Scale:
                pose::sample(s, time, 3, false, v);
                n.scale = {v[0], v[1], v[2]};
                break;
            case AnimationPath::Weights:
                rig.sampled.resize(n.weights.size());
                pose::sample(s, time, n.weights.size(), false, rig.sampled.data());
                for (size_t k = 0; k < n.weights.size(); ++k) n.weights[k] = float(rig.sampled[k]);
                break;
        }
    }
}

// Writes d's instance's vertices: the bind pose plus its node's weighted morph targets, then skinned.
void deform(Scene& scene, const Deformer& d) {
    Rig& rig = scene.rig;
    Instance& inst = scene.instances[d.instance];
    const Geometry& bind = scene.geometries[d.bind];
    Geometry& out = scene.geometries[inst.geometry];
    std::copy(bind.positions.begin(), bind.positions.end(), out.positions.begin());
    std::copy(bind.normals.begin(), bind.normals.end(), out.normals.begin());
    std::copy(bind.tangents.begin(), bind.tangents.end(), out.tangents.begin());
    const std::vector<float>& weights = rig.posed[inst.node].weights;
    for (size_t k = 0; k < bind.targets.size() && k < weights.size(); ++k) {
        const float w = weights[k];
        if (w == 0) continue;  // the common case of a face rig: most targets are off
        const MorphTarget& t = bind.targets[k];
        for (size_t i = 0; i < t.positions.size(); ++i) out.positions[i] += w * t.positions[i];
        for (size_t i = 0; i < t.normals.size(); ++i) out.normals[i] += w * t.normals[i];
        for (size_t i = 0; i < t.tangents.size(); ++i) out.tangents[i] += glm::vec4(w * t.tangents[i], 0.0f);
    }
    if (d.skin >= 0) {
        const Skin& skin = rig.skins[size_t(d.skin)];
        rig.joints.resize(skin.joints.size());
        bool ok = true;
        for (size_t j = 0; j < skin.joints.size(); ++j) {
            rig.joints[j] = glm::mat4(rig.world[skin.joints[j]] * skin.inverseBind[j]);
            ok = ok && finite(rig.joints[j]);
        }
        inst.worldFromModel = ok ? glm::mat4(1.0f) : collapsed();  // joint matrices take the vertices to world space
        if (!ok) return;
        const glm::mat4* joints = rig.joints.data();
        for (size_t i = 0; i < out.positions.size(); ++i) {
            const glm::u16vec4 j = bind.joints[i];
            const glm::vec4 w = bind.weights[i];
            const glm::mat4 m = w.x * joints[j.x] + w.y * joints[j.y] + w.z * joints[j.z] + w.w * joints[j.w];
            out.positions[i] = glm::vec3(m * glm::vec4(out.positions[i], 1.0f));
            const glm::mat3 a(m);
            if (!out.normals.empty()) {
                // The cofactor matrix: det(a) * inverse-transpose(a), defined even where a is singular.
                const glm::mat3 cofactor(glm::cross(a[1], a[2]), glm::cross(a[2], a[0]), glm::cross(a[0], a[1]));
                const float sign = glm::dot(a[0], cofactor[0]) < 0 ? -1.0f : 1.0f;
                out.normals[i] = sign * (cofactor * out.normals[i]);
            }
            if (!out.tangents.empty()) out.tangents[i] = glm::vec4(a * glm::vec3(out.tangents[i]), out.tangents[i].w);
        }
    }
    bool ok = true;
    for (const glm::vec3& p : out.positions) ok = ok && finite(p);
    if (!ok) std::fill(out.positions.begin(), out.positions.end(), glm::vec3(0.0f));  // covers no pixel
}

}  // namespace

void poseScene(Scene& scene, std::optional<double> time, size_t animation) {
    Rig& rig = scene.rig;
    if (time && !std::isfinite(*time)) throw std::invalid_argument("poseScene: the time is not finite");
    if (time && animation >= rig.animations.size())
        throw std::invalid_argument("poseScene: animation " + std::to_string(animation) + " does not exist (" +
                                    scene.name + " has " + std::to_string(rig.animations.size()) + ")");
    if (rig.empty()) return;
    ++rig.poses;
    rig.posed = rig.nodes;  // element-wise: the weights' capacity is reused
    if (time) setNodes(rig, *time, rig.animations[animation]);
    rig.world.resize(rig.nodes.size());
    for (const uint32_t i : rig.order) {
        const int32_t parent = rig.posed[i].parent;
        rig.world[i] = (parent < 0 ? glm::dmat4(1.0) : rig.world[size_t(parent)]) * pose::localMatrix(rig.posed[i]);
    }
    for (Instance& inst : scene.instances) {
        const glm::mat4 m(rig.world[inst.node]);
        inst.worldFromModel = finite(m) ? m : collapsed();
    }
    for (size_t i = 0; i < scene.lights.size() && i < rig.lightNodes.size(); ++i)
        pose::placeLight(scene.lights[i], rig.world[rig.lightNodes[i]]);  // beyond float range: stays where it was
    if (scene.camera && rig.cameraNode >= 0) {
        const glm::dmat4& w = rig.world[size_t(rig.cameraNode)];
        if (finite(glm::mat4(w))) scene.camera->worldFromView = w;
    }
    for (const Deformer& d : rig.deformers) deform(scene, d);
}

}  // namespace tessera
