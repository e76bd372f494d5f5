// _Study: a study document checked and run by the library as `rdea run` / `rdea calibrate` do it,
// and _evaluate: one sample of a study, as the runner evaluates it.
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>
#include <pybind11/stl.h>

#include "apps/cli_support.hpp"
#include "python/arrays.hpp"
#include "python/bindings.hpp"
#include "python/interrupt.hpp"
#include "python/json_convert.hpp"
#include "uq/core/driver.hpp"
#include "uq/run/estimate_record.hpp"
#include "uq/run/resume_check.hpp"
#include "uq/run/runner.hpp"
#include "uq/study/study.hpp"

namespace rdea::python {

namespace {

namespace fs = std::filesystem;

const char* end_name(uq::RunEnd end) {
  switch (end) {
    case uq::RunEnd::interrupted: return "interrupted";
    case uq::RunEnd::aborted: return "aborted";
    case uq::RunEnd::all_failed: return "all_failed";
    case uq::RunEnd::finished: break;
  }
  return "finished";
}

std::optional<std::int64_t> optional_int(const py::object& value) {
  if (value.is_none()) return std::nullopt;
  return value.cast<std::int64_t>();
}

class PyStudy {
 public:
  PyStudy(nlohmann::json document, std::string source) : document_(std::move(document)), source_(std::move(source)) {
    uq::Study study = build({});  // StudyError now, not at run
    resolved_ = study.resolved;
    warnings_ = study.warnings;
  }

  static PyStudy from_file(const std::string& path) { return PyStudy(uq::read_study_file(path), path); }
  static PyStudy from_object(const py::handle& document, const std::string& source) {
    return PyStudy(to_json(document, source), source);
  }

  [[nodiscard]] py::object resolved() const { return to_python(resolved_); }
  [[nodiscard]] py::object document() const { return to_python(document_); }
  [[nodiscard]] const std::string& source() const { return source_; }
  [[nodiscard]] const std::vector<std::string>& warnings() const { return warnings_; }
  [[nodiscard]] std::string kind() const { return std::string(registry().driver_for(resolved_).kind()); }
  [[nodiscard]] std::string command() const { return std::string(registry().driver_for(resolved_).command()); }

  [[nodiscard]] std::string describe() const {
    uq::Study study = build({});
    return registry().driver_for(study.resolved).describe(study);
  }

  py::object estimate(const py::object& out, const py::object& samples, const py::object& samples_at_once) const {
    uq::Study study = build(overrides(out, samples, samples_at_once));
    const uq::StudyDriver& driver = registry().driver_for(study.resolved);
    int code = 0;
    {
      py::gil_scoped_release nogil;
      code = driver.estimate(study);
      std::fflush(stdout);
    }
    if (code != 0) throw py::value_error(source_ + ": a " + std::string(driver.kind()) + " study has no estimate");
    const fs::path file = uq::estimate_path(study.output.dir);
    if (!fs::exists(file)) return py::none();
    return to_python(uq::read_study_file(file));
  }

  py::dict run(const std::string& command, const py::object& out, const py::object& samples, const py::object& samples_at_once,
               bool resume, bool retry_failed, const py::object& progress, double max_wall, bool figures) const {
    if (retry_failed && !resume) throw py::value_error("retry_failed needs resume=True (it reruns the failed samples in out)");
    uq::Study study = build(overrides(out, samples, samples_at_once));
    const uq::StudyDriver& driver = registry().driver_for(study.resolved);
    refuse(command, driver, !samples.is_none());
    RunControl control(progress, resume, max_wall);
    uq::RunOptions options = control.options();
    options.retry_failed = retry_failed;
    uq::StudyOutcome outcome;
    try {
      py::gil_scoped_release nogil;
      outcome = driver.run(study, options);
      std::fflush(stdout);
      if (figures && study.output.figures && outcome.has_results) app::write_figures(outcome.dir, driver.figures_script());
    } catch (const uq::OutputDirError& e) {
      throw py::value_error(e.what());
    }
    control.rethrow();
    py::dict result;
    result["dir"] = outcome.dir.string();
    result["end"] = end_name(outcome.end);
    result["pending"] = outcome.pending;
    result["summary"] = to_python(outcome.summary);
    result["kind"] = std::string(driver.kind());
    return result;
  }

