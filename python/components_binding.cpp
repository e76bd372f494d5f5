// _components and _describe: what `rdea list` and `rdea describe` print, as Python data.
#include <string>

#include <pybind11/stl.h>

#include "python/bindings.hpp"
#include "python/json_convert.hpp"
#include "uq/study/reference_docs.hpp"

namespace rdea::python {

namespace {

py::list components(const std::string& kind) {
  py::list list;
  for (const auto* info : registry().all()) {
    if (!kind.empty() && uq::kind_name(info->kind) != kind) continue;
    py::dict entry;
    entry["kind"] = uq::kind_name(info->kind);
    entry["name"] = info->name;
    entry["summary"] = info->summary;
    list.append(entry);
  }
  return list;
}

const uq::ComponentInfo& find(const std::string& name) {
  std::vector<std::string> names;
  for (const auto* info : registry().all()) {
    if (info->name == name) return *info;
    names.push_back(info->name);
  }
  throw py::key_error("unknown component '" + name + "'" + uq::did_you_mean(name, names) + "; see rdea.components()");
}

py::dict describe(const std::string& name) {
  const uq::ComponentInfo& info = find(name);
  py::dict d;
  d["kind"] = uq::kind_name(info.kind);
  d["name"] = info.name;
  d["summary"] = info.summary;
  py::list params;
  for (const auto& spec : info.params.specs()) {
    py::dict p;
    p["key"] = spec.key;
    p["type"] = uq::type_name(spec.type);
    p["unit"] = spec.unit;
    p["doc"] = spec.doc;
    p["required"] = !spec.default_value.has_value();
    p["default"] = spec.default_value ? to_python(*spec.default_value) : py::none();
    p["allowed"] = spec.allowed();
    params.append(p);
  }
  d["params"] = params;
  py::list outputs;
  for (const auto& o : info.outputs) {
    py::dict entry;
    entry["name"] = o.name;
    entry["kind"] = o.kind == uq::OutputKind::scalar ? "scalar" : "series";
    entry["unit"] = o.unit;
    entry["doc"] = o.doc;
    if (!o.axis.empty()) entry["axis"] = o.axis;
    outputs.append(entry);
  }
  d["outputs"] = outputs;
  d["text"] = uq::describe_component(info);
  return d;
}

}  // namespace

void bind_components(py::module_& m) {
  m.def("_components", &components, py::arg("kind") = "");
  m.def("_describe", &describe, py::arg("name"));
  m.def("_describe_study", [] { return uq::describe_study_sections(registry()); });
}

}  // namespace rdea::python
