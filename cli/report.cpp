// tessera report: every variant of the renderer against the double-precision reference, error
// against time, per scene. Writes report.csv, report.md and one SVG plot per scene into --out.
// Each variant renders one untimed warm-up frame (the image that is measured), then the variants'
// timed frames take turns, round robin, so that all see the same phases of a shared machine; each
// gets its median and interquartile range, and the tessera render flags that run it.
#include <OpenImageIO/argparse.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "cli.h"
#include "median.h"
#include "tessera/cpu.h"
#include "tessera/gltf.h"
#include "tessera/image.h"

namespace tessera::cli {
namespace {

namespace fs = std::filesystem;

struct Variant {
    std::string name;
    std::string flags;  // what `tessera render SCENE --width W --height H --threads 2` adds to run this variant
    std::string trade;  // what it gives up and what it buys, one sentence
    PhongOptions options;
    int threads = 2;
    bool isDefault = false;  // what tessera render and renderPhong run without options
};

constexpr int kThreads = 2;  // every variant but the one-thread one

PhongOptions reportOptions() {
    PhongOptions options;
    options.keepShadowMaps = false;  // each frame pays for its shadow maps
    return options;
}

// The double-precision reference: every other variant is measured against its image.
Variant referenceVariant() {
    Variant v{"double-reference", "--reference",
              "every shading term in double precision, shadows by ray casting: the image the others are measured "
              "against",
              reportOptions(), kThreads, false};
    v.options.reference = true;
    return v;
}

const char* powName(PowMode pow) {
    switch (pow) {
        case PowMode::Libm: return "libm";
        case PowMode::Poly6: return "poly6";
        case PowMode::Poly4: return "poly4";
        case PowMode::Poly2: return "poly2";
    }
    return "?";
}

const char* rsqrtName(RsqrtMode rsqrt) {
    switch (rsqrt) {
        case RsqrtMode::Exact: return "exact";
        case RsqrtMode::Newton: return "newton";
        case RsqrtMode::Fast: return "fast";
    }
    return "?";
}

// The --pow and --rsqrt flags that differ from the defaults.
std::string mathFlags(PowMode pow, RsqrtMode rsqrt) {
    std::string flags;
    if (pow != kDefaultPow) flags += std::string("--pow ") + powName(pow);
    if (rsqrt != kDefaultRsqrt) flags += std::string(flags.empty() ? "" : " ") + "--rsqrt " + rsqrtName(rsqrt);
    return flags;
}

std::vector<Variant> variants() {
    auto make = [](std::string name, std::string trade, PowMode pow, RsqrtMode rsqrt, int threads = kThreads) {
        Variant v{std::move(name), mathFlags(pow, rsqrt), std::move(trade), reportOptions(), threads, false};
        v.options.pow = pow;
        v.options.rsqrt = rsqrt;
        if (threads != kThreads) v.flags = "--threads " + std::to_string(threads);
        return v;
    };
    // Every variant differs from the default (poly6 pow, Newton reciprocals) in what its name says; a name
    // with '+' reads as its --pow and --rsqrt values.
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
        make("poly6+rsqrt-exact", "IEEE sqrt and divide instead of Newton reciprocals", PowMode::Poly6,
             RsqrtMode::Exact),
        make("poly4", "shorter polynomials (pow within 9e-5 relative, 4e-5 absolute)", PowMode::Poly4, kDefaultRsqrt),
        make("poly2", "shortest polynomials (pow within 1e-2 relative, 6.4e-3 absolute)", PowMode::Poly2,
             kDefaultRsqrt),
        make("poly4+rsqrt-fast", "poly4 pow with the bare reciprocal estimates (2^-14 on AVX-512, 3.7e-4 elsewhere)",
             PowMode::Poly4, RsqrtMode::Fast),
        make("poly2+rsqrt-fast", "the cheapest math: poly2 pow and bare reciprocal estimates", PowMode::Poly2,
             RsqrtMode::Fast),
    };
    list[1].isDefault = true;
    Variant generic = make("generic-loop",
                           "one loop over all lights deciding each light's type at run time, no per-material shortcuts",
                           kDefaultPow, kDefaultRsqrt);
    generic.options.specialized = false;
    generic.flags = "--generic";
    list.push_back(generic);
    Variant noCull =
        make("no-culling", "every light at every pixel: no per-tile light lists", kDefaultPow, kDefaultRsqrt);
    noCull.options.cullLights = false;
    noCull.flags = "--no-cull";
    list.push_back(noCull);
    for (int denominator : {1024, 256, 64}) {
        Variant v = make(
            "cull-eps-1/" + std::to_string(denominator),
            "drops lights without range where they add less than 1/" + std::to_string(denominator) + " of full scale",
            kDefaultPow, kDefaultRsqrt);
        v.options.cullEpsilon = 1.0f / float(denominator);
        char epsilon[32];
        std::snprintf(epsilon, sizeof epsilon, "%.10g", double(v.options.cullEpsilon));  // exact: a power of 2
        v.flags = std::string("--epsilon ") + epsilon;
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
                  "--shadow-map " + std::to_string(size),
                  "shadow maps of " + std::to_string(size) + "^2 texels per map and cube face instead of " +
                      std::to_string(kDefaultShadowMapSize) + "^2",
                  reportOptions(),
                  kThreads,
                  false};
        v.options.shadowMapSize = size;
        list.push_back(v);
    }
    return list;
}

