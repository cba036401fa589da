find_package(Catch2 2 REQUIRED)
include(Catch)

# One test binary; each *_test.cpp is the specification of one stage or module.
file(GLOB TESSERA_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(tessera_tests main.cpp ${TESSERA_TEST_SOURCES})
target_link_libraries(tessera_tests PRIVATE tessera Catch2::Catch2 TinyGLTF::TinyGLTF OpenImageIO::OpenImageIO
                                            nlohmann_json::nlohmann_json)
target_include_directories(tessera_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(tessera_tests PRIVATE
  TESSERA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  TESSERA_BINARY_DIR="${PROJECT_BINARY_DIR}"
  TESSERA_CLI="$<TARGET_FILE:tessera_cli>")
catch_discover_tests(tessera_tests)
if(TARGET tessera_cli)
  add_dependencies(tessera_tests tessera_cli)
endif()
