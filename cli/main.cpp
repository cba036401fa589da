// tessera: the command-line renderer.
//   tessera render [SCENE] -o OUT [--width W] [--height H] [--threads N] [--frames N] [--stats json] ...
// Exit codes: 0 success, 1 input error (scene, image), 2 usage error.
#include <OpenImageIO/argparse.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <optional>
#include <numbers>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#if defined(__GLIBC__)
#include <malloc.h>
#endif
#include <unistd.h>

#include "tessera/gltf.h"
#include "tessera/image.h"
#include "tessera/phong.h"
#include "cli.h"
#include "median.h"

namespace tessera::cli {

std::vector<double> parseNumbers(const std::string& text, const char* what) {
    if (text.empty() || text.back() == ',') throw UsageError(std::string(what) + ": a value is missing in '" + text + "'");
    std::vector<double> values;
    std::stringstream in(text);
    std::string item;
    while (std::getline(in, item, ',')) {
        try {
            size_t used = 0;
            values.push_back(std::stod(item, &used));
            if (used != item.size() || !std::isfinite(values.back())) throw std::invalid_argument(item);
        } catch (const std::exception&) {
            throw UsageError(std::string(what) + ": '" + item + "' is not a finite number");
        }
    }
    return values;
}

double parseTime(const std::string& text, const char* what) {
    const std::vector<double> values = parseNumbers(text, what);
    if (values.size() != 1) throw UsageError(std::string(what) + " takes one time in seconds, not '" + text + "'");
    return values[0];
}

int parseInteger(const std::string& text, const char* what) {
    int value = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (ec != std::errc() || end != text.data() + text.size() || text.empty())
        throw UsageError(std::string(what) + ": '" + text + "' is not a whole number in the range of int");
    return value;
}

namespace {

// Edits (insertions, deletions, substitutions) that take a to b.
size_t editDistance(const std::string& a, const std::string& b) {
    std::vector<size_t> row(b.size() + 1);
    for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (size_t i = 1; i <= a.size(); ++i) {
        size_t diagonal = row[0];
        row[0] = i;
        for (size_t j = 1; j <= b.size(); ++j) {
            const size_t above = row[j];
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
            diagonal = above;
        }
    }
    return row[b.size()];
}

}  // namespace

bool parseArguments(Options& options, const char* command, int argc, const char** argv) {
    bool help = false;
    options.arg("--help", &help).help("print this help");
    options.arg("-h", &help).hidden();
    // --name=value as --name value.
    std::vector<std::string> split;
    for (int i = 0; i < argc; ++i) {
        const std::string a = argv[i];
        const size_t equals = a.find('=');
        if (i > 0 && a.rfind("--", 0) == 0 && equals != std::string::npos) {
            split.push_back(a.substr(0, equals));
            split.push_back(a.substr(equals + 1));
        } else {
            split.push_back(a);
        }
    }
    std::vector<const char*> args;
    for (const std::string& a : split) args.push_back(a.c_str());
    if (options.parser.parse_args(int(args.size()), args.data()) < 0) {
        const std::string hint = std::string(" (see 'tessera ") + command + " --help')";
        for (size_t i = 1; i < split.size(); ++i) {
            const std::string& a = split[i];
            if (a.size() < 2 || a[0] != '-' || (a[1] >= '0' && a[1] <= '9') ||
                std::find(options.names.begin(), options.names.end(), a) != options.names.end())
                continue;
            std::string closest;
            size_t best = 3;  // at most 2 edits away
            for (const std::string& name : options.names)
                if (const size_t d = editDistance(a, name); d < best) best = d, closest = name;
            throw UsageError("unknown option '" + a + "'" + (closest.empty() ? "" : "; did you mean " + closest + "?") +
                             hint);
        }
        throw UsageError(options.parser.geterror() + hint);
    }
    if (help) options.parser.print_help();
    return help;
}

void checkImageSize(int width, int height) {
    if (width < 1 || height < 1 || width > kMaxFramebufferSize || height > kMaxFramebufferSize)
        throw UsageError("--width and --height must be in [1, " + std::to_string(kMaxFramebufferSize) + "], not " +
                         std::to_string(width) + "x" + std::to_string(height));
}

PowMode parsePow(const std::string& s) {
    if (s == "libm") return tessera::PowMode::Libm;
    if (s == "poly6") return tessera::PowMode::Poly6;
    if (s == "poly4") return tessera::PowMode::Poly4;
    if (s == "poly2") return tessera::PowMode::Poly2;
    throw UsageError("--pow must be libm, poly6, poly4 or poly2, not '" + s + "'");
}

RsqrtMode parseRsqrt(const std::string& s) {
    if (s == "exact") return tessera::RsqrtMode::Exact;
    if (s == "newton") return tessera::RsqrtMode::Newton;
    if (s == "fast") return tessera::RsqrtMode::Fast;
    throw UsageError("--rsqrt must be exact, newton or fast, not '" + s + "'");
}

bool endsWith(std::string s, const std::string& suffix) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// --aov's list as Aov bits.
uint32_t parseAovs(const std::string& list) {
    if (list.empty()) return 0;
    if (list.back() == ',') throw UsageError("--aov: a name is missing in '" + list + "'");
    uint32_t aovs = 0;
    std::stringstream in(list);
    for (std::string name; std::getline(in, name, ',');) {
        const uint32_t aov = aovNamed(name);
        if (!aov)
            throw UsageError("--aov: '" + name +
                             "' is not depth, depth.ndc, normal, position, instance, primitive or material");
        aovs |= aov;
    }
    return aovs;
}

// The single bits of aovs, in order.
std::vector<uint32_t> aovBits(uint32_t aovs) {
    std::vector<uint32_t> bits;
    for (uint32_t b = 1; b & kAovAll; b <<= 1)
        if (aovs & b) bits.push_back(b);
    return bits;
}

// Where an AOV goes beside a non-EXR image: out.png -> out.<aov>.exr.
std::string aovPath(const std::string& image, Aov aov) {
    return image.substr(0, extensionStart(image)) + "." + aovName(aov) + ".exr";
}

int renderCommand(int argc, const char** argv) {
    using namespace tessera;
    std::vector<std::string> positional;
    std::string output, stats, camera, powName = "poly6", rsqrtName = "newton", lightsName = "auto";
    // Numbers are read as text: ArgParse's %d takes "12abc" as 12 and "1e3" as 1.
    std::string widthText = "1280", heightText = "720", threadsText = "0", framesText = "0";
    std::string shadowMapText = std::to_string(tessera::kDefaultShadowMapSize);
    bool shadows = false, noShadows = false, srgb = false;
    std::string epsilonText = "0", timeText, animationText, aovText, viewsFile, orbitText, rangeText;
    bool reference = false, generic = false, noCull = false;

    Options ap;
    ap.parser.intro("tessera render: render a glTF 2.0 scene (or the built-in demo scene) with forward Phong lighting")
        .usage("tessera render [SCENE.gltf|.glb] -o OUT.(png|jpg|tif|exr) [options]")
        .exit_on_error(false)
        .add_help(false);
    ap.arg("filename").hidden().action([&](OIIO::cspan<const char*> a) { positional.emplace_back(a[0]); });
    ap.arg("-o %s:OUT", &output).help("output image; the format follows the extension (EXR: unclamped float)");
    ap.arg("--output %s:OUT", &output).help("the same as -o");
    ap.arg("--width %s:W", &widthText).help("image width in pixels (default 1280)");
    ap.arg("--height %s:H", &heightText).help("image height in pixels (default 720)");
    ap.arg("--threads %s:N", &threadsText).help("render threads (default: all hardware threads)");
    ap.arg("--frames %s:N", &framesText)
        .help("render 1 warm-up and N timed frames; print median and minimum ms per frame");
    ap.arg("--stats %s:FORMAT", &stats).help("'json': print one JSON object with the frame statistics on stdout");
    ap.arg("--camera %s:EYE,TARGET[,UP[,YFOV]]", &camera)
        .help("override the camera: ex,ey,ez,tx,ty,tz[,ux,uy,uz[,yfov_degrees]]");
    ap.arg("--reference", &reference).help("evaluate every shading term in double precision");
    ap.arg("--pow %s:MODE", &powName).help("specular pow: libm, poly6 (default), poly4, poly2");
    ap.arg("--rsqrt %s:MODE", &rsqrtName)
        .help("1/sqrt and 1/x: exact (IEEE), newton (default: estimate + Newton step), fast (estimate)");
    ap.arg("--generic", &generic).help("use the generic light loop instead of the specialized one");
    ap.arg("--no-cull", &noCull).help("evaluate every light at every pixel (no per-tile light lists)");
    ap.arg("--epsilon %s:E", &epsilonText).help("per-tile culling tolerance for lights without range (default 0: exact)");
    ap.arg("--lights %s:SOURCE", &lightsName)
        .help("auto (default: the scene's lights, or the camera rig when it has none), scene, rig");
    ap.arg("--srgb", &srgb).help("8-bit output sRGB-encoded (IEC 61966-2-1) and tagged so; default: linear");
    ap.arg("--shadows", &shadows).help("every light casts shadows, the camera rig's included");
    ap.arg("--no-shadows", &noShadows).help("no light casts shadows (default: those with extras.phong.shadows)");
    ap.arg("--time %s:T", &timeText)
        .help("pose the scene at T seconds of its glTF animation (clamped to its keys); without it nodes keep "
              "their own transforms, and skins and morph weights still apply");
    ap.arg("--animation %s:N", &animationText).help("the animation --time samples, from 0 (default 0: the first)");
    ap.arg("--shadow-map %s:N", &shadowMapText)
        .help("texels per side of each shadow map and cube face (default " +
              std::to_string(tessera::kDefaultShadowMapSize) + ")");
    ap.arg("--aov %s:LIST", &aovText)
        .help("also write AOVs, comma-separated: depth, depth.ndc, normal, position, instance, primitive, material; "
              "channels of an EXR output, else OUT.<aov>.exr beside it");
    ap.arg("--views %s:FILE.json", &viewsFile)
        .help("render a sequence, one image per view of the JSON array: {\"eye\":[x,y,z], \"target\":[x,y,z], "
              "\"up\":[x,y,z], \"yfov\":degrees} (up, yfov optional, as --camera) or {\"matrix\":[16 numbers, "
              "column-major camera-to-world], \"yfov\":degrees}; OUT gets _0000, _0001, ... before its extension");
    ap.arg("--orbit %s:N", &orbitText)
        .help("render a sequence of N views on a turntable around the scene's bounds (view 0: the default camera)");
    ap.arg("--range %s:I:J", &rangeText)
        .help("render only views [I, J) of the sequence (zero-based), keeping their indices in the file names");
    if (parseArguments(ap, "render", argc, argv)) return 0;
    if (positional.size() > 1) throw UsageError("expected at most one scene file");
    if (output.empty()) throw UsageError("missing -o OUT (the output image)");
    const int width = parseInteger(widthText, "--width"), height = parseInteger(heightText, "--height");
    const int threads = parseInteger(threadsText, "--threads"), frames = parseInteger(framesText, "--frames");
    checkImageSize(width, height);  // before the scene is loaded or the frame allocated
    if (threads < 0 || threads > 1024)
        throw UsageError("--threads must be in [0, 1024]");  // each thread gets ~100 KB of tile scratch
    if (frames < 0) throw UsageError("--frames must be >= 0");
    if (!stats.empty() && stats != "json") throw UsageError("--stats supports only 'json'");
    const std::vector<double> epsilonValues = parseNumbers(epsilonText, "--epsilon");
    const double epsilon = epsilonValues.size() == 1 ? epsilonValues[0] : -1;
    if (!(epsilon >= 0 && epsilon < 1)) throw UsageError("--epsilon must be one number in [0, 1), not " + epsilonText);
    if (shadows && noShadows) throw UsageError("--shadows and --no-shadows contradict each other");
    const int shadowMapSize = parseInteger(shadowMapText, "--shadow-map");
    if (shadowMapSize < tessera::kMinShadowMapSize || shadowMapSize > tessera::kMaxShadowMapSize)
        throw UsageError("--shadow-map must be in [" + std::to_string(tessera::kMinShadowMapSize) + ", " +
                         std::to_string(tessera::kMaxShadowMapSize) + "], not " + shadowMapText);
    tessera::PhongOptions options;
    options.reference = reference;
    options.pow = parsePow(powName);
    options.rsqrt = parseRsqrt(rsqrtName);
    options.specialized = !generic;
    options.cullLights = !noCull;
    options.cullEpsilon = float(epsilon);
    options.shadows = shadows ? tessera::Shadows::All : noShadows ? tessera::Shadows::Off : tessera::Shadows::PerLight;
    options.shadowMapSize = shadowMapSize;
    if (lightsName == "auto")
        options.lights = tessera::LightSource::Auto;
    else if (lightsName == "scene")
        options.lights = tessera::LightSource::Scene;
    else if (lightsName == "rig")
        options.lights = tessera::LightSource::CameraRig;
    else
        throw UsageError("--lights must be auto, scene or rig, not '" + lightsName + "'");
    std::optional<double> time;
    if (!timeText.empty()) time = parseTime(timeText, "--time");
    const int animation = animationText.empty() ? 0 : parseInteger(animationText, "--animation");
    if (!animationText.empty() && !time) throw UsageError("--animation picks what --time samples: give --time too");
    if (animation < 0) throw UsageError("--animation must be >= 0, not " + animationText);
    std::optional<ViewSpec> cameraView;  // --camera
    if (!camera.empty()) {
        const std::vector<double> v = parseNumbers(camera, "--camera");
        if (v.size() != 6 && v.size() != 9 && v.size() != 10)
            throw UsageError("--camera takes 6, 9 or 10 comma-separated numbers");
        ViewSpec c;
        c.eye = {v[0], v[1], v[2]};
        c.target = {v[3], v[4], v[5]};
        if (v.size() >= 9) c.up = {v[6], v[7], v[8]};
        if (v.size() == 10) c.yfovDegrees = v[9];
        if (const ViewProblem p = viewProblem(c); !p.problem.empty())
            throw UsageError("--camera: " + p.member + " " + p.problem);
        cameraView = c;
    }
    // The sequence: --views or --orbit; a single image otherwise.
    if (!viewsFile.empty() + !orbitText.empty() + cameraView.has_value() > 1)
        throw UsageError("--camera, --views and --orbit each choose the views: give one of them");
    const bool sequence = !viewsFile.empty() || !orbitText.empty();
    if (sequence && frames > 0)
        throw UsageError("--frames times one view; a sequence (--views, --orbit) prints its own rate");
    if (!rangeText.empty() && !sequence) throw UsageError("--range selects views of --views or --orbit");
    std::vector<ViewSpec> views;  // --views
    size_t viewCount = 1;
    if (!viewsFile.empty()) {
        views = loadViews(viewsFile);
        viewCount = views.size();
    } else if (!orbitText.empty()) {
        const int n = parseInteger(orbitText, "--orbit");
        if (n < 1) throw UsageError("--orbit must be >= 1, not " + orbitText);
        viewCount = size_t(n);
    }
    size_t first = 0, last = viewCount;  // the views rendered: [first, last)
    if (!rangeText.empty()) {
        const size_t colon = rangeText.find(':');
        const std::string range = "--range: '" + rangeText + "' is not I:J with 0 <= I < J <= " +
                                  std::to_string(viewCount) + " (the sequence's length)";
        if (colon == std::string::npos) throw UsageError(range);
        const int i = parseInteger(rangeText.substr(0, colon), "--range"),
                  j = parseInteger(rangeText.substr(colon + 1), "--range");
        if (!(i >= 0 && i < j && size_t(j) <= viewCount)) throw UsageError(range);
        first = size_t(i);
        last = size_t(j);
    }
    auto imagePath = [&](size_t view) { return sequence ? sequencePath(output, view) : output; };

    const uint32_t aovs = parseAovs(aovText);
    const bool exr = endsWith(output, ".exr");
    if (srgb && exr) throw UsageError("--srgb is for 8-bit formats; " + output + " stores linear float");
    try {  // before the scene is read: a render whose images cannot be written is not started
        for (size_t view = first; view < last; ++view) {
            tessera::checkImageOutput(imagePath(view));
            if (!exr)
                for (uint32_t a : aovBits(aovs)) tessera::checkImageOutput(aovPath(imagePath(view), tessera::Aov(a)));
        }
    } catch (const tessera::ImageError& e) {
        throw UsageError(e.what());
    }

    tessera::Scene scene = positional.empty() ? tessera::demoScene() : tessera::loadGltf(positional[0]);
    for (const std::string& w : scene.warnings) std::cerr << "tessera: warning: " << w << "\n";
    const std::string sceneLabel = positional.empty() ? "the scene" : positional[0];  // for messages
    const size_t animations = scene.rig.animations.size();
    if (time && !animationText.empty() && size_t(animation) >= animations)
        throw UsageError("--animation " + animationText + ": " + sceneLabel +
                         " has " + (animations == 0 ? "no animations" : std::to_string(animations) + " (0 to " +
                                                                             std::to_string(animations - 1) + ")"));
    if (time && animations == 0)
        std::cerr << "tessera: warning: " << sceneLabel
                  << " has no animations: --time poses nothing\n";
    else if (time)
        tessera::poseScene(scene, *time, size_t(animation));
    if (scene.instances.empty())
        std::cerr << "tessera: warning: " << sceneLabel
                  << " has no meshes in its default scene: the image is black\n";
    const double aspect = double(width) / height;
    const tessera::Camera defaultView = tessera::sceneCamera(scene, aspect);
    auto viewAt = [&](size_t v) {  // view v of the sequence, or the one view
        if (!views.empty()) return viewCamera(views[v], defaultView);
        if (!orbitText.empty())
            return tessera::orbitCamera(scene, aspect, 2 * std::numbers::pi * double(v) / double(viewCount));
        return cameraView ? viewCamera(*cameraView, defaultView) : defaultView;
    };
    tessera::Camera view = viewAt(first);

    tessera::Framebuffer fb;
    if (!resizeFramebuffer(fb, width, height, exr || srgb ? tessera::ColorFormat::RGBA32F : tessera::ColorFormat::RGBA8,
                           tessera::DepthOutput::Discard))  // the image files hold colour only
        throw std::logic_error("--width/--height passed their checks but not resizeFramebuffer's");
    tessera::resizeAovs(fb, aovs);
    tessera::Renderer renderer(threads);
    const std::vector<tessera::Draw> draws = tessera::sceneDraws(scene);
    std::vector<double> times;
    auto write = [&](const std::string& path) {
        tessera::writeImage(path, fb, srgb ? tessera::ImageEncoding::Srgb : tessera::ImageEncoding::Linear);
        if (!exr)
            for (uint32_t a : aovBits(aovs)) tessera::writeAovImage(aovPath(path, tessera::Aov(a)), fb, a);
    };
    if (sequence) {
        // One load and one renderer for every view; the frames' times exclude the writing of the images.
        const bool progress = ::isatty(2) != 0;
        const auto start = std::chrono::steady_clock::now();
        for (size_t v = first; v < last; ++v) {
            view = viewAt(v);
            const auto t0 = std::chrono::steady_clock::now();
            tessera::renderPhong(renderer, scene, draws, view, options, fb);
            times.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
            write(imagePath(v));
            if (progress)
                std::fprintf(stderr, "\rtessera: view %zu of %zu written (%s)", v - first + 1, last - first,
                             imagePath(v).c_str());
        }
        if (progress) std::fprintf(stderr, "\n");
        const double wall = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
        if (stats != "json")
            std::printf("%zu view%s at %dx%d on %d thread%s: median %.3f ms per view rendering, %.3f ms with writing\n",
                        last - first, last - first == 1 ? "" : "s", width, height, renderer.threads(),
                        renderer.threads() == 1 ? "" : "s", tessera::median(times), wall / double(last - first));
    } else {
        for (int frame = 0; frame < std::max(1, frames + (frames > 0 ? 1 : 0)); ++frame) {
            const auto start = std::chrono::steady_clock::now();
            tessera::renderPhong(renderer, scene, draws, view, options, fb);
            const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
            if (frames == 0 || frame > 0) times.push_back(ms);  // frame 0 is the warm-up when timing
        }
        write(output);
    }

    const double median = tessera::median(times), fastest = *std::min_element(times.begin(), times.end());
    const tessera::RenderStats& s = renderer.stats();
    if (stats == "json") {
        nlohmann::json j;
        j["scene"] = positional.empty() ? "demo_spot (built-in)" : positional[0];
        j["width"] = width;
        j["height"] = height;
        j["threads"] = renderer.threads();
        j["frames"] = times.size();
        if (time) j["time"] = *time, j["animation"] = animation;
        if (sequence) j["views"] = {first, last};
        j["median_ms"] = median;
        j["min_ms"] = fastest;
        j["triangles"] = s.triangles;
        j["setup_triangles"] = s.setupTriangles;
        j["fragments_shaded"] = s.fragmentsShaded;
        j["lights"] = tessera::frameLights(scene, view, options.lights).size();
        j["camera_rig"] = tessera::usesCameraRig(scene, options.lights);
        j["isa"] = reference ? "double reference" : tessera::phongIsaName();
        j["stage_ms"] = {{"vertex", s.vertexMs},
                         {"clip_setup_bin", s.setupBinMs},
                         {"tiles_wall", s.tilesMs},
                         {"raster_thread_sum", s.rasterMs},
                         {"shade_thread_sum", s.shadeMs},
                         {"shadow_maps", s.shadowMs}};
        j["shadow_maps"] = {{"rendered", s.shadowMapsRendered}, {"kept", s.shadowMapsKept}};
        std::cout << j.dump(2) << "\n";
    } else if (frames > 0 && !sequence) {
        std::printf("%d frame%s at %dx%d on %d thread%s: median %.3f ms, min %.3f ms per frame\n",
                    int(times.size()), times.size() == 1 ? "" : "s", width, height, renderer.threads(),
                    renderer.threads() == 1 ? "" : "s", median, fastest);
    }
    return 0;
}

namespace {

void printHelp() {
    std::cout << "tessera " << kVersion << ": a tile-based CPU rasterizer with forward Phong lighting\n\n"
              << "usage:\n"
              << "  tessera render [SCENE.gltf|.glb] -o OUT.png [options]   render (default: built-in demo scene)\n"
              << "  tessera help render                                    render options (or render --help)\n"
              << "  tessera report [SCENE...] --out DIR                      error against time of every variant\n"
              << "  tessera --version\n";
}

}  // namespace
}  // namespace tessera::cli

