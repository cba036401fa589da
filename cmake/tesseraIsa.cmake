# Code compiled once per x86-64 instruction-set level, with the copy to run picked at run time.
#
#   tessera_add_isa_objects(<target> SOURCE <file> NAMESPACE <name>
#                           [ISAS <isa>...] [ENCLOSING <namespace>...] [COMPILE_OPTIONS <option>...])
#
# compiles <file> once per ISA (default: all of TESSERA_ISAS), with that level's flags
# (tessera_isa_flags) and -DTESSERA_ISA_NAMESPACE=<name>_<isa>, as <target>'s own sources are compiled
# (call it after target_link_libraries(<target> ...)), and adds the objects to <target>. The file puts
# its code in namespace TESSERA_ISA_NAMESPACE; Tessera's headers put their inline code in
# tessera::TESSERA_ISA_NAMESPACE.
#
# Each object keeps global only the symbols of that namespace, at global scope, in tessera:: or in one
# of the ENCLOSING namespaces (for example tessera::test); every other symbol it defines is made local,
# and its COMDAT groups are dissolved. The reason: an object compiled for AVX-512 also emits out-of-line
# copies of inline functions and templates that are not in its namespace (std::vector<T>'s members,
# GLM's functions). They are weak, so the linker keeps one copy of each for the whole program, which
# may be the AVX-512 one, and AVX2 or baseline code then calls it and faults. Which copies an object
# emits depends on the optimizer's inlining, so no rule about what per-ISA code may use can prevent
# it; making them local can. Each object is checked afterwards (the build fails otherwise): no global,
# weak or unique symbol outside those namespaces, and no COMDAT group.
#
# Run as a script (cmake -DNM=... -DREADELF=... -DOBJECTS=<o;...> -DKEEP=<prefix,...> -P this file),
# it performs that check. With TESSERA_ISA_TESTS set, each object's check is also a test.

if(CMAKE_SCRIPT_MODE_FILE)
  string(REPLACE "," ";" KEEP "${KEEP}")
  foreach(object IN LISTS OBJECTS)
    execute_process(COMMAND "${NM}" --defined-only "${object}" RESULT_VARIABLE rc OUTPUT_VARIABLE symbols
                    ERROR_VARIABLE err)
    if(NOT rc EQUAL 0)
      message(FATAL_ERROR "${object}: nm failed: ${err}")
    endif()
    string(REPLACE "\n" ";" lines "${symbols}")
    set(exported "")
    foreach(line IN LISTS lines)
      # "address type name": upper-case types are global or weak, u is GNU unique; lower-case are local.
      if(NOT line MATCHES "^[0-9a-f]* ([A-Zu]) (.*)$")
        continue()
      endif()
      set(name "${CMAKE_MATCH_2}")
      set(allowed FALSE)
      foreach(prefix IN LISTS KEEP)
        string(FIND "${name}" "${prefix}" at)
        if(at EQUAL 0)
          set(allowed TRUE)
        endif()
      endforeach()
      if(NOT allowed)
        string(APPEND exported "  ${line}\n")
      endif()
    endforeach()
    if(exported)
      message(FATAL_ERROR "${object} exports symbols outside its instruction set's namespace (${KEEP}); "
                          "another object could bind to them:\n${exported}")
    endif()
    execute_process(COMMAND "${READELF}" --section-groups "${object}" RESULT_VARIABLE rc OUTPUT_VARIABLE groups)
    if(NOT rc EQUAL 0 OR groups MATCHES "COMDAT group")
      message(FATAL_ERROR "${object} still has COMDAT groups: the linker could discard its copies for another object's")
    endif()
  endforeach()
  return()
endif()

include_guard(GLOBAL)
set(TESSERA_ISA_CHECK_SCRIPT "${CMAKE_CURRENT_LIST_FILE}")

# The levels, widest first, and their flags; src/simd/dispatch.cpp tests the same CPU features at run time.
# On x86-64 every level, the baseline being the compiler's defaults (SSE2). On aarch64 NEON with the
# compiler's defaults, and a baseline without Advanced SIMD, which runs the portable C++ of simd.h (the
# fallbacks no x86 level compiles). Elsewhere the baseline alone, with the compiler's defaults.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  set(TESSERA_ISAS avx512 avx2 sse4 baseline)
  set(TESSERA_ISA_FLAGS_baseline "")
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64|ARM64)$")
  set(TESSERA_ISAS neon baseline)
  set(TESSERA_ISA_FLAGS_baseline -march=armv8-a+nosimd)
else()
  set(TESSERA_ISAS baseline)
  set(TESSERA_ISA_FLAGS_baseline "")
endif()
set(TESSERA_ISA_FLAGS_avx512 -march=x86-64-v4 -mprefer-vector-width=512)
set(TESSERA_ISA_FLAGS_avx2 -march=x86-64-v3)
set(TESSERA_ISA_FLAGS_sse4 -march=x86-64-v2)
set(TESSERA_ISA_FLAGS_neon "")

function(tessera_isa_flags isa out)
  if(NOT isa IN_LIST TESSERA_ISAS)
    message(FATAL_ERROR "tessera_isa_flags: unknown instruction set '${isa}' (one of ${TESSERA_ISAS})")
  endif()
  set(${out} ${TESSERA_ISA_FLAGS_${isa}} PARENT_SCOPE)
endfunction()

