// Whole-frame benchmarks: tessera::renderPhong of every scene at 1920x1080, 1 and 2 threads.
//
// Scenes are found at start-up (the folders may still be filling up while the generator runs):
//   TESSERA_SCENES_DIR/*.gltf|*.glb            the shipped scenes
//   TESSERA_GENERATED_SCENES_DIR/*.glb         large generated meshes in the build tree (mesh_1m)
//   the built-in tessera::demoScene()          "demo_builtin"
//   buildOverdrawScene(1)                      "overdraw_1", one layer of overdraw_32
//   buildMaterialsScene()                      "materials", every real-world material feature, as
//                                              variants: default (all), no_<feature> (one left out), none
// plus, for the built-in demo scene, a variant with cullEpsilon = 1/256 and one with the generic
// light loop. TESSERA_BENCH_SCENES=a.glb:b.gltf (file paths) replaces the globbed list.
//
// Names: Frame/<scene>/<variant>/threads:<N>; time is wall-clock per frame (ms); counters:
//   Mpix, tris (source triangles), frag_lights (light evaluations), rates per second of wall-clock
//   (printed "Mpix=172/s", "tris=649k/s": Google Benchmark appends "/s" to a rate counter's value),
//   vertex_ms, setup_bin_ms (clip + setup + bin), tiles_ms (raster + shade, wall-clock),
//   raster_ms, shade_ms (both summed over threads, so up to threads x wall-clock), per frame.
// Scaling/<scene>: the two-thread scaling, robust to a shared VM. 1-thread frames pinned to the first
//   CPU, then to the second, then 2-thread frames, in alternating runs of kScalingRun (the first of each
//   untimed), so that all see the same phases of the machine. (Run one after the other, as Frame/ runs
//   them, the ratio can move by 20 % between runs on a shared VM, and one vCPU can be much slower than
//   the other, so a 1-thread time depends on where the thread runs.) Counters (medians):
//   ms_1_thread_cpu0, ms_1_thread_cpu1, ms_2_threads; speedup = the faster 1-thread time / the 2-thread
//   time; efficiency = the 2-thread frame rate / the sum of the two CPUs' 1-thread rates (1 = both CPUs
//   fully used, whatever their speeds). Alternating single frames instead makes each frame start on the
//   other renderer's caches (a 1-thread frame then ran up to 30 % slower). Where the 2-thread frame loses:
//   front_end_ms_1 (mean of the two CPUs') and front_end_ms_2 (vertex + clip/setup/bin), tile_work_ratio
//   (raster + shade summed over threads, 2 threads over 1), tile_idle_ms (2 x the tile stage's wall-clock
//   minus that work: the wait at its end and the hand-offs). cross_cpu_ns: what a cache line costs to
//   move from one CPU to the other (crossCpuLineNs), which a VM's host may change at any time.
// TESSERA_ISA=avx2 (or sse4, baseline) forces renderPhong's kernel, as in the CLI.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#if defined(__linux__)
#include <pthread.h>
#include <sched.h>
#endif
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "scenes/scene_builders.h"
#include "median.h"
#include "tessera/gltf.h"
#include "tessera/phong.h"
#include "tessera/render.h"
#include "tessera/scene.h"
#include "tessera/shadow.h"

#ifndef TESSERA_SCENES_DIR
#define TESSERA_SCENES_DIR "scenes"
#endif
#ifndef TESSERA_GENERATED_SCENES_DIR
#define TESSERA_GENERATED_SCENES_DIR "build/scenes"
#endif

