#include "uq/sweep/sweep.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>

#include <gsl/gsl_qrng.h>

#include "rdea_version.hpp"
#include "uq/store/hdf5_file.hpp"
#include "uq/store/results.hpp"
#include "uq/statistics/strength_envelope.hpp"

namespace rdea::uq {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

ParamDecl make_sweep_decl() {
  ParamDecl d;
  d.add("parameters", ParamType::object).with_default(json::object()).with_doc(
      "JSON pointer -> values: a list [v1, v2, ...] or a range {\"from\": a, \"to\": b, \"n\": k, \"spacing\": \"linear\"|\"log\"}.");
  d.add("design", ParamType::string).one_of({"factorial", "zip", "sobol"}).with_default("factorial").with_doc(
      "'factorial': every combination of the values; 'zip': the i-th value of every parameter together (equal lengths); "
      "'sobol': `points` design points of a Sobol' sequence over the ranges (each parameter a range; its n is not used).");
  d.add("points", ParamType::integer).at_least(2).at_most(100000).with_default(16).with_doc(
      "Number of design points of a 'sobol' design (the sequence from its second point: the first is the corner).");
  d.add("seeds", ParamType::string).one_of({"common", "independent"}).with_default("common").with_doc(
      "'common': every design point uses the study seed (common random numbers: smoother trends); "
      "'independent': point k uses seed + k.");
  d.add("envelope", ParamType::object).optional().with_doc(
      "A strength envelope over the design points: {\"peak\": output (default \"peak_stress\"), \"level\": 0.95, "
      "\"resamples\": 2000}. The one swept parameter is the confining stress sigma_3 [Pa] and seeds must be 'common', "
      "so sample i of every point is the same realization: Mohr-Coulomb (c, phi) and Hoek-Brown (m_i, with sigma_ci the "
      "peak at sigma_3 = 0 when swept, else fitted) per realization and of the mean peaks with bootstrap intervals, in "
      "the sweep's summary.json 'envelope' and results.h5 /envelope.");
  return d;
}

ParamDecl make_envelope_decl() {
  ParamDecl d;
  d.add("peak", ParamType::string).with_default("peak_stress").with_doc(
      "Scalar output holding each sample's peak axial stress sigma_1 [Pa].");
  d.add("level", ParamType::number).with_unit("1").above(0).below(1).with_default(0.95).with_doc(
      "Confidence level of the intervals.");
  d.add("resamples", ParamType::integer).at_least(0).at_most(1000000).with_default(2000).with_doc(
      "Bootstrap draws of the realizations for the intervals of the mean envelope.");
  return d;
}

ParamDecl make_range_decl() {
  ParamDecl d;
  d.add("from", ParamType::number).with_unit("as the parameter").with_doc("First value.");
  d.add("to", ParamType::number).with_unit("as the parameter").with_doc("Last value.");
  d.add("n", ParamType::integer).at_least(2).at_most(10000).optional().with_doc(
      "Number of values (not used by a 'sobol' design).");
  d.add("spacing", ParamType::string).one_of({"linear", "log"}).with_default("linear").with_doc(
      "Linear or logarithmic spacing (log needs from, to > 0).");
  return d;
}

/// The values of one swept parameter (list or range), or empty after reporting a problem.
std::vector<json> values_of(const json& spec, const std::string& path, Diagnostics& diagnostics) {
  if (spec.is_array()) {
    if (spec.empty()) diagnostics.error(path, "must list at least one value");
    return std::vector<json>(spec.begin(), spec.end());
  }
  static const ParamDecl range = make_range_decl();
  const std::size_t before = diagnostics.size();
  const json r = range.resolve(spec, path, ResolveContext{}, diagnostics, {});
  if (diagnostics.size() != before) return {};
  const double from = r["from"].get<double>(), to = r["to"].get<double>();
  const bool log = r["spacing"] == "log";
  if (log && !(from > 0 && to > 0)) {
    diagnostics.error(path, "logarithmic spacing needs from > 0 and to > 0");
    return {};
  }
  if (r["n"].is_null()) {
    diagnostics.error(pointer_append(path, "n"), "is required for a 'factorial' or 'zip' design (the number of values)");
    return {};
  }
  const auto n = r["n"].get<std::size_t>();
  std::vector<json> out;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / static_cast<double>(n - 1);
    out.emplace_back(log ? from * std::pow(to / from, t) : from + t * (to - from));
  }
  return out;
}

