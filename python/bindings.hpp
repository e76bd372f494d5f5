#pragma once
/// What the files of the Python module share: the registry every study of this interpreter is
/// built with, and one bind_* function per file (module.cpp calls them).

#include <pybind11/pybind11.h>

#include "uq/core/registry.hpp"

namespace rdea::python {

namespace py = pybind11;

/// The registry of rdea's components plus the Python models registered so far. Registering a model
/// makes a new registry; the old ones stay alive (never freed), because studies built with them
/// keep a pointer to theirs and a Python model's function must not be released without the GIL.
const uq::Registry& registry();
/// Adds (or replaces, by name) a model written in Python; the registry is rebuilt with it.
void set_python_model(uq::ComponentInfo info, uq::Factory<uq::Model> make);

void bind_errors(py::module_& m);      ///< StudyError (json_convert.cpp)
void bind_study(py::module_& m);       ///< _Study, _evaluate (study_binding.cpp)
void bind_results(py::module_& m);     ///< _read_results (results_binding.cpp)
void bind_python_model(py::module_& m);  ///< _register_model (python_model.cpp)
void bind_components(py::module_& m);  ///< _components, _describe (components_binding.cpp)

}  // namespace rdea::python