namespace {

constexpr int kWidth = 1920, kHeight = 1080;

struct LoadedScene {
    std::string name;
    tessera::Scene scene;
    std::vector<tessera::Draw> draws;  // point into scene
    tessera::Camera camera;
};

// A benchmark's renderer and target, created (and warmed up) on its first run and kept for the
// next ones: Google Benchmark calls the function several times while it settles the iteration count.
struct FrameContext {
    explicit FrameContext(int threads) : renderer(threads) {}
    tessera::Renderer renderer;
    tessera::Framebuffer fb;
};

struct FrameConfig {
    const LoadedScene* scene;
    tessera::PhongOptions options;
    int threads;
    std::shared_ptr<std::unique_ptr<FrameContext>> context = std::make_shared<std::unique_ptr<FrameContext>>();
};

// A renderer and target for `threads`, warmed up on the scene (its storage grown to the scene's needs);
// null, with the benchmark skipped, on failure.
std::unique_ptr<FrameContext> makeContext(benchmark::State& state, const LoadedScene& s,
                                          const tessera::PhongOptions& options, int threads) {
    auto fresh = std::make_unique<FrameContext>(threads);
    if (!tessera::resizeFramebuffer(fresh->fb, kWidth, kHeight, tessera::ColorFormat::RGBA8,
                                    tessera::DepthOutput::Discard)) {  // as the CLI
        state.SkipWithError("resizeFramebuffer failed");
        return nullptr;
    }
    try {
        tessera::renderPhong(fresh->renderer, s.scene, s.draws, s.camera, options, fresh->fb);
    } catch (const std::exception& e) {
        state.SkipWithError(e.what());
        return nullptr;
    }
    return fresh;
}

void renderFrames(benchmark::State& state, const FrameConfig& config) {
    const LoadedScene& s = *config.scene;
    std::unique_ptr<FrameContext>& context = *config.context;
    if (!context && !(context = makeContext(state, s, config.options, config.threads))) return;
    tessera::Renderer& renderer = context->renderer;
    tessera::Framebuffer& fb = context->fb;
    double vertex = 0, setupBin = 0, tiles = 0, raster = 0, shade = 0, shadow = 0, fragmentLights = 0;
    uint64_t triangles = 0, setupTriangles = 0, fragments = 0;
    for (auto _ : state) {
        const tessera::PhongStats ps = tessera::renderPhong(renderer, s.scene, s.draws, s.camera, config.options, fb);
        const tessera::RenderStats& r = renderer.stats();
        vertex += r.vertexMs;
        setupBin += r.setupBinMs;
        tiles += r.tilesMs;
        raster += r.rasterMs;
        shade += r.shadeMs;
        shadow += r.shadowMs;
        fragmentLights += double(ps.fragmentLights);
        triangles = r.triangles;
        setupTriangles = r.setupTriangles;
        fragments = r.fragmentsShaded;
    }
    benchmark::DoNotOptimize(fb.rgba8.data());
    using C = benchmark::Counter;
    // Rates: Google Benchmark appends "/s" (console "Mpix=172/s", "tris=649k/s", "frag_lights=1.1G/s").
    state.counters["Mpix"] = C(double(kWidth) * kHeight * 1e-6, C::kIsIterationInvariantRate);
    state.counters["tris"] = C(double(triangles), C::kIsIterationInvariantRate);
    state.counters["frag_lights"] = C(fragmentLights, C::kIsRate);
    state.counters["vertex_ms"] = C(vertex, C::kAvgIterations);
    state.counters["setup_bin_ms"] = C(setupBin, C::kAvgIterations);
    state.counters["tiles_ms"] = C(tiles, C::kAvgIterations);
    state.counters["raster_ms"] = C(raster, C::kAvgIterations);
    state.counters["shade_ms"] = C(shade, C::kAvgIterations);
    state.counters["shadow_ms"] = C(shadow, C::kAvgIterations);
    state.counters["triangles"] = C(double(triangles));
    state.counters["setup_tris"] = C(double(setupTriangles));
    state.counters["fragments"] = C(double(fragments));
    state.counters["lights"] = C(double(s.scene.lights.size()));
}

struct ScalingContext {
    std::unique_ptr<FrameContext> one, two;
};
constexpr int kScalingRun = 8;

// Pins the calling thread to one CPU of its original set (cpu >= 0), or gives that set back (cpu < 0).
// False where that is not possible (not Linux, or fewer than two CPUs).
bool pinToCpu(int cpu) {
#if defined(__linux__)
    static cpu_set_t original = [] {
        cpu_set_t set;
        CPU_ZERO(&set);
        pthread_getaffinity_np(pthread_self(), sizeof set, &set);
        return set;
    }();
    if (CPU_COUNT(&original) < 2) return false;
    if (cpu < 0) return pthread_setaffinity_np(pthread_self(), sizeof original, &original) == 0;
    for (int c = 0, seen = 0; c < CPU_SETSIZE; ++c) {
        if (!CPU_ISSET(c, &original) || seen++ != cpu) continue;
        cpu_set_t one;
        CPU_ZERO(&one);
        CPU_SET(c, &one);
        return pthread_setaffinity_np(pthread_self(), sizeof one, &one) == 0;
    }
    return false;
#else
    (void)cpu;
    return false;
#endif
}

// Nanoseconds for the second CPU to read a cache line the first wrote last (a random walk over 256 KB,
// within either CPU's L2). It tells where the host put the two vCPUs: ~20 ns (a shared L3) or 100-120 ns
// (as far as memory), and a VM's host may switch between the two within seconds; every line the threads
// hand over costs that much.
double crossCpuLineNs() {
    constexpr uint32_t kLines = 4096;
    struct alignas(64) Line {
        uint32_t next;
    };
    static std::vector<Line> lines(kLines);
    static const std::vector<uint32_t> walk = [] {
        std::vector<uint32_t> w(kLines);
        for (uint32_t i = 0; i < kLines; ++i) w[i] = i;
        for (uint32_t i = kLines - 1, seed = 1; i > 1; --i) {  // Fisher-Yates, w[0] = 0 stays first
            seed = seed * 1664525u + 1013904223u;
            std::swap(w[i], w[1 + seed % i]);
        }
        return w;
    }();
    std::this_thread::sleep_for(std::chrono::milliseconds(1));  // until the pool's workers stop polling (~0.1 ms)
    pinToCpu(0);
    for (uint32_t i = 0; i < kLines; ++i) lines[walk[i]].next = walk[(i + 1) % kLines];
    pinToCpu(1);
    const auto start = std::chrono::steady_clock::now();
    uint32_t at = 0;
    for (uint32_t i = 0; i < kLines; ++i) at = lines[at].next;  // each load waits for the previous one
    const double ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - start).count();
    benchmark::DoNotOptimize(at);
    pinToCpu(-1);
    return ns / kLines;
}

