// An independent double-precision evaluation of the "One fragment" equations of
// docs/scene-and-lighting.md, written from the contract text (not from phong.h), for the
// Phong, texture and stability tests. Everything is in double; inputs are taken from the scene's
// float data (tessera::Light / tessera::Material), which is what both renderers read.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "tessera/scene.h"

namespace tessera::test {

struct RefMaterial {
    glm::dvec3 ambient{1.0}, diffuse{1.0}, specular{0.0}, emissive{0.0};
    double shininess = 1.0;
};

inline RefMaterial refMaterial(const Material& m) {
    RefMaterial r;
    r.ambient = glm::dvec3(m.ambient);
    r.diffuse = glm::dvec3(m.diffuse);
    r.specular = glm::dvec3(m.specular);
    r.emissive = glm::dvec3(m.emissive);
    r.shininess = double(m.shininess);
    return r;
}

// Unit vector of v, computed without overflow or underflow (denormal input keeps its direction);
// the zero vector (or a non-finite one) gives 0.
inline glm::dvec3 refNormalize(glm::dvec3 v) {
    const double m = std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)});
    if (!(m > 0) || !std::isfinite(m)) return glm::dvec3(0.0);
    v = glm::dvec3(v.x / m, v.y / m, v.z / m);
    return v / std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z);
}

// The contract's pow: x^0 = 1 (also for x = 0), 0^y = 0 for y > 0.
inline double refPow(double x, double y) {
    if (y == 0) return 1.0;
    if (x <= 0) return 0.0;
    return std::pow(x, y);
}

// One light's share of the colour, before the material's coefficients are applied, so that tests
// can isolate terms: color = Ma*ambient + Md*diffuse + Ms*specular (per channel).
struct RefLightTerms {
    double att = 1.0;   // attenuation (with range window)
    double spot = 1.0;  // spot factor s*s
    double nDotL = 0.0;
    double rDotVPow = 0.0;  // pow(max(0, R.V), shininess), 0 where NdotL <= 0
    glm::dvec3 L{0.0};
    glm::dvec3 ambient{0.0}, diffuse{0.0}, specular{0.0};  // att*La, att*spot*Ld*max(0,NdotL), att*spot*Ls*pow
};

// The loop body of "One fragment" for one light. N unit, V unit.
inline RefLightTerms refLightTerms(const Light& light, const glm::dvec3& P, const glm::dvec3& N, const glm::dvec3& V,
                                   double shininess) {
    RefLightTerms t;
    glm::dvec3 L;
    if (light.type == LightType::Directional) {
        L = -refNormalize(glm::dvec3(light.direction));
        t.att = 1.0;
    } else {
        const glm::dvec3 D = glm::dvec3(light.position) - P;
        const double d = std::sqrt(D.x * D.x + D.y * D.y + D.z * D.z);
        L = d == 0 ? N : D / d;
        const double c = light.constant, l = light.linear, q = light.quadratic;
        t.att = 1.0 / std::max(c + l * d + q * d * d, 1e-30);
        if (light.range > 0) {
            const double r = d / double(light.range);
            const double w = std::clamp(1.0 - r * r * r * r, 0.0, 1.0);
            t.att *= w * w;
        }
        if (light.type == LightType::Spot) {
            const double cd = glm::dot(-L, refNormalize(glm::dvec3(light.direction)));
            const double cosInner = std::cos(double(light.innerConeAngle)),
                         cosOuter = std::cos(double(light.outerConeAngle));
            const double scale = 1.0 / std::max(0.001, cosInner - cosOuter);
            const double s = std::clamp((cd - cosOuter) * scale, 0.0, 1.0);
            t.spot = s * s;
        }
    }
    t.L = L;
    t.nDotL = glm::dot(N, L);
    if (t.nDotL > 0) {
        const glm::dvec3 R = 2.0 * t.nDotL * N - L;
        t.rDotVPow = refPow(std::max(0.0, glm::dot(R, V)), shininess);
    }
    const glm::dvec3 La(light.ambient), Ld(light.diffuse), Ls(light.specular);
    t.ambient = t.att * La;
    t.diffuse = t.att * t.spot * Ld * std::max(0.0, t.nDotL);
    t.specular = t.att * t.spot * Ls * t.rDotVPow;
    return t;
}

// E + color of one fragment (unclamped). `texel` multiplies Md and Ma (the base colour texture).
inline glm::dvec3 refShade(const glm::dvec3& P, const glm::dvec3& N, const glm::dvec3& eye, const RefMaterial& m,
                           std::span<const Light> lights, const glm::dvec3& texel = glm::dvec3(1.0)) {
    const glm::dvec3 V = refNormalize(eye - P);
    glm::dvec3 color(0.0);
    for (const Light& light : lights) {
        const RefLightTerms t = refLightTerms(light, P, N, V, m.shininess);
        color += m.ambient * texel * t.ambient + m.diffuse * texel * t.diffuse + m.specular * t.specular;
    }
    return m.emissive + color;
}

// The fragment normal of the contract: the interpolated normal, normalized; where it is (near)
// zero, the triangle's geometric normal turned toward the viewer. `tiny` is the length below which
// a normal counts as zero (the contract leaves the threshold open).
inline glm::dvec3 refFragmentNormal(const glm::dvec3& interpolated, const glm::dvec3& face, const glm::dvec3& P,
                                    const glm::dvec3& eye, double tiny = 1e-6) {
    if (glm::length(interpolated) > tiny) return refNormalize(interpolated);
    const glm::dvec3 f = refNormalize(face);
    return glm::dot(f, eye - P) < 0 ? -f : f;
}

// Pixel = clamp(value, 0, 1) in 8 bits, round to nearest.
inline int refUnorm8(double v) {
    if (!(v > 0)) return 0;
    if (v >= 1) return 255;
    return int(std::lround(v * 255.0));
}

}  // namespace tessera::test
