// The compiled half of the Python package `rdea` (python/rdea/__init__.py is the other): the
// library itself, not a subprocess. docs/python.md.
#include "python/bindings.hpp"

#include <memory>
#include <mutex>
#include <vector>

#include "apps/components.hpp"
#include "rdea_version.hpp"

namespace rdea::python {

namespace {

struct PythonModelEntry {
  uq::ComponentInfo info;
  uq::Factory<uq::Model> make;
};

// Never freed either: its factories hold Python functions, which must not be released after the
// interpreter has finalised (static destructors run after it).
std::vector<PythonModelEntry>& python_models() {
  static auto* models = new std::vector<PythonModelEntry>;
  return *models;
}

const uq::Registry*& current() {
  static const uq::Registry* registry = nullptr;
  return registry;
}

}  // namespace

const uq::Registry& registry() {
  if (current() == nullptr) current() = new uq::Registry(app::make_registry());  // never freed: see bindings.hpp
  return *current();
}

void set_python_model(uq::ComponentInfo info, uq::Factory<uq::Model> make) {
  std::vector<PythonModelEntry> models = python_models();
  std::erase_if(models, [&](const PythonModelEntry& e) { return e.info.name == info.name; });
  models.push_back({std::move(info), std::move(make)});
  auto next = std::make_unique<uq::Registry>(app::make_registry());
  for (const auto& entry : models) next->add_model(entry.info, entry.make);  // throws for a built-in's name
  python_models() = std::move(models);  // kept only once the registry accepted it
  current() = next.release();
}

}  // namespace rdea::python

PYBIND11_MODULE(_rdea, m) {
  namespace rp = rdea::python;
  m.doc() = "rdea's library, bound by pybind11; use the package rdea (python/rdea/__init__.py).";
  m.attr("version") = RDEA_VERSION_STRING;
  rp::bind_errors(m);
  rp::bind_study(m);
  rp::bind_results(m);
  rp::bind_python_model(m);
  rp::bind_components(m);
}