// One iteration: a run of kScalingRun frames on 1 thread on each CPU, then one on 2 threads.
void renderScaling(benchmark::State& state, const LoadedScene& s, std::unique_ptr<ScalingContext>& context) {
    if (!context) {
        auto fresh = std::make_unique<ScalingContext>();
        if (!(fresh->one = makeContext(state, s, {}, 1)) || !(fresh->two = makeContext(state, s, {}, 2))) return;
        context = std::move(fresh);
    }
    if (!pinToCpu(0) || !pinToCpu(-1)) {
        state.SkipWithError("cannot pin the benchmark thread to one of two CPUs");
        return;
    }
    // Per frame: wall-clock, front end, tile work summed over threads, tile stage idle time.
    struct Times {
        std::vector<double> ms, frontEnd, tileWork, tileIdle;
    } times[3];  // 1 thread on the first CPU, on the second; 2 threads
    std::vector<double> lineNs;
    auto run = [&](FrameContext& c, Times& out) {
        for (int f = 0; f < kScalingRun; ++f) {
            const auto start = std::chrono::steady_clock::now();
            tessera::renderPhong(c.renderer, s.scene, s.draws, s.camera, {}, c.fb);
            if (f == 0) continue;
            const tessera::RenderStats& stats = c.renderer.stats();
            const double work = stats.rasterMs + stats.shadeMs;
            out.ms.push_back(
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
            out.frontEnd.push_back(stats.vertexMs + stats.setupBinMs);
            out.tileWork.push_back(work);
            out.tileIdle.push_back(c.renderer.threads() * stats.tilesMs - work);
        }
    };
    for (auto _ : state) {
        for (int cpu = 0; cpu < 2; ++cpu) {
            pinToCpu(cpu);
            run(*context->one, times[cpu]);
        }
        pinToCpu(-1);
        run(*context->two, times[2]);
        lineNs.push_back(crossCpuLineNs());
    }
    using tessera::median;
    const double first = median(times[0].ms), second = median(times[1].ms), two = median(times[2].ms);
    state.counters["ms_1_thread_cpu0"] = first;
    state.counters["ms_1_thread_cpu1"] = second;
    state.counters["ms_2_threads"] = two;
    state.counters["speedup"] = std::min(first, second) / two;
    state.counters["efficiency"] = (1 / two) / (1 / first + 1 / second);
    // Where the 2-thread frame loses (see the top of this file).
    state.counters["front_end_ms_1"] = (median(times[0].frontEnd) + median(times[1].frontEnd)) / 2;
    state.counters["front_end_ms_2"] = median(times[2].frontEnd);
    state.counters["tile_work_ratio"] =
        median(times[2].tileWork) / ((median(times[0].tileWork) + median(times[1].tileWork)) / 2);
    state.counters["tile_idle_ms"] = median(times[2].tileIdle);
    state.counters["cross_cpu_ns"] = median(lineNs);
}

// The depth-only pass's fill rate: one spot light's 2048 x 2048 map, filled by a quad facing it, on 1 thread.
void depthFill(benchmark::State& state) {
    constexpr int kSize = 2048;
    static const glm::vec3 corners[] = {{-2, -2, 0}, {2, -2, 0}, {2, 2, 0}, {-2, -2, 0}, {2, 2, 0}, {-2, 2, 0}};
    tessera::Scene scene;
    scene.materials.emplace_back();
    tessera::Draw quad;
    quad.mesh.positions = corners;
    tessera::Light light;
    light.type = tessera::LightType::Spot;
    light.position = {0, 0, 1};
    light.direction = {0, 0, -1};
    light.outerConeAngle = 0.5f;  // the cone, with its 1-texel border, lies inside the quad
    const tessera::Camera camera = tessera::lookAt({0, 0, 3}, {0, 0, 0}, {0, 1, 0}, 0.8, 0.1, 10);
    tessera::Renderer renderer(1);
    tessera::ShadowMap map;
    tessera::renderShadowMap(renderer, scene, {&quad, 1}, light, camera, 1.0, kSize, map);  // warm-up
    for (auto _ : state) tessera::renderShadowMap(renderer, scene, {&quad, 1}, light, camera, 1.0, kSize, map);
    using C = benchmark::Counter;
    // Giga-texels per second, which is texels per ns (console "Gtexels=1.39/s").
    state.counters["Gtexels"] = C(double(kSize) * kSize * 1e-9, C::kIsIterationInvariantRate);
    benchmark::DoNotOptimize(map.depth.data());
}

bool isSceneFile(const std::filesystem::path& p, bool glbOnly) {
    const std::string ext = p.extension().string();
    return ext == ".glb" || (!glbOnly && ext == ".gltf");
}

std::vector<std::filesystem::path> findScenes() {
    namespace fs = std::filesystem;
    std::vector<fs::path> files;
    if (const char* list = std::getenv("TESSERA_BENCH_SCENES"); list && *list) {
        std::string all(list);
        for (size_t start = 0; start <= all.size();) {
            const size_t end = std::min(all.find(':', start), all.size());
            if (end > start) files.emplace_back(all.substr(start, end - start));
            start = end + 1;
        }
        return files;
    }
    for (const auto& [dir, glbOnly] : {std::pair<const char*, bool>{TESSERA_SCENES_DIR, false},
                                       std::pair<const char*, bool>{TESSERA_GENERATED_SCENES_DIR, true}}) {
        std::error_code ec;
        std::vector<fs::path> found;
        for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
            if (it->is_regular_file(ec) && isSceneFile(it->path(), glbOnly)) found.push_back(it->path());
        if (ec) std::fprintf(stderr, "frame_bench: cannot list %s: %s\n", dir, ec.message().c_str());
        std::sort(found.begin(), found.end());
        files.insert(files.end(), found.begin(), found.end());
    }
    return files;
}

std::unique_ptr<LoadedScene> prepare(std::string name, tessera::Scene scene) {
    auto s = std::make_unique<LoadedScene>();
    s->name = std::move(name);
    s->scene = std::move(scene);
    s->draws = tessera::sceneDraws(s->scene);
    s->camera = tessera::sceneCamera(s->scene, double(kWidth) / kHeight);
    return s;
}

void registerFrame(const LoadedScene* scene, const char* variant, const tessera::PhongOptions& options) {
    for (int threads : {1, 2}) {
        const std::string name = "Frame/" + scene->name + "/" + variant + "/threads:" + std::to_string(threads);
        const FrameConfig config{scene, options, threads};
        benchmark::RegisterBenchmark(name.c_str(), [config](benchmark::State& st) { renderFrames(st, config); })
            ->Unit(benchmark::kMillisecond)
            ->UseRealTime();
    }
}

}  // namespace

