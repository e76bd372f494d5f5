# The Python module: `import rdea` (docs/python.md). pybind11 over rdea::app, the library the CLI
# runs; built for Debian's /usr/bin/python3 (python3-dev, pybind11-dev). The package is assembled in
# BUILD/python/rdea (the compiled _rdea beside the pure-Python files), importable with
# PYTHONPATH=BUILD/python, and installed by `cmake --install BUILD --component python`.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)  # not a pyenv python3 first on PATH: Debian's, with its packages
endif()
find_package(Python 3.9 COMPONENTS Interpreter Development.Module QUIET)
if(NOT Python_FOUND)
  message(FATAL_ERROR "rdea: the Python module needs Python's headers. Install them with:\n"
                      "    apt-get install python3-dev\n"
                      "or configure with -DRDEA_PYTHON=OFF.")
endif()
set(RDEA_PYTHON_EXECUTABLE ${Python_EXECUTABLE} CACHE INTERNAL "the python3 the module is built for (tests/python)")
set(PYBIND11_FINDPYTHON ON)
rdea_require(pybind11 pybind11-dev CONFIG)

pybind11_add_module(rdea_python MODULE NO_EXTRAS
  module.cpp json_convert.cpp interrupt.cpp study_binding.cpp results_binding.cpp python_model.cpp
  components_binding.cpp)
target_link_libraries(rdea_python PRIVATE rdea::app rdea_options)
target_compile_definitions(rdea_python PRIVATE RDEA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set(RDEA_PY_DIR ${PROJECT_BINARY_DIR}/python/rdea)
set_target_properties(rdea_python PROPERTIES OUTPUT_NAME _rdea LIBRARY_OUTPUT_DIRECTORY ${RDEA_PY_DIR})

file(GLOB RDEA_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/rdea/*.py)
set(RDEA_PY_COPIES)
foreach(source ${RDEA_PY_SOURCES})
  get_filename_component(name ${source} NAME)
  add_custom_command(OUTPUT ${RDEA_PY_DIR}/${name} COMMAND ${CMAKE_COMMAND} -E copy_if_different ${source} ${RDEA_PY_DIR}/${name}
                     DEPENDS ${source} COMMENT "rdea python: ${name}")
  list(APPEND RDEA_PY_COPIES ${RDEA_PY_DIR}/${name})
endforeach()
add_custom_target(rdea_python_files ALL DEPENDS ${RDEA_PY_COPIES})
add_dependencies(rdea_python rdea_python_files)

# Debian's python3 reads /usr/local/lib/python3.X/dist-packages; a prefix of /usr/local installs there.
execute_process(COMMAND ${Python_EXECUTABLE} -c "import sys; print(f'python{sys.version_info[0]}.{sys.version_info[1]}')"
                OUTPUT_VARIABLE RDEA_PY_VERSION_DIR OUTPUT_STRIP_TRAILING_WHITESPACE)
set(RDEA_PY_INSTALL_DIR lib/${RDEA_PY_VERSION_DIR}/dist-packages)
install(TARGETS rdea_python LIBRARY DESTINATION ${RDEA_PY_INSTALL_DIR}/rdea COMPONENT python)
install(FILES ${RDEA_PY_SOURCES} DESTINATION ${RDEA_PY_INSTALL_DIR}/rdea COMPONENT python)
