// Included by kernels.cpp, compiled once per instruction set with TESSERA_ISA_NAMESPACE naming it.
#include "shading/phong_shader.h"
#include "simd/kernels.h"

#include <stdexcept>

namespace tessera {
namespace TESSERA_ISA_NAMESPACE {

namespace {

template <bool kTextured, bool kSpecialized, PowMode P, RsqrtMode R>
void run(Renderer& renderer, const PhongFrame& frame, std::span<const Draw> draws, const Camera& camera,
         const PhongOptions& options, Framebuffer& target) {
    PhongShader<float, kTextured, kSpecialized, P, R> shader;
    shader.frame = &frame;
    shader.cullLights = options.cullLights;
    render(renderer, camera, draws, shader, target);
}

template <bool kTextured>
void dispatch(Renderer& r, const PhongFrame& f, std::span<const Draw> d, const Camera& c, const PhongOptions& o,
              Framebuffer& t) {
    if (!o.specialized) {
        if (o.pow != kDefaultPow || o.rsqrt != kDefaultRsqrt)
            throw std::invalid_argument("the generic light loop is built with the default math only");
        return run<kTextured, false, kDefaultPow, kDefaultRsqrt>(r, f, d, c, o, t);
    }
    switch (o.rsqrt) {
        case RsqrtMode::Exact:
            switch (o.pow) {
                case PowMode::Libm:
                    return run<kTextured, true, PowMode::Libm, RsqrtMode::Exact>(r, f, d, c, o, t);
                case PowMode::Poly6:
                    return run<kTextured, true, PowMode::Poly6, RsqrtMode::Exact>(r, f, d, c, o, t);
                case PowMode::Poly4:
                    return run<kTextured, true, PowMode::Poly4, RsqrtMode::Exact>(r, f, d, c, o, t);
                case PowMode::Poly2:
                    return run<kTextured, true, PowMode::Poly2, RsqrtMode::Exact>(r, f, d, c, o, t);
            }
            break;
        case RsqrtMode::Newton:
            switch (o.pow) {
                case PowMode::Poly6:
                    return run<kTextured, true, PowMode::Poly6, RsqrtMode::Newton>(r, f, d, c, o, t);
                case PowMode::Poly4:
                    return run<kTextured, true, PowMode::Poly4, RsqrtMode::Newton>(r, f, d, c, o, t);
                case PowMode::Poly2:
                    return run<kTextured, true, PowMode::Poly2, RsqrtMode::Newton>(r, f, d, c, o, t);
                default:
                    break;
            }
            break;
        case RsqrtMode::Fast:
            switch (o.pow) {
                case PowMode::Poly4:
                    return run<kTextured, true, PowMode::Poly4, RsqrtMode::Fast>(r, f, d, c, o, t);
                case PowMode::Poly2:
                    return run<kTextured, true, PowMode::Poly2, RsqrtMode::Fast>(r, f, d, c, o, t);
                default:
                    break;
            }
            break;
    }
    throw std::invalid_argument("this combination of pow and rsqrt variants is not built");
}

}  // namespace

void renderPhongKernel(Renderer& r, const PhongFrame& f, std::span<const Draw> d, const Camera& c,
                       const PhongOptions& o, bool textured, Framebuffer& t) {
    if (textured)
        dispatch<true>(r, f, d, c, o, t);
    else
        dispatch<false>(r, f, d, c, o, t);
}

}  // namespace TESSERA_ISA_NAMESPACE
}  // namespace tessera
