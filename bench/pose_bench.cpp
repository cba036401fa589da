// Posing benchmarks: tessera::poseScene of a skinned and of a morphed grid mesh, what a frame of an
// animated scene costs on the CPU before the pipeline (one thread: posing is not parallel).
//
// Pose/skinned/<vertices>: a grid skinned to a chain of 16 joints, four non-zero weights per vertex,
//   every joint's rotation animated (LINEAR, slerp); positions and normals are blended.
// Pose/morphed/<vertices>: the grid with 8 morph targets of POSITION and NORMAL, all 8 weights animated.
// Counter: Mverts, million vertices posed per second (1000 / Mverts = ns per vertex).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <random>

#include "tessera/scene.h"

namespace {

using namespace tessera;

constexpr int kJoints = 16, kTargets = 8;

// An n x n grid in the XY plane, drawn by one instance of its own geometry (geometries[1]) deformed
// from the bind pose (geometries[0]).
Scene grid(int n) {
    Scene s;
    Geometry g;
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            g.positions.push_back({float(x) / float(n - 1) * kJoints, float(y) / float(n - 1), 0});
            g.normals.push_back({0, 0, 1});
        }
    for (int y = 0; y + 1 < n; ++y)
        for (int x = 0; x + 1 < n; ++x) {
            const uint32_t i = uint32_t(y * n + x);
            g.indices.insert(g.indices.end(), {i, i + 1, i + uint32_t(n) + 1, i, i + uint32_t(n) + 1, i + uint32_t(n)});
        }
    s.geometries.push_back(g);
    s.geometries.push_back(g);
    s.instances.push_back({1, 0, glm::mat4(1.0f), 0});
    s.materials.push_back({});
    return s;
}

Scene skinned(int n) {
    Scene s = grid(n);
    Geometry& g = s.geometries[0];
    std::mt19937 rng(1);
    for (const glm::vec3& p : g.positions) {
        const int j = std::min(int(p.x), kJoints - 4);
        std::uniform_real_distribution<float> u(0.1f, 1.0f);
        glm::vec4 w(u(rng), u(rng), u(rng), u(rng));
        w /= w.x + w.y + w.z + w.w;
        g.joints.push_back(glm::u16vec4(j, j + 1, j + 2, j + 3));
        g.weights.push_back(w);
    }
    Rig& rig = s.rig;
    rig.nodes.resize(kJoints + 1);  // nodes[0] draws the mesh; joint j is nodes[j + 1], a chain along +X
    Skin skin;
    Animation a;
    for (int j = 0; j < kJoints; ++j) {
        Node& joint = rig.nodes[size_t(j) + 1];
        joint.parent = j == 0 ? -1 : j;
        joint.translation = {j == 0 ? 0.0 : 1.0, 0, 0};
        skin.joints.push_back(uint32_t(j + 1));
        glm::dmat4 ibm(1.0);
        ibm[3] = {-double(j), 0, 0, 1};
        skin.inverseBind.push_back(ibm);
        AnimationSampler sampler;
        sampler.times = {0, 1};
        const float h = std::sin(0.1f), c = std::cos(0.1f);
        sampler.values = {0, 0, 0, 1, 0, h, 0, c};
        a.samplers.push_back(sampler);
        a.channels.push_back({uint32_t(j), uint32_t(j + 1), AnimationPath::Rotation});
    }
    a.end = 1;
    for (uint32_t i = 0; i <= kJoints; ++i) rig.order.push_back(i);
    rig.skins.push_back(skin);
    rig.animations.push_back(a);
    rig.deformers.push_back({0, 0, 0});
    return s;
}

Scene morphed(int n) {
    Scene s = grid(n);
    Geometry& g = s.geometries[0];
    for (int t = 0; t < kTargets; ++t) {
        MorphTarget target;
        for (const glm::vec3& p : g.positions) {
            target.positions.push_back({0, 0, std::sin(p.x * float(t + 1))});
            target.normals.push_back({0.1f * float(t), 0, 0});
        }
        g.targets.push_back(target);
    }
    Rig& rig = s.rig;
    rig.nodes.resize(1);
    rig.nodes[0].weights.assign(kTargets, 0.0f);
    rig.order = {0};
    Animation a;
    AnimationSampler sampler;
    sampler.times = {0, 1};
    sampler.values.assign(2 * kTargets, 0.5f);
    for (int t = 0; t < kTargets; ++t) sampler.values[size_t(kTargets + t)] = 1.0f / float(t + 1);
    a.samplers.push_back(sampler);
    a.channels.push_back({0, 0, AnimationPath::Weights});
    a.end = 1;
    rig.animations.push_back(a);
    rig.deformers.push_back({0, 0, -1});
    return s;
}

template <Scene (*Make)(int)>
void pose(benchmark::State& state) {
    const int n = int(state.range(0));
    Scene s = Make(n);
    double t = 0;
    for (auto _ : state) {
        poseScene(s, t);
        t = t < 1 ? t + 0.01 : 0;
        benchmark::DoNotOptimize(s.geometries[1].positions.data());
    }
    const double vertices = double(n) * n;
    state.counters["Mverts"] =
        benchmark::Counter(vertices * double(state.iterations()) / 1e6, benchmark::Counter::kIsRate);
}

BENCHMARK(pose<skinned>)->Name("Pose/skinned")->Arg(64)->Arg(256)->Arg(1024)->Unit(benchmark::kMillisecond);
BENCHMARK(pose<morphed>)->Name("Pose/morphed")->Arg(64)->Arg(256)->Arg(1024)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