int main(int argc, const char** argv) {
    using namespace tessera::cli;
#if defined(__GLIBC__)
    // glibc raises its mmap threshold (up to 32 MB) whenever a larger mapped block is freed, as the glTF
    // loader's file and buffers are. Every later block up to that size then comes from the heap, where
    // those a growing vector leaves behind stay resident: about 10 MB of the peak with mesh_1m. A fixed
    // threshold (the default, 128 KiB) keeps large blocks in mappings of their own, returned when freed.
    // Frames allocate nothing once capacities have grown, so this costs no frame time.
    mallopt(M_MMAP_THRESHOLD, 128 * 1024);
#endif
    try {
        if (argc < 2) {
            printHelp();
            return 2;
        }
        const std::string command = argv[1];
        if (command == "--help" || command == "-h" || (command == "help" && argc == 2)) {
            printHelp();
            return 0;
        }
        if (command == "help") {  // help COMMAND: that command's --help
            const std::string about = argv[2];
            const char* helpArgs[] = {argv[2], "--help"};
            if (about == "render") return renderCommand(2, helpArgs);
            if (about == "report") return reportCommand(2, helpArgs);
            throw UsageError("no help for '" + about + "': the commands are render and report (try 'tessera --help')");
        }
        if (command == "--version") {
            std::cout << "tessera " << kVersion << "\n";
            return 0;
        }
        if (command == "render") return renderCommand(argc - 1, argv + 1);
        if (command == "report") return reportCommand(argc - 1, argv + 1);
        throw UsageError("unknown command '" + command + "' (try 'tessera --help')");
    } catch (const UsageError& e) {
        std::cerr << "tessera: " << e.what() << "\n";
        return 2;
    } catch (const std::invalid_argument& e) {  // options the library refuses (a pow/rsqrt pair not built, TESSERA_ISA)
        std::cerr << "tessera: " << e.what() << "\n";
        return 2;
    } catch (const tessera::SceneError& e) {
        std::cerr << "tessera: " << e.what() << "\n";
        return 1;
    } catch (const tessera::ImageError& e) {
        std::cerr << "tessera: " << e.what() << "\n";
        return 1;
    } catch (const InputError& e) {
        std::cerr << "tessera: " << e.what() << "\n";
        return 1;
    } catch (const std::exception& e) {
        std::cerr << "tessera: " << e.what() << "\n";
        return 1;
    }
}
