#include "samplers/design_sampler.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "uq/core/diagnostics.hpp"
#include "uq/store/hdf5_file.hpp"

namespace rdea::samplers {

namespace {

/// At most this many rows (a design is read whole; a study of more samples is not screened).
constexpr std::size_t kMaxDesignRows = 10'000'000;

std::string trim(std::string s) {
  const auto not_space = [](unsigned char c) { return !std::isspace(c); };
  s.erase(s.begin(), std::find_if(s.begin(), s.end(), not_space));
  s.erase(std::find_if(s.rbegin(), s.rend(), not_space).base(), s.end());
  if (s.size() >= 2 && s.front() == '"' && s.back() == '"') s = s.substr(1, s.size() - 2);
  return s;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream in(line);
  for (std::string cell; std::getline(in, cell, ',');) cells.push_back(trim(cell));
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

std::string joined(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

/// The columns `parameters` of a CSV file: header, then rows; blank lines and '#' lines skipped.
std::vector<double> read_csv(const std::filesystem::path& file, const std::vector<std::string>& parameters,
                             const std::string& path) {
  std::ifstream in(file);
  if (!in) throw uq::InputError(path, "cannot read the design file '" + file.string() + "'");
  std::string line;
  std::size_t line_no = 0;
  std::vector<std::string> header;
  while (header.empty() && std::getline(in, line)) {
    ++line_no;
    if (!trim(line).empty() && trim(line)[0] != '#') header = split(line);
  }
  if (header.empty()) throw uq::InputError(path, "the design file '" + file.string() + "' has no header line");
  std::vector<std::size_t> column;
  for (const auto& name : parameters) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) {
      throw uq::InputError(path, "the design file's header (line " + std::to_string(line_no) + ") has no column '" +
                                     name + "' for /parameters/" + name + "; its columns: " + joined(header));
    }
    column.push_back(static_cast<std::size_t>(it - header.begin()));
  }
  std::vector<double> table;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    const auto cells = split(line);
    if (cells.size() != header.size()) {
      throw uq::InputError(path, "line " + std::to_string(line_no) + " of the design file has " + std::to_string(cells.size()) +
                                     " cells, its header " + std::to_string(header.size()));
    }
    for (std::size_t j = 0; j < parameters.size(); ++j) {
      const std::string& cell = cells[column[j]];
      double v = NAN;
      const auto r = std::from_chars(cell.data(), cell.data() + cell.size(), v);
      if (r.ec != std::errc() || r.ptr != cell.data() + cell.size()) {
        throw uq::InputError(path, "line " + std::to_string(line_no) + ", column '" + parameters[j] + "' of the design file: '" +
                                       cell + "' is not a number");
      }
      table.push_back(v);
    }
    if (table.size() / parameters.size() > kMaxDesignRows) {
      throw uq::InputError(path, "the design file has more than " + std::to_string(kMaxDesignRows) + " rows");
    }
  }
  return table;
}

/// The columns of an HDF5 file: /inputs/NAME (an rdea results.h5) or /NAME, all of one length.
std::vector<double> read_hdf5(const std::filesystem::path& file, const std::vector<std::string>& parameters,
                              const std::string& path) {
  std::vector<std::vector<double>> columns;
  try {
    const uq::Hdf5File h5(file, uq::Hdf5File::Mode::read_only);
    for (const auto& name : parameters) {
      const std::string where = h5.exists("/inputs/" + name) ? "/inputs/" + name : "/" + name;
      if (!h5.exists(where)) {
        throw uq::InputError(path, "the design file '" + file.string() + "' has no dataset /inputs/" + name + " or /" +
                                       name + " for /parameters/" + name);
      }
      columns.push_back(h5.read_doubles(where));
      if (columns.back().size() != columns.front().size()) {
        throw uq::InputError(path, "the design file's dataset for '" + name + "' has " + std::to_string(columns.back().size()) +
                                       " values, that for '" + parameters.front() + "' " + std::to_string(columns.front().size()));
      }
    }
  } catch (const uq::InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw uq::InputError(path, "cannot read the design file '" + file.string() + "' as HDF5: " + e.what());
  }
  const std::size_t rows = columns.empty() ? 0 : columns.front().size();
  if (rows > kMaxDesignRows) throw uq::InputError(path, "the design file has more than " + std::to_string(kMaxDesignRows) + " rows");
  std::vector<double> table(rows * parameters.size());
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t j = 0; j < parameters.size(); ++j) table[r * parameters.size() + j] = columns[j][r];
  }
  return table;
}

}  // namespace