// A pixel's channel is lit where the reference's radiance exceeds this; relative errors divide by at least it.
constexpr double kLit = 1e-3;

// The error of the linear radiance E + color (RGBA32F, unclamped, before any quantization) against the
// reference's, per channel c (R, G, B) over the pixels lit in c: relative error |a - r| / max(r, kLit).
struct RadianceError {
    double maxRel[3] = {0, 0, 0};    // largest relative error
    double rmsRel[3] = {0, 0, 0};    // root mean square over the lit pixels
    double worstRel[3] = {0, 0, 0};  // root mean square over the worst 1 % of the lit pixels (at least one)
    size_t lit[3] = {0, 0, 0};       // lit pixels
};

// The largest of the three channels' values: the worst channel, as report.md and the plots show it.
double worstChannel(const double (&perChannel)[3]) { return std::max({perChannel[0], perChannel[1], perChannel[2]}); }

RadianceError compareRadiance(const Framebuffer& image, const Framebuffer& reference) {
    if (image.format != ColorFormat::RGBA32F || reference.format != ColorFormat::RGBA32F ||
        image.width != reference.width || image.height != reference.height)
        throw std::logic_error("compareRadiance: two RGBA32F images of one size");
    RadianceError e;
    const size_t pixels = size_t(reference.width) * size_t(reference.height);
    std::vector<double> rel;
    rel.reserve(pixels);
    for (int c = 0; c < 3; ++c) {
        rel.clear();
        double sumSquares = 0;
        for (size_t p = 0; p < pixels; ++p) {
            const double r = reference.rgba32f[4 * p + size_t(c)], a = image.rgba32f[4 * p + size_t(c)];
            if (!(r > kLit)) continue;
            const double x = std::abs(a - r) / std::max(r, kLit);
            rel.push_back(x);
            sumSquares += x * x;
            e.maxRel[c] = std::max(e.maxRel[c], x);
        }
        e.lit[c] = rel.size();
        if (rel.empty()) continue;
        e.rmsRel[c] = std::sqrt(sumSquares / double(rel.size()));
        const size_t worst = (rel.size() + 99) / 100;  // 1 %, rounded up
        std::nth_element(rel.begin(), rel.begin() + std::ptrdiff_t(worst - 1), rel.end(), std::greater<>());
        double worstSquares = 0;
        for (size_t i = 0; i < worst; ++i) worstSquares += rel[i] * rel[i];
        // At least the RMS: the other pixels' errors are no larger than the smallest of the worst.
        e.worstRel[c] = std::max(std::sqrt(worstSquares / double(worst)), e.rmsRel[c]);
    }
    return e;
}

struct Row {
    std::string scene;
    Variant variant;
    Quartiles ms;  // per frame
    double fragmentLightsPerSecond = 0;
    ImageDifference error;    // of the 8-bit image, in 8-bit units
    RadianceError radiance;  // of the linear radiance, relative
};

// Where the shipped scenes are: installed, <prefix>/share/tessera/scenes beside <prefix>/bin/tessera; otherwise
// (a build tree) the source tree's scenes/ and the build tree's (the generated mesh_1m).
std::vector<std::string> sceneFolders() {
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) {
        const fs::path installed = (exe.parent_path() / TESSERA_INSTALLED_SCENES_DIR).lexically_normal();
        if (fs::is_directory(installed, ec)) return {installed.string()};
    }
    std::vector<std::string> folders;
    std::stringstream dirs(TESSERA_SCENES_DIRS);
    std::string dir;
    while (std::getline(dirs, dir, ':'))
        if (fs::is_directory(dir, ec)) folders.push_back(dir);
    return folders;
}

// The .gltf and .glb files in folders: folder by folder, each sorted by name.
std::vector<std::string> defaultScenes(const std::vector<std::string>& folders) {
    std::vector<std::string> files;
    for (const std::string& dir : folders) {
        std::vector<std::string> here;
        std::error_code ec;
        for (const auto& entry : fs::directory_iterator(dir, ec)) {
            const std::string ext = entry.path().extension().string();
            if (entry.is_regular_file() && (ext == ".gltf" || ext == ".glb")) here.push_back(entry.path().string());
        }
        std::sort(here.begin(), here.end());
        files.insert(files.end(), here.begin(), here.end());
    }
    return files;
}

