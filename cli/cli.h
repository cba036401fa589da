// Pieces shared by the tessera subcommands.
#pragma once
#include <stdexcept>
#include <string>
#include <vector>

#include <OpenImageIO/argparse.h>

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

int renderCommand(int argc, const char** argv);
int reportCommand(int argc, const char** argv);

}  // namespace tessera::cli