int main(int argc, char** argv) {
    std::vector<std::unique_ptr<LoadedScene>> scenes;
    const auto files = findScenes();
    if (files.empty())
        std::fprintf(stderr, "frame_bench: no scene files in %s or %s (yet): only the built-in demo scene runs\n",
                     TESSERA_SCENES_DIR, TESSERA_GENERATED_SCENES_DIR);
    for (const auto& file : files) {
        try {
            scenes.push_back(prepare(file.stem().string(), tessera::loadGltf(file.string())));
        } catch (const std::exception& e) {
            std::fprintf(stderr, "frame_bench: skipping %s: %s\n", file.string().c_str(), e.what());
        }
    }
    // One layer of the overdraw stack: overdraw_32 against it is issue 4's growth figure (<= 1.3x).
    try {
        const std::string data = tessera::demo::serializeModel(tessera::demo::buildOverdrawScene(1), false);
        scenes.push_back(
            prepare("overdraw_1",
                    tessera::loadGltfFromMemory("overdraw_1.gltf", reinterpret_cast<const unsigned char*>(data.data()),
                                                data.size(), "")));
    } catch (const std::exception& e) {
        std::fprintf(stderr, "frame_bench: skipping overdraw_1: %s\n", e.what());
    }
    // The built-in demo scene without its shadows, as the speed goals measure it; with them in demo_shadows.
    const LoadedScene* demo = nullptr;
    std::unique_ptr<LoadedScene> demoShadows, spheresShadows;
    try {
        tessera::Scene unshadowed = tessera::demoScene();
        for (tessera::Light& light : unshadowed.lights) light.castsShadows = false;
        scenes.push_back(prepare("demo_builtin", std::move(unshadowed)));
        demo = scenes.back().get();
        demoShadows = prepare("demo_shadows", tessera::demoScene());
    } catch (const std::exception& e) {
        std::fprintf(stderr, "frame_bench: skipping the built-in demo scene: %s\n", e.what());
    }
    // spheres_64 with 8 of its point lights casting (cube maps).
    for (const auto& s : scenes)
        if (s->name == "spheres_64") {
            tessera::Scene eight = s->scene;
            for (size_t i = 0; i < eight.lights.size(); i += std::max<size_t>(1, eight.lights.size() / 8))
                eight.lights[i].castsShadows = true;
            spheresShadows = prepare("spheres_64_shadows_8", std::move(eight));
        }

    // The real-world materials scene, whole and with one feature at a time left out (its cost:
    // Frame/materials/default minus Frame/materials/no_<feature>), after the scenes Scaling/ runs.
    std::vector<std::pair<const char*, std::unique_ptr<LoadedScene>>> materials;
    {
        using tessera::demo::MaterialsFeatures;
        const std::pair<const char*, MaterialsFeatures> variants[] = {
            {"default", {}},
            {"no_normal_map", {.normalMap = false}},
            {"no_occlusion", {.occlusion = false}},
            {"no_vertex_colours", {.vertexColours = false}},
            {"no_mask", {.mask = false}},
            {"no_blend", {.blend = false}},
            {"none", {false, false, false, false, false, false}},
        };
        for (const auto& [variant, features] : variants)
            materials.emplace_back(variant, prepare("materials", tessera::demo::buildMaterialsScene(features)));
    }

    const tessera::PhongOptions defaults;
    for (const auto& s : scenes) registerFrame(s.get(), "default", defaults);
    for (const auto& [variant, scene] : materials) registerFrame(scene.get(), variant, defaults);
    for (const auto& s : scenes) {
        const LoadedScene* scene = s.get();
        auto context = std::make_shared<std::unique_ptr<ScalingContext>>();
        benchmark::RegisterBenchmark(("Scaling/" + scene->name).c_str(),
                                     [scene, context](benchmark::State& st) { renderScaling(st, *scene, *context); })
            ->Unit(benchmark::kMillisecond)
            ->UseRealTime();
    }
    if (demo) {
        tessera::PhongOptions epsilon = defaults;
        epsilon.cullEpsilon = 1.0f / 256.0f;
        registerFrame(demo, "eps_1_256", epsilon);
        tessera::PhongOptions generic = defaults;
        generic.specialized = false;
        registerFrame(demo, "generic", generic);
    }
    // Shadows: the map rebuilt every frame (its cost; the cache across frames off), and kept (a static scene).
    tessera::PhongOptions rebuilt = defaults;
    rebuilt.keepShadowMaps = false;
    for (const auto* s : {demoShadows.get(), spheresShadows.get()}) {
        if (!s) continue;
        registerFrame(s, "rebuilt", rebuilt);
        registerFrame(s, "kept", defaults);
    }
    benchmark::RegisterBenchmark("ShadowFill/full_quad", depthFill)->Unit(benchmark::kMillisecond)->UseRealTime();
    if (scenes.empty()) std::fprintf(stderr, "frame_bench: no scene could be loaded: nothing to run\n");

    benchmark::AddCustomContext("phong_isa", tessera::phongIsaName());
    benchmark::AddCustomContext("resolution", std::to_string(kWidth) + "x" + std::to_string(kHeight));
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
