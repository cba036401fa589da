find_package(Catch2 2 REQUIRED)
include(Catch)

# One test binary; each */*_test.cpp is the specification of one stage or module, in a folder named as
# the source folder it tests (pipeline/, tile/, shading/, io/, simd/, threads/; cli/ for the command).
# A file that includes a part's header (or uses the command) needs that part; the rest test tessera::core
# alone, which is what a build with TESSERA_GLTF=OFF TESSERA_IMAGE=OFF runs (tools/check-aarch64.sh).
file(GLOB_RECURSE TESSERA_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
set(needs_gltf "tessera/gltf\\.h|support/gltf_|tinygltf|nlohmann/")
set(needs_image "tessera/image\\.h|OpenImageIO/")
set(needs_cli "TESSERA_CLI")
set(built_gltf ${TESSERA_GLTF})
set(built_image ${TESSERA_IMAGE})
set(built_cli ${TESSERA_BUILD_CLI})
foreach(source IN LISTS TESSERA_TEST_SOURCES)
  file(READ ${source} text)
  if(NOT (TESSERA_GLTF AND TESSERA_IMAGE AND TESSERA_BUILD_CLI))
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${source})  # what it includes may change
  endif()
  foreach(part gltf image cli)
    if(NOT built_${part} AND text MATCHES "${needs_${part}}")
      list(REMOVE_ITEM TESSERA_TEST_SOURCES ${source})
    endif()
  endforeach()
endforeach()
add_executable(tessera_tests main.cpp ${TESSERA_TEST_SOURCES} support/simd_errors.cpp)
target_link_libraries(tessera_tests PRIVATE tessera Catch2::Catch2)
if(TESSERA_GLTF)
  target_link_libraries(tessera_tests PRIVATE tessera_scene_builders TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json)
endif()
if(TESSERA_IMAGE)
  target_link_libraries(tessera_tests PRIVATE OpenImageIO::OpenImageIO)
