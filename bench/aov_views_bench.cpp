// What AOVs and many views cost, each measured side by side with its baseline in one run, so that the
// phases of a shared machine fall on both alike: tessera::renderPhong at 1280x720 (the CLI's default size)
// on all hardware threads, of the built-in demo scene and the shipped spheres_64.gltf.
//
// Aov/<scene>: rounds of one frame per variant (no AOVs, each AOV alone, all seven), kRounds rounds, the
//   first untimed. Counters: ms_<variant>, the median ms per frame; pct_<aov> = 100 (ms_<aov> / ms_none - 1),
//   an AOV's cost as a share of the frame.
// Views/<scene>: rounds of kViews frames of one view (the CLI's --frames, after one untimed frame) then
//   kViews frames of kViews different views (--orbit kViews). Counters: ms_same_view, ms_orbit_view (medians per frame) and
//   throughput = ms_same_view / ms_orbit_view, the rate per view of a sequence against repeated frames.
// TESSERA_ISA=avx2 (or sse4, baseline) forces renderPhong's kernel, as in the CLI.
#include <benchmark/benchmark.h>

#include <chrono>
#include <numbers>
#include <string>
#include <vector>

#include "median.h"
#include "tessera/gltf.h"
#include "tessera/phong.h"
#include "tessera/scene.h"

#ifndef TESSERA_SCENES_DIR
#define TESSERA_SCENES_DIR "scenes"
#endif

namespace {

constexpr int kWidth = 1280, kHeight = 720, kRounds = 21, kViews = 8;

double frameMs(tessera::Renderer& renderer, const tessera::Scene& scene, const std::vector<tessera::Draw>& draws,
               const tessera::Camera& camera, tessera::Framebuffer& fb) {
    const auto start = std::chrono::steady_clock::now();
    tessera::renderPhong(renderer, scene, draws, camera, tessera::PhongOptions{}, fb);
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

tessera::Scene loadScene(const std::string& name) {
    return name == "demo_builtin" ? tessera::demoScene() : tessera::loadGltf(std::string(TESSERA_SCENES_DIR) + "/" + name);
}

void aovCost(benchmark::State& state, const std::string& name) {
    const tessera::Scene scene = loadScene(name);
    const std::vector<tessera::Draw> draws = tessera::sceneDraws(scene);
    const tessera::Camera camera = tessera::sceneCamera(scene, double(kWidth) / kHeight);
    tessera::Renderer renderer;
    struct Variant {
        std::string name;
        uint32_t aovs;
        tessera::Framebuffer fb;
        std::vector<double> ms;
    };
    std::vector<Variant> variants;
    variants.push_back({"none", 0, {}, {}});
    for (uint32_t a = 1; a & tessera::kAovAll; a <<= 1) variants.push_back({tessera::aovName(tessera::Aov(a)), a, {}, {}});
    variants.push_back({"all", tessera::kAovAll, {}, {}});
    for (Variant& v : variants) {
        if (!tessera::resizeFramebuffer(v.fb, kWidth, kHeight, tessera::ColorFormat::RGBA8, tessera::DepthOutput::Discard))
            return state.SkipWithError("resizeFramebuffer failed");
        tessera::resizeAovs(v.fb, v.aovs);
    }
    for (auto _ : state)
        for (int round = 0; round < kRounds; ++round)
            for (Variant& v : variants) {
                const double ms = frameMs(renderer, scene, draws, camera, v.fb);
                if (round > 0) v.ms.push_back(ms);
            }
    const double none = tessera::median(variants[0].ms);
    for (const Variant& v : variants) {
        const double ms = tessera::median(v.ms);
        state.counters["ms_" + v.name] = ms;
        if (v.aovs) state.counters["pct_" + v.name] = 100.0 * (ms / none - 1.0);
    }
}

void viewThroughput(benchmark::State& state, const std::string& name) {
    const tessera::Scene scene = loadScene(name);
    const std::vector<tessera::Draw> draws = tessera::sceneDraws(scene);
    const double aspect = double(kWidth) / kHeight;
    std::vector<tessera::Camera> orbit;
    for (int v = 0; v < kViews; ++v) orbit.push_back(tessera::orbitCamera(scene, aspect, 2 * std::numbers::pi * v / kViews));
    tessera::Renderer renderer;
    tessera::Framebuffer fb;
    if (!tessera::resizeFramebuffer(fb, kWidth, kHeight, tessera::ColorFormat::RGBA8, tessera::DepthOutput::Discard))
        return state.SkipWithError("resizeFramebuffer failed");
    std::vector<double> same, views;
    for (auto _ : state)
        for (int round = 0; round < kRounds; ++round) {
            // A run of one view, its first frame untimed (as --frames' warm-up), then a run of all views.
            for (int f = 0; f <= kViews; ++f) {
                const double ms = frameMs(renderer, scene, draws, orbit[0], fb);
                if (round > 0 && f > 0) same.push_back(ms);
            }
            for (int v = 0; v < kViews; ++v) {
                const double ms = frameMs(renderer, scene, draws, orbit[size_t(v)], fb);
                if (round > 0) views.push_back(ms);
            }
        }
    state.counters["ms_same_view"] = tessera::median(same);
    state.counters["ms_orbit_view"] = tessera::median(views);
    state.counters["throughput"] = tessera::median(same) / tessera::median(views);
}

}  // namespace

int main(int argc, char** argv) {
    for (const std::string name : {"demo_builtin", "spheres_64.gltf"}) {
        benchmark::RegisterBenchmark(("Aov/" + name).c_str(), [name](benchmark::State& s) { aovCost(s, name); })
            ->Iterations(1)
            ->Unit(benchmark::kMillisecond);
        benchmark::RegisterBenchmark(("Views/" + name).c_str(), [name](benchmark::State& s) { viewThroughput(s, name); })
            ->Iterations(1)
            ->Unit(benchmark::kMillisecond);
    }
    benchmark::Initialize(&argc, argv);
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
}
