# Packaging test, run with cmake -P: installs a built tessera tree into a fresh prefix, configures and
# builds tests/consumer/ against that prefix alone, and runs the consumer.
#   -DTESSERA_BINARY_DIR=<built tessera tree>   -DCONSUMER_SOURCE_DIR=<tests/consumer>
#   -DWORK_DIR=<scratch directory under the build tree>
#   optional: -DCONSUMER_GENERATOR=<generator> -DCONSUMER_CXX_COMPILER=<compiler> -DBUILD_CONFIG=<config>
cmake_minimum_required(VERSION 3.25)

foreach(var TESSERA_BINARY_DIR CONSUMER_SOURCE_DIR WORK_DIR)
  if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
    message(FATAL_ERROR "run.cmake: -D${var}=... is required")
  endif()
endforeach()
if(NOT EXISTS "${TESSERA_BINARY_DIR}/cmake_install.cmake")
  message(FATAL_ERROR "run.cmake: ${TESSERA_BINARY_DIR} is not a configured tessera build tree")
endif()
if(NOT DEFINED BUILD_CONFIG OR BUILD_CONFIG STREQUAL "")
  set(BUILD_CONFIG Release)
endif()

# A fresh, unique directory per run (concurrent runs do not collide; stale runs are never reused).
string(TIMESTAMP stamp "%Y%m%d-%H%M%S")
string(RANDOM LENGTH 8 ALPHABET "0123456789abcdefghijklmnopqrstuvwxyz" salt)
set(run_dir "${WORK_DIR}/run-${stamp}-${salt}")
file(REMOVE_RECURSE "${run_dir}")
file(MAKE_DIRECTORY "${run_dir}")
set(prefix "${run_dir}/prefix")
set(build "${run_dir}/build")

function(step name)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "package test: ${name} failed (${rc})\n${out}\n${err}\n(files kept in ${run_dir})")
  endif()
  message(STATUS "package test: ${name}: ok")
  set(step_output "${out}" PARENT_SCOPE)
endfunction()

# 1. Install the built tree.
step("install" "${CMAKE_COMMAND}" --install "${TESSERA_BINARY_DIR}" --prefix "${prefix}" --config "${BUILD_CONFIG}")
file(GLOB_RECURSE config_files "${prefix}/*/tesseraConfig.cmake")
file(GLOB_RECURSE headers "${prefix}/include/tessera/render.h")
if(NOT config_files OR NOT headers)
  message(FATAL_ERROR "package test: the install lacks tesseraConfig.cmake or include/tessera/render.h (in ${prefix})")
endif()

# 2. Configure the consumer against the prefix only: no package registry, no build tree.
set(configure_args -S "${CONSUMER_SOURCE_DIR}" -B "${build}" "-DCMAKE_PREFIX_PATH=${prefix}"
    -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF -DCMAKE_FIND_USE_SYSTEM_PACKAGE_REGISTRY=OFF "-DCMAKE_BUILD_TYPE=${BUILD_CONFIG}")
if(DEFINED CONSUMER_GENERATOR AND NOT CONSUMER_GENERATOR STREQUAL "")
  list(APPEND configure_args -G "${CONSUMER_GENERATOR}")
endif()
if(DEFINED CONSUMER_CXX_COMPILER AND NOT CONSUMER_CXX_COMPILER STREQUAL "")
  list(APPEND configure_args "-DCMAKE_CXX_COMPILER=${CONSUMER_CXX_COMPILER}")
endif()
step("configure consumer" "${CMAKE_COMMAND}" ${configure_args})
file(STRINGS "${build}/CMakeCache.txt" found_dir REGEX "^tessera_DIR:")
string(FIND "${found_dir}" "${prefix}" at)
if(at EQUAL -1)
  message(FATAL_ERROR "package test: the consumer found tessera outside the install prefix: ${found_dir}")
endif()

# 3. Build it.
step("build consumer" "${CMAKE_COMMAND}" --build "${build}" --config "${BUILD_CONFIG}")

# 4. Run it.
file(GLOB_RECURSE exe LIST_DIRECTORIES false "${build}/tessera_consumer" "${build}/tessera_consumer.exe")
if(NOT exe)
  message(FATAL_ERROR "package test: no tessera_consumer executable under ${build}")
endif()
list(GET exe 0 exe)
step("run consumer" "${exe}")
message(STATUS "${step_output}")

# 5. The README's embedding example renders the built-in scene to a PNG.
file(GLOB_RECURSE example LIST_DIRECTORIES false "${build}/render_scene" "${build}/render_scene.exe")
if(NOT example)
  message(FATAL_ERROR "package test: no render_scene executable under ${build}")
endif()
list(GET example 0 example)
step("run the README example" "${example}" "${run_dir}/example.png")
file(SIZE "${run_dir}/example.png" example_bytes)
if(example_bytes LESS 1000)
  message(FATAL_ERROR "package test: the README example wrote ${example_bytes} bytes to ${run_dir}/example.png")
endif()

# 6. A consumer of tessera::core alone, configured with tinygltf, nlohmann-json and OpenImageIO made
#    unfindable: find_package(tessera COMPONENTS core) must not look for them, nor the link need them.
set(core_build "${run_dir}/build-core")
step("configure the core-only consumer" "${CMAKE_COMMAND}" ${configure_args} -B "${core_build}" -DCONSUMER_CORE_ONLY=ON
     -DCMAKE_DISABLE_FIND_PACKAGE_TinyGLTF=ON -DCMAKE_DISABLE_FIND_PACKAGE_nlohmann_json=ON
     -DCMAKE_DISABLE_FIND_PACKAGE_OpenImageIO=ON)
step("build the core-only consumer" "${CMAKE_COMMAND}" --build "${core_build}" --config "${BUILD_CONFIG}")
file(GLOB_RECURSE core_exe LIST_DIRECTORIES false "${core_build}/tessera_consumer" "${core_build}/tessera_consumer.exe")
list(GET core_exe 0 core_exe)
step("run the core-only consumer" "${core_exe}")
execute_process(COMMAND ldd "${core_exe}" OUTPUT_VARIABLE core_libs ERROR_QUIET)
if(core_libs MATCHES "OpenImageIO|tinygltf")
  message(FATAL_ERROR "package test: the core-only consumer links OpenImageIO or tinygltf:\n${core_libs}")
endif()

# Success: remove this run's files.
file(REMOVE_RECURSE "${run_dir}")
