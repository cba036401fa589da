// Pieces shared by the tessera subcommands.
#pragma once
#include <stdexcept>
#include <string>
#include <vector>

#include "tessera/phong.h"

namespace tessera::cli {

inline constexpr const char* kVersion = "0.1.0";

// A bad command line: exit code 2.
struct UsageError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

std::vector<double> parseNumbers(const std::string& text, const char* what);
PowMode parsePow(const std::string& name);
RsqrtMode parseRsqrt(const std::string& name);

int renderCommand(int argc, const char** argv);
int reportCommand(int argc, const char** argv);

}  // namespace tessera::cli