std::string joined(const std::vector<std::string>& items, const char* separator) {
    std::string out;
    for (const std::string& item : items) out += (out.empty() ? "" : separator) + item;
    return out;
}

// The CPU, as /proc/cpuinfo names it: "AMD EPYC (family 26, model 2)".
std::string machineName() {
    std::ifstream cpuinfo("/proc/cpuinfo");
    std::string line, model, family, number;
    auto value = [&](const char* key, std::string& into) {
        if (!into.empty() || line.rfind(key, 0) != 0) return;
        const size_t colon = line.find(':');
        if (colon == std::string::npos || line.find_first_not_of(" \t", std::strlen(key)) != colon) return;
        const size_t begin = line.find_first_not_of(" \t", colon + 1);
        into = begin == std::string::npos ? "" : line.substr(begin);
    };
    while (std::getline(cpuinfo, line)) {
        value("model name", model);
        value("cpu family", family);
        value("model", number);
    }
    std::string name = model.empty() ? "unknown CPU" : model;
    if (!family.empty() && !number.empty()) name += " (family " + family + ", model " + number + ")";
    return name;
}

double renderMs(Renderer& renderer, const Scene& scene, const std::vector<Draw>& draws, const Camera& camera,
                const PhongOptions& options, Framebuffer& fb, PhongStats& stats) {
    const auto start = std::chrono::steady_clock::now();
    stats = renderPhong(renderer, scene, draws, camera, options, fb);
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

std::string csvField(const std::string& s) {
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string out = "\"";
    for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
    return out + "\"";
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

std::string fixed(double v, int digits) {
    if (std::isinf(v)) return "inf";
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", digits, v);
    return buf;
}

// 2 significant digits, "0" for 0: relative errors span many decades.
std::string scientific(double v) {
    if (v == 0) return "0";
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.1e", v);
    return buf;
}

// The error budget of the recommendation in report.md.
constexpr double kBudgetRmsRel = 1e-3, kBudgetMaxAbs8bit = 1;
bool withinBudget(const Row& r) {
    // maxAbs is a whole number of units computed in float (1 may read as 1.0000001): compared rounded.
    return worstChannel(r.radiance.rmsRel) <= kBudgetRmsRel && std::round(r.error.maxAbs) <= kBudgetMaxAbs8bit;
}

// Indices of rows on the Pareto front of (median time, error): no other row is both faster and more accurate.
std::vector<size_t> paretoFront(const std::vector<Row>& rows, const std::function<double(const Row&)>& error) {
    std::vector<size_t> order(rows.size());
    for (size_t i = 0; i < rows.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
        return rows[a].ms.median != rows[b].ms.median ? rows[a].ms.median < rows[b].ms.median
                                                      : error(rows[a]) < error(rows[b]);
    });
    std::vector<size_t> front;
    double best = std::numeric_limits<double>::infinity();
    for (size_t i : order) {
        if (error(rows[i]) < best) {
            front.push_back(i);
            best = error(rows[i]);
        }
    }
    return front;
}

struct Box {
    double x = 0, y = 0, w = 0, h = 0;  // top left corner, size
};

bool overlap(const Box& a, const Box& b) {
    return a.x < b.x + b.w && b.x < a.x + a.w && a.y < b.y + b.h && b.y < a.y + a.h;
}

bool inside(const Box& a, const Box& area) {
    return a.x >= area.x && a.y >= area.y && a.x + a.w <= area.x + area.w && a.y + a.h <= area.y + area.h;
}

// A box for each label (sizes[i], beside the marker at centres[i]) inside area, overlapping no other label and
// no marker (a square of markerRadius around each centre): the first free spot on rings of growing radius
// around the marker, 16 directions per ring. A label with no free spot gets w = 0 (not drawn; the table
// beside the plot still lists it).
std::vector<Box> placeLabels(const std::vector<std::pair<double, double>>& centres,
                             const std::vector<std::pair<double, double>>& sizes, double markerRadius,
                             const Box& area) {
    std::vector<Box> taken;
    for (const auto& [x, y] : centres)
        taken.push_back({x - markerRadius, y - markerRadius, 2 * markerRadius, 2 * markerRadius});
    std::vector<Box> labels(centres.size());
    for (size_t i = 0; i < centres.size(); ++i) {
        const auto [x, y] = centres[i];
        const auto [w, h] = sizes[i];
        bool placed = false;
        for (double radius = markerRadius + 0.5 * h + 1; !placed && radius < area.w + area.h; radius += 0.6 * h)
            for (int k = 0; k < 16 && !placed; ++k) {
                // Up-right first, then around: the usual place of a point's label.
                const double angle = -std::numbers::pi / 4 + 2 * std::numbers::pi * k / 16;
                const double cx = x + (radius + 0.5 * w - 0.5 * h) * std::cos(angle), cy = y + radius * std::sin(angle);
                const Box box{cx - 0.5 * w, cy - 0.5 * h, w, h};
                if (!inside(box, area) ||
                    std::any_of(taken.begin(), taken.end(), [&](const Box& t) { return overlap(box, t); }))
                    continue;
                labels[i] = box;
                taken.push_back(box);
                placed = true;
            }
    }
    return labels;
}

std::string number(double v, const char* format) {
    char buf[64];
    std::snprintf(buf, sizeof buf, format, v);
    return buf;
}

// Log error against log median time, one panel per error measure, stacked over one time axis: a dot per
// variant, numbered (labels placed so that none overlaps another or a dot; the numbers key the table at
// the right), its interquartile range as a horizontal bar, the Pareto front of each panel in red.
void writePlot(const std::string& path, const std::string& scene, const std::vector<Row>& rows) {
    constexpr double kW = 1060, kLeft = 90, kPlotW = 560, kTop = 50, kPanelH = 300, kGap = 70, kMarker = 4;
    constexpr double kLabelH = 11, kDigitW = 6;  // label box: font-size 10, a digit is at most 6 px wide
    const double kH = kTop + 2 * kPanelH + kGap + 60;
    struct Panel {
        const char* title;
        const char* axis;
        double floor;  // errors below it sit on the bottom line
        std::function<double(const Row&)> error;
    };
    const Panel panels[2] = {
        {"float: RMS relative error of the linear radiance (worst channel, lit pixels)", "RMS relative error", 1e-7,
         [](const Row& r) { return worstChannel(r.radiance.rmsRel); }},
        {"8-bit: RMSE of the 8-bit image", "RMSE (8-bit units)", 1e-3, [](const Row& r) { return r.error.rmse; }},
    };
    double loMs = std::numeric_limits<double>::infinity(), hiMs = 0;
    for (const Row& r : rows) {
        loMs = std::min(loMs, r.ms.q1);
        hiMs = std::max(hiMs, r.ms.q3);
    }
    loMs = std::max(loMs, 1e-6) / 1.15;
    hiMs = std::max(hiMs * 1.15, loMs * 2);
    auto px = [&](double ms) {
        return kLeft + kPlotW * (std::log10(std::max(ms, loMs)) - std::log10(loMs)) / (std::log10(hiMs) - std::log10(loMs));
    };
    std::ofstream svg(path);
    svg << "<svg xmlns='http://www.w3.org/2000/svg' width='" << kW << "' height='" << kH
        << "' font-family='sans-serif' font-size='12'>\n"
        << "<rect width='100%' height='100%' fill='white'/>\n"
        << "<text x='" << kLeft << "' y='24' font-size='16'>" << escapeXml(scene)
        << ": error against time per variant (log–log)</text>\n";
    for (int p = 0; p < 2; ++p) {
        const Panel& panel = panels[p];
        const double top = kTop + p * (kPanelH + kGap), bottom = top + kPanelH;
        double maxErr = panel.floor * 10;
        for (const Row& r : rows) maxErr = std::max(maxErr, panel.error(r));
        const double logLo = std::log10(panel.floor), logHi = std::ceil(std::log10(maxErr) - 1e-9);
        auto py = [&](double err) {
            const double l = std::log10(std::max(err, panel.floor));
            return bottom - kPanelH * (l - logLo) / (logHi - logLo);
        };
        svg << "<text x='" << kLeft << "' y='" << top - 8 << "' font-size='13'>" << panel.title << "</text>\n"
            << "<rect x='" << kLeft << "' y='" << top << "' width='" << kPlotW << "' height='" << kPanelH
            << "' fill='none' stroke='black'/>\n";
        for (double l = logLo; l <= logHi + 1e-9; l += 1) {
            const double y = py(std::pow(10.0, l));
            svg << "<line x1='" << kLeft << "' y1='" << y << "' x2='" << kLeft + kPlotW << "' y2='" << y
                << "' stroke='#ddd'/>\n"
                << "<text x='" << kLeft - 8 << "' y='" << y + 4 << "' text-anchor='end'>"
                << (l == logLo ? "≤1e" : "1e") << int(l) << "</text>\n";
        }
        for (int decade = int(std::floor(std::log10(loMs))); decade <= int(std::ceil(std::log10(hiMs))); ++decade)
            for (double m : {1.0, 2.0, 3.0, 5.0}) {
                const double ms = m * std::pow(10.0, decade);
                if (ms < loMs || ms > hiMs) continue;
                const double x = px(ms);
                svg << "<line x1='" << x << "' y1='" << top << "' x2='" << x << "' y2='" << bottom
                    << "' stroke='#eee'/>\n"
                    << "<text x='" << x << "' y='" << bottom + 16 << "' text-anchor='middle'>" << number(ms, "%g")
                    << "</text>\n";
            }
        svg << "<text x='" << kLeft + kPlotW / 2 << "' y='" << bottom + 34
            << "' text-anchor='middle'>median ms per frame, log scale (bars: interquartile range)</text>\n"
            << "<text transform='translate(22," << (top + bottom) / 2 << ") rotate(-90)' text-anchor='middle'>"
            << panel.axis << ", log scale</text>\n";
        const std::vector<size_t> front = paretoFront(rows, panel.error);
        svg << "<polyline fill='none' stroke='#d22' stroke-width='1.5' points='";
        for (size_t i : front) svg << px(rows[i].ms.median) << "," << py(panel.error(rows[i])) << " ";
        svg << "'/>\n";
        std::vector<std::pair<double, double>> centres, sizes;
        for (size_t i = 0; i < rows.size(); ++i) {
            centres.emplace_back(px(rows[i].ms.median), py(panel.error(rows[i])));
            sizes.emplace_back(kDigitW * double(std::to_string(i + 1).size()) + 2, kLabelH);
        }
        const std::vector<Box> labels = placeLabels(centres, sizes, kMarker + 1, {kLeft, top, kPlotW, kPanelH});
        for (size_t i = 0; i < rows.size(); ++i) {
            const bool onFront = std::find(front.begin(), front.end(), i) != front.end();
            const auto [x, y] = centres[i];
            const char* colour = onFront ? "#d22" : "#36c";
            svg << "<line x1='" << px(rows[i].ms.q1) << "' y1='" << y << "' x2='" << px(rows[i].ms.q3) << "' y2='"
                << y << "' stroke='" << colour << "' stroke-width='2' opacity='0.5'/>\n"
                << "<circle class='marker' cx='" << x << "' cy='" << y << "' r='" << kMarker << "' fill='" << colour
                << "'" << (rows[i].variant.isDefault ? " stroke='black' stroke-width='1.5'" : "") << "/>\n";
            const Box& b = labels[i];
            if (b.w == 0) continue;
            const double lx = b.x + b.w / 2, ly = b.y + b.h / 2;
            const double distance = std::hypot(lx - x, ly - y);
            if (distance > kMarker + kLabelH)  // not next to its dot: a leader line from the dot's edge
                svg << "<line x1='" << x + (lx - x) * kMarker / distance << "' y1='" << y + (ly - y) * kMarker / distance
                    << "' x2='" << lx << "' y2='" << ly << "' stroke='#888' stroke-width='0.6'/>\n";
            svg << "<text class='label' data-box='" << b.x << " " << b.y << " " << b.w << " " << b.h << "' x='" << lx
                << "' y='" << b.y + b.h - 1.5 << "' text-anchor='middle' font-size='10'>" << i + 1 << "</text>\n";
        }
    }
    // The table keyed by marker number.
    const double tx = kLeft + kPlotW + 24;
    double ty = kTop + 4;
    svg << "<g font-size='11'>\n"
        << "<text x='" << tx << "' y='" << ty << "' font-weight='bold'>#</text><text x='" << tx + 22 << "' y='" << ty
        << "' font-weight='bold'>variant</text><text x='" << tx + 230 << "' y='" << ty
        << "' text-anchor='end' font-weight='bold'>ms</text><text x='" << tx + 300 << "' y='" << ty
        << "' text-anchor='end' font-weight='bold'>RMS rel</text><text x='" << tx + 370 << "' y='" << ty
        << "' text-anchor='end' font-weight='bold'>RMSE 8b</text>\n";
    for (size_t i = 0; i < rows.size(); ++i) {
        ty += 16;
        svg << "<text x='" << tx << "' y='" << ty << "'>" << i + 1 << "</text><text x='" << tx + 22 << "' y='" << ty
            << "'>" << escapeXml(rows[i].variant.name) << (rows[i].variant.isDefault ? " (default)" : "")
            << "</text><text x='" << tx + 230 << "' y='" << ty << "' text-anchor='end'>"
            << number(rows[i].ms.median, "%.2f") << "</text><text x='" << tx + 300 << "' y='" << ty
            << "' text-anchor='end'>" << scientific(worstChannel(rows[i].radiance.rmsRel)) << "</text><text x='"
            << tx + 370 << "' y='" << ty << "' text-anchor='end'>" << number(rows[i].error.rmse, "%.4f")
            << "</text>\n";
    }
    svg << "<text x='" << tx << "' y='" << ty + 24 << "' fill='#d22'>red: on the Pareto front of that panel</text>\n"
        << "<text x='" << tx << "' y='" << ty + 40 << "'>black ring: the default</text>\n"
        << "</g>\n</svg>\n";
}

}  // namespace

