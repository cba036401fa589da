// Catch2 checks of a vector against the one expected, component by component, printing both.
#pragma once
#include <cmath>

#include <catch2/catch.hpp>
#include <glm/glm.hpp>

namespace tessera::test {

inline void checkVec(const glm::dvec3& got, const glm::dvec3& want, double eps = 1e-9) {
    INFO("got (" << got.x << ", " << got.y << ", " << got.z << "), want (" << want.x << ", " << want.y << ", " << want.z
                 << ")");
    CHECK(std::abs(got.x - want.x) <= eps);
    CHECK(std::abs(got.y - want.y) <= eps);
    CHECK(std::abs(got.z - want.z) <= eps);
}
// A float vector: within float precision of values of order 1.
inline void checkVec(const glm::vec3& got, const glm::dvec3& want, double eps = 1e-5) {
    checkVec(glm::dvec3(got), want, eps);
}

}  // namespace tessera::test
