#include "uq/core/model.hpp"
#include "uq/core/sample_progress.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <stdexcept>

namespace rdea::uq {

void Outputs::set(std::string_view name, double value) { scalars_.emplace_back(name, value); }

void Outputs::set_series(std::string_view name, std::vector<double> values) {
  series_.emplace_back(name, std::move(values));
}

Model::Model(std::vector<OutputSpec> outputs) : outputs_(std::move(outputs)) {}

std::vector<std::string> Model::scalar_names() const {
  std::vector<std::string> names;
  for (const auto& o : outputs_) {
    if (o.kind == OutputKind::scalar) names.push_back(o.name);
  }
  return names;
}

std::vector<std::string> Model::series_names() const {
  std::vector<std::string> names;
  for (const auto& o : outputs_) {
    if (o.kind == OutputKind::series) names.push_back(o.name);
  }
  return names;
}

namespace {

/// Moves the value named `name` out of `values`; error text if absent or set twice.
template <class T>
std::string take(std::vector<std::pair<std::string, T>>& values, const std::string& name, T& out) {
  const auto count = std::count_if(values.begin(), values.end(),
                                   [&](const auto& v) { return v.first == name; });
  if (count == 0) return "output '" + name + "' was not set by the model";
  if (count > 1) return "output '" + name + "' was set " + std::to_string(count) + " times";
  out = std::move(std::find_if(values.begin(), values.end(),
                               [&](const auto& v) { return v.first == name; })
                      ->second);
  return {};
}

}  // namespace

CostSample Model::measure_cost(const SampleInput& input) const {
  const Evaluation e = evaluate(input);
  if (!e.ok) throw std::runtime_error("cost probe of sample " + std::to_string(input.index) + " failed: " + e.error);
  CostSample c;
  c.seconds = e.wall_s;
  // The runner keeps a sample's scalars and diagnostics (curves go to series.bin), plus the
  // record's own bookkeeping (~0.5 KiB: 100,000 analytic samples peak at 91 MB in all).
  c.record_bytes = 8.0 * static_cast<double>(e.scalars.size() + e.diagnostics.size()) + kRecordOverheadBytes;
  for (const auto& s : e.series) {
    c.largest_series_bytes = std::max(c.largest_series_bytes, 8.0 * static_cast<double>(s.size()));
  }
  c.method = "one full evaluation";
  return c;
}

Evaluation Model::evaluate(const SampleInput& input) const {
  Evaluation result;
  Outputs produced;
  const auto start = std::chrono::steady_clock::now();
  try {
    evaluate_impl(input, produced);
  } catch (const SampleHalted&) {
    throw;  // stopped, not failed: the runner leaves the sample pending
  } catch (const std::exception& e) {
    result.error = e.what();
  } catch (...) {
    result.error = "unknown exception";
  }
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.diagnostics = std::move(produced.diagnostics_);
  if (!result.error.empty()) return result;

  const std::size_t declared = outputs_.size();
  const std::size_t given = produced.scalars_.size() + produced.series_.size();
  for (const auto& spec : outputs_) {
    std::string problem;
    if (spec.kind == OutputKind::scalar) {
      double v = 0.0;
      problem = take(produced.scalars_, spec.name, v);
      if (problem.empty() && !std::isfinite(v)) {
        problem = "output '" + spec.name + "' is " + (std::isnan(v) ? "NaN" : "infinite");
      }
      result.scalars.push_back(v);
    } else {
      std::vector<double> s;
      problem = take(produced.series_, spec.name, s);
      if (problem.empty() && !std::all_of(s.begin(), s.end(), [](double x) { return std::isfinite(x); })) {
        problem = "series output '" + spec.name + "' holds a non-finite value";
      }
      result.series.push_back(std::move(s));
    }
    if (!problem.empty()) {
      result.error = problem;
      return result;
    }
  }
  if (given != declared) {
    result.error = "the model set " + std::to_string(given) + " outputs but declares " +
                   std::to_string(declared) + " (an undeclared name was set)";
    return result;
  }
  result.ok = true;
  return result;
}

}  // namespace rdea::uq
