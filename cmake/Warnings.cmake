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
if(RDEA_TSAN)
  target_compile_options(rdea_options INTERFACE -fsanitize=thread -fno-omit-frame-pointer)
  target_link_options(rdea_options INTERFACE -fsanitize=thread)
endif()
target_include_directories(rdea_options INTERFACE ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)

# One library per folder: rdea_add_library(uq SOURCES ... DEPS ...) makes rdea::uq.
function(rdea_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(rdea_${name} STATIC ${ARG_SOURCES})
  add_library(rdea::${name} ALIAS rdea_${name})
  target_link_libraries(rdea_${name} PUBLIC rdea_options ${ARG_DEPS})
endfunction()
