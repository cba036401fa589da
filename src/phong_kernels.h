// The Phong render entry points compiled once per instruction set (phong_<isa>.cpp), each inside
// its own inline namespace so that no template instantiation is shared between them.
#pragma once
#include "tessera/phong.h"

namespace tessera {

using PhongKernel = void (*)(Renderer&, const PhongFrame&, std::span<const Draw>, const Camera&, const PhongOptions&,
                             bool textured, Framebuffer&);

namespace isa_avx512 { void renderPhongKernel(Renderer&, const PhongFrame&, std::span<const Draw>, const Camera&, const PhongOptions&, bool, Framebuffer&); }
namespace isa_avx2 { void renderPhongKernel(Renderer&, const PhongFrame&, std::span<const Draw>, const Camera&, const PhongOptions&, bool, Framebuffer&); }
namespace isa_sse4 { void renderPhongKernel(Renderer&, const PhongFrame&, std::span<const Draw>, const Camera&, const PhongOptions&, bool, Framebuffer&); }
namespace isa_baseline { void renderPhongKernel(Renderer&, const PhongFrame&, std::span<const Draw>, const Camera&, const PhongOptions&, bool, Framebuffer&); }

}  // namespace tessera