# The mangled-name prefixes of what namespace <ns> inside <enclosing> ("" for the global scope) defines:
# functions and objects (tessera::isa_avx2 gives _ZN7tessera8isa_avx2), const member functions (_ZNK),
# and the static locals of its functions with their guard variables (_ZZN, _ZGVZN).
function(_tessera_mangled_prefixes ns enclosing out)
  set(nested "")
  if(NOT enclosing STREQUAL "")
    string(REPLACE "::" ";" parts "${enclosing}")
    foreach(part IN LISTS parts)
      string(LENGTH "${part}" n)
      string(APPEND nested "${n}${part}")
    endforeach()
  endif()
  string(LENGTH "${ns}" n)
  set(name "${nested}${n}${ns}")
  set(${out} "_ZN${name}" "_ZNK${name}" "_ZZN${name}" "_ZZNK${name}" "_ZGVZN${name}" "_ZGVZNK${name}" PARENT_SCOPE)
endfunction()

function(tessera_add_isa_objects target)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "SOURCE;NAMESPACE" "ISAS;ENCLOSING;COMPILE_OPTIONS")
  if(NOT arg_SOURCE OR NOT arg_NAMESPACE)
    message(FATAL_ERROR "tessera_add_isa_objects(${target}): SOURCE and NAMESPACE are required")
  endif()
  if(NOT arg_ISAS)
    set(arg_ISAS ${TESSERA_ISAS})
  endif()
  foreach(tool CMAKE_OBJCOPY CMAKE_NM CMAKE_READELF)
    if(NOT ${tool})
      message(FATAL_ERROR "tessera_add_isa_objects: ${tool} is not set (binutils' objcopy, nm and readelf are needed)")
    endif()
  endforeach()
  get_filename_component(source "${arg_SOURCE}" ABSOLUTE)
  get_filename_component(stem "${arg_SOURCE}" NAME_WE)
  get_target_property(pic ${target} POSITION_INDEPENDENT_CODE)
  get_target_property(libraries ${target} LINK_LIBRARIES)

  foreach(isa IN LISTS arg_ISAS)
    tessera_isa_flags(${isa} flags)
    set(ns "${arg_NAMESPACE}_${isa}")
    set(raw "${target}_${stem}_${isa}_unlocalized")
    # Compiled like <target>'s own sources: its include directories, definitions and options, and the
    # usage requirements (C++20 among them) of the libraries it links so far.
    add_library(${raw} OBJECT "${source}")
    if(libraries)
      target_link_libraries(${raw} PRIVATE ${libraries})
    endif()
    target_include_directories(${raw} PRIVATE $<TARGET_PROPERTY:${target},INCLUDE_DIRECTORIES>)
    target_compile_definitions(${raw} PRIVATE $<TARGET_PROPERTY:${target},COMPILE_DEFINITIONS>
                                              TESSERA_ISA_NAMESPACE=${ns})
    # No link-time optimization: objcopy needs machine code, and LTO would mix the levels again. GCC
    # gives static data of inline code GNU-unique binding, which objcopy cannot make local: weak instead.
    target_compile_options(${raw} PRIVATE $<TARGET_PROPERTY:${target},COMPILE_OPTIONS> ${flags} -fno-lto
                                          $<$<CXX_COMPILER_ID:GNU>:-fno-gnu-unique> ${arg_COMPILE_OPTIONS})
    set_target_properties(${raw} PROPERTIES INTERPROCEDURAL_OPTIMIZATION OFF)
    if(pic)
      set_target_properties(${raw} PROPERTIES POSITION_INDEPENDENT_CODE ON)
    endif()

    set(keep "")
    foreach(enclosing "" tessera ${arg_ENCLOSING})
      _tessera_mangled_prefixes(${ns} "${enclosing}" prefixes)
      list(APPEND keep ${prefixes})
    endforeach()
    set(keep_args "")
    foreach(prefix IN LISTS keep)
      list(APPEND keep_args "--keep-global-symbol=${prefix}*")
    endforeach()

    set(object "${CMAKE_CURRENT_BINARY_DIR}/tessera_isa/${target}_${stem}_${isa}${CMAKE_CXX_OUTPUT_EXTENSION}")
    string(REPLACE ";" "," keep_arg "${keep}")  # one argument in a command list
    set(check "${CMAKE_COMMAND}" "-DNM=${CMAKE_NM}" "-DREADELF=${CMAKE_READELF}" "-DOBJECTS=${object}"
              "-DKEEP=${keep_arg}" -P "${TESSERA_ISA_CHECK_SCRIPT}")
    add_custom_command(OUTPUT "${object}"
      COMMAND "${CMAKE_COMMAND}" -E make_directory "${CMAKE_CURRENT_BINARY_DIR}/tessera_isa"
      COMMAND "${CMAKE_OBJCOPY}" --wildcard ${keep_args} --remove-section=.group "$<TARGET_OBJECTS:${raw}>" "${object}"
      COMMAND ${check}
      DEPENDS "$<TARGET_OBJECTS:${raw}>" ${raw} "${TESSERA_ISA_CHECK_SCRIPT}"
      COMMENT "Localizing the non-${ns} symbols of ${stem} (${isa})"
      VERBATIM)
    set_source_files_properties("${object}" PROPERTIES EXTERNAL_OBJECT TRUE GENERATED TRUE)
    target_sources(${target} PRIVATE "${object}")
    if(TESSERA_ISA_TESTS)  # Tessera's own build: the same check as a test, in every build type
      add_test(NAME "isa symbols: ${target} ${stem} ${isa}" COMMAND ${check})
      set_tests_properties("isa symbols: ${target} ${stem} ${isa}" PROPERTIES LABELS isa)
    endif()
  endforeach()
endfunction()
