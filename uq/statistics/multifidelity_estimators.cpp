#include "uq/statistics/multifidelity_estimators.hpp"

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_statistics_double.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace rdea::uq::mf {

namespace {

constexpr std::size_t kMaxModels = 12;  // 2^11 subsets: instant
// 1 − ρ² below this counts as perfectly correlated (the ratios are then bounded by it, not infinite)
constexpr double kMinDecorrelation = 1e-12;

double t_quantile(double level, double dof) {
  const double q = (1.0 - level) / 2.0;
  return std::isfinite(dof) ? gsl_cdf_tdist_Qinv(q, dof) : gsl_cdf_ugaussian_Qinv(q);
}

struct Candidate {
  std::vector<std::size_t> models;
  std::vector<double> rho2;  // with a trailing 0 (ρ²_{m+1})
};

// Peherstorfer et al. (2016), Theorem 3.4: the ordering and cost conditions of a subset.
bool admissible(const Candidate& c, std::span<const double> costs) {
  const std::size_t m = c.models.size();
  for (std::size_t i = 1; i < m; ++i) {
    if (!(c.rho2[i] < c.rho2[i - 1]) || c.rho2[i] <= 0.0) return false;
    const double lhs = costs[c.models[i - 1]] / costs[c.models[i]];
    const double rhs = (c.rho2[i - 1] - c.rho2[i]) / (c.rho2[i] - c.rho2[i + 1]);
    if (!(lhs > rhs)) return false;
  }
  return true;
}

double work_of(const Candidate& c, std::span<const double> costs) {
  double s = 0.0;
  for (std::size_t i = 0; i < c.models.size(); ++i) s += std::sqrt(costs[c.models[i]] * (c.rho2[i] - c.rho2[i + 1]));
  return s * s;
}

}  // namespace

double MfmcAllocation::cost_per_sample() const {
  double s = 0.0;
  for (std::size_t i = 0; i < ratios.size(); ++i) s += costs[i] * ratios[i];
  return s;
}

MfmcAllocation mfmc_allocation(std::span<const double> costs, std::span<const double> correlations) {
  const std::size_t k = costs.size();
  if (k == 0 || k != correlations.size()) throw std::invalid_argument("mfmc: one cost and one correlation per model");
  if (k > kMaxModels) throw std::invalid_argument("mfmc: at most " + std::to_string(kMaxModels) + " models");
  for (std::size_t i = 0; i < k; ++i) {
    if (!(costs[i] > 0.0) || !std::isfinite(costs[i])) {
      throw std::invalid_argument("mfmc: the cost of model " + std::to_string(i) + " must be positive and finite");
    }
    if (!(std::abs(correlations[i]) <= 1.0 + 1e-12)) {
      throw std::invalid_argument("mfmc: the correlation of model " + std::to_string(i) + " is not in [-1, 1]");
    }
  }
  Candidate best;
  double best_work = INFINITY;
  for (std::size_t mask = 0; mask < (std::size_t{1} << (k - 1)); ++mask) {
    Candidate c;
    c.models.push_back(0);
    for (std::size_t j = 1; j < k; ++j) {
      if (mask & (std::size_t{1} << (j - 1))) c.models.push_back(j);
    }
    auto rho2 = [&](std::size_t model) {
      return model == 0 ? 1.0 : std::min(correlations[model] * correlations[model], 1.0 - kMinDecorrelation);
    };
    std::stable_sort(c.models.begin() + 1, c.models.end(),
                     [&](std::size_t a, std::size_t b) { return rho2(a) > rho2(b); });
    for (std::size_t model : c.models) c.rho2.push_back(rho2(model));
    c.rho2.push_back(0.0);
    if (!admissible(c, costs)) continue;
    const double work = work_of(c, costs);
    if (work < best_work) {
      best_work = work;
      best = std::move(c);
    }
  }
  MfmcAllocation a;
  a.models = best.models;
  a.work = best_work;
  const double w0 = costs[0];
  const double decorrelation = 1.0 - best.rho2[1];
  a.variance_factor = decorrelation;
  for (std::size_t i = 0; i < best.models.size(); ++i) {
    a.costs.push_back(costs[best.models[i]]);
    if (i == 0) {
      a.ratios.push_back(1.0);
      continue;
    }
    const double drop = best.rho2[i] - best.rho2[i + 1];
    const double r = std::sqrt(w0 * drop / (costs[best.models[i]] * decorrelation));
    a.ratios.push_back(r);
    a.variance_factor += drop / r;
  }
  return a;
}

std::vector<double> mlmc_allocation(std::span<const double> variances, std::span<const double> costs,
                                    double target_variance) {
  if (variances.size() != costs.size() || variances.empty()) {
    throw std::invalid_argument("mlmc: one variance and one cost per level");
  }
  if (!(target_variance > 0.0)) throw std::invalid_argument("mlmc: the target variance must be positive");
  double sum = 0.0;
  for (std::size_t l = 0; l < costs.size(); ++l) {
    if (!(costs[l] > 0.0) || !(variances[l] >= 0.0)) {
      throw std::invalid_argument("mlmc: level " + std::to_string(l) + " needs a positive cost and a variance >= 0");
    }
    sum += std::sqrt(variances[l] * costs[l]);
  }
  std::vector<double> n(costs.size());
  for (std::size_t l = 0; l < costs.size(); ++l) n[l] = std::sqrt(variances[l] / costs[l]) * sum / target_variance;
  return n;
}

double mean_of(std::span<const double> x, std::size_t n) { return gsl_stats_mean(x.data(), 1, n); }

double covariance_of(std::span<const double> x, std::span<const double> y, std::size_t n) {
  return gsl_stats_covariance(x.data(), 1, y.data(), 1, n);
}

MfmcEstimate mfmc_estimate(const std::vector<std::vector<double>>& values, double level) {
  if (values.empty() || values[0].size() < 2) throw std::invalid_argument("mfmc: the high fidelity needs 2 samples");
  for (std::size_t k = 1; k < values.size(); ++k) {
    if (values[k].size() < values[k - 1].size()) {
      throw std::invalid_argument("mfmc: model " + std::to_string(k) + " has fewer samples than model " +
                                  std::to_string(k - 1));
    }
  }
  const std::size_t n0 = values[0].size();
  const double s00 = covariance_of(values[0], values[0], n0);
  MfmcEstimate e;
  e.mean = mean_of(values[0], n0);
  e.variance = s00 / static_cast<double>(n0);
  e.used = n0;
  e.terms.push_back({1.0, 1.0, s00});
  for (std::size_t k = 1; k < values.size(); ++k) {
    const auto& y = values[k];
    MfmcTerm t;
    t.variance = covariance_of(y, y, n0);
    const double c0k = covariance_of(values[0], y, n0);
    t.alpha = t.variance > 0.0 ? c0k / t.variance : 0.0;
    t.correlation = t.variance > 0.0 && s00 > 0.0 ? c0k / std::sqrt(t.variance * s00) : 0.0;
    const std::size_t n_prev = values[k - 1].size(), n_k = y.size();
    e.mean += t.alpha * (mean_of(y, n_k) - mean_of(y, n_prev));
    e.variance += (1.0 / static_cast<double>(n_prev) - 1.0 / static_cast<double>(n_k)) *
                  (t.alpha * t.alpha * t.variance - 2.0 * t.alpha * c0k);
    e.used += n_k - n_prev;
    e.terms.push_back(t);
  }
  e.variance = std::max(e.variance, 0.0);
  e.dof = static_cast<double>(n0 - 1);
  e.half_width = t_quantile(level, e.dof) * std::sqrt(e.variance);
  return e;
}

MeanEstimate mlmc_estimate(const std::vector<std::vector<double>>& differences, double level) {
  if (differences.empty()) throw std::invalid_argument("mlmc: no levels");
  MeanEstimate e;
  double ws_denominator = 0.0;
  for (std::size_t l = 0; l < differences.size(); ++l) {
    const auto& y = differences[l];
    if (y.size() < 2) throw std::invalid_argument("mlmc: level " + std::to_string(l) + " needs 2 samples");
    const double n = static_cast<double>(y.size());
    const double v = covariance_of(y, y, y.size()) / n;
    e.mean += mean_of(y, y.size());
    e.variance += v;
    ws_denominator += v * v / (n - 1.0);
    e.used += y.size();
  }
  e.dof = ws_denominator > 0.0 ? e.variance * e.variance / ws_denominator : INFINITY;
  e.half_width = t_quantile(level, e.dof) * std::sqrt(e.variance);
  return e;
}

}  // namespace rdea::uq::mf
