find_package(Catch2 2 REQUIRED)
include(Catch)

# One test binary; each *_test.cpp is the specification of one stage or module.
file(GLOB TESSERA_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
# support/simd_errors.cpp measures simd.h's lane math; it is compiled again for AVX2 and AVX-512, each
# copy in its own namespace (simd_test.cpp checks the copies the CPU can run). The default-flag objects
# come first so that, for inline functions the copies share, the linker keeps the default-ISA code.
set(TESSERA_SIMD_TEST_OBJECTS)
foreach(isa avx2 avx512)
  add_library(tessera_simd_errors_${isa} OBJECT support/simd_errors.cpp)
  target_link_libraries(tessera_simd_errors_${isa} PRIVATE tessera)
  target_include_directories(tessera_simd_errors_${isa} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(tessera_simd_errors_${isa} PRIVATE TESSERA_ISA_NAMESPACE=simdtest_${isa})
  list(APPEND TESSERA_SIMD_TEST_OBJECTS $<TARGET_OBJECTS:tessera_simd_errors_${isa}>)
endforeach()
target_compile_options(tessera_simd_errors_avx2 PRIVATE -Wall -Wextra -march=x86-64-v3)
target_compile_options(tessera_simd_errors_avx512 PRIVATE -Wall -Wextra -march=x86-64-v4 -mprefer-vector-width=512)
add_executable(tessera_tests main.cpp ${TESSERA_TEST_SOURCES} support/simd_errors.cpp ${TESSERA_SIMD_TEST_OBJECTS})
target_link_libraries(tessera_tests PRIVATE tessera Catch2::Catch2 TinyGLTF::TinyGLTF OpenImageIO::OpenImageIO
                                            nlohmann_json::nlohmann_json)
target_compile_options(tessera_tests PRIVATE -Wall -Wextra)
target_include_directories(tessera_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(tessera_tests PRIVATE
  TESSERA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  TESSERA_BINARY_DIR="${PROJECT_BINARY_DIR}"
  TESSERA_CLI="$<TARGET_FILE:tessera_cli>")
catch_discover_tests(tessera_tests)
# The kernels of the narrower instruction sets (the default run uses the widest this CPU has).
foreach(isa avx2 sse4 baseline)
  add_test(NAME "kernels on ${isa}" COMMAND tessera_tests "[isa],[phong],[raster],[render],[stability]")
  set_tests_properties("kernels on ${isa}" PROPERTIES ENVIRONMENT TESSERA_ISA=${isa})
endforeach()
if(TARGET tessera_cli)
  add_dependencies(tessera_tests tessera_cli)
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