/// Maps u ∈ [0, 1) onto a range spec {from, to, spacing} (already checked).
json range_value(const json& spec, double u) {
  const double from = spec.at("from").get<double>(), to = spec.at("to").get<double>();
  const bool log = spec.value("spacing", std::string("linear")) == "log";
  return log ? from * std::pow(to / from, u) : from + u * (to - from);
}

/// "fields.alpha.marginal.cov" for "/fields/alpha/marginal/cov": an HDF5-friendly name.
std::string dataset_name(const std::string& pointer) {
  std::string out;
  for (std::size_t i = 1; i < pointer.size(); ++i) out += pointer[i] == '/' ? '.' : pointer[i];
  return out;
}

std::string point_dir_name(std::size_t k) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "point_%03zu", k);
  return buffer;
}

}  // namespace

const ParamDecl& sweep_decl() {
  static const ParamDecl d = make_sweep_decl();
  return d;
}

void check_sweep(const json& resolved, Diagnostics& diagnostics) {
  if (!resolved.contains("sweep")) return;
  const json& sweep = resolved["sweep"];
  if (sweep.contains("envelope") && !sweep["envelope"].is_null()) {
    static const ParamDecl envelope = make_envelope_decl();
    (void)envelope.resolve(sweep["envelope"], "/sweep/envelope", ResolveContext{}, diagnostics, {});
    if (sweep["parameters"].size() != 1) {
      diagnostics.error("/sweep/envelope", "needs exactly one swept parameter, the confining stress; the sweep has " +
                                               std::to_string(sweep["parameters"].size()));
    }
    if (sweep["seeds"] != "common") {
      diagnostics.error("/sweep/envelope", "needs /sweep/seeds 'common' (sample i of every point the same realization)");
    }
  }
  std::size_t length = 0;
  bool first = true;
  for (const auto& [pointer, spec] : sweep["parameters"].items()) {
    const std::string path = pointer_append("/sweep/parameters", pointer);
    if (pointer.empty() || pointer[0] != '/') {
      diagnostics.error(path, "must be a JSON pointer such as /fields/alpha/marginal/cov");
      continue;
    }
    if (pointer.rfind("/sweep", 0) == 0 || pointer.rfind("/output", 0) == 0 || pointer.rfind("/execution", 0) == 0) {
      diagnostics.error(path, "cannot sweep /sweep, /output or /execution");
      continue;
    }
    json::json_pointer target;
    try {
      target = json::json_pointer(pointer);
    } catch (const json::exception&) {
      diagnostics.error(path, "is not a valid JSON pointer");
      continue;
    }
    if (!resolved.contains(target)) {
      diagnostics.error(path, "names no value of the study (with its defaults filled in)");
      continue;
    }
    if (sweep["design"] == "sobol") {
      if (!spec.is_object()) {
        diagnostics.error(path, "a 'sobol' design needs a range {\"from\": a, \"to\": b} for every parameter");
        continue;
      }
      static const ParamDecl range = make_range_decl();
      const std::size_t before = diagnostics.size();
      const json r = range.resolve(spec, path, ResolveContext{}, diagnostics, {});
      if (diagnostics.size() == before && r["spacing"] == "log" &&
          !(r["from"].get<double>() > 0 && r["to"].get<double>() > 0)) {
        diagnostics.error(path, "logarithmic spacing needs from > 0 and to > 0");
      }
      continue;
    }
    const auto values = values_of(spec, path, diagnostics);
    if (sweep["design"] == "zip") {
      if (!first && values.size() != length) {
        diagnostics.error(path, "has " + std::to_string(values.size()) + " values; a 'zip' design needs " +
                                    std::to_string(length) + " like the first parameter");
      }
      length = values.size();
      first = false;
    }
  }
}

