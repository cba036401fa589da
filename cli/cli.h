// Pieces shared by the tessera subcommands.
#pragma once
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <OpenImageIO/argparse.h>

#include "tessera/camera.h"
#include "tessera/phong.h"

namespace tessera::cli {

inline constexpr const char* kVersion = "0.1.0";

// A bad command line: exit code 2.
struct UsageError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

std::vector<double> parseNumbers(const std::string& text, const char* what);
// One finite time in seconds (--time T); throws UsageError naming the option `what` otherwise.
double parseTime(const std::string& text, const char* what);
// The whole of text as an int; throws UsageError naming the option `what` otherwise.
int parseInteger(const std::string& text, const char* what);

// A subcommand's options: OIIO's ArgParse, and the option names it was given, for suggestions on a typo.
struct Options {
    OIIO::ArgParse parser;
    std::vector<std::string> names;  // "--width", "-o", ...
    template <class... T>
    OIIO::ArgParse::Arg& arg(const char* spec, T... args) {
        const std::string all(spec), name = all.substr(0, all.find(' '));
        if (name.size() > 1 && name[0] == '-') names.push_back(name);
        return parser.arg(spec, args...);
    }
};

// Adds --help and -h, parses (taking --name=value as --name value); throws UsageError on a bad command
// line, naming the closest option to an unknown one. True: help was printed, exit 0.
bool parseArguments(Options& options, const char* command, int argc, const char** argv);

// Throws UsageError unless width and height are within the framebuffer's limits.
void checkImageSize(int width, int height);
PowMode parsePow(const std::string& name);
RsqrtMode parseRsqrt(const std::string& name);

// A file the command reads (a views file) that cannot be used: exit code 1.
struct InputError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// One camera of --camera or of a --views file, before the scene gives the defaults.
struct ViewSpec {
    bool matrix = false;  // worldFromView given; else eye, target and up
    glm::dvec3 eye{0.0}, target{0.0, 0.0, -1.0}, up{0.0, 1.0, 0.0};
    glm::dmat4 worldFromView{1.0};
    std::optional<double> yfovDegrees;  // none: the scene camera's
};

// What makes v no camera: the member at fault and the problem, or an empty problem.
struct ViewProblem {
    std::string member, problem;
};
[[nodiscard]] ViewProblem viewProblem(const ViewSpec& v);

// v's camera, with the yfov (unless v has one), znear and zfar of the scene's camera `defaults`.
[[nodiscard]] Camera viewCamera(const ViewSpec& v, const Camera& defaults);

// The JSON array of views in path; throws InputError naming the file, the JSON pointer and the problem
// ("views.json: /2/up: is parallel to the view direction").
[[nodiscard]] std::vector<ViewSpec> loadViews(const std::string& path);

// Where path's extension starts (its size when it has none).
[[nodiscard]] size_t extensionStart(const std::string& path);

// Frame `index` of a sequence written to output: out.png -> out_0012.png (at least 4 digits). The index
// runs over the views; a time range would run inside each view (index = view * times + time).
[[nodiscard]] std::string sequencePath(const std::string& output, size_t index);

int renderCommand(int argc, const char** argv);
int reportCommand(int argc, const char** argv);

}  // namespace tessera::cli
