find_package(benchmark REQUIRED)

set(TESSERA_BENCH_WARNINGS -Wall -Wextra -Wno-psabi)

# --- Light-loop micro-benchmarks -------------------------------------------------------------------
# The Phong kernels are templates: they are compiled with the flags of the translation unit that
# instantiates them. light_loop_bench.cpp is therefore compiled once per instruction set, like
# src/kernels_<isa>.cpp, each copy in its own TESSERA_ISA_NAMESPACE; a third copy (default flags)
# holds main, which registers an ISA's benchmarks only when the CPU supports it.
# No fast-math flags (the kernels rely on IEEE semantics); -fno-math-errno as in the library.
set(TESSERA_BENCH_ISAS avx512 avx2)
set(TESSERA_BENCH_FLAGS_avx512 -march=x86-64-v4 -mprefer-vector-width=512)
set(TESSERA_BENCH_FLAGS_avx2 -march=x86-64-v3)
set(TESSERA_LIGHT_LOOP_OBJECTS)
foreach(isa IN LISTS TESSERA_BENCH_ISAS)
  add_library(tessera_light_loop_${isa} OBJECT light_loop_bench.cpp)
  target_link_libraries(tessera_light_loop_${isa} PRIVATE tessera benchmark::benchmark)
  target_compile_definitions(tessera_light_loop_${isa} PRIVATE
    TESSERA_LIGHT_LOOP_KERNELS TESSERA_ISA_NAMESPACE=bench_${isa})
  target_compile_options(tessera_light_loop_${isa} PRIVATE
    ${TESSERA_BENCH_WARNINGS} -fno-math-errno ${TESSERA_BENCH_FLAGS_${isa}})
  list(APPEND TESSERA_LIGHT_LOOP_OBJECTS $<TARGET_OBJECTS:tessera_light_loop_${isa}>)
endforeach()

# main's object is linked first so that, for inline functions and templates shared with the ISA
# objects (std::vector members and the like), the linker keeps the default-ISA copy.
add_library(tessera_light_loop_main OBJECT light_loop_bench.cpp)
target_link_libraries(tessera_light_loop_main PRIVATE tessera benchmark::benchmark)
target_compile_definitions(tessera_light_loop_main PRIVATE TESSERA_LIGHT_LOOP_MAIN)
target_include_directories(tessera_light_loop_main PRIVATE ${PROJECT_SOURCE_DIR}/src)  # dispatch.h: cpuHas
target_compile_options(tessera_light_loop_main PRIVATE ${TESSERA_BENCH_WARNINGS} -fno-math-errno)
add_executable(tessera_light_loop_bench $<TARGET_OBJECTS:tessera_light_loop_main> ${TESSERA_LIGHT_LOOP_OBJECTS})
target_link_libraries(tessera_light_loop_bench PRIVATE tessera benchmark::benchmark)

# --- Whole-frame benchmarks ------------------------------------------------------------------------
# Scenes are globbed at run time (the scene generator may still be filling the folders):
# the shipped scenes/*.gltf|*.glb and the generated large meshes in the build tree.
add_executable(tessera_frame_bench frame_bench.cpp)
target_link_libraries(tessera_frame_bench PRIVATE tessera benchmark::benchmark TinyGLTF::TinyGLTF)
target_include_directories(tessera_frame_bench PRIVATE ${PROJECT_SOURCE_DIR}/src)  # demo_scene.h: overdraw_1; median.h
target_compile_definitions(tessera_frame_bench PRIVATE
  TESSERA_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes"
  TESSERA_GENERATED_SCENES_DIR="${PROJECT_BINARY_DIR}/scenes")
target_compile_options(tessera_frame_bench PRIVATE ${TESSERA_BENCH_WARNINGS})
if(TESSERA_BUILD_CLI)  # the generator target is defined after this directory
  add_dependencies(tessera_frame_bench tessera_large_scenes)
endif()

# --- Peer benchmark: Mesa llvmpipe through OSMesa (built when libosmesa6-dev is present) ----------
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(OSMESA QUIET IMPORTED_TARGET osmesa)
endif()
if(OSMESA_FOUND)
  add_executable(tessera_llvmpipe_peer llvmpipe_peer.cpp)
  target_link_libraries(tessera_llvmpipe_peer PRIVATE tessera PkgConfig::OSMESA)
  target_compile_options(tessera_llvmpipe_peer PRIVATE ${TESSERA_BENCH_WARNINGS})
  target_include_directories(tessera_llvmpipe_peer PRIVATE ${PROJECT_SOURCE_DIR}/src)  # median.h
else()
  message(STATUS "OSMesa not found (apt-get install libosmesa6-dev): the llvmpipe peer benchmark is not built")
endif()