namespace {

/// Points 1..P of the Sobol' sequence over the ranges (point 0, the corner u = 0, is left out), ≤ 40 dimensions.
std::vector<std::vector<json>> sobol_combos(const json& sweep, std::size_t dim) {
  std::vector<std::vector<json>> combos;
  if (dim > 40) throw InputError("/sweep/parameters", "a 'sobol' design supports at most 40 parameters; got " + std::to_string(dim));
  const auto n_points = sweep["points"].get<std::size_t>();
  std::unique_ptr<gsl_qrng, decltype(&gsl_qrng_free)> q(gsl_qrng_alloc(gsl_qrng_sobol, static_cast<unsigned>(dim)),
                                                       gsl_qrng_free);
  if (!q) throw std::runtime_error("GSL could not allocate a Sobol' sequence");
  std::vector<double> u(dim);  // GSL's sequence starts after the corner: (1/2, ...), (3/4, 1/4, ...), ...
  for (std::size_t k = 0; k < n_points; ++k) {
    if (gsl_qrng_get(q.get(), u.data()) != 0) throw std::runtime_error("GSL's Sobol' sequence ran out of points");
    std::vector<json> c;
    std::size_t j = 0;
    for (const auto& [pointer, spec] : sweep["parameters"].items()) c.push_back(range_value(spec, u[j++]));
    combos.push_back(std::move(c));
  }
  return combos;
}

/// The i-th value of every parameter together.
std::vector<std::vector<json>> zip_combos(const std::vector<std::vector<json>>& values) {
  std::vector<std::vector<json>> combos;
  for (std::size_t i = 0; i < values.front().size(); ++i) {
    std::vector<json> c;
    for (const auto& v : values) c.push_back(v[i]);
    combos.push_back(c);
  }
  return combos;
}

/// Every combination of the values, the last parameter varying fastest.
std::vector<std::vector<json>> factorial_combos(const std::vector<std::vector<json>>& values) {
  std::vector<std::vector<json>> combos;
  // Bounded before anything is built: each point is a whole study in memory (1000 × 1000 values
  // once took 3.5 GB and minutes before failing).
  double points = 1.0;
  std::string shape;
  for (const auto& v : values) {
    points *= static_cast<double>(v.size());
    shape += (shape.empty() ? "" : " × ") + std::to_string(v.size());
  }
  if (points > static_cast<double>(kMaxSweepPoints)) {
    std::ostringstream m;
    m.precision(6);
    m << "a factorial design of " << shape << " = " << points << " design points is too large (at most "
      << kMaxSweepPoints << "): sweep fewer values, or use design 'sobol' with 'points'";
    throw InputError("/sweep/parameters", m.str());
  }
  combos.push_back({});
  for (const auto& v : values) {
    std::vector<std::vector<json>> next;
    for (const auto& c : combos) {
      for (const auto& x : v) {
        auto extended = c;
        extended.push_back(x);
        next.push_back(std::move(extended));
      }
    }
    combos = std::move(next);
  }
  return combos;
}

/// Design point k's study, built once to check it: its problems are reported with the point.
SweepPoint make_point(const json& resolved, const Registry& registry, const StudyOverrides& overrides,
                      const Sweep& out, std::vector<json> combo, std::size_t k, Diagnostics& diagnostics) {
  // Values go into the resolved study (so defaults the sweep overrides exist), which is then
  // checked again as a whole: a value out of range is reported with its design point.
  json point = resolved;
  point.erase("sweep");
  for (std::size_t j = 0; j < out.pointers.size(); ++j) point[json::json_pointer(out.pointers[j])] = combo[j];
  point["output"]["dir"] = (fs::path(out.dir) / point_dir_name(k)).string();
  point["name"] = resolved["name"].get<std::string>() + "/" + point_dir_name(k);
  if (resolved["sweep"]["seeds"] == "independent") point["seed"] = resolved["seed"].get<std::uint64_t>() + k;
  StudyOverrides point_overrides = overrides;
  point_overrides.out_dir.reset();
  std::size_t samples = 0;
  try {
    const Study built = build_study(point, registry, point_overrides);
    samples = built.sampler ? built.sampler->size() : 0;
  } catch (const InputError& e) {
    std::string where = "design point " + std::to_string(k) + " (";
    for (std::size_t j = 0; j < out.pointers.size(); ++j) {
      where += (j ? ", " : "") + out.pointers[j] + " = " + describe_value(combo[j]);
    }
    where += ")";
    for (const auto& issue : e.issues()) diagnostics.error(issue.path, issue.message + " [in " + where + "]");
  }
  return {std::move(combo), point, samples};
}

/// /sweep/envelope, checked against the first design point's model.
EnvelopeSpec make_envelope(const json& resolved, const Registry& registry, const Sweep& out,
                           Diagnostics& diagnostics) {
  static const ParamDecl decl = make_envelope_decl();
  const json e = decl.resolve(resolved["sweep"]["envelope"], "/sweep/envelope", ResolveContext{}, diagnostics, {});
  diagnostics.throw_if_any();
  EnvelopeSpec spec{e["peak"].get<std::string>(), e["level"].get<double>(), e["resamples"].get<std::size_t>(),
                    resolved["seed"].get<std::uint64_t>()};
  const Study first = build_study(out.points.front().document, registry, StudyOverrides{});
  const auto& outputs = first.model->outputs();
  if (std::none_of(outputs.begin(), outputs.end(),
                   [&](const OutputSpec& o) { return o.name == spec.peak && o.kind == OutputKind::scalar; })) {
    diagnostics.error("/sweep/envelope/peak", "'" + spec.peak + "' is not a scalar output of the model");
  }
  for (const auto& p : out.points) {
    if (!p.values[0].is_number()) diagnostics.error("/sweep/parameters", "the envelope's confining stresses must be numbers");
  }
  return spec;
}

}  // namespace

