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
// The whole of text as an int; throws UsageError naming the option `what` otherwise.
int parseInteger(const std::string& text, const char* what);

// Adds --help, parses; throws UsageError on a bad command line. True: help was printed, exit 0.
bool parseArguments(OIIO::ArgParse& ap, int argc, const char** argv);

// Throws UsageError unless width and height are within the framebuffer's limits.
void checkImageSize(int width, int height);
PowMode parsePow(const std::string& name);
RsqrtMode parseRsqrt(const std::string& name);

int renderCommand(int argc, const char** argv);
int reportCommand(int argc, const char** argv);

}  // namespace tessera::cli
