// tessera report: every variant of the renderer against the double-precision reference, error
// against time, per scene. Writes report.csv, report.md and one SVG plot per scene into --out.
#include <OpenImageIO/argparse.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "cli.h"
#include "median.h"
#include "tessera/gltf.h"
#include "tessera/image.h"

namespace tessera::cli {
namespace {

namespace fs = std::filesystem;

struct Variant {
    std::string name;
    std::string trade;  // what it gives up and what it buys, one sentence
    PhongOptions options;
    int threads = 2;
};

std::vector<Variant> variants() {
    auto make = [](std::string name, std::string trade, PowMode pow, RsqrtMode rsqrt, int threads = 2) {
        Variant v{std::move(name), std::move(trade), {}, threads};
        v.options.pow = pow;
        v.options.rsqrt = rsqrt;
        v.options.keepShadowMaps = false;  // each frame pays for its shadow maps
        return v;
    };
    // Every variant differs from the default (poly6 pow, Newton reciprocals) in what its name says.
    std::vector<Variant> list = {
        make("float-exact",
             "float shading with std::pow per lane and IEEE sqrt and divide: the exact float path, pow runs scalar",
             PowMode::Libm, RsqrtMode::Exact),
        make("poly6",
             "the default: exp2/log2 polynomials (pow within 2.5e-6 relative, 1.5e-7 absolute), vectorized, and "
             "reciprocals as estimate + one Newton step (~2e-7)",
             kDefaultPow, kDefaultRsqrt),
        make("poly6-1thread", "the default on one thread: same image, the 2-thread speed-up is the ratio", kDefaultPow,
             kDefaultRsqrt, 1),
        make("poly6+exact-div", "IEEE sqrt and divide instead of Newton reciprocals", PowMode::Poly6, RsqrtMode::Exact),
        make("poly4", "shorter polynomials (pow within 9e-5 relative, 4e-5 absolute)", PowMode::Poly4, kDefaultRsqrt),
        make("poly2", "shortest polynomials (pow within 1e-2 relative, 6.4e-3 absolute)", PowMode::Poly2,
             kDefaultRsqrt),
        make("poly4+fast-rcp", "poly4 pow with the bare reciprocal estimates (2^-14 on AVX-512, 3.7e-4 elsewhere)",
             PowMode::Poly4, RsqrtMode::Fast),
        make("poly2+fast-rcp", "the cheapest math: poly2 pow and bare reciprocal estimates", PowMode::Poly2,
             RsqrtMode::Fast),
    };
    Variant generic = make("generic-loop",
                           "one loop over all lights deciding each light's type at run time, no per-material shortcuts",
                           kDefaultPow, kDefaultRsqrt);
    generic.options.specialized = false;
    list.push_back(generic);
    Variant noCull =
        make("no-culling", "every light at every pixel: no per-tile light lists", kDefaultPow, kDefaultRsqrt);
    noCull.options.cullLights = false;
    list.push_back(noCull);
    for (int denominator : {1024, 256, 64}) {
        Variant v = make(
            "cull-eps-1/" + std::to_string(denominator),
            "drops lights without range where they add less than 1/" + std::to_string(denominator) + " of full scale",
            kDefaultPow, kDefaultRsqrt);
        v.options.cullEpsilon = 1.0f / float(denominator);
        list.push_back(v);
    }
    return list;
}

// For a scene with shadow-casting lights: the default math with other map sizes (the default's is
// kDefaultShadowMapSize), against the reference's ray cast.
std::vector<Variant> shadowVariants() {
    std::vector<Variant> list;
    for (int size : {256, 512, 2048}) {
        Variant v{"shadow-map-" + std::to_string(size),
                  "shadow maps of " + std::to_string(size) + "^2 texels per map and cube face instead of " +
                      std::to_string(kDefaultShadowMapSize) + "^2",
                  {},
                  2};
        v.options.shadowMapSize = size;
        v.options.keepShadowMaps = false;
        list.push_back(v);
    }
    return list;
}

struct Row {
    std::string scene, variant;
    double medianMs = 0, minMs = 0, fragmentLightsPerSecond = 0;
    ImageDifference error;
};

std::vector<std::string> defaultScenes() {
    std::vector<std::string> files;
    std::stringstream dirs(TESSERA_SCENES_DIRS);
    std::string dir;
    while (std::getline(dirs, dir, ':')) {
        std::error_code ec;
        for (const auto& entry : fs::directory_iterator(dir, ec)) {
            const std::string ext = entry.path().extension().string();
            if (entry.is_regular_file() && (ext == ".gltf" || ext == ".glb")) files.push_back(entry.path().string());
        }
    }
    std::sort(files.begin(), files.end());
    return files;
}

struct Timing {
    double medianMs, minMs;
    PhongStats stats;
};

Timing timeRenders(Renderer& renderer, const Scene& scene, const std::vector<Draw>& draws, const Camera& camera,
                   const PhongOptions& options, int frames, Framebuffer& fb) {
    renderPhong(renderer, scene, draws, camera, options, fb);  // warm-up
    std::vector<double> ms;
    PhongStats stats;
    for (int f = 0; f < frames; ++f) {
        const auto start = std::chrono::steady_clock::now();
        stats = renderPhong(renderer, scene, draws, camera, options, fb);
        ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
    }
    return {median(ms), *std::min_element(ms.begin(), ms.end()), stats};
}

std::string escapeXml(const std::string& s) {
    std::string out;
    for (char c : s) {
        if (c == '<')
            out += "&lt;";
        else if (c == '>')
            out += "&gt;";
        else if (c == '&')
            out += "&amp;";
        else
            out += c;
    }
    return out;
}

// Indices of rows on the Pareto front (no other row is both faster and more accurate).
std::vector<size_t> paretoFront(const std::vector<Row>& rows) {
    std::vector<size_t> order(rows.size());
    for (size_t i = 0; i < rows.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
        return rows[a].medianMs != rows[b].medianMs ? rows[a].medianMs < rows[b].medianMs
                                                    : rows[a].error.rmse < rows[b].error.rmse;
    });
    std::vector<size_t> front;
    double best = std::numeric_limits<double>::infinity();
    for (size_t i : order) {
        if (rows[i].error.rmse < best) {
            front.push_back(i);
            best = rows[i].error.rmse;
        }
    }
    return front;
}

// Error (RMSE, log scale) against median time, one dot per variant, the Pareto front in red.
void writePlot(const std::string& path, const std::string& scene, const std::vector<Row>& rows) {
    constexpr double kW = 860, kH = 520, kLeft = 80, kRight = 250, kTop = 50, kBottom = 60;
    constexpr double kFloor = 1e-3;  // RMSE below this (the reference itself, exact variants) sits on the axis
    double maxMs = 0, maxErr = kFloor * 10;
    for (const Row& r : rows) {
        maxMs = std::max(maxMs, r.medianMs);
        maxErr = std::max(maxErr, r.error.rmse);
    }
    maxMs *= 1.08;
    const double logLo = std::log10(kFloor), logHi = std::ceil(std::log10(maxErr));
    auto px = [&](double ms) { return kLeft + (kW - kLeft - kRight) * ms / maxMs; };
    auto py = [&](double err) {
        const double l = std::log10(std::max(err, kFloor));
        return kH - kBottom - (kH - kTop - kBottom) * (l - logLo) / (logHi - logLo);
    };
    std::ofstream svg(path);
    svg << "<svg xmlns='http://www.w3.org/2000/svg' width='" << kW << "' height='" << kH
        << "' font-family='sans-serif' font-size='12'>\n"
        << "<rect width='100%' height='100%' fill='white'/>\n"
        << "<text x='" << kLeft << "' y='24' font-size='16'>" << escapeXml(scene)
        << ": error against time per variant</text>\n";
    // Axes and grid.
    svg << "<line x1='" << kLeft << "' y1='" << kH - kBottom << "' x2='" << kW - kRight << "' y2='" << kH - kBottom
        << "' stroke='black'/>\n"
        << "<line x1='" << kLeft << "' y1='" << kTop << "' x2='" << kLeft << "' y2='" << kH - kBottom
        << "' stroke='black'/>\n";
    for (double l = logLo; l <= logHi + 1e-9; l += 1) {
        const double y = py(std::pow(10.0, l));
        svg << "<line x1='" << kLeft << "' y1='" << y << "' x2='" << kW - kRight << "' y2='" << y
            << "' stroke='#ddd'/>\n"
            << "<text x='" << kLeft - 8 << "' y='" << y + 4 << "' text-anchor='end'>" << (l == logLo ? "≤1e" : "1e")
            << int(l) << "</text>\n";
    }
    for (int i = 0; i <= 5; ++i) {
        const double ms = maxMs * i / 5, x = px(ms);
        char label[32];
        std::snprintf(label, sizeof label, "%.3g", ms);
        svg << "<text x='" << x << "' y='" << kH - kBottom + 18 << "' text-anchor='middle'>" << label << "</text>\n";
    }
    svg << "<text x='" << (kLeft + kW - kRight) / 2 << "' y='" << kH - 16
        << "' text-anchor='middle'>median ms per frame</text>\n"
        << "<text transform='translate(20," << (kTop + kH - kBottom) / 2
        << ") rotate(-90)' text-anchor='middle'>RMSE vs double reference (8-bit units)</text>\n";
    const std::vector<size_t> front = paretoFront(rows);
    svg << "<polyline fill='none' stroke='#d22' stroke-width='1.5' points='";
    for (size_t i : front) svg << px(rows[i].medianMs) << "," << py(rows[i].error.rmse) << " ";
    svg << "'/>\n";
    for (size_t i = 0; i < rows.size(); ++i) {
        const bool onFront = std::find(front.begin(), front.end(), i) != front.end();
        const double x = px(rows[i].medianMs), y = py(rows[i].error.rmse);
        svg << "<circle cx='" << x << "' cy='" << y << "' r='4' fill='" << (onFront ? "#d22" : "#36c") << "'/>\n";
        svg << "<text x='" << kW - kRight + 12 << "' y='" << kTop + 16 * double(i) << "' fill='"
            << (onFront ? "#d22" : "#36c") << "'>" << i + 1 << ". " << escapeXml(rows[i].variant) << "</text>\n"
            << "<text x='" << x + 6 << "' y='" << y - 6 << "' font-size='10'>" << i + 1 << "</text>\n";
    }
    svg << "<text x='" << kW - kRight + 12 << "' y='" << kTop + 16 * double(rows.size()) + 12
        << "' fill='#d22'>red: Pareto front</text>\n";
    svg << "</svg>\n";
}

std::string fixed(double v, int digits) {
    if (std::isinf(v)) return "inf";
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", digits, v);
    return buf;
}

}  // namespace

