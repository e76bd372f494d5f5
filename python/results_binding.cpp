// _read_results: a study's results.h5 read by the library's own HDF5 adapter into NumPy arrays
// that own the buffers HDF5 filled (no copy). docs/results-format.md is the layout.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <pybind11/stl.h>

#include "python/arrays.hpp"
#include "python/bindings.hpp"
#include "python/json_convert.hpp"
#include "uq/store/hdf5_file.hpp"

namespace rdea::python {

namespace {

namespace fs = std::filesystem;

py::dict column_attributes(const uq::Hdf5File& h5, const std::string& object) {
  py::dict attrs;
  for (const char* name : {"unit", "doc", "axis"}) {
    if (h5.has_attribute(object, name)) attrs[name] = h5.read_string_attribute(object, name);
  }
  if (h5.has_attribute(object, "axis_step")) attrs["axis_step"] = h5.read_double_attribute(object, "axis_step");
  return attrs;
}

/// Every dataset of a group of N-vectors: {name: (array, attributes)}.
py::dict read_columns(const uq::Hdf5File& h5, const std::string& group) {
  py::dict columns;
  if (!h5.exists(group)) return columns;
  for (const auto& name : h5.list(group)) {
    const std::string object = group + "/" + name;
    columns[py::str(name)] = py::make_tuple(to_array(h5.read_doubles(object)), column_attributes(h5, object));
  }
  return columns;
}

py::dict read_series(const uq::Hdf5File& h5, std::size_t n) {
  py::dict series;
  if (!h5.exists("/series")) return series;
  for (const auto& name : h5.list("/series")) {
    const std::string values_path = "/series/" + name + "/values";
    std::vector<double> values = h5.read_doubles(values_path);
    const auto rows = static_cast<py::ssize_t>(n);
    const py::ssize_t cols = n == 0 ? 0 : static_cast<py::ssize_t>(values.size() / n);
    py::dict entry = column_attributes(h5, values_path);
    entry["values"] = to_array(std::move(values), {rows, cols});
    entry["length"] = to_array(h5.read_uint64("/series/" + name + "/length"));
    series[py::str(name)] = entry;
  }
  return series;
}

py::dict read_results(const std::string& dir) {
  const fs::path path = fs::path(dir) / "results.h5";
  if (!fs::is_regular_file(path)) throw py::value_error(path.string() + " not found (give the output directory of a study)");
  const uq::Hdf5File h5(path, uq::Hdf5File::Mode::read_only);
  if (!h5.has_attribute("/", "format") || h5.read_string_attribute("/", "format") != "rdea-results") {
    throw py::value_error(path.string() + " is not an rdea results file (no format attribute 'rdea-results')");
  }
  py::dict r;
  r["study"] = to_python(nlohmann::json::parse(h5.read_string_attribute("/", "study")));
  r["summary"] = to_python(nlohmann::json::parse(h5.read_string_attribute("/", "summary")));
  r["rdea_version"] = h5.read_string_attribute("/", "rdea_version");
  py::dict samples;
  std::vector<std::uint64_t> index = h5.read_uint64("/samples/index");
  const std::size_t n = index.size();
  samples["index"] = to_array(std::move(index));
  samples["status"] = to_array(h5.read_doubles("/samples/status"));
  samples["seed"] = to_array(h5.read_uint64("/samples/seed"));
  samples["wall_time"] = to_array(h5.read_doubles("/samples/wall_time"));
  if (h5.exists("/samples/evaluations")) samples["evaluations"] = to_array(h5.read_uint64("/samples/evaluations"));
  samples["error"] = py::cast(h5.read_strings("/samples/error"));
  r["samples"] = samples;
  r["inputs"] = read_columns(h5, "/inputs");
  r["outputs"] = read_columns(h5, "/outputs");
  r["diagnostics"] = read_columns(h5, "/diagnostics");
  r["series"] = read_series(h5, n);
  return r;
}

}  // namespace

void bind_results(py::module_& m) {
  m.def("_read_results", &read_results, py::arg("dir"),
        "results.h5 of an output directory as dicts of NumPy arrays (the buffers HDF5 filled, not copied).");
}

}  // namespace rdea::python
