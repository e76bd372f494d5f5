#pragma once

#include <vector>

#include "uq/core/registry.hpp"
#include "uq/core/statistic.hpp"

namespace rdea::uq {

/// Sample percentiles at chosen levels (type-7 interpolation, see descriptive.hpp) with
/// distribution-free confidence intervals from order statistics: [x_(l), x_(u)] with the ranks
/// chosen so that P(l ≤ B < u) ≥ level for B ~ Binomial(n, p) (docs/theory.md); null where n is
/// too small for that coverage.
class PercentilesStatistic final : public Statistic {
 public:
  PercentilesStatistic(std::vector<double> levels, double confidence)
      : levels_(std::move(levels)), confidence_(confidence) {}
  static ComponentInfo info();

  /// {"percentiles": {level: value}, "percentile_ci": {level: [lower, upper] or null, "level": c}}
  [[nodiscard]] nlohmann::json compute(std::span<const double> values) const override;
  [[nodiscard]] const std::vector<double>& levels() const { return levels_; }

 private:
  std::vector<double> levels_;  ///< in percent, each in [0, 100]
  double confidence_;           ///< confidence level of the intervals, in (0, 1)
};

/// 1-based ranks (l, u) of the order-statistic interval for the p-quantile, or (0, 0) if none
/// has coverage ≥ confidence: l is the largest rank with P(B < l) ≤ α/2, u the smallest with
/// P(B ≥ u) ≤ α/2, B ~ Binomial(n, p), α = 1 − confidence.
std::pair<std::size_t, std::size_t> order_statistic_ranks(std::size_t n, double p, double confidence);

}  // namespace rdea::uq