int reportCommand(int argc, const char** argv) {
    std::vector<std::string> scenes;
    std::string out;
    std::string widthText = "960", heightText = "540", framesText = "5";  // text: see renderCommand
    Options ap;
    ap.parser.intro(
          "tessera report: error against run time of every renderer variant, measured against the double-precision "
          "reference")
        .usage("tessera report [SCENE...] --out DIR [--width W] [--height H] [--frames N]")
        .exit_on_error(false)
        .add_help(false);
    ap.arg("filename").hidden().action([&](OIIO::cspan<const char*> a) { scenes.emplace_back(a[0]); });
    ap.arg("--out %s:DIR", &out).help("folder for report.csv, report.md and the plots (created if missing)");
    ap.arg("--width %s:W", &widthText).help("image width (default 960)");
    ap.arg("--height %s:H", &heightText).help("image height (default 540)");
    ap.arg("--frames %s:N", &framesText).help("timed frames per variant after one warm-up (default 5, at least 5)");
    if (parseArguments(ap, "report", argc, argv)) return 0;
    if (out.empty()) throw UsageError("missing --out DIR");
    const int width = parseInteger(widthText, "--width"), height = parseInteger(heightText, "--height");
    const int frames = parseInteger(framesText, "--frames");
    if (frames < 5) throw UsageError("--frames must be at least 5");
    checkImageSize(width, height);
    if (scenes.empty()) {
        scenes = defaultScenes();
        scenes.push_back("");  // the built-in demo scene, whose spotlight casts shadows
    }
    std::error_code ec;
    fs::create_directories(out, ec);
    if (ec) throw ImageError(out + ": cannot create the folder: " + ec.message());

    std::vector<Variant> list = variants();
    const size_t plainVariants = list.size();
    std::vector<Row> all;
    Renderer one(1), two(2);
    for (size_t s = 0; s < scenes.size(); ++s) {
        const Scene scene = scenes[s].empty() ? demoScene() : loadGltf(scenes[s]);
        const std::string name = scenes[s].empty() ? "demo_shadows (built-in)" : fs::path(scenes[s]).stem().string();
        list.resize(plainVariants);
        if (std::any_of(scene.lights.begin(), scene.lights.end(), [](const Light& l) { return l.castsShadows; }))
            for (Variant& v : shadowVariants()) list.push_back(std::move(v));
        const std::vector<Draw> draws = sceneDraws(scene);
        const Camera camera = sceneCamera(scene, double(width) / height);
        Framebuffer reference, image;
        resizeFramebuffer(reference, width, height, ColorFormat::RGBA8);
        resizeFramebuffer(image, width, height, ColorFormat::RGBA8);
        std::fprintf(stderr, "[scene %zu/%zu %s] reference (double precision)...\n", s + 1, scenes.size(),
                     name.c_str());
        PhongOptions referenceOptions;
        referenceOptions.reference = true;
        const Timing ref = timeRenders(two, scene, draws, camera, referenceOptions, 1, reference);
        std::vector<Row> rows;
        rows.push_back(
            {name, "double-reference", ref.medianMs, ref.minMs, ref.stats.fragmentLights / (ref.medianMs * 1e-3), {}});
        rows.back().error.psnr = std::numeric_limits<double>::infinity();
        for (size_t v = 0; v < list.size(); ++v) {
            std::fprintf(stderr, "[scene %zu/%zu %s] variant %zu/%zu %s\n", s + 1, scenes.size(), name.c_str(), v + 1,
                         list.size(), list[v].name.c_str());
            const Timing t =
                timeRenders(list[v].threads == 1 ? one : two, scene, draws, camera, list[v].options, frames, image);
            rows.push_back({name, list[v].name, t.medianMs, t.minMs, t.stats.fragmentLights / (t.medianMs * 1e-3),
                            compareImages(image, reference)});
        }
        std::string plotName = name.substr(0, name.find(' '));
        writePlot((fs::path(out) / (plotName + ".svg")).string(), name, rows);
        all.insert(all.end(), rows.begin(), rows.end());
    }

    std::ofstream csv(fs::path(out) / "report.csv");
    csv << "scene,variant,median_ms,min_ms,fragment_lights_per_s,max_abs_8bit,rmse_8bit,psnr_db,fraction_above_1\n";
    for (const Row& r : all)
        csv << r.scene << "," << r.variant << "," << r.medianMs << "," << r.minMs << "," << r.fragmentLightsPerSecond
            << "," << r.error.maxAbs << "," << r.error.rmse << "," << r.error.psnr << "," << r.error.fractionAbove1
            << "\n";
    std::ofstream md(fs::path(out) / "report.md");
    md << "| scene | variant | median ms | min ms | G fragment-lights/s | max abs | RMSE | PSNR dB | > 1 unit |\n"
       << "|---|---|---:|---:|---:|---:|---:|---:|---:|\n";
    for (const Row& r : all)
        md << "| " << r.scene << " | " << r.variant << " | " << fixed(r.medianMs, 2) << " | " << fixed(r.minMs, 2)
           << " | " << fixed(r.fragmentLightsPerSecond * 1e-9, 3) << " | " << fixed(r.error.maxAbs, 0) << " | "
           << fixed(r.error.rmse, 4) << " | " << fixed(r.error.psnr, 1) << " | "
           << fixed(100 * r.error.fractionAbove1, 3) << "% |\n";
    md << "\nVariants:\n\n";
    for (const Variant& v : variants()) md << "- **" << v.name << "**: " << v.trade << ".\n";
    for (const Variant& v : shadowVariants())
        md << "- **" << v.name << "** (scenes with shadow-casting lights): " << v.trade << ".\n";
    std::fprintf(stderr, "wrote %s/report.csv, report.md and %zu plot(s)\n", out.c_str(), scenes.size());
    return 0;
}

}  // namespace tessera::cli
