#pragma once
/// Python objects ↔ JSON through Python's own json module, so a study given as a dict is checked
/// exactly as the same text in a file (duplicate keys, depth and size limits, non-finite numbers).

#include <string>

#include <nlohmann/json.hpp>
#include <pybind11/pybind11.h>

namespace rdea::python {

namespace py = pybind11;

/// A dict, list or scalar as JSON; `source` names it in messages. StudyError for what JSON cannot hold.
nlohmann::json to_json(const py::handle& value, const std::string& source);
/// JSON as Python's json.loads would give it.
py::object to_python(const nlohmann::json& value);

}  // namespace rdea::python
