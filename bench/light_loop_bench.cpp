// Micro-benchmarks of the per-fragment light loop: tessera::shadePhong on VFloat batches (16 lanes,
// one 4x4 block) of synthetic fragments, one core, no rasterization.
//
// This file is compiled three times (bench/CMakeLists.txt):
//   - for AVX-512 and for AVX2 by tessera_add_isa_objects, which defines TESSERA_ISA_NAMESPACE
//     (bench_avx512, bench_avx2): the kernels are templates, so they take the instruction set of the
//     translation unit that instantiates them. These objects hold only the timed loops (one function
//     per variant); nothing in them runs unless main has checked the CPU.
//   - with the default flags: scenes, lights, fragments, counters, registration (only for
//     instruction sets the CPU has) and main.
//
// Benchmark names: LightLoop/<isa>/<lights>/<variant>/lights:<N>
//   lights:  directional | point | spot | mix (round-robin directional, point, spot)
//   variant: spec_<pow>_<rsqrt> (the specialized per-type loops) or generic_poly6_newton (one loop
//            that tests the light type per light; built with the default math only in the library)
// Counters: time_per_frag_light (seconds per fragment and light, shown as e.g. "2.4ns"; it includes
//           the per-fragment work, normalizations and final sum, divided by N) and frag_lights
//           (fragment-lights per second, printed "424M/s"; the same name in frame_bench.cpp). Both use
//           CPU time, which a busy machine inflates less.
#ifdef TESSERA_ISA_NAMESPACE  // before any header defines a default: only the per-ISA copies set it
#define TESSERA_LIGHT_LOOP_KERNELS 1
#endif
#include <benchmark/benchmark.h>

#include <cstdint>
#include <vector>

#include "shading/phong_shader.h"

namespace lightloop {

inline constexpr int kBatches = 32;  // 32 x 16 fragments per iteration: 12 KiB of inputs, in L1
inline constexpr int kLanes = tessera::kBatchLanes;

// The synthetic fragments, structure of arrays per batch (filled by the main translation unit).
struct Fragments {
    alignas(64) float position[kBatches][3][kLanes];
    alignas(64) float normal[kBatches][3][kLanes];  // not normalized, lengths vary
    float face[kBatches][3];                        // unit geometric normal per batch
};

// One light setup: a scene, its prepared frame and the (unculled) tile light list.
struct Fixture {
    const tessera::PhongFrame* frame = nullptr;
    const tessera::Material* material = nullptr;
    const tessera::PhongTileLights* tile = nullptr;
    const Fragments* fragments = nullptr;
    int lights = 0;
    bool flushDenormals = true;  // FTZ/DAZ as on the render threads; false measures what it saves
};

using RunFn = void (*)(benchmark::State&, const Fixture&);

struct Variant {
    const char* name;
    RunFn run;
};

// Defined in the main object, called from the kernel objects (keeps std::map and the like out of them).
void setCounters(benchmark::State& state, const Fixture& fixture);

}  // namespace lightloop

#if defined(TESSERA_LIGHT_LOOP_KERNELS)

#include <cstring>
#include <optional>

