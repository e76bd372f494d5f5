// A model written in Python, run by the C++ engine: its samplers, fields, journal, resume,
// failure policy and statistics. The engine's worker threads each take the GIL for the call, so
// pure-Python code runs one sample at a time; code that releases the GIL (NumPy, a solver in C)
// runs on as many threads as /execution/samples_at_once gives (docs/python.md measures both).
#include <Python.h>

#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "python/arrays.hpp"
#include "python/bindings.hpp"
#include "python/json_convert.hpp"
#include "uq/core/model.hpp"
#include "uq/core/stream.hpp"

namespace rdea::python {

namespace {

/// What a registration holds: the callable and its declarations. Kept alive by the registries'
/// factories, which are never freed, so no Python reference is dropped on a thread without the GIL.
struct PythonModelSpec {
  py::object function;
  std::vector<uq::OutputSpec> outputs;
  std::vector<uq::Point3> field_points;
};

/// "ValueError: message (at file.py:64 in function)": the exception and where it was raised, on
/// one line for the journal and summary.json (pybind11's what() adds the whole traceback).
std::string one_line(py::error_already_set& e) {
  std::string text = py::str(e.type().attr("__name__"));
  const std::string message = py::str(e.value());
  if (!message.empty()) text += ": " + message;
  py::object tb = e.trace();
  if (!tb.is_none()) {
    while (!tb.attr("tb_next").is_none()) tb = tb.attr("tb_next");
    const py::object code = tb.attr("tb_frame").attr("f_code");
    text += " (at " + std::string(py::str(code.attr("co_filename"))) + ":" + std::string(py::str(tb.attr("tb_lineno"))) +
            " in " + std::string(py::str(code.attr("co_name"))) + ")";
  }
  return text;
}

/// The sample as the function sees it (its third argument).
struct SampleContext {
  std::size_t index = 0;
  std::uint64_t study_seed = 0, seed = 0;
  unsigned threads = 1;
  py::object params;  ///< the model's own resolved parameters (a dict)
};

/// Python references a model owns, released with the GIL taken (a sweep or calibration destroys
/// its studies on a thread that released it), or leaked once the interpreter is gone.
struct GilObject {
  py::object object;
  GilObject() = default;
  GilObject(const GilObject&) = delete;
  GilObject& operator=(const GilObject&) = delete;
  ~GilObject() {
    if (Py_IsInitialized() == 0) {
      (void)object.release();
      return;
    }
    py::gil_scoped_acquire gil;
    object = py::object();
  }
};

class PythonModel final : public uq::Model {
 public:
  PythonModel(std::shared_ptr<const PythonModelSpec> spec, const uq::BuildContext& context)
      : uq::Model(spec->outputs), spec_(std::move(spec)), parameter_names_(context.study.parameter_names) {
    nlohmann::json params = context.params;
    params.erase("type");
    py::gil_scoped_acquire gil;
    params_.object = to_python(params);
  }

  [[nodiscard]] std::span<const uq::Point3> field_points() const override { return spec_->field_points; }

 protected:
  void evaluate_impl(const uq::SampleInput& input, uq::Outputs& outputs) const override {
    std::string error;
    {
      py::gil_scoped_acquire gil;
      try {
        call(input, outputs);
      } catch (py::error_already_set& e) {
        error = one_line(e);  // with the GIL held while e is alive
      } catch (const py::cast_error& e) {
        error = std::string("an output is not a number: ") + e.what();
      }
    }
    if (!error.empty()) throw std::runtime_error(error);
  }

 private:
  void call(const uq::SampleInput& input, uq::Outputs& outputs) const {
    py::dict x;
    for (std::size_t k = 0; k < parameter_names_.size() && k < input.parameters.size(); ++k) {
      x[py::str(parameter_names_[k])] = input.parameters[k];
    }
    py::dict fields;
    if (input.fields != nullptr) {
      for (std::size_t k = 0; k < input.fields->names.size(); ++k) {
        fields[py::str(input.fields->names[k])] = to_array(std::vector<double>(input.fields->values[k]));
      }
    }
    SampleContext context{input.index, input.study_seed, uq::sample_seed(input.study_seed, input.index), input.threads,
                          params_.object};
    const py::object result = spec_->function(x, fields, context);
    if (!py::isinstance<py::dict>(result)) {
      throw std::runtime_error("the model returned " + std::string(py::str(py::type::of(result).attr("__name__"))) +
                               ", not a dict of its outputs");
    }
    for (const auto& [key, value] : result.cast<py::dict>()) {
      const std::string name = py::str(key);
      const uq::OutputSpec* spec = find(name);
      if (spec == nullptr) throw std::runtime_error("the model returned '" + name + "', which is not a declared output");
      if (spec->kind == uq::OutputKind::scalar) {
        outputs.set(name, value.cast<double>());
      } else {
        const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(value);
        if (!a || a.ndim() != 1) throw std::runtime_error("series output '" + name + "' is not a 1-D array of numbers");
        outputs.set_series(name, std::vector<double>(a.data(), a.data() + a.size()));
      }
    }
  }