Sweep expand_sweep(const json& resolved, const Registry& registry, const StudyOverrides& overrides) {
  Diagnostics diagnostics;
  const json& sweep = resolved["sweep"];
  Sweep out;
  out.dir = resolved["output"]["dir"].get<std::string>();
  std::vector<std::vector<json>> values;
  const bool sobol = sweep["design"] == "sobol";
  for (const auto& [pointer, spec] : sweep["parameters"].items()) {
    out.pointers.push_back(pointer);
    if (!sobol) values.push_back(values_of(spec, pointer_append("/sweep/parameters", pointer), diagnostics));
  }
  diagnostics.throw_if_any();
  const std::vector<std::vector<json>> combos = sobol ? sobol_combos(sweep, out.pointers.size())
                                                : sweep["design"] == "zip" ? zip_combos(values)
                                                                           : factorial_combos(values);
  for (std::size_t k = 0; k < combos.size(); ++k) {
    out.points.push_back(make_point(resolved, registry, overrides, out, combos[k], k, diagnostics));
  }
  if (sweep.contains("envelope") && !sweep["envelope"].is_null()) {
    out.envelope = make_envelope(resolved, registry, out, diagnostics);
  }
  diagnostics.throw_if_any();
  return out;
}

namespace {

void print_point(const Sweep& sweep, std::size_t k) {
  std::fprintf(stderr, "rdea: sweep point %zu/%zu:", k + 1, sweep.points.size());
  for (std::size_t j = 0; j < sweep.pointers.size(); ++j) {
    std::fprintf(stderr, " %s = %s", sweep.pointers[j].c_str(), sweep.points[k].values[j].dump().c_str());
  }
  std::fprintf(stderr, "\n");
}

/// With `rdea run --estimate` kept for the points: the sweep's prediction against what happened.
void add_estimate(SweepResult& result) {
  double predicted = 0, actual = 0, predicted_mb = 0, peak_mb = 0;
  bool estimated = false;
  for (const auto& r : result.points) {
    if (!r.summary.contains("estimate")) continue;
    const json& e = r.summary["estimate"];
    estimated = true;
    predicted += e["predicted_wall_s"].get<double>();
    actual += e["actual_wall_s"].get<double>();
    predicted_mb = std::max(predicted_mb, e["predicted_memory_mb"].get<double>());
    peak_mb = std::max(peak_mb, e["peak_rss_mb"].get<double>());
  }
  if (estimated) {
    result.summary["estimate"] = {{"predicted_wall_s", predicted}, {"actual_wall_s", actual},
                                  {"ratio", predicted > 0 ? actual / predicted : 0.0},
                                  {"predicted_memory_mb", predicted_mb}, {"peak_rss_mb", peak_mb}};
  }
}

/// The strength envelope from every point's peaks (read back from its results.h5).
void add_envelope(const Sweep& sweep, SweepResult& result) {
  std::vector<double> sigma3;
  std::vector<std::vector<double>> peaks;
  for (std::size_t k = 0; k < result.points.size(); ++k) {
    sigma3.push_back(sweep.points[k].values[0].get<double>());
    peaks.push_back(Hdf5File(result.points[k].dir / "results.h5", Hdf5File::Mode::read_only)
                        .read_doubles("/outputs/" + sweep.envelope->peak));
  }
  json env = strength_envelope(sigma3, peaks, sweep.envelope->level, sweep.envelope->resamples, sweep.envelope->seed);
  env["confinement"] = sweep.pointers[0];
  env["peak"] = sweep.envelope->peak;
  result.summary["envelope"] = std::move(env);
}

/// /outputs/NAME/STAT: one row per design point, NaN where a point lacks it.
void write_output_columns(Hdf5File& file, json& points) {
  const std::size_t n = points.size();
  file.create_group("/outputs");
  for (const auto& [name, entry] : points[0]["outputs"].items()) {
    for (const char* stat : {"mean", "std", "cov", "min", "max"}) {
      std::vector<double> column(n, std::nan(""));
      for (std::size_t k = 0; k < n; ++k) {
        const json& e = points[k]["outputs"][name];
        if (e.contains(stat) && e[stat].is_number()) column[k] = e[stat].get<double>();
      }
      file.write("/outputs/" + name + "/" + stat, column);
    }
  }
}

/// results.h5 of the sweep: one row per design point.
void write_sweep_results(const Sweep& sweep, SweepResult& result, json& points) {
  const fs::path tmp = fs::path(sweep.dir) / ".results.h5.tmp";
  {
    Hdf5File file(tmp, Hdf5File::Mode::create_truncate);
    file.set_attribute("/", "format", std::string("rdea-sweep"));
    file.set_attribute("/", "rdea_version", std::string(RDEA_VERSION_STRING));
    file.set_attribute("/", "summary", result.summary.dump(2));
    file.create_group("/values");
    const std::size_t n = points.size();
    for (std::size_t j = 0; j < sweep.pointers.size(); ++j) {
      std::vector<double> column(n, std::nan(""));
      for (std::size_t k = 0; k < n; ++k) {
        const json& v = sweep.points[k].values[j];
        if (v.is_number()) column[k] = v.get<double>();
      }
      file.write("/values/" + dataset_name(sweep.pointers[j]), column);
      file.set_attribute("/values/" + dataset_name(sweep.pointers[j]), "pointer", sweep.pointers[j]);
    }
    if (n > 0) write_output_columns(file, points);
    if (result.summary.contains("envelope")) {  // the per-realization envelope terms
      file.create_group("/envelope");
      for (const auto& [term, d] : result.summary["envelope"]["per_realization"].items()) {
        file.write("/envelope/" + term, d["values"].get<std::vector<double>>());
      }
    }
    file.close();  // HDF5 writes its metadata here: a full disk is an error, not a broken file
  }
  commit_hdf5_file(tmp, fs::path(sweep.dir) / "results.h5");
}

}  // namespace