namespace TESSERA_ISA_NAMESPACE {

using tessera::PowMode;
using tessera::RsqrtMode;
using tessera::Vec3;
using tessera::VFloat;

namespace {

VFloat load(const float* p) {
    VFloat v;
    std::memcpy(&v, p, sizeof v);
    return v;
}

template <bool kSpecialized, PowMode P, RsqrtMode R>
void run(benchmark::State& state, const lightloop::Fixture& fx) {
    std::optional<tessera::DenormalsAreZero> ftz;
    if (fx.flushDenormals) ftz.emplace();  // as on the render threads
    using lightloop::kBatches;
    const lightloop::Fragments& f = *fx.fragments;
    // Each 16-fragment batch is kSteps SIMD steps of the ISA's native width, as in PhongShader::shade.
    constexpr int kSteps = lightloop::kLanes / tessera::kSimdLanes;
    Vec3<VFloat> pos[kBatches][kSteps], nrm[kBatches][kSteps], face[kBatches];
    for (int b = 0; b < kBatches; ++b) {
        for (int s = 0; s < kSteps; ++s) {
            const int o = s * tessera::kSimdLanes;
            pos[b][s] = {load(f.position[b][0] + o), load(f.position[b][1] + o), load(f.position[b][2] + o)};
            nrm[b][s] = {load(f.normal[b][0] + o), load(f.normal[b][1] + o), load(f.normal[b][2] + o)};
        }
        face[b] = {tessera::splat(f.face[b][0]), tessera::splat(f.face[b][1]), tessera::splat(f.face[b][2])};
    }
    const Vec3<VFloat> tex{tessera::splat(1.0f), tessera::splat(1.0f), tessera::splat(1.0f)};
    // The inputs escape: the compiler must assume they (and the lights) change between iterations.
    benchmark::DoNotOptimize(pos);
    benchmark::DoNotOptimize(nrm);
    benchmark::DoNotOptimize(face);
    for (auto _ : state) {
        for (int b = 0; b < kBatches; ++b) {
            for (int s = 0; s < kSteps; ++s) {
                Vec3<VFloat> c = tessera::shadePhong<kSpecialized, P, R>(
                    *fx.frame, *fx.material, *fx.tile, pos[b][s], nrm[b][s], [&] { return face[b]; }, tessera::VInt{},
                    tex);
                benchmark::DoNotOptimize(c);
            }
        }
        benchmark::ClobberMemory();
    }
    lightloop::setCounters(state, fx);
}

}  // namespace

// The variants this instruction set offers; the list ends with {nullptr, nullptr}.
const lightloop::Variant* lightLoopVariants() {
    static constexpr lightloop::Variant kVariants[] = {
        {"spec_poly6_newton", &run<true, PowMode::Poly6, RsqrtMode::Newton>},  // the renderer's default
        {"generic_poly6_newton", &run<false, PowMode::Poly6, RsqrtMode::Newton>},
        {"spec_poly6_exact", &run<true, PowMode::Poly6, RsqrtMode::Exact>},
        {"spec_libm_exact", &run<true, PowMode::Libm, RsqrtMode::Exact>},
        {"spec_poly4_exact", &run<true, PowMode::Poly4, RsqrtMode::Exact>},
        {"spec_poly2_exact", &run<true, PowMode::Poly2, RsqrtMode::Exact>},
        {"spec_libm_newton", &run<true, PowMode::Libm, RsqrtMode::Newton>},
        {"spec_poly4_newton", &run<true, PowMode::Poly4, RsqrtMode::Newton>},
        {"spec_poly2_newton", &run<true, PowMode::Poly2, RsqrtMode::Newton>},
        {"spec_libm_fast", &run<true, PowMode::Libm, RsqrtMode::Fast>},
        {"spec_poly6_fast", &run<true, PowMode::Poly6, RsqrtMode::Fast>},
        {"spec_poly4_fast", &run<true, PowMode::Poly4, RsqrtMode::Fast>},
        {"spec_poly2_fast", &run<true, PowMode::Poly2, RsqrtMode::Fast>},
        {nullptr, nullptr},
    };
    return kVariants;
}

}  // namespace TESSERA_ISA_NAMESPACE

#else  // the main copy

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "tessera/cpu.h"

#include "tessera/scene.h"

namespace bench_avx512 {
const lightloop::Variant* lightLoopVariants();
}
namespace bench_avx2 {
const lightloop::Variant* lightLoopVariants();
}

