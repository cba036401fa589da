// Camera and projection conventions.
// World and view space are right-handed, the camera looks down -Z with +Y up (glTF).
// Clip space: x, y in [-w, w]; reversed-Z depth z/w in [0, 1], 1 at znear, 0 at zfar
// (0 at infinity when zfar is infinite). Keeps surface order right even with znear = 1e-4.
#pragma once
#include <glm/glm.hpp>
#include <limits>

namespace tessera {

inline constexpr float kInfinity = std::numeric_limits<float>::infinity();

struct Camera {
    glm::dmat4 worldFromView{1.0};     // camera pose (rotation + translation; scale is ignored)
    double yfov = 0.7853981633974483;  // radians
    double znear = 0.1;
    double zfar = kInfinity;  // infinity = no far plane
};

// Reversed-Z perspective projection, for the aspect ratio width/height.
[[nodiscard]] glm::dmat4 reversedZPerspective(double yfovRadians, double aspect, double znear, double zfar);

// A camera at eye looking at target, up as close to `up` as the view direction allows. The field of view
// is in radians, as in glTF (the CLI's --camera takes degrees).
[[nodiscard]] Camera lookAt(glm::dvec3 eye, glm::dvec3 target, glm::dvec3 up, double yfovRadians, double znear,
                            double zfar);

[[nodiscard]] glm::dvec3 cameraPosition(const Camera& camera);
[[nodiscard]] glm::dmat4 viewFromWorld(const Camera& camera);
[[nodiscard]] glm::dmat4 clipFromWorld(const Camera& camera, double aspect);

}  // namespace tessera
