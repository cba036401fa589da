// Inline functions and templates of the hot path live in tessera::TESSERA_ISA_NAMESPACE, an inline
// namespace: code compiled for several instruction sets (src/phong_<isa>.cpp) then gets one
// distinct copy per set instead of the linker picking one arbitrarily. Users never name it.
#pragma once
#ifndef TESSERA_ISA_NAMESPACE
#define TESSERA_ISA_NAMESPACE isa_default
#endif
