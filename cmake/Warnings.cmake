# Flags shared by every rdea target, applied through the rdea_options interface target.
add_library(rdea_options INTERFACE)
target_compile_options(rdea_options INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                       -Wno-sign-conversion)
# GCC 12 at -O2/-O3 reports false -Wrestrict overlaps inside std::string's operator+ (GCC bug
# 105329); the warning stays on for other compilers and versions.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_GREATER_EQUAL 12 AND
   CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(rdea_options INTERFACE -Wno-restrict)
endif()
# clang reports a `#pragma omp simd` loop it does not vectorise (the SSE2 build of the bond block,
# dem/bond_block.hpp) as a warning; vectorisation is a speed hint there, not a correctness need.
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  target_compile_options(rdea_options INTERFACE -Wno-pass-failed)
endif()
if(RDEA_WERROR)
  target_compile_options(rdea_options INTERFACE -Werror)
endif()
if(RDEA_SANITIZE)
  target_compile_options(rdea_options INTERFACE -fsanitize=address,undefined
                         -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(rdea_options INTERFACE -fsanitize=address,undefined)
endif()
if(RDEA_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "rdea: RDEA_FUZZ needs clang (apt-get install clang libclang-rt-14-dev); use the fuzz preset")
  endif()
  target_compile_options(rdea_options INTERFACE -fsanitize=fuzzer-no-link,address,undefined
                         -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(rdea_options INTERFACE -fsanitize=address,undefined)
endif()
# The fuzz build's coverage steers libFuzzer through the study validator, the .geo reader and the
# results reader. The numeric kernels (force loops, integration, packing, field generators, ODE
# solvers) branch on values, not on input structure: their counters and comparison traces buy the
# fuzzers nothing and slowed the sanitizer suites run in this build (unit + verification: 322 s
# with them, 178 s without, on 2 cores). rdea_no_fuzz_coverage(files...) leaves them out; the
# test suites' own code is left out whole (and left uninstrumented by ASan/UBSan: tests/CMakeLists.txt).
set(RDEA_NO_COVERAGE_FLAG -fno-sanitize-coverage=inline-8bit-counters,indirect-calls,trace-cmp,pc-table)
function(rdea_no_fuzz_coverage)
  if(RDEA_FUZZ)
    # Appended: a file may carry options of its own (dem/integration_avx512.cpp's -ffp-contract=off).
    set_property(SOURCE ${ARGN} APPEND PROPERTY COMPILE_OPTIONS ${RDEA_NO_COVERAGE_FLAG})
  endif()
endfunction()
if(RDEA_TSAN)
  target_compile_options(rdea_options INTERFACE -fsanitize=thread -fno-omit-frame-pointer)
  target_link_options(rdea_options INTERFACE -fsanitize=thread)
endif()
target_include_directories(rdea_options INTERFACE ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)

# Build time (CI compiles three builds from scratch on 2 cores): under GCC every target parses the
# standard headers, nlohmann/json and Eigen once, as a precompiled header — 1.2-1.7 s less per
# source file (measured on bond_test.cpp, dem_trouble_test.cpp, cli.cpp). Not under clang: its
# sanitizer builds spend their time in code generation, and a PCH saved nothing there.
option(RDEA_PCH "Precompiled standard/json/Eigen headers in GCC builds" ON)
set(RDEA_PCH_HEADERS <algorithm> <cmath> <cstdint> <filesystem> <fstream> <functional> <map> <memory>
    <optional> <span> <sstream> <stdexcept> <string> <vector> <nlohmann/json.hpp> <Eigen/Dense>)
function(rdea_precompile target)
  if(RDEA_PCH AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_precompile_headers(${target} PRIVATE ${RDEA_PCH_HEADERS} ${ARGN})
  endif()
endfunction()

# The sanitizer builds (presets fuzz and tsan, clang) compile each library's files 8 to a
# translation unit: clang spends their time generating the same json / Eigen / std code once per
# file, and a batch does it once — the uq library's batches took 0.42-0.51 of the CPU time of its
# files alone. Not in the release build, whose bits the golden tests pin: inlining across the
# files of a batch could move an FMA contraction. Sources with their own COMPILE_OPTIONS (the
# kernels without fuzz coverage) are compiled alone by CMake's rule.
option(RDEA_UNITY_LIBS "Compile each library's sources in batches (unity build; the sanitizer presets)" OFF)

# One library per folder: rdea_add_library(uq SOURCES ... DEPS ...) makes rdea::uq.
function(rdea_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(rdea_${name} STATIC ${ARG_SOURCES})
  add_library(rdea::${name} ALIAS rdea_${name})
  target_link_libraries(rdea_${name} PUBLIC rdea_options ${ARG_DEPS} nlohmann_json::nlohmann_json Eigen3::Eigen)
  rdea_precompile(rdea_${name})
  if(RDEA_UNITY_LIBS)
    set_target_properties(rdea_${name} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
  endif()
endfunction()
