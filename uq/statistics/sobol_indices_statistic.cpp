#include "uq/statistics/sobol_indices_statistic.hpp"

#include <algorithm>
#include <cmath>

#include "uq/statistics/descriptive.hpp"
#include "uq/statistics/design_check.hpp"
#include "uq/core/stream.hpp"

namespace rdea::uq {

using nlohmann::json;

ComponentInfo SobolIndicesStatistic::info() {
  ComponentInfo info(Kind::statistic, "sobol_indices",
                     "First-order (Saltelli 2010, Jansen, Martinez or Janon), total (Jansen) and second-order Sobol' indices with bootstrap intervals; needs the saltelli sampler.");
  info.params.add("bootstrap", ParamType::integer).at_least(0).at_most(100000).with_default(500).with_doc(
      "Bootstrap resamples of the design rows for the intervals (0: none).");
  info.params.add("level", ParamType::number).with_unit("1").above(0).below(1).with_default(0.95).with_doc(
      "Confidence level of the intervals.");
  info.params.add("seed", ParamType::integer).at_least(0).with_default(1).with_doc("Seed of the bootstrap.");
  info.params.add("first_order", ParamType::string).one_of({"saltelli", "jansen", "martinez", "janon"})
      .with_default("saltelli")
      .with_doc("Estimator of the first-order indices from the pairs (f_B, f_AB^(i)): 'saltelli' (2010), 'jansen' "
                "(1 - mean((f_B - f_AB)^2)/2V), 'martinez' (their correlation, 2011) or 'janon' (2014); the last "
                "three are several times more accurate for a large index (docs/theory.md).");
  info.params.check([](const json&, const std::string& path, const ResolveContext& study, Diagnostics& d) {
    require_design_sampler(study, path, "sobol_indices", "saltelli", "its A, B, A_B design", d);
  });
  return info;
}

json SobolIndicesStatistic::compute(std::span<const double>) const {
  return {{"sobol_indices", {{"error", "needs every sample in design order"}}}};
}

namespace {

struct Indices {
  std::vector<double> first, total;
  std::vector<double> second;  ///< S_ij for i < j, row by row (second order only)
};

/// One first-order index from the pairs (f_B, f_ABi), which share input i, centred on the mean of
/// f_A and f_B; `var` is V.
double first_order(FirstOrderEstimator how, std::span<const double> y, std::size_t n, std::size_t i,
                   const std::vector<std::size_t>& rows, double mean, double var) {
  const double k = static_cast<double>(rows.size());
  double sum = 0.0, sb = 0.0, sab = 0.0, sbb = 0.0, saa = 0.0, sba = 0.0;
  for (const std::size_t r : rows) {
    const double fb = y[n + r] - mean, fab = y[(2 + i) * n + r] - mean;
    switch (how) {
      case FirstOrderEstimator::saltelli:
        // Saltelli (2010) with f_B centred: E[f_AB − f_A] = 0, so subtracting the mean changes the
        // estimate by O(1/N) only, and removes the mean² term from its variance.
        sum += fb * (y[(2 + i) * n + r] - y[r]);
        break;
      case FirstOrderEstimator::jansen:
        sum += (fb - fab) * (fb - fab);
        break;
      default:  // martinez and janon: the moments of the pair
        sb += fb;
        sab += fab;
        sbb += fb * fb;
        saa += fab * fab;
        sba += fb * fab;
        break;
    }
  }
  if (!(var > 0)) return NAN;
  switch (how) {
    case FirstOrderEstimator::saltelli:
      return sum / k / var;
    case FirstOrderEstimator::jansen:
      return 1.0 - sum / (2 * k) / var;
    case FirstOrderEstimator::martinez: {  // Pearson correlation of f_B and f_ABi (Martinez 2011)
      const double mb = sb / k, mab = sab / k;
      const double cov = sba / k - mb * mab, vb = sbb / k - mb * mb, vab = saa / k - mab * mab;
      return vb > 0 && vab > 0 ? cov / std::sqrt(vb * vab) : NAN;
    }
    case FirstOrderEstimator::janon: {  // Janon et al. (2014): both members of the pair for the mean
      const double m = (sb + sab) / (2 * k);
      const double denom = (sbb + saa) / (2 * k) - m * m;
      return denom > 0 ? (sba / k - m * m) / denom : NAN;
    }
  }
  return NAN;
}

/// Estimates on the given rows (indices into the base matrices).
Indices estimate(std::span<const double> y, std::size_t n, std::size_t d, const std::vector<std::size_t>& rows,
                 FirstOrderEstimator how, bool second) {
  double sum = 0.0;
  for (const std::size_t r : rows) sum += y[r] + y[n + r];
  const double m = static_cast<double>(2 * rows.size());
  const double mean = sum / m;
  double var = 0.0;  // two passes: an output whose mean dwarfs its spread (a modulus in Pa) must not cancel
  for (const std::size_t r : rows) var += (y[r] - mean) * (y[r] - mean) + (y[n + r] - mean) * (y[n + r] - mean);
  var /= m;
  Indices out{std::vector<double>(d), std::vector<double>(d), {}};
  const double k = static_cast<double>(rows.size());
  for (std::size_t i = 0; i < d; ++i) {
    double st = 0.0;
    for (const std::size_t r : rows) {
      const double fa = y[r], fab = y[(2 + i) * n + r];
      st += (fa - fab) * (fa - fab);
    }
    out.first[i] = first_order(how, y, n, i, rows, mean, var);
    out.total[i] = var > 0 ? st / (2 * k) / var : NAN;
  }
  if (second) {
    // S_ij = mean(f_BAi f_ABj − f_A f_B)/V − S_i − S_j (Saltelli 2002; SALib), on centred outputs.
    for (std::size_t i = 0; i < d; ++i) {
      for (std::size_t j = i + 1; j < d; ++j) {
        double v = 0.0;
        for (const std::size_t r : rows) {
          const double fba = y[(2 + d + i) * n + r] - mean, fab = y[(2 + j) * n + r] - mean;
          v += fba * fab - (y[r] - mean) * (y[n + r] - mean);
        }
        out.second.push_back(var > 0 ? v / k / var - out.first[i] - out.first[j] : NAN);
      }
    }
  }
  return out;
}

}  // namespace

json SobolIndicesStatistic::compute_samples(std::span<const double> y) const {
  const std::size_t d = parameters_.size(), blocks = second_order_ ? 2 * d + 2 : d + 2;
  if (y.size() != n_ * blocks) {
    return {{"sobol_indices", {{"error", "the study's samples are not a complete saltelli design"}}}};
  }
  std::vector<std::size_t> rows;
  for (std::size_t r = 0; r < n_; ++r) {
    bool complete = true;
    for (std::size_t b = 0; b < blocks; ++b) complete = complete && !std::isnan(y[b * n_ + r]);
    if (complete) rows.push_back(r);
  }
  json out = {{"base_samples", n_}, {"rows_used", rows.size()}, {"rows_dropped", n_ - rows.size()}};
  if (rows.size() < 2) {
    out["error"] = "fewer than 2 complete design rows";
    return {{"sobol_indices", out}};
  }
  const Indices point = estimate(y, n_, d, rows, estimator_, second_order_);
  std::vector<std::vector<double>> boot_first(d), boot_total(d), boot_second(point.second.size());
  Stream stream(seed_, 0, StreamPurpose::model);
  std::vector<std::size_t> resample(rows.size());
  for (std::size_t b = 0; b < bootstrap_; ++b) {
    for (auto& r : resample) r = rows[static_cast<std::size_t>(stream.uniform() * static_cast<double>(rows.size()))];
    const Indices e = estimate(y, n_, d, resample, estimator_, second_order_);
    for (std::size_t i = 0; i < d; ++i) {
      boot_first[i].push_back(e.first[i]);
      boot_total[i].push_back(e.total[i]);
    }
    for (std::size_t p = 0; p < e.second.size(); ++p) boot_second[p].push_back(e.second[p]);
  }
  const double lo = (1 - level_) / 2, hi = 1 - lo;
  const auto with_ci = [&](double estimate, std::vector<double>& boot) {
    json entry = {{"estimate", estimate}};
    if (bootstrap_ > 0) {
      std::sort(boot.begin(), boot.end());
      entry["ci"] = {quantile_sorted(boot, lo), quantile_sorted(boot, hi)};
    }
    return entry;
  };
  json first = json::object(), total = json::object(), second = json::object();
  for (std::size_t i = 0; i < d; ++i) {
    first[parameters_[i]] = with_ci(point.first[i], boot_first[i]);
    total[parameters_[i]] = with_ci(point.total[i], boot_total[i]);
  }
  for (std::size_t i = 0, p = 0; i < d && second_order_; ++i) {
    for (std::size_t j = i + 1; j < d; ++j, ++p) {
      second[parameters_[i] + "," + parameters_[j]] = with_ci(point.second[p], boot_second[p]);
    }
  }
  static const char* const names[] = {"saltelli", "jansen", "martinez", "janon"};
  out["first_order_estimator"] = names[static_cast<int>(estimator_)];
  out["first_order"] = first;
  out["total"] = total;
  if (second_order_) out["second_order"] = second;
  out["level"] = level_;
  return {{"sobol_indices", out}};
}

}  // namespace rdea::uq