  [[nodiscard]] const uq::OutputSpec* find(const std::string& name) const {
    for (const auto& spec : outputs()) {
      if (spec.name == name) return &spec;
    }
    return nullptr;
  }

  std::shared_ptr<const PythonModelSpec> spec_;
  std::vector<std::string> parameter_names_;
  GilObject params_;
};

uq::ParamType param_type(const std::string& type, const std::string& key) {
  if (type == "number") return uq::ParamType::number;
  if (type == "integer") return uq::ParamType::integer;
  if (type == "boolean") return uq::ParamType::boolean;
  if (type == "string") return uq::ParamType::string;
  if (type == "number_list") return uq::ParamType::number_list;
  if (type == "string_list") return uq::ParamType::string_list;
  throw py::value_error("params['" + key + "']: type '" + type +
                        "' is not one of number, integer, boolean, string, number_list, string_list");
}

/// One declared parameter from {"type", "default", "unit", "doc", "min", "max", "choices"}.
void declare(uq::ParamDecl& decl, const std::string& key, const nlohmann::json& d) {
  uq::ParamSpec& spec = decl.add(key, param_type(d.value("type", "number"), key));
  spec.with_unit(d.value("unit", "")).with_doc(d.value("doc", ""));
  if (d.contains("default")) {
    if (d["default"].is_null()) spec.optional();
    else spec.with_default(d["default"]);
  }
  if (d.contains("min")) spec.at_least(d["min"].get<double>());
  if (d.contains("max")) spec.at_most(d["max"].get<double>());
  if (d.contains("choices")) spec.one_of(d["choices"].get<std::vector<std::string>>());
}

std::vector<uq::Point3> points_of(const py::object& points) {
  std::vector<uq::Point3> result;
  if (points.is_none()) return result;
  const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(points);
  if (!a || a.ndim() != 2 || a.shape(1) != 3) throw py::value_error("field_points: give an N × 3 array of positions [m]");
  for (py::ssize_t i = 0; i < a.shape(0); ++i) result.push_back({a.at(i, 0), a.at(i, 1), a.at(i, 2)});
  return result;
}

/// outputs: [(name, kind, unit, doc)] as the Python side normalised them.
void register_model(const std::string& name, const py::object& function, const std::vector<py::tuple>& outputs,
                    const py::dict& params, const std::string& summary, const py::object& field_points) {
  if (PyCallable_Check(function.ptr()) == 0) throw py::type_error("function: give a callable(x, fields, sample)");
  auto spec = std::make_shared<PythonModelSpec>();
  spec->function = function;
  for (const auto& o : outputs) {
    const auto kind = o[1].cast<std::string>() == "series" ? uq::OutputKind::series : uq::OutputKind::scalar;
    spec->outputs.emplace_back(o[0].cast<std::string>(), kind, o[2].cast<std::string>(), o[3].cast<std::string>());
  }
  if (spec->outputs.empty()) throw py::value_error("outputs: a model declares at least one output");
  spec->field_points = points_of(field_points);
  uq::ComponentInfo info(uq::Kind::model, name, summary.empty() ? "a model written in Python" : summary);
  for (const auto& [key, declaration] : params) declare(info.params, py::str(key), to_json(declaration, "params"));
  info.outputs = spec->outputs;
  std::shared_ptr<const PythonModelSpec> shared = spec;
  try {
    set_python_model(std::move(info), [shared](const uq::BuildContext& c) -> std::unique_ptr<uq::Model> {
      return std::make_unique<PythonModel>(shared, c);
    });
  } catch (const std::exception& e) {
    throw py::value_error(e.what());
  }
}

}  // namespace

void bind_python_model(py::module_& m) {
  py::class_<SampleContext>(m, "Sample", "What a Python model is told about the sample it evaluates.")
      .def_readonly("index", &SampleContext::index, "the sample's index in the study")
      .def_readonly("seed", &SampleContext::seed, "the sample's own seed, sample_seed(study seed, index): draw from "
                                                  "numpy.random.default_rng(sample.seed) for reproducible noise")
      .def_readonly("study_seed", &SampleContext::study_seed, "the study's /seed")
      .def_readonly("threads", &SampleContext::threads, "cores the runner leaves to this sample")
      .def_readonly("params", &SampleContext::params, "the model's own parameters, resolved (defaults filled in)")
      .def("__repr__", [](const SampleContext& s) { return "<rdea.Sample index=" + std::to_string(s.index) + ">"; });
  m.def("_register_model", &register_model, py::arg("name"), py::arg("function"), py::arg("outputs"), py::arg("params"),
        py::arg("summary"), py::arg("field_points"));
}

}  // namespace rdea::python
