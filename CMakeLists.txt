cmake_minimum_required(VERSION 3.25)
project(tessera VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(TESSERA_BUILD_TESTS "Build the Catch2 test suite" ON)
option(TESSERA_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(TESSERA_BUILD_CLI "Build the tessera command-line renderer" ON)
option(TESSERA_FUZZ "Build libFuzzer targets (clang)" OFF)
set(TESSERA_SANITIZE "" CACHE STRING "Sanitizers: empty, 'address' (ASan + UBSan) or 'thread' (TSan)")

if(TESSERA_SANITIZE STREQUAL "address")
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
elseif(TESSERA_SANITIZE STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
elseif(NOT TESSERA_SANITIZE STREQUAL "" AND NOT TESSERA_SANITIZE STREQUAL "OFF")
  message(FATAL_ERROR "TESSERA_SANITIZE must be empty (or OFF), 'address' or 'thread'")
endif()

include(GNUInstallDirs)
include(cmake/tesseraIsa.cmake)
if(TESSERA_BUILD_TESTS)
  enable_testing()
  set(TESSERA_ISA_TESTS ON)  # each per-ISA object's symbol check is also a test
endif()
find_package(glm REQUIRED)
find_package(TinyGLTF REQUIRED)
include(cmake/tesseraOpenImageIO.cmake)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)

# The library: public headers in include/tessera/, one source per pipeline stage in src/.
add_library(tessera
  src/pipeline/camera.cpp
  src/pipeline/vertex.cpp
  src/pipeline/clip.cpp
  src/pipeline/setup.cpp
  src/pipeline/bin.cpp
  src/tile/raster.cpp
  src/tile/framebuffer.cpp
  src/tile/render.cpp
  src/threads/scheduler.cpp
  src/simd/dispatch.cpp
  src/shading/phong.cpp
  src/io/scene.cpp
  src/io/gltf.cpp
  src/io/demo_scene.cpp
  src/io/image.cpp
)
add_library(tessera::tessera ALIAS tessera)
target_include_directories(tessera PRIVATE src)  # the internal headers: src/<folder>/*.h
target_include_directories(tessera PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(tessera PUBLIC glm::glm Threads::Threads
                              PRIVATE TinyGLTF::TinyGLTF OpenImageIO::OpenImageIO nlohmann_json::nlohmann_json)
target_compile_options(tessera PRIVATE -Wall -Wextra -fno-math-errno)
set_target_properties(tessera PROPERTIES POSITION_INDEPENDENT_CODE ON)
# The raster and shading kernels, once per instruction set; dispatch.cpp picks one at run time. No fast-math flags:
# the kernels guard NaN/Inf and need IEEE semantics. -fno-math-errno only lets sqrt vectorize.
tessera_add_isa_objects(tessera SOURCE src/simd/kernels.cpp NAMESPACE isa)
target_compile_options(tessera PRIVATE -Wno-psabi)
target_compile_options(tessera PUBLIC $<$<COMPILE_LANGUAGE:CXX>:-Wno-psabi>)
target_compile_definitions(tessera PUBLIC GLM_FORCE_XYZW_ONLY)

# Installation and the exported CMake package (find_package(tessera)).
include(CMakePackageConfigHelpers)
install(TARGETS tessera EXPORT tesseraTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/tessera DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT tesseraTargets NAMESPACE tessera:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tessera)
configure_package_config_file(cmake/tesseraConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/tesseraConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tessera)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/tesseraConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/tesseraConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/tesseraConfigVersion.cmake
  cmake/tesseraOpenImageIO.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tessera)

if(TESSERA_BUILD_CLI)
  add_executable(tessera_cli cli/main.cpp cli/report.cpp)
  target_compile_definitions(tessera_cli PRIVATE TESSERA_SCENES_DIRS="${PROJECT_SOURCE_DIR}/scenes:${PROJECT_BINARY_DIR}/scenes")
  set_target_properties(tessera_cli PROPERTIES OUTPUT_NAME tessera)
  target_link_libraries(tessera_cli PRIVATE tessera OpenImageIO::OpenImageIO nlohmann_json::nlohmann_json)
  target_include_directories(tessera_cli PRIVATE ${PROJECT_SOURCE_DIR}/src)  # median.h
  install(TARGETS tessera_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

if(TESSERA_BUILD_TESTS)
  add_subdirectory(tests)
endif()

if(TESSERA_BUILD_BENCH)
  add_subdirectory(bench)
endif()

if(TESSERA_FUZZ)
  add_subdirectory(fuzz)
endif()

# The scene generator (tools/make_scenes.cpp, builders in src/io/demo_scene.cpp): writes the shipped
# scenes/. It is built on tinygltf alone (without the loader half of demo_scene.cpp), so scenes can
# be generated before and independently of the renderer.
if(TESSERA_BUILD_CLI)
  add_executable(tessera_make_scenes tools/make_scenes.cpp src/io/demo_scene.cpp)
  set_target_properties(tessera_make_scenes PROPERTIES OUTPUT_NAME tessera-make-scenes)
  target_link_libraries(tessera_make_scenes PRIVATE TinyGLTF::TinyGLTF glm::glm)
  target_include_directories(tessera_make_scenes PRIVATE src include)
  target_compile_definitions(tessera_make_scenes PRIVATE TESSERA_SCENE_BUILDERS_ONLY GLM_FORCE_XYZW_ONLY)
  target_compile_options(tessera_make_scenes PRIVATE -Wall -Wextra)
  # mesh_1m (1M triangles, ~24 MB) is too big to commit: it is generated into the build tree.
  add_custom_command(OUTPUT ${PROJECT_BINARY_DIR}/scenes/mesh_1m.glb
    COMMAND tessera_make_scenes --only mesh_1m ${PROJECT_BINARY_DIR}/scenes
    DEPENDS tessera_make_scenes
    COMMENT "Generating scenes/mesh_1m.glb"
    VERBATIM)
  add_custom_target(tessera_large_scenes ALL DEPENDS ${PROJECT_BINARY_DIR}/scenes/mesh_1m.glb)
endif()