namespace lightloop {

void setCounters(benchmark::State& state, const Fixture& fx) {
    const double perIteration = double(kBatches) * kLanes * fx.lights;  // fragment-lights
    using C = benchmark::Counter;
    // Fragment-lights per second of CPU time (console: "frag_lights=412M/s": the rate flag appends "/s").
    state.counters["frag_lights"] = C(perIteration, C::kIsIterationInvariantRate);
    // Its inverse: seconds per fragment-light (console: "2.43ns"; JSON/CSV: seconds, e.g. 2.43e-09).
    state.counters["time_per_frag_light"] = C(perIteration, C::kIsIterationInvariantRate | C::kInvert);
}

namespace {

// Deterministic uniform numbers in [lo, hi).
struct Random {
    uint64_t state = 0x9e3779b97f4a7c15ull;
    float operator()(float lo, float hi) {
        state = state * 6364136223846793005ull + 1442695040888963407ull;
        return lo + (hi - lo) * float(double(state >> 40) / double(1ull << 24));
    }
};

enum class Kind { Directional, Point, Spot, Mix };
const char* kindName(Kind k) {
    switch (k) {
        case Kind::Directional:
            return "directional";
        case Kind::Point:
            return "point";
        case Kind::Spot:
            return "spot";
        case Kind::Mix:
            return "mix";
    }
    return "?";
}

// A surface patch around the origin, facing +Z, seen from (0, 0, 5); every lane differs.
Fragments makeFragments() {
    Fragments f{};
    Random rnd;
    for (int b = 0; b < kBatches; ++b) {
        const float bx = rnd(-2.0f, 2.0f), by = rnd(-2.0f, 2.0f);
        for (int lane = 0; lane < kLanes; ++lane) {
            f.position[b][0][lane] = bx + 0.01f * float(lane & 3) + rnd(0.0f, 0.001f);
            f.position[b][1][lane] = by + 0.01f * float(lane >> 2) + rnd(0.0f, 0.001f);
            f.position[b][2][lane] = rnd(-0.2f, 0.2f);
            const float len = rnd(0.7f, 1.3f);  // interpolated normals are not unit
            f.normal[b][0][lane] = len * rnd(-0.3f, 0.3f);
            f.normal[b][1][lane] = len * rnd(-0.3f, 0.3f);
            f.normal[b][2][lane] = len;
        }
        f.face[b][0] = 0.0f;
        f.face[b][1] = 0.0f;
        f.face[b][2] = 1.0f;
    }
    return f;
}

// Lights above the patch (z in [1, 3]) so that N.L > 0 on most lanes and the specular path runs;
// no range: nothing is culled and the window term is not evaluated.
tessera::Light makeLight(tessera::LightType type, Random& rnd) {
    tessera::Light l;
    l.type = type;
    l.position = {rnd(-3.0f, 3.0f), rnd(-3.0f, 3.0f), rnd(1.0f, 3.0f)};
    const glm::vec3 target{rnd(-1.0f, 1.0f), rnd(-1.0f, 1.0f), 0.0f};
    l.direction = glm::normalize(target - l.position);
    const glm::vec3 color{rnd(0.2f, 1.0f), rnd(0.2f, 1.0f), rnd(0.2f, 1.0f)};
    l.ambient = 0.1f * color;
    l.diffuse = color;
    l.specular = color;
    l.constant = 1.0f;
    l.linear = 0.1f;
    l.quadratic = 0.5f;
    l.range = 0.0f;
    l.innerConeAngle = 0.3f;
    l.outerConeAngle = 0.6f;
    return l;
}

struct Setup {
    tessera::Scene scene;
    tessera::PhongFrame frame;
    tessera::PhongTileLights tile;
    Fixture fixture;
};

// Not an integer: the pow polynomials of each variant run. An integer shininess takes powInteger
// (phong.h) in every polynomial variant; the IntegerShininess/ benchmarks measure that path.
inline constexpr float kShininess = 32.5f;

std::unique_ptr<Setup> makeSetup(Kind kind, int count, const Fragments& fragments, float shininess = kShininess) {
    auto s = std::make_unique<Setup>();
    Random rnd;
    rnd.state += uint64_t(count) * 7919u + uint64_t(kind);
    tessera::Material m;
    m.ambient = {0.8f, 0.7f, 0.6f};
    m.diffuse = {0.8f, 0.7f, 0.6f};
    m.specular = {0.5f, 0.5f, 0.5f};
    m.shininess = shininess;
    s->scene.name = "light-loop";
    s->scene.materials.push_back(m);
    for (int i = 0; i < count; ++i) {
        const tessera::LightType type = kind == Kind::Directional ? tessera::LightType::Directional
                                        : kind == Kind::Point     ? tessera::LightType::Point
                                        : kind == Kind::Spot      ? tessera::LightType::Spot
                                                                  : tessera::LightType(i % 3);
        s->scene.lights.push_back(makeLight(type, rnd));
    }
    const int width = 1920, height = 1080;
    const tessera::Camera camera =
        tessera::lookAt({0.0, 0.0, 5.0}, {0.0, 0.0, 0.0}, {0.0, 1.0, 0.0}, 0.7853981633974483, 0.1, tessera::kInfinity);
    tessera::preparePhongFrame(s->scene, s->scene.lights, camera, width, height, 0.0f, s->frame);
    tessera::TileInfo info{};
    info.x0 = 0;
    info.y0 = 0;
    info.x1 = tessera::kTileSize;
    info.y1 = tessera::kTileSize;
    info.visiblePixels = tessera::kTileSize * tessera::kTileSize;
    info.empty = false;
    tessera::cullLightsForTile(s->frame, info, tessera::TileCulling::Off, s->tile);
    s->fixture = {&s->frame, &s->scene.materials[0], &s->tile, &fragments, count};
    return s;
}

void registerIsa(const char* isa, const Variant* variants, const Fragments& fragments,
                 std::vector<std::unique_ptr<Setup>>& setups) {
    for (Kind kind : {Kind::Directional, Kind::Point, Kind::Spot, Kind::Mix}) {
        for (int count : {1, 4, 16, 64, 256, 1024}) {
            setups.push_back(makeSetup(kind, count, fragments));
            const Fixture* fx = &setups.back()->fixture;
            if (int(fx->tile->lights.size()) != count) {
                std::fprintf(stderr, "light_loop_bench: expected %d lights in the tile list, got %zu\n", count,
                             fx->tile->lights.size());
                std::exit(1);
            }
            for (const Variant* v = variants; v->name; ++v) {
                const std::string name = std::string("LightLoop/") + isa + "/" + kindName(kind) + "/" + v->name +
                                         "/lights:" + std::to_string(count);
                const RunFn run = v->run;
                benchmark::RegisterBenchmark(name.c_str(), [run, fx](benchmark::State& st) { run(st, *fx); });
            }
        }
    }
    // Integer shininess (most Phong materials): x^32 by five squarings instead of log2 and exp2.
    for (int count : {64, 256}) {
        setups.push_back(makeSetup(Kind::Point, count, fragments, 32.0f));
        const Fixture* fx = &setups.back()->fixture;
        for (const Variant* v = variants; v->name; ++v) {
            if (std::string(v->name) != "spec_poly6_newton") continue;
            const std::string name = std::string("IntegerShininess/") + isa + "/point/" + v->name +
                                     "/shininess:32/lights:" + std::to_string(count);
            const RunFn run = v->run;
            benchmark::RegisterBenchmark(name.c_str(), [run, fx](benchmark::State& st) { run(st, *fx); });
        }
    }
    // Denormals: shininess 1e4 drives pow's results through the denormal range; with flush-to-zero
    // off, any denormal arithmetic shows up as a slowdown against shininess 32.5.
    for (float shininess : {kShininess, 1e4f}) {  // 1e4 = 10000 is an integer beyond 256: the polynomials run
        for (bool ftz : {true, false}) {
            setups.push_back(makeSetup(Kind::Point, 64, fragments, shininess));
            setups.back()->fixture.flushDenormals = ftz;
            const Fixture* fx = &setups.back()->fixture;
            for (const Variant* v = variants; v->name; ++v) {
                if (std::string(v->name) != "spec_poly6_newton" && std::string(v->name) != "spec_libm_exact") continue;
                const std::string name = std::string("Denormals/") + isa + "/point/" + v->name +
                                         "/shininess:" + (shininess > 100 ? "1e4" : "32.5") +
                                         "/ftz:" + (ftz ? "on" : "off") + "/lights:64";
                const RunFn run = v->run;
                benchmark::RegisterBenchmark(name.c_str(), [run, fx](benchmark::State& st) { run(st, *fx); });
            }
        }
    }
}

}  // namespace
}  // namespace lightloop

int main(int argc, char** argv) {
    const bool avx512 = tessera::cpuHas(tessera::Isa::Avx512), avx2 = tessera::cpuHas(tessera::Isa::Avx2);
    static const lightloop::Fragments fragments = lightloop::makeFragments();
    std::vector<std::unique_ptr<lightloop::Setup>> setups;
    if (avx512)
        lightloop::registerIsa("avx512", bench_avx512::lightLoopVariants(), fragments, setups);
    else
        std::fprintf(stderr, "light_loop_bench: this CPU has no AVX-512 (F/BW/DQ/VL): avx512 benchmarks skipped\n");
    if (avx2)
        lightloop::registerIsa("avx2", bench_avx2::lightLoopVariants(), fragments, setups);
    else
        std::fprintf(stderr, "light_loop_bench: this CPU has no AVX2+FMA: avx2 benchmarks skipped\n");
    benchmark::AddCustomContext("batch", std::to_string(lightloop::kBatches) + " x " +
                                             std::to_string(lightloop::kLanes) + " fragments per iteration");
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}

#endif
