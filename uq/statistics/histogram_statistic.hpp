#pragma once

#include "uq/core/registry.hpp"
#include "uq/core/statistic.hpp"

namespace rdea::uq {

/// Histogram with Freedman–Diaconis bins (width 2 IQR n^(−1/3), or a given count) and a Gaussian
/// kernel density estimate with Silverman's bandwidth h = 0.9 min(s, IQR/1.34) n^(−1/5), on a grid
/// of `kde_points` spanning the data ± 3h.
class HistogramStatistic final : public Statistic {
 public:
  HistogramStatistic(std::size_t bins, std::size_t kde_points) : bins_(bins), kde_points_(kde_points) {}
  static ComponentInfo info();
  /// {"histogram": {"edges", "counts", "density", "rule"}, "kde": {"bandwidth", "x", "density"}}
  [[nodiscard]] nlohmann::json compute(std::span<const double> values) const override;

 private:
  std::size_t bins_;        ///< 0: Freedman–Diaconis
  std::size_t kde_points_;  ///< 0: no KDE
};

}  // namespace rdea::uq
