# Every dependency comes from a Debian package; a missing one stops configure and names the
# package to install (scripts/setup.sh installs them all).
function(rdea_require package debian_package)
  find_package(${package} ${ARGN} QUIET)
  if(NOT ${package}_FOUND)
    message(FATAL_ERROR
      "rdea: dependency '${package}' not found. Install it with:\n"
      "    apt-get install ${debian_package}\n"
      "or run scripts/setup.sh, which installs every package rdea needs.")
  endif()
endfunction()

rdea_require(Eigen3 libeigen3-dev 3.3 NO_MODULE)
rdea_require(GSL libgsl-dev)
rdea_require(nlohmann_json nlohmann-json3-dev 3.10)
rdea_require(CLI11 libcli11-dev)
rdea_require(Threads libc6-dev)
rdea_require(OpenMP "g++ (libgomp)" COMPONENTS CXX)
rdea_require(MPI "libopenmpi-dev openmpi-bin" COMPONENTS CXX)
set(HDF5_PREFER_PARALLEL OFF)
rdea_require(HDF5 libhdf5-dev COMPONENTS C)
rdea_require(SUNDIALS libsundials-dev 6.4 CONFIG)
rdea_require(ZLIB zlib1g-dev)  # crc32 of the journal lines and series.bin blocks
# NLopt's C++ build (nlopt.hpp, NLopt::nlopt_cxx) installs its config beside the C one's; ask for it by path.
rdea_require(NLopt libnlopt-cxx-dev 2.7 CONFIG NAMES NLopt PATH_SUFFIXES nlopt_cxx
             PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/nlopt_cxx NO_DEFAULT_PATH)
if(RDEA_BUILD_TESTS)
  rdea_require(doctest doctest-dev)
endif()
if(RDEA_BUILD_BENCH)
  rdea_require(benchmark libbenchmark-dev)
endif()

# HDF5's FindHDF5 provides hdf5::hdf5 since CMake 3.19; give it one stable name here.
if(NOT TARGET rdea_hdf5)
  add_library(rdea_hdf5 INTERFACE)
  if(TARGET hdf5::hdf5)
    target_link_libraries(rdea_hdf5 INTERFACE hdf5::hdf5)
  else()
    target_include_directories(rdea_hdf5 INTERFACE ${HDF5_INCLUDE_DIRS})
    target_link_libraries(rdea_hdf5 INTERFACE ${HDF5_C_LIBRARIES})
    target_compile_definitions(rdea_hdf5 INTERFACE ${HDF5_DEFINITIONS})
  endif()
endif()
