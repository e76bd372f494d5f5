include(/usr/lib/cmake/doctest/doctest.cmake OPTIONAL RESULT_VARIABLE _rdea_doctest_cmake)
if(NOT _rdea_doctest_cmake)
  include(doctest)  # elsewhere: found through doctest_DIR
endif()

option(RDEA_UNITY_TESTS "Compile the test files in batches (unity build)" ON)

# One doctest executable per label; each test case becomes its own CTest test.
function(rdea_add_test_suite name label)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE rdea::app doctest::doctest)
  target_compile_definitions(${name} PRIVATE
    RDEA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    RDEA_EXE="$<TARGET_FILE:rdea>"
    RDEA_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp")
  add_dependencies(${name} rdea)
  # The tests' own code needs no -O3 (the libraries they call keep it): -O1 compiles them ~25 %
  # faster (bond_test.cpp 7.8 -> 5.4 s).
  if(CMAKE_BUILD_TYPE STREQUAL "Release")
    target_compile_options(${name} PRIVATE -O1)
  endif()
  # The test files are compiled 8 to a translation unit: doctest's, json's and Eigen's templates
  # are instantiated (and, in the sanitizer builds, instrumented) once per batch, not per file —
  # the fuzz build's test suites took 290 instead of ~490 CPU-seconds. Files whose file-local
  # helpers share a name with another's (run, registry, outputs_of, Pair, UntilStrain) stay on
  # their own. RDEA_UNITY_TESTS=OFF compiles every file alone (to find such a clash).
  if(RDEA_UNITY_TESTS)
    set_target_properties(${name} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
    set_source_files_properties(unit/faults_test.cpp unit/safe_write_test.cpp verification/calibration_test.cpp verification/field_set_test.cpp
                                verification/relations_test.cpp verification/packing_test.cpp verification/brazilian_test.cpp
                                verification/control_variate_test.cpp verification/convergence_test.cpp
                                verification/dem_trouble_test.cpp verification/ucs_parameters_test.cpp verification/specimen_preparation_test.cpp
                                verification/flat_joint_test.cpp
                                TARGET_DIRECTORY ${name} PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
  endif()
  if(RDEA_FUZZ)
    # No fuzzer runs the tests' code, and the sanitizers check the libraries, not the harness: the
    # suites' own code is compiled without coverage hooks and without ASan/UBSan instrumentation
    # (the libraries keep both: every access their code makes is checked, and the runtime still
    # tracks every allocation and leak). Uninstrumented, a unity batch of the verification tests
    # compiles in 18.8 s instead of 38.2 s (about 2 minutes of CI on 2 cores, estimated from it).
    target_compile_options(${name} PRIVATE ${RDEA_NO_COVERAGE_FLAG} -fno-sanitize=address,undefined)
  endif()
  rdea_precompile(${name} <doctest/doctest.h>)
  # main.cpp defines DOCTEST_CONFIG_IMPLEMENT before it includes doctest.
  set_source_files_properties(main.cpp TARGET_DIRECTORY ${name} PROPERTIES SKIP_PRECOMPILE_HEADERS ON
                             SKIP_UNITY_BUILD_INCLUSION ON)
  doctest_discover_tests(${name} ADD_LABELS 0 PROPERTIES LABELS ${label} TIMEOUT 600)
endfunction()

# Every unit/*_test.cpp is in the suite: a new test file needs no line here.
file(GLOB _rdea_unit CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} unit/*_test.cpp)
rdea_add_test_suite(rdea_unit_tests unit main.cpp ${_rdea_unit})

# Every verification/*_test.cpp is in the suite: a new test file needs no line here.
file(GLOB _rdea_verification CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} verification/*_test.cpp)
rdea_add_test_suite(rdea_verification_tests verification main.cpp ${_rdea_verification})

# Every validation/*_test.cpp is in the suite: a new test file needs no line here.
file(GLOB _rdea_validation CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} validation/*_test.cpp)
rdea_add_test_suite(rdea_validation_tests validation main.cpp ${_rdea_validation})

# MPI tests launch mpirun themselves; not run under the sanitizers (OpenMPI's own allocations).
rdea_add_test_suite(rdea_mpi_tests mpi
  main.cpp
  mpi/mpi_test.cpp)

# Under ThreadSanitizer (preset tsan) only the threaded tests run, as their own suite: the
# runner's thread pool (unit/runner_test.cpp) and the DEM's OpenMP loops (the scene tests: 1 and 2
# threads on a failing UCS scene). Both files are also in the unit and verification suites.
if(RDEA_TSAN)
  rdea_add_test_suite(rdea_thread_tests threads
    main.cpp
    unit/runner_test.cpp
    verification/dem_scene_test.cpp)
endif()

# The Python module's tests and examples (label python), with Debian's python3 and the package of
# this build (python/CMakeLists.txt); run from the repository root, each file one CTest test.
if(RDEA_PYTHON)
  set(_rdea_py_env "PYTHONPATH=${PROJECT_BINARY_DIR}/python:${CMAKE_CURRENT_SOURCE_DIR}/python"
                   "RDEA_EXE=$<TARGET_FILE:rdea>" "RDEA_TEST_TMP=${CMAKE_CURRENT_BINARY_DIR}/tmp")
  file(GLOB _rdea_python_tests CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/python
       ${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py)
  foreach(_test ${_rdea_python_tests})
    string(REGEX REPLACE "^test_(.*)\\.py$" "\\1" _file "${_test}")
    add_test(NAME "python: ${_file}" COMMAND ${RDEA_PYTHON_EXECUTABLE} -m unittest -v test_${_file}
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties("python: ${_file}" PROPERTIES LABELS python TIMEOUT 900 ENVIRONMENT "${_rdea_py_env}")
  endforeach()
endif()

# CTest starts the costliest tests first when it knows their times; without, it starts them in file
# order, and a clean build (CI) started the 240-s Bayesian recovery 455th of 470, where a slower
# host would leave it alone at the end (on this one the release tests took 282 s either way).
# CTest's own record of the times (Testing/Temporary/CTestCostData.txt) cannot be read back for
# names with spaces, so the times of a clean-clone run are kept in ctest_costs/ (one
# "seconds<TAB>name" per line; scripts/update_test_costs.sh refreshes them) and set as each test's
# COST: the doctest-discovered ones through an include file read after their own, the Python ones
# here. A test not listed costs 0 (it starts after the listed ones).
if(RDEA_FUZZ)
  set(_rdea_cost_set fuzz)
elseif(RDEA_TSAN)
  set(_rdea_cost_set tsan)
else()
  set(_rdea_cost_set release)
endif()
set(_rdea_costs ${CMAKE_CURRENT_SOURCE_DIR}/ctest_costs/${_rdea_cost_set}.txt)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_rdea_costs})
file(STRINGS ${_rdea_costs} _rdea_cost_lines ENCODING UTF-8)
set(_rdea_cost_include "")
foreach(_line IN LISTS _rdea_cost_lines)
  string(FIND "${_line}" "\t" _tab)
  if(_tab LESS 1)
    continue()
  endif()
  string(SUBSTRING "${_line}" 0 ${_tab} _cost)
  math(EXPR _from "${_tab} + 1")
  string(SUBSTRING "${_line}" ${_from} -1 _name)
  string(APPEND _rdea_cost_include "set_tests_properties([==[${_name}]==] PROPERTIES COST ${_cost})\n")
  if(TEST "${_name}")
    set_tests_properties("${_name}" PROPERTIES COST ${_cost})
  endif()
endforeach()
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/rdea_test_costs.cmake "${_rdea_cost_include}")
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_BINARY_DIR}/rdea_test_costs.cmake)
