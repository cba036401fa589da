#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>

// catch_discover_tests (tests/CMakeLists.txt) registers each test case with CTest through a CMake
// list, in which an unbalanced [ or ] groups what follows: a name with one merged the next 58 test
// cases into one that matched nothing, and they stopped running without a failure.
TEST_CASE("every test case name has balanced square brackets, so that CTest registers each", "[runner]") {
    for (const Catch::TestCase& test : Catch::getRegistryHub().getTestCaseRegistry().getAllTests()) {
        int depth = 0;
        bool balanced = true;
        for (char c : test.name) {
            depth += c == '[' ? 1 : c == ']' ? -1 : 0;
            balanced &= depth >= 0;
        }
        INFO(test.name);
        CHECK((balanced && depth == 0));
    }
}
