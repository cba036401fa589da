# libFuzzer targets (issue 6). Configure a separate build dir with clang, ASan + UBSan and
# -DTESSERA_FUZZ=ON; fuzz/README.md has the exact commands.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "TESSERA_FUZZ needs clang's libFuzzer: configure with CC=clang CXX=clang++")
endif()
if(NOT TESSERA_SANITIZE STREQUAL "address")
  message(FATAL_ERROR "TESSERA_FUZZ needs -DTESSERA_SANITIZE=address (ASan + UBSan in the library too)")
endif()

# The library gets libFuzzer's coverage instrumentation (the top level already adds
# -fsanitize=address,undefined to every target); -fsanitize=fuzzer-no-link in CMAKE_CXX_FLAGS, as
# the README's command passes it, does the same for the whole build dir.
foreach(_part IN LISTS TESSERA_PARTS)
  target_compile_options(tessera_${_part} PRIVATE -fsanitize=fuzzer-no-link)
endforeach()

# tinygltf and stb_image are shipped by Debian as uninstrumented shared libraries. When the stb
# headers are there (apt-get install libstb-dev), both are compiled into the fuzz programs instead,
# instrumented: the fuzzer then sees and ASan checks the JSON/GLB parser and the image decoders.
find_path(TESSERA_STB_INCLUDE_DIR stb_image.h PATH_SUFFIXES stb)
set(_tessera_fuzz_deps "")
if(TESSERA_STB_INCLUDE_DIR)
  add_library(tessera_fuzz_tinygltf OBJECT tinygltf_instrumented.cpp)
  target_include_directories(tessera_fuzz_tinygltf PRIVATE ${TESSERA_STB_INCLUDE_DIR})
  target_link_libraries(tessera_fuzz_tinygltf PRIVATE nlohmann_json::nlohmann_json)
  target_compile_options(tessera_fuzz_tinygltf PRIVATE -fsanitize=fuzzer-no-link -w)
  set(_tessera_fuzz_deps $<TARGET_OBJECTS:tessera_fuzz_tinygltf>)
else()
  message(WARNING "stb_image.h not found (libstb-dev): tinygltf and stb_image run uninstrumented in the fuzzers")
endif()

foreach(_target fuzz_load fuzz_render)
  add_executable(${_target} ${_target}.cpp ${_tessera_fuzz_deps})
  target_link_libraries(${_target} PRIVATE tessera)
  target_compile_options(${_target} PRIVATE -fsanitize=fuzzer -Wall -Wextra)
  target_link_options(${_target} PRIVATE -fsanitize=fuzzer)
endforeach()

# The seed corpus generator, and a target that writes the corpus into <build>/fuzz/corpus.
if(TESSERA_STB_INCLUDE_DIR)
  add_executable(tessera_fuzz_make_corpus make_corpus.cpp ${_tessera_fuzz_deps})
  set_target_properties(tessera_fuzz_make_corpus PROPERTIES OUTPUT_NAME tessera-fuzz-make-corpus)
  target_include_directories(tessera_fuzz_make_corpus PRIVATE ${TESSERA_STB_INCLUDE_DIR}/..)
  target_link_libraries(tessera_fuzz_make_corpus PRIVATE tessera nlohmann_json::nlohmann_json)
  target_compile_options(tessera_fuzz_make_corpus PRIVATE -Wall -Wextra)
  add_custom_target(fuzz_corpus
    COMMAND tessera_fuzz_make_corpus ${CMAKE_CURRENT_BINARY_DIR}/corpus ${PROJECT_SOURCE_DIR}/scenes
    DEPENDS tessera_fuzz_make_corpus
    COMMENT "Writing the fuzz seed corpus to ${CMAKE_CURRENT_BINARY_DIR}/corpus"
    VERBATIM)
endif()
