#include "python/json_convert.hpp"

#include <string>
#include <vector>

#include "python/bindings.hpp"
#include "uq/core/diagnostics.hpp"
#include "uq/study/study.hpp"

namespace rdea::python {

nlohmann::json to_json(const py::handle& value, const std::string& source) {
  if (py::isinstance<py::str>(value)) {
    // A str is a value, not JSON text: as a study it is refused by the study's own checks.
    return nlohmann::json(value.cast<std::string>());
  }
  const py::module_ json = py::module_::import("json");
  std::string text;
  try {
    text = json.attr("dumps")(value, py::arg("allow_nan") = false).cast<std::string>();
  } catch (py::error_already_set& e) {
    throw uq::InputError("", source + " cannot be written as JSON: " + std::string(e.what()));
  }
  return uq::parse_json_text(text, source);
}

py::object to_python(const nlohmann::json& value) {
  return py::module_::import("json").attr("loads")(value.dump());
}

void bind_errors(py::module_& m) {
  // StudyError(ValueError): a bad study; .issues lists (JSON pointer, message) like the CLI's report.
  static py::handle error_type =
      py::exception<uq::InputError>(m, "StudyError", PyExc_ValueError).release();
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const uq::InputError& e) {
      py::list issues;
      std::string text = std::to_string(e.issues().size()) + (e.issues().size() == 1 ? " problem" : " problems") + ":";
      for (const auto& issue : e.issues()) {
        const std::string path = issue.path.empty() ? "/" : issue.path;
        issues.append(py::make_tuple(path, issue.message));
        text += "\n  " + path + ": " + issue.message;
      }
      py::object error = error_type(text);
      error.attr("issues") = issues;
      PyErr_SetObject(error_type.ptr(), error.ptr());
    }
  });
}

}  // namespace rdea::python
