# A project outside the tessera tree: uses only the installed package (find_package + tessera::tessera).
cmake_minimum_required(VERSION 3.25)
project(tessera_consumer LANGUAGES CXX)

# No CMAKE_CXX_STANDARD: the exported target brings its C++20 requirement.
# CONSUMER_CORE_ONLY: only find_package(tessera COMPONENTS core), which must need neither tinygltf nor
# OpenImageIO (run.cmake configures it with both made unfindable).
option(CONSUMER_CORE_ONLY "Link tessera::core alone" OFF)
if(CONSUMER_CORE_ONLY)
  find_package(tessera REQUIRED COMPONENTS core)
else()
  find_package(tessera REQUIRED)
endif()
message(STATUS "tessera ${tessera_VERSION} from ${tessera_DIR}")

add_executable(tessera_consumer main.cpp)  # the pipeline and a shader of its own: core alone
target_link_libraries(tessera_consumer PRIVATE tessera::core)
target_compile_options(tessera_consumer PRIVATE -Wall -Wextra)
# A shader of its own, once per instruction set (namespaces consumer_avx512 ... consumer_baseline).
tessera_add_isa_objects(tessera_consumer SOURCE normal_shader.cpp NAMESPACE consumer)

if(CONSUMER_CORE_ONLY)
  return()
endif()

# The README's embedding example (examples/render_scene.cpp), built as a user would.
add_executable(render_scene ${CMAKE_CURRENT_SOURCE_DIR}/../../examples/render_scene.cpp)
target_link_libraries(render_scene PRIVATE tessera::tessera)
target_compile_options(render_scene PRIVATE -Wall -Wextra)
