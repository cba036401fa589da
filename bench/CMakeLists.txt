find_package(benchmark REQUIRED)

set(TESSERA_BENCH_WARNINGS -Wall -Wextra -Wno-psabi)

# --- Light-loop micro-benchmarks -------------------------------------------------------------------
# The Phong kernels are templates: they are compiled with the flags of the translation unit that
# instantiates them. light_loop_bench.cpp is therefore compiled once more per instruction set, like
# src/kernels.cpp, each copy in its own namespace (bench_<isa>) with its other symbols local; the
# default-flag copy holds main, which registers an ISA's benchmarks only when the CPU supports it.
add_executable(tessera_light_loop_bench light_loop_bench.cpp)
target_link_libraries(tessera_light_loop_bench PRIVATE tessera benchmark::benchmark)
target_include_directories(tessera_light_loop_bench PRIVATE ${PROJECT_SOURCE_DIR}/src)  # shading/phong_shader.h
# No fast-math flags (the kernels rely on IEEE semantics); -fno-math-errno as in the library.
target_compile_options(tessera_light_loop_bench PRIVATE ${TESSERA_BENCH_WARNINGS} -fno-math-errno)
tessera_add_isa_objects(tessera_light_loop_bench SOURCE light_loop_bench.cpp NAMESPACE bench ISAS avx512 avx2)

# --- Whole-frame benchmarks ------------------------------------------------------------------------
# Scenes are globbed at run time (the scene generator may still be filling the folders):
# the shipped scenes/*.gltf|*.glb and the generated large meshes in the build tree.
add_executable(tessera_frame_bench frame_bench.cpp)
target_link_libraries(tessera_frame_bench PRIVATE tessera tessera_scene_builders benchmark::benchmark)
target_include_directories(tessera_frame_bench PRIVATE ${PROJECT_SOURCE_DIR}/src)  # median.h
target_compile_definitions(tessera_frame_bench PRIVATE
  TESSERA_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes"
  TESSERA_GENERATED_SCENES_DIR="${PROJECT_BINARY_DIR}/scenes")
target_compile_options(tessera_frame_bench PRIVATE ${TESSERA_BENCH_WARNINGS})
if(TESSERA_BUILD_CLI)  # the generator target is defined after this directory
  add_dependencies(tessera_frame_bench tessera_large_scenes)
endif()

# --- Posing benchmarks: poseScene of a skinned and a morphed grid (animated scenes' CPU work per frame) ----
add_executable(tessera_pose_bench pose_bench.cpp)
target_link_libraries(tessera_pose_bench PRIVATE tessera benchmark::benchmark)
target_compile_options(tessera_pose_bench PRIVATE ${TESSERA_BENCH_WARNINGS})

# --- AOVs and many views, each beside its baseline ------------------------------------------------
add_executable(tessera_aov_views_bench aov_views_bench.cpp)
target_link_libraries(tessera_aov_views_bench PRIVATE tessera benchmark::benchmark)
target_include_directories(tessera_aov_views_bench PRIVATE ${PROJECT_SOURCE_DIR}/src)  # median.h
target_compile_definitions(tessera_aov_views_bench PRIVATE TESSERA_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
target_compile_options(tessera_aov_views_bench PRIVATE ${TESSERA_BENCH_WARNINGS})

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
