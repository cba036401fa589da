// Inline functions and templates of the hot path live in tessera::TESSERA_ISA_NAMESPACE, an inline
// namespace: code compiled for several instruction sets (tessera_add_isa_objects in
// cmake/tesseraIsa.cmake) then gets one distinct copy per set instead of the linker picking one
// arbitrarily. The standard library's and GLM's inline code has no such namespace; that function makes
// its copies local to each object. Users never name the namespace.
#pragma once
#ifndef TESSERA_ISA_NAMESPACE
#define TESSERA_ISA_NAMESPACE isa_default
#endif
