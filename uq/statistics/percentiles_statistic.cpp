#include "uq/statistics/percentiles_statistic.hpp"

#include <gsl/gsl_cdf.h>

#include <algorithm>

#include "uq/statistics/descriptive.hpp"

namespace rdea::uq {

ComponentInfo PercentilesStatistic::info() {
  ComponentInfo info(Kind::statistic, "percentiles",
                     "Sample percentiles (type 7) with distribution-free order-statistic confidence intervals.");
  info.params.add("levels", ParamType::number_list)
      .with_unit("%")
      .at_least(0)
      .at_most(100)
      .with_min_items(1)
      .with_default(nlohmann::json::array({0, 5, 50, 95, 100}))
      .with_doc("Levels in percent.");
  info.params.add("confidence", ParamType::number)
      .with_unit("1")
      .above(0)
      .below(1)
      .with_default(0.95)
      .with_doc("Confidence level of the intervals.");
  return info;
}

std::pair<std::size_t, std::size_t> order_statistic_ranks(std::size_t n, double p, double confidence) {
  if (n == 0 || p <= 0.0 || p >= 1.0) return {0, 0};
  const double alpha = 1.0 - confidence;
  const auto n_u = static_cast<unsigned>(n);
  // P(B ≤ k) for the lower rank: l = largest k + 1 with P(B ≤ k) ≤ α/2 (then P(B < l) ≤ α/2).
  std::size_t lower = 0;
  for (unsigned k = 0; k < n_u; ++k) {
    if (gsl_cdf_binomial_P(k, p, n_u) <= alpha / 2) {
      lower = k + 1;
    } else {
      break;
    }
  }
  // u = smallest rank with P(B ≥ u) ≤ α/2, i.e. P(B ≤ u − 1) ≥ 1 − α/2.
  std::size_t upper = 0;
  for (unsigned k = n_u; k >= 1; --k) {
    if (gsl_cdf_binomial_Q(k - 1, p, n_u) <= alpha / 2) {  // Q(k−1) = P(B > k − 1) = P(B ≥ k)
      upper = k;
    } else {
      break;
    }
  }
  if (lower == 0 || upper == 0 || upper <= lower) return {0, 0};
  return {lower, upper};
}

nlohmann::json PercentilesStatistic::compute(std::span<const double> values) const {
  nlohmann::json percentiles = nlohmann::json::object();
  nlohmann::json ci = nlohmann::json::object();
  ci["level"] = confidence_;
  if (!values.empty()) {
    std::vector<double> sorted(values.begin(), values.end());
    std::sort(sorted.begin(), sorted.end());
    for (const double level : levels_) {
      const std::string key = level_key(level);
      percentiles[key] = quantile_sorted(sorted, level / 100.0);
      const auto [l, u] = order_statistic_ranks(sorted.size(), level / 100.0, confidence_);
      ci[key] = l == 0 ? nlohmann::json(nullptr) : nlohmann::json::array({sorted[l - 1], sorted[u - 1]});
    }
  }
  return {{"percentiles", percentiles}, {"percentile_ci", ci}};
}

}  // namespace rdea::uq
