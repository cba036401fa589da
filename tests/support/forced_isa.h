// TESSERA_ISA set (or unset) for one scope, restored at its end: for tests that choose the kernels of a
// process they start, or check selectedIsa (tessera/cpu.h).
#pragma once
#include <cstdlib>
#include <optional>
#include <string>

namespace tessera::test {

class ForcedIsa {
public:
    explicit ForcedIsa(const char* value) {
        if (const char* old = std::getenv("TESSERA_ISA")) saved_ = old;
        set(value);
    }
    ~ForcedIsa() { set(saved_ ? saved_->c_str() : nullptr); }
    ForcedIsa(const ForcedIsa&) = delete;
    ForcedIsa& operator=(const ForcedIsa&) = delete;

private:
    static void set(const char* value) {  // nullptr unsets it
        if (value)
            setenv("TESSERA_ISA", value, 1);
        else
            unsetenv("TESSERA_ISA");
    }

    std::optional<std::string> saved_;
};

}  // namespace tessera::test
