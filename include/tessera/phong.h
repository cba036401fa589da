// The forward Phong shader of docs/scene-and-lighting.md ("One fragment"): ambient + diffuse + specular
// of every light, with attenuation and spot cones. renderPhong runs it on the widest SIMD the CPU has.
#pragma once
#include <cstdint>
#include <span>

#include "tessera/framebuffer.h"
#include "tessera/precision.h"
#include "tessera/renderer.h"
#include "tessera/scene.h"
#include "tessera/shadow.h"

namespace tessera {

// The fast path's default math: its largest error against the double reference is exact float math's
// (tessera report); the generic loop is built with it only.
inline constexpr PowMode kDefaultPow = PowMode::Poly6;
inline constexpr RsqrtMode kDefaultRsqrt = RsqrtMode::Newton;

// Which lights cast shadows (docs/scene-and-lighting.md, "Shadows").
enum class Shadows : uint8_t {
    PerLight,  // those with Light::castsShadows (extras.phong.shadows)
    All,       // every light, the camera rig's included
    Off,
};

struct PhongOptions {
    bool reference = false;  // double-precision evaluation of every shading term
    PowMode pow = kDefaultPow;
    RsqrtMode rsqrt = kDefaultRsqrt;
    bool specialized = true;                 // false: one generic loop over all lights, no per-material shortcuts
    bool cullLights = true;                  // per-tile light lists
    float cullEpsilon = 0;                   // for lights without range: drop contributions below this (0 = exact)
    LightSource lights = LightSource::Auto;  // the scene's lights, or the camera rig when it has none
    Shadows shadows = Shadows::PerLight;
    int shadowMapSize = kDefaultShadowMapSize;  // texels per side of each map and cube face (shadow.h)
    // Reuse a light's map while the light, the draws (spans, transforms, materials' alpha modes, and a MASK
    // material's cutoff, alpha factor and texture) and the camera are those of the frame that rendered it;
    // a spot light's perspective map, which covers its cone whatever the camera sees, also for another camera.
    // Vertex data or texels changed in place are not noticed, except by poseScene (scene.h), which counts its poses.
    bool keepShadowMaps = true;
};

struct PhongStats {
    uint64_t fragmentLights = 0;  // light evaluations: visible pixels x lights in their tile's list
};

// Renders scene with the Phong shader; picks the widest SIMD the CPU has (phong.cpp).
PhongStats renderPhong(Renderer& renderer, const Scene& scene, std::span<const Draw> draws, const Camera& camera,
                       const PhongOptions& options, Framebuffer& target);

// The instruction set renderPhong uses on this CPU (TESSERA_ISA=avx512|avx2|sse4|baseline forces one).
[[nodiscard]] const char* phongIsaName();

}  // namespace tessera