endif()
target_compile_options(tessera_tests PRIVATE -Wall -Wextra)
target_include_directories(tessera_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(tessera_tests PRIVATE
  TESSERA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  TESSERA_BINARY_DIR="${PROJECT_BINARY_DIR}")
if(TARGET tessera_cli)
  target_compile_definitions(tessera_tests PRIVATE TESSERA_CLI="$<TARGET_FILE:tessera_cli>")
endif()
# support/simd_errors.cpp measures simd.h's lane math; it is compiled again for each level whose lane math
# differs from the default flags' (AVX2 and AVX-512 on x86-64; on aarch64, where the default is NEON, the
# baseline), each copy in its own namespace (simdtest_<isa>), and simd_test.cpp checks those the CPU can run.
set(simd_test_isas ${TESSERA_ISAS})
list(REMOVE_ITEM simd_test_isas sse4 neon)
if("avx2" IN_LIST TESSERA_ISAS)
  list(REMOVE_ITEM simd_test_isas baseline)
endif()
tessera_add_isa_objects(tessera_tests SOURCE support/simd_errors.cpp NAMESPACE simdtest ISAS ${simd_test_isas}
                        ENCLOSING tessera::test)
catch_discover_tests(tessera_tests)
# The kernels of the narrower instruction sets (the default run uses the widest this CPU has).
set(narrower_isas ${TESSERA_ISAS})
list(POP_FRONT narrower_isas)
foreach(isa IN LISTS narrower_isas)
  add_test(NAME "kernels on ${isa}" COMMAND tessera_tests "[isa],[phong],[raster],[render],[stability]")
  set_tests_properties("kernels on ${isa}" PROPERTIES ENVIRONMENT TESSERA_ISA=${isa})
endforeach()
if(TARGET tessera_cli)
  add_dependencies(tessera_tests tessera_cli)
endif()

if(TARGET tessera_make_scenes)
  add_test(NAME "shipped scenes are what the generator writes"
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/shipped_scenes.sh $<TARGET_FILE:tessera_make_scenes>
                   ${PROJECT_SOURCE_DIR}/scenes ${CMAKE_CURRENT_BINARY_DIR}/shipped_scenes)
endif()

add_test(NAME "the README's embedding snippet is examples/render_scene.cpp's"
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/tools/readme_example.sh ${PROJECT_SOURCE_DIR}/README.md
                 ${PROJECT_SOURCE_DIR}/examples/render_scene.cpp)

# The Khronos glTF-Validator as the loader's oracle (tests/tools/gltf_oracle.sh): gltf_test.cpp's documents
# and fuzz/regressions/ are recorded with Tessera's outcome, and every file the validator errors on (in a
# part the loader reads) must be refused, every other one must load; deliberate differences are listed in
# tests/tools/gltf_oracle_allowlist.json. Skipped (77) without node or the validator
# (tools/install-deps.sh), unless TESSERA_REQUIRE_GLTF_VALIDATOR=1. Not under sanitizers: it re-runs the
# glTF tests, which the sanitizer run already covers, and compares outcomes that do not depend on them.
if(TESSERA_GLTF AND (NOT TESSERA_SANITIZE OR TESSERA_SANITIZE STREQUAL "OFF"))
  add_test(NAME "glTF loader agrees with the Khronos validator"
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/tools/gltf_oracle.sh $<TARGET_FILE:tessera_tests>
                   ${CMAKE_CURRENT_BINARY_DIR}/gltf_oracle)
  set_tests_properties("glTF loader agrees with the Khronos validator" PROPERTIES SKIP_RETURN_CODE 77
                       LABELS "gltf;oracle" TIMEOUT 300)
endif()

# The same on emulated CPUs of each level below AVX-512 (qemu-user executes nothing the model lacks, so
# an AVX-512 instruction reached from AVX2 code is SIGILL there): the kernel tests without the [slow]
# ones, and the CLI on every shipped scene against native runs forced to the model's level
# (tests/isa/emulated_cpu.sh). Not under sanitizers, whose shadow memory qemu does not run well.
find_program(TESSERA_QEMU_X86_64 qemu-x86_64)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64)$" AND (NOT TESSERA_SANITIZE OR TESSERA_SANITIZE STREQUAL "OFF"))
  if(TESSERA_QEMU_X86_64)
    file(GLOB shipped_scenes ${PROJECT_SOURCE_DIR}/scenes/*.gltf)
    set(fast_kernel_tests "[isa]~[slow],[simd]~[slow],[phong]~[slow],[raster]~[slow],[render]~[slow],[stability]~[slow]")
    foreach(model_isa Haswell:avx2 Nehalem:sse4 qemu64:baseline)
      string(REPLACE ":" ";" model_isa ${model_isa})
      list(GET model_isa 0 model)
      list(GET model_isa 1 isa)
      add_test(NAME "kernels on emulated ${model} (${isa})"
               COMMAND ${TESSERA_QEMU_X86_64} -cpu ${model} $<TARGET_FILE:tessera_tests> ${fast_kernel_tests})
      add_test(NAME "cli on emulated ${model} (${isa})"
               COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/isa/emulated_cpu.sh ${TESSERA_QEMU_X86_64} ${model} ${isa}
                       $<TARGET_FILE:tessera_cli> ${CMAKE_CURRENT_BINARY_DIR}/emulated_cpu/${model} "" ${shipped_scenes})
      set_tests_properties("kernels on emulated ${model} (${isa})" "cli on emulated ${model} (${isa})"
                           PROPERTIES LABELS "isa;qemu" TIMEOUT 900)
    endforeach()
  else()
    message(STATUS "qemu-x86_64 not found (apt-get install qemu-user): the emulated-CPU tests are not built")
  endif()
endif()

# Packaging test (tests/consumer/): install this build into a fresh prefix under the build tree,
# build a tiny outside project with find_package(tessera) against it, and run it.
if(NOT TESSERA_SANITIZE OR TESSERA_SANITIZE STREQUAL "OFF")  # the consumer is built without sanitizers
add_test(NAME tessera_package_consumer
  COMMAND ${CMAKE_COMMAND}
    -DTESSERA_BINARY_DIR=${PROJECT_BINARY_DIR}
    -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package_test
    -DCONSUMER_GENERATOR=${CMAKE_GENERATOR}
    -DCONSUMER_CXX_COMPILER=${CMAKE_CXX_COMPILER}
    -DBUILD_CONFIG=$<CONFIG>
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
set_tests_properties(tessera_package_consumer PROPERTIES LABELS "package" TIMEOUT 900)
endif()