int reportCommand(int argc, const char** argv) {
    std::vector<std::string> scenes;
    std::string out;
    std::string widthText = "960", heightText = "540", framesText = "15";  // text: see renderCommand
    const std::vector<std::string> folders = sceneFolders();
    Options ap;
    ap.parser
        .intro("tessera report: error against run time of every renderer variant, measured against the "
               "double-precision reference. Without SCENE: every .gltf and .glb in " +
               (folders.empty() ? std::string("(no scene folder found)") : joined(folders, " and ")) +
               ", then the built-in demo scene with its spotlight's shadows on. Each variant renders one untimed "
               "warm-up frame, then the variants take turns frame by frame (round robin); the report gives each "
               "variant's median time and interquartile range, and its tessera render flags.")
        .usage("tessera report [SCENE...] --out DIR [--width W] [--height H] [--frames N]")
        .exit_on_error(false)
        .add_help(false);
    ap.arg("filename").hidden().action([&](OIIO::cspan<const char*> a) { scenes.emplace_back(a[0]); });
    ap.arg("--out %s:DIR", &out).help("folder for report.csv, report.md and the plots (created if missing)");
    ap.arg("--width %s:W", &widthText).help("image width (default 960)");
    ap.arg("--height %s:H", &heightText).help("image height (default 540)");
    ap.arg("--frames %s:N", &framesText).help("timed frames per variant after one warm-up (default 15, at least 5)");
    if (parseArguments(ap, "report", argc, argv)) return 0;
    if (out.empty()) throw UsageError("missing --out DIR");
    const int width = parseInteger(widthText, "--width"), height = parseInteger(heightText, "--height");
    const int frames = parseInteger(framesText, "--frames");
    if (frames < 5) throw UsageError("--frames must be at least 5");
    checkImageSize(width, height);
    if (scenes.empty()) {
        scenes = defaultScenes(folders);
        scenes.push_back("");  // the built-in demo scene, whose spotlight casts shadows
        std::fprintf(stderr, "tessera report: the scenes in %s and the built-in demo scene\n",
                     folders.empty() ? "(no scene folder found)" : joined(folders, " and ").c_str());
    }
    std::error_code ec;
    fs::create_directories(out, ec);
    if (ec) throw ImageError(out + ": cannot create the folder: " + ec.message());

    std::vector<Row> all;
    std::vector<std::string> sceneNames;
    bool anyShadows = false;
    Renderer one(1), two(kThreads);
    for (size_t s = 0; s < scenes.size(); ++s) {
        const Scene scene = scenes[s].empty() ? demoScene() : loadGltf(scenes[s]);
        const std::string name = scenes[s].empty() ? "demo_shadows (built-in)" : fs::path(scenes[s]).stem().string();
        sceneNames.push_back(scenes[s].empty() ? name : name + " (" + scenes[s] + ")");
        // The reference first: its warm-up frame is the image the others are compared with.
        std::vector<Variant> list = {referenceVariant()};
        for (Variant& v : variants()) list.push_back(std::move(v));
        if (std::any_of(scene.lights.begin(), scene.lights.end(), [](const Light& l) { return l.castsShadows; })) {
            anyShadows = true;
            for (Variant& v : shadowVariants()) list.push_back(std::move(v));
        }
        const std::vector<Draw> draws = sceneDraws(scene);
        const Camera camera = sceneCamera(scene, double(width) / height);
        Framebuffer reference, image, referenceRadiance, radiance;
        if (!resizeFramebuffer(reference, width, height, ColorFormat::RGBA8, DepthOutput::Discard) ||  // as the CLI's
            !resizeFramebuffer(image, width, height, ColorFormat::RGBA8, DepthOutput::Discard) ||
            !resizeFramebuffer(referenceRadiance, width, height, ColorFormat::RGBA32F, DepthOutput::Discard) ||
            !resizeFramebuffer(radiance, width, height, ColorFormat::RGBA32F, DepthOutput::Discard))
            throw std::logic_error("--width/--height passed their checks but not resizeFramebuffer's");
        std::vector<Row> rows(list.size());
        std::vector<std::vector<double>> ms(list.size());
        std::vector<double> fragmentLights(list.size());
        PhongStats stats;
        // One untimed warm-up frame per variant (it grows the renderer's storage), whose 8-bit image is measured,
        // then one untimed RGBA32F frame, whose linear radiance is.
        for (size_t v = 0; v < list.size(); ++v) {
            std::fprintf(stderr, "[scene %zu/%zu %s] warm-up %zu/%zu %s\n", s + 1, scenes.size(), name.c_str(), v + 1,
                         list.size(), list[v].name.c_str());
            Renderer& renderer = list[v].threads == 1 ? one : two;
            renderMs(renderer, scene, draws, camera, list[v].options, v ? image : reference, stats);
            fragmentLights[v] = double(stats.fragmentLights);
            renderMs(renderer, scene, draws, camera, list[v].options, v ? radiance : referenceRadiance, stats);
            rows[v].scene = name;
            rows[v].variant = list[v];
            rows[v].error = compareImages(v ? image : reference, reference);
            rows[v].radiance = compareRadiance(v ? radiance : referenceRadiance, referenceRadiance);
        }
        // Timed frames, round robin: frame f of every variant, then frame f + 1, so that every variant sees the
        // same phases of a shared machine.
        for (int f = 0; f < frames; ++f) {
            std::fprintf(stderr, "[scene %zu/%zu %s] frame %d/%d of %zu variants\n", s + 1, scenes.size(), name.c_str(),
                         f + 1, frames, list.size());
            for (size_t v = 0; v < list.size(); ++v)
                ms[v].push_back(
                    renderMs(list[v].threads == 1 ? one : two, scene, draws, camera, list[v].options, image, stats));
        }
        for (size_t v = 0; v < list.size(); ++v) {
            rows[v].ms = quartiles(ms[v]);
            rows[v].fragmentLightsPerSecond = fragmentLights[v] / (rows[v].ms.median * 1e-3);
        }
        std::string plotName = name.substr(0, name.find(' '));
        writePlot((fs::path(out) / (plotName + ".svg")).string(), name, rows);
        all.insert(all.end(), rows.begin(), rows.end());
    }

    std::ofstream csv(fs::path(out) / "report.csv");
    // Units: *_ms milliseconds; *_8bit 8-bit units (1/255 of full scale); *_rel relative errors (a ratio);
    // lit_px_* pixel counts. The channel suffix is r, g or b.
    csv << "scene,variant,default,flags,threads,median_ms,q1_ms,q3_ms,fragment_lights_per_s";
    for (const char* measure : {"max_rel", "rms_rel", "worst1pct_rms_rel"})
        for (const char* c : {"r", "g", "b"}) csv << "," << measure << "_" << c;
    csv << ",lit_px_r,lit_px_g,lit_px_b,max_abs_8bit,rmse_8bit,psnr_db,fraction_above_1\n";
    for (const Row& r : all) {
        csv << csvField(r.scene) << "," << csvField(r.variant.name) << "," << (r.variant.isDefault ? 1 : 0) << ","
            << csvField(r.variant.flags) << "," << r.variant.threads << "," << r.ms.median << "," << r.ms.q1 << ","
            << r.ms.q3 << "," << r.fragmentLightsPerSecond;
        for (const double* measure : {r.radiance.maxRel, r.radiance.rmsRel, r.radiance.worstRel})
            for (int c = 0; c < 3; ++c) csv << "," << measure[c];
        for (int c = 0; c < 3; ++c) csv << "," << r.radiance.lit[c];
        csv << "," << r.error.maxAbs << "," << r.error.rmse << "," << r.error.psnr << "," << r.error.fractionAbove1
            << "\n";
    }

    const char* forcedIsa = std::getenv("TESSERA_ISA");
    std::ofstream md(fs::path(out) / "report.md");
    md << "# tessera report: error against time\n\n"
       << "- Machine: " << machineName() << ", " << std::thread::hardware_concurrency() << " hardware threads\n"
       << "- Instruction set: " << phongIsaName() << " (the kernels renderPhong dispatched to"
       << (forcedIsa && *forcedIsa ? std::string(", TESSERA_ISA=") + forcedIsa : std::string()) << ")\n"
       << "- Resolution: " << width << "x" << height << "\n"
       << "- Threads: " << kThreads << " (poly6-1thread: 1)\n"
       << "- Frames: " << frames << " timed per variant after one untimed warm-up, round robin (frame 1 of every "
       << "variant, then frame 2, ...)" << (anyShadows ? "; shadow maps rendered every frame" : "") << "\n"
       << "- Times: the median ms per frame, and q1–q3, the interquartile range of the timed frames\n"
       << "- Float error: of the linear radiance `E + color` (an untimed RGBA32F frame, unclamped) against the "
       << "reference's, per channel over the lit pixels (reference radiance > 1e-3 in that channel), relative: "
       << "|a − r| / max(r, 1e-3). *max rel* is the largest, *RMS rel* the root mean square, *worst 1 %* the root mean "
       << "square over the worst 1 % of the lit pixels; the table shows the worst of the three channels, report.csv "
       << "each channel\n"
       << "- 8-bit error: of the 8-bit image (clamped, rounded), in 8-bit units (1/255 of full scale): the largest "
       << "channel difference, the RMSE over all channels, the PSNR and the share of pixels off by more than 1 unit\n"
       << "- Flags: each variant is `tessera render SCENE --width " << width << " --height " << height
       << " --threads " << kThreads << "` plus its flags; the default takes none\n"
       << "- Scenes: " << joined(sceneNames, ", ") << "\n"
       << "- tessera " << kVersion << "\n\n";

    // The recommendation: per scene, the fastest variant within the error budget.
    md << "## Fastest within the error budget\n\n"
       << "Budget: float RMS rel ≤ " << fixed(kBudgetRmsRel * 1e3, 0) << "e-3 in every channel and 8-bit max abs ≤ "
       << fixed(kBudgetMaxAbs8bit, 0)
       << " unit; of the variants within it, the fastest of those clearly faster than the default (q3 below the "
          "default's q1), else the default. By the times of this run; the reference (what the others are measured "
          "against) and one-thread variants excluded. Where none is within budget, the row names none and the "
          "variant of least float error.\n\n"
       << "| scene | fastest within budget | flags | median ms | default's ms | float RMS rel | 8-bit max abs |\n"
       << "|---|---|---|---:|---:|---:|---:|\n";
    for (size_t begin = 0; begin < all.size();) {
        size_t end = begin;
        while (end < all.size() && all[end].scene == all[begin].scene) ++end;
        const Row* standard = nullptr;
        for (size_t i = begin; i < end; ++i)
            if (all[i].variant.isDefault) standard = &all[i];
        // The fastest within budget among the variants clearly faster than the default (their q3 below its
        // q1); without one, the default if it is within budget, else the fastest within budget.
        const auto candidate = [](const Row& r) { return r.variant.threads == kThreads && !r.variant.options.reference; };
        const Row* best = nullptr;
        for (int pass = 0; pass < 3 && !best; ++pass)
            for (size_t i = begin; i < end; ++i) {
                const Row& r = all[i];
                if (!candidate(r) || !withinBudget(r)) continue;
                if (pass == 0 && !(standard && r.ms.q3 < standard->ms.q1)) continue;
                if (pass == 1 && &r != standard) continue;
                if (!best || r.ms.median < best->ms.median) best = &r;
            }
        md << "| " << all[begin].scene << " | ";
        if (best)
            md << best->variant.name << (best->variant.isDefault ? " (default)" : "") << " | "
               << (best->variant.flags.empty() ? std::string("(none)") : "`" + best->variant.flags + "`") << " | "
               << fixed(best->ms.median, 2) << " | " << (standard ? fixed(standard->ms.median, 2) : "–") << " | "
               << scientific(worstChannel(best->radiance.rmsRel)) << " | " << fixed(best->error.maxAbs, 0) << " |\n";
        else {
            const Row* closest = nullptr;  // least float error, for the reader to see how far the budget is
            for (size_t i = begin; i < end; ++i)
                if (candidate(all[i]) && (!closest || worstChannel(all[i].radiance.rmsRel) <
                                                          worstChannel(closest->radiance.rmsRel)))
                    closest = &all[i];
            md << "none within budget; least float error: "
               << (closest ? closest->variant.name + (closest->variant.isDefault ? " (default)" : "") : "–") << " | "
               << (closest && !closest->variant.flags.empty() ? "`" + closest->variant.flags + "`" : "(none)") << " | "
               << (closest ? fixed(closest->ms.median, 2) : "–") << " | "
               << (standard ? fixed(standard->ms.median, 2) : "–") << " | "
               << (closest ? scientific(worstChannel(closest->radiance.rmsRel)) : "–") << " | "
               << (closest ? fixed(closest->error.maxAbs, 0) : "–") << " |\n";
        }
        begin = end;
    }

    md << "\n## Every variant\n\n"
       << "| scene | variant | flags | median ms | q1–q3 ms | G fragment-lights/s | float max rel | float RMS rel "
          "| float worst 1 % | 8-bit max abs (units) | 8-bit RMSE (units) | PSNR dB | > 1 unit |\n"
       << "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    for (const Row& r : all)
        md << "| " << r.scene << " | " << r.variant.name << (r.variant.isDefault ? " (default)" : "") << " | "
           << (r.variant.flags.empty() ? std::string("(none)") : "`" + r.variant.flags + "`") << " | "
           << fixed(r.ms.median, 2) << " | " << fixed(r.ms.q1, 2) << "–" << fixed(r.ms.q3, 2) << " | "
           << fixed(r.fragmentLightsPerSecond * 1e-9, 3) << " | " << scientific(worstChannel(r.radiance.maxRel))
           << " | " << scientific(worstChannel(r.radiance.rmsRel)) << " | "
           << scientific(worstChannel(r.radiance.worstRel)) << " | " << fixed(r.error.maxAbs, 0) << " | "
           << fixed(r.error.rmse, 4) << " | " << fixed(r.error.psnr, 1) << " | "
           << fixed(100 * r.error.fractionAbove1, 3) << "% |\n";
    md << "\n## Variants\n\n";
    auto describe = [&](const Variant& v, const char* note) {
        md << "- **" << v.name << "**" << (v.isDefault ? " (default)" : "") << note << ", "
           << (v.flags.empty() ? std::string("no flags") : "`" + v.flags + "`") << ": " << v.trade << ".\n";
    };
    describe(referenceVariant(), "");
    for (const Variant& v : variants()) describe(v, "");
    if (anyShadows)
        for (const Variant& v : shadowVariants()) describe(v, " (scenes with shadow-casting lights)");
    std::fprintf(stderr, "wrote %s/report.csv, report.md and %zu plot(s)\n", out.c_str(), scenes.size());
    return 0;
}

}  // namespace tessera::cli
