// tinygltf 2.7.0 and stb_image compiled into the fuzz targets, so that libFuzzer sees their
// coverage and ASan/UBSan check them: Debian ships both as uninstrumented shared libraries
// (libtinygltf.so, libstb.so), which the library links otherwise. The definitions here come
// first on the link line and so take the place of the shared libraries' ones.
#define TINYGLTF_IMPLEMENTATION
#define STB_IMAGE_IMPLEMENTATION
#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <tiny_gltf.h>
