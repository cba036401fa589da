#include "tessera/camera.h"

#include <cmath>

namespace tessera {

glm::dmat4 reversedZPerspective(double yfov, double aspect, double znear, double zfar) {
    const double f = 1.0 / std::tan(yfov / 2);
    glm::dmat4 m(0.0);  // column-major: m[column][row]
    m[0][0] = f / aspect;
    m[1][1] = f;
    m[2][3] = -1.0;  // w_clip = -z_view
    if (std::isinf(zfar)) {
        m[3][2] = znear;  // z_clip = znear: depth = znear / w, 1 at the near plane, 0 at infinity
    } else {
        // depth = a + b / w with depth(znear) = 1 and depth(zfar) = 0
        m[2][2] = znear / (zfar - znear);  // z_clip = a*w + b, a = -n/(f-n), b = n*f/(f-n), w = -z_view
        m[3][2] = znear * zfar / (zfar - znear);
    }
    return m;
}

Camera lookAt(glm::dvec3 eye, glm::dvec3 target, glm::dvec3 up, double yfov, double znear, double zfar) {
    Camera c;
    const glm::dvec3 back = glm::normalize(eye - target);
    glm::dvec3 right = glm::cross(up, back);
    if (glm::dot(right, right) < 1e-24) right = glm::cross(glm::dvec3(0, 0, 1), back);  // up parallel to view
    if (glm::dot(right, right) < 1e-24) right = glm::dvec3(1, 0, 0);
    right = glm::normalize(right);
    const glm::dvec3 trueUp = glm::cross(back, right);
    c.worldFromView = glm::dmat4(glm::dvec4(right, 0), glm::dvec4(trueUp, 0), glm::dvec4(back, 0), glm::dvec4(eye, 1));
    c.yfov = yfov;
    c.znear = znear;
    c.zfar = zfar;
    return c;
}

glm::dvec3 cameraPosition(const Camera& camera) { return glm::dvec3(camera.worldFromView[3]); }

glm::dmat4 viewFromWorld(const Camera& camera) {
    // Orthonormalize the rotation: the camera node's scale is ignored.
    glm::dmat4 m = camera.worldFromView;
    for (int c = 0; c < 3; ++c) {
        glm::dvec3 axis(m[c]);
        const double len = glm::length(axis);
        m[c] = glm::dvec4(len > 0 ? axis / len : axis, 0.0);
    }
    return glm::inverse(m);
}

glm::dmat4 clipFromWorld(const Camera& camera, double aspect) {
    return reversedZPerspective(camera.yfov, aspect, camera.znear, camera.zfar) * viewFromWorld(camera);
}

}  // namespace tessera