SweepResult run_sweep(const Sweep& sweep, const Registry& registry, const RunOptions& options,
                      const PointRunner& runner) {
  SweepResult result;
  fs::create_directories(sweep.dir);
  json points = json::array();
  for (std::size_t k = 0; k < sweep.points.size(); ++k) {
    if (options.stop != nullptr && options.stop->load()) {
      result.interrupted = true;
      break;
    }
    Study study = build_study(sweep.points[k].document, registry);
    print_point(sweep, k);
    RunResult r = runner ? runner(study, options) : run_study(study, options);
    result.interrupted = result.interrupted || r.interrupted;
    json values = json::object();
    for (std::size_t j = 0; j < sweep.pointers.size(); ++j) values[sweep.pointers[j]] = sweep.points[k].values[j];
    points.push_back({{"index", k}, {"dir", point_dir_name(k)}, {"values", values}, {"n_done", r.n_done},
                      {"n_failed", r.n_failed}, {"n_pending", r.n_pending}, {"outputs", r.summary["outputs"]}});
    result.points.push_back(std::move(r));
  }
  result.summary = {{"sweep", {{"parameters", sweep.pointers}, {"points", points}}},
                    {"rdea_version", RDEA_VERSION_STRING},
                    {"complete", !result.interrupted && result.points.size() == sweep.points.size()}};
  add_estimate(result);
  if (sweep.envelope && result.summary["complete"].get<bool>()) add_envelope(sweep, result);
  write_summary_json(fs::path(sweep.dir) / "summary.json", result.summary);
  write_sweep_results(sweep, result, points);
  return result;
}

}  // namespace rdea::uq