 private:
  /// Builds the study with the GIL released: a DEM study generates or reads its packing here.
  [[nodiscard]] uq::Study build(const uq::StudyOverrides& o) const {
    py::gil_scoped_release nogil;
    return uq::build_study(document_, registry(), o);
  }

  static uq::StudyOverrides overrides(const py::object& out, const py::object& samples, const py::object& samples_at_once) {
    uq::StudyOverrides o;
    if (!out.is_none()) o.out_dir = py::str(out).cast<std::string>();  // a str or a pathlib.Path
    o.samples = optional_int(samples);
    o.samples_at_once = optional_int(samples_at_once);
    return o;
  }

  void refuse(const std::string& command, const uq::StudyDriver& driver, bool samples_given) const {
    const std::string why = uq::refuse_command(driver, {command, samples_given, false, false}, source_, "rdea.calibrate()");
    if (!why.empty()) throw py::value_error(why);
  }

  nlohmann::json document_;
  std::string source_;
  nlohmann::json resolved_;
  std::vector<std::string> warnings_;
};

/// Sample `index` of a study, evaluated as the runner does (fields, inputs, model): the record's
/// values as a dict of arrays and numbers. Nothing is written.
py::dict evaluate(const py::handle& document, std::size_t index, unsigned threads) {
  const nlohmann::json doc = to_json(document, "the model's study");
  uq::Study study = [&] {
    py::gil_scoped_release nogil;
    return uq::build_study(doc, registry());
  }();
  if (index >= study.sampler->size()) {
    throw py::value_error("index " + std::to_string(index) + " is beyond the study's " +
                          std::to_string(study.sampler->size()) + " samples");
  }
  uq::SampleRecord record;
  record.index = index;
  {
    py::gil_scoped_release nogil;
    uq::prepare_study(study);
    uq::FieldValues fields;
    uq::evaluate_sample(study, record, fields, threads == 0 ? 1 : threads);
  }
  py::dict result;
  result["ok"] = record.status == uq::SampleStatus::done;
  result["error"] = record.error;
  py::dict inputs, outputs, series, diagnostics;
  for (std::size_t k = 0; k < study.parameter_names.size() && k < record.inputs.size(); ++k) {
    inputs[py::str(study.parameter_names[k])] = record.inputs[k];
  }
  const auto scalars = study.model->scalar_names();
  for (std::size_t k = 0; k < scalars.size() && k < record.scalars.size(); ++k) outputs[py::str(scalars[k])] = record.scalars[k];
  const auto curves = study.model->series_names();
  for (std::size_t k = 0; k < curves.size() && k < record.series.size(); ++k) {
    series[py::str(curves[k])] = to_array(std::move(record.series[k]));
  }
  for (const auto& [name, value] : record.diagnostics) diagnostics[py::str(name)] = value;
  result["inputs"] = inputs;
  result["outputs"] = outputs;
  result["series"] = series;
  result["diagnostics"] = diagnostics;
  result["wall_s"] = record.wall_s;
  return result;
}

}  // namespace

void bind_study(py::module_& m) {
  py::class_<PyStudy>(m, "_Study")
      .def_static("from_file", &PyStudy::from_file, py::arg("path"))
      .def_static("from_object", &PyStudy::from_object, py::arg("document"), py::arg("source"))
      .def_property_readonly("resolved", &PyStudy::resolved)
      .def_property_readonly("document", &PyStudy::document)
      .def_property_readonly("source", &PyStudy::source)
      .def_property_readonly("warnings", &PyStudy::warnings)
      .def_property_readonly("kind", &PyStudy::kind)
      .def_property_readonly("command", &PyStudy::command)
      .def("describe", &PyStudy::describe)
      .def("estimate", &PyStudy::estimate, py::arg("out"), py::arg("samples"), py::arg("samples_at_once"))
      .def("run", &PyStudy::run, py::arg("command"), py::arg("out"), py::arg("samples"), py::arg("samples_at_once"),
           py::arg("resume"), py::arg("retry_failed"), py::arg("progress"), py::arg("max_wall"), py::arg("figures"));
  m.def("_evaluate", &evaluate, py::arg("document"), py::arg("index"), py::arg("threads") = 1);
}

}  // namespace rdea::python
