#include "uq/statistics/sobol_indices_statistic.hpp"

#include <algorithm>
#include <cmath>

#include "uq/statistics/descriptive.hpp"
#include "uq/stream.hpp"

namespace rdea::uq {

using nlohmann::json;

ComponentInfo SobolIndicesStatistic::info() {
  ComponentInfo info;
  info.kind = Kind::statistic;
  info.name = "sobol_indices";
  info.summary = "First-order (Saltelli 2010) and total (Jansen) Sobol' indices with bootstrap intervals; needs the saltelli sampler.";
  info.params.add("bootstrap", ParamType::integer).with_unit("").at_least(0).at_most(100000).with_default(500).with_doc(
      "Bootstrap resamples of the design rows for the intervals (0: none).");
  info.params.add("level", ParamType::number).with_unit("1").above(0).below(1).with_default(0.95).with_doc(
      "Confidence level of the intervals.");
  info.params.add("seed", ParamType::integer).with_unit("").at_least(0).with_default(1).with_doc("Seed of the bootstrap.");
  info.params.check([](const json&, const std::string& path, const ResolveContext& study, Diagnostics& d) {
    if (!study.sampler.is_object() || study.sampler.value("type", "") != "saltelli") {
      d.error(pointer_append(path, "type"), "statistic 'sobol_indices' needs the 'saltelli' sampler (its A, B, A_B design); got '" +
                                                (study.sampler.is_object() ? study.sampler.value("type", std::string("?")) : std::string("?")) + "'");
    }
  });
  return info;
}

json SobolIndicesStatistic::compute(std::span<const double>) const {
  return {{"sobol_indices", {{"error", "needs every sample in design order"}}}};
}

namespace {

struct Indices {
  std::vector<double> first, total;
};

/// Estimates on the given rows (indices into the base matrices).
Indices estimate(std::span<const double> y, std::size_t n, std::size_t d, const std::vector<std::size_t>& rows) {
  double sum = 0.0;
  for (const std::size_t r : rows) sum += y[r] + y[n + r];
  const double m = static_cast<double>(2 * rows.size());
  const double mean = sum / m;
  double var = 0.0;  // two passes: an output whose mean dwarfs its spread (a modulus in Pa) must not cancel
  for (const std::size_t r : rows) var += (y[r] - mean) * (y[r] - mean) + (y[n + r] - mean) * (y[n + r] - mean);
  var /= m;
  Indices out{std::vector<double>(d), std::vector<double>(d)};
  for (std::size_t i = 0; i < d; ++i) {
    double s1 = 0.0, st = 0.0;
    for (const std::size_t r : rows) {
      const double fa = y[r], fb = y[n + r], fab = y[(2 + i) * n + r];
      // Saltelli (2010) with f_B centred: E[f_AB − f_A] = 0, so subtracting the mean changes the
      // estimate by O(1/N) only, and removes the mean² term from its variance.
      s1 += (fb - mean) * (fab - fa);
      st += (fa - fab) * (fa - fab);
    }
    const double k = static_cast<double>(rows.size());
    out.first[i] = var > 0 ? s1 / k / var : NAN;
    out.total[i] = var > 0 ? st / (2 * k) / var : NAN;
  }
  return out;
}

}  // namespace

json SobolIndicesStatistic::compute_samples(std::span<const double> y) const {
  const std::size_t d = parameters_.size();
  if (y.size() != n_ * (d + 2)) {
    return {{"sobol_indices", {{"error", "the study's samples are not a complete saltelli design"}}}};
  }
  std::vector<std::size_t> rows;
  for (std::size_t r = 0; r < n_; ++r) {
    bool complete = true;
    for (std::size_t b = 0; b < d + 2; ++b) complete = complete && !std::isnan(y[b * n_ + r]);
    if (complete) rows.push_back(r);
  }
  json out = {{"base_samples", n_}, {"rows_used", rows.size()}, {"rows_dropped", n_ - rows.size()}};
  if (rows.size() < 2) {
    out["error"] = "fewer than 2 complete design rows";
    return {{"sobol_indices", out}};
  }
  const Indices point = estimate(y, n_, d, rows);
  std::vector<std::vector<double>> boot_first(d), boot_total(d);
  Stream stream(seed_, 0, StreamPurpose::model);
  std::vector<std::size_t> resample(rows.size());
  for (std::size_t b = 0; b < bootstrap_; ++b) {
    for (auto& r : resample) r = rows[static_cast<std::size_t>(stream.uniform() * static_cast<double>(rows.size()))];
    const Indices e = estimate(y, n_, d, resample);
    for (std::size_t i = 0; i < d; ++i) {
      boot_first[i].push_back(e.first[i]);
      boot_total[i].push_back(e.total[i]);
    }
  }
  json first = json::object(), total = json::object();
  for (std::size_t i = 0; i < d; ++i) {
    json f = {{"estimate", point.first[i]}}, t = {{"estimate", point.total[i]}};
    if (bootstrap_ > 0) {
      std::sort(boot_first[i].begin(), boot_first[i].end());
      std::sort(boot_total[i].begin(), boot_total[i].end());
      const double lo = (1 - level_) / 2, hi = 1 - lo;
      f["ci"] = {quantile_sorted(boot_first[i], lo), quantile_sorted(boot_first[i], hi)};
      t["ci"] = {quantile_sorted(boot_total[i], lo), quantile_sorted(boot_total[i], hi)};
    }
    first[parameters_[i]] = f;
    total[parameters_[i]] = t;
  }
  out["first_order"] = first;
  out["total"] = total;
  out["level"] = level_;
  return {{"sobol_indices", out}};
}

}  // namespace rdea::uq
