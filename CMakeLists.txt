cmake_minimum_required(VERSION 3.25)
project(rdea VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Uncertainty quantification with random discrete element analysis")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(RDEA_WERROR "Treat compiler warnings as errors" OFF)
option(RDEA_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(RDEA_BUILD_TESTS "Build the doctest suites" ON)
option(RDEA_BUILD_BENCH "Build the Google Benchmark harness" ON)
option(RDEA_FUZZ "Build the libFuzzer targets, every library instrumented (clang; preset fuzz)" OFF)
option(RDEA_TSAN "Build with ThreadSanitizer (clang + libomp; preset tsan)" OFF)
option(RDEA_PYTHON "Build the Python module rdea for Debian's /usr/bin/python3 (pybind11; docs/python.md)" ON)
if(RDEA_PYTHON)
  # The module is a shared object that links the static libraries, so they are position-independent.
  # Without semantic interposition the compiler still inlines across a library's own functions as it
  # does under the executable's default -fPIE (measured: bench/, docs/python.md).
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  add_compile_options(-fno-semantic-interposition)
endif()

include(cmake/Dependencies.cmake)
include(cmake/Warnings.cmake)

# Sources include headers from the repository root: #include "uq/core/registry.hpp".
add_subdirectory(uq)
add_subdirectory(ode)
add_subdirectory(bar)
add_subdirectory(samplers)
add_subdirectory(fields)
add_subdirectory(dem)
add_subdirectory(analytic)
add_subdirectory(apps)
if(RDEA_PYTHON)
  add_subdirectory(python)
endif()

if(RDEA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(RDEA_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(RDEA_FUZZ)
  add_subdirectory(fuzz)
endif()