std::vector<double> read_design(const std::filesystem::path& file, const std::string& format,
                                const std::vector<std::string>& parameters, bool probabilities,
                                const std::string& path) {
  const std::string ext = file.extension().string();
  const bool hdf5 = format == "hdf5" || (format == "auto" && (ext == ".h5" || ext == ".hdf5"));
  std::vector<double> table = hdf5 ? read_hdf5(file, parameters, path) : read_csv(file, parameters, path);
  if (table.empty()) throw uq::InputError(path, "the design file '" + file.string() + "' has no rows");
  const std::size_t d = parameters.size();
  for (std::size_t k = 0; k < table.size(); ++k) {
    const double v = table[k];
    const bool ok = probabilities ? (v > 0.0 && v < 1.0) : std::isfinite(v);
    if (!ok) {
      throw uq::InputError(path, "row " + std::to_string(k / d + 1) + ", column '" + parameters[k % d] + "' of the design file is " +
                                     uq::format_g(v) + (probabilities ? ": probabilities lie in (0, 1)" : ": not finite"));
    }
  }
  return table;
}

uq::ComponentInfo DesignSampler::info() {
  uq::ComponentInfo info(uq::Kind::sampler, "design",
                         "A design read from a CSV or HDF5 file: one sample per row, a column per parameter (values, or probabilities in (0, 1)).");
  info.params.add("file", uq::ParamType::string)
      .with_doc("The design: a CSV file (a header line naming the columns, then one row per sample; '#' lines "
                "skipped) or an HDF5 file with a 1-D dataset per parameter (/inputs/NAME, as an rdea results.h5 "
                "holds them, or /NAME). Every /parameters name needs its column; other columns are ignored.");
  info.params.add("format", uq::ParamType::string).one_of({"auto", "csv", "hdf5"}).with_default("auto")
      .with_doc("auto: HDF5 for .h5 and .hdf5 files, else CSV.");
  info.params.add("columns", uq::ParamType::string).one_of({"values", "probabilities"}).with_default("values")
      .with_doc("values: each cell is the parameter itself, used exactly (its distribution is not applied); "
                "probabilities: each cell is in (0, 1) and the parameter's quantile maps it, as for any sampler.");
  info.params.check([](const nlohmann::json& p, const std::string& path, const uq::ResolveContext& study, uq::Diagnostics& d) {
    if (study.parameter_names.empty()) {
      d.error(path, "sampler 'design' needs at least one parameter in /parameters (its columns)");
      return;
    }
    try {
      (void)read_design(p.at("file").get<std::string>(), p.at("format").get<std::string>(), study.parameter_names,
                        p.at("columns") == "probabilities", uq::pointer_append(path, "file"));
    } catch (const uq::InputError& e) {
      for (const auto& issue : e.issues()) d.error(issue.path, issue.message);
    }
  });
  return info;
}

void DesignSampler::prepare(std::uint64_t, std::size_t dim) {
  if (dim != dim_) throw uq::InputError("/sampler", "design read for " + std::to_string(dim_) + " inputs, got " + std::to_string(dim));
}

void DesignSampler::coordinates(std::uint64_t, std::size_t index, std::span<double> u) const {
  if (values_) throw std::logic_error("a design of values has no coordinates: Sampler::values gives its samples");
  std::copy_n(table_.begin() + static_cast<std::ptrdiff_t>(index * dim_), dim_, u.begin());
}

bool DesignSampler::values(std::size_t index, std::span<double> x) const {
  if (!values_) return false;
  std::copy_n(table_.begin() + static_cast<std::ptrdiff_t>(index * dim_), dim_, x.begin());
  return true;
}

}  // namespace rdea::samplers
