find_package(Catch2 2 REQUIRED)
include(Catch)

# One test binary; each *_test.cpp is the specification of one stage or module.
file(GLOB TESSERA_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(tessera_tests main.cpp ${TESSERA_TEST_SOURCES})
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
