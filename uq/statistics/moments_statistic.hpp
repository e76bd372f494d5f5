#pragma once

#include <cstdint>

#include "uq/core/registry.hpp"
#include "uq/core/statistic.hpp"

namespace rdea::uq {

/// How `moments` gives its intervals of the spread.
struct MomentsOptions {
  double level = 0.95;  ///< confidence level in (0, 1)
  /// σ: Bonett's distribution-free interval (the default), or χ² (exact for normal data only:
  /// it covers 70-78 % at 95 % on lognormal data of σ_log 0.5).
  enum class StdInterval : std::uint8_t { bonett, chi2 } std_interval = StdInterval::bonett;
  std::size_t bootstrap = 0;  ///< resamples (0: no bootstrap intervals)
  enum class BootstrapInterval : std::uint8_t { bca, percentile } bootstrap_interval = BootstrapInterval::bca;
  std::uint64_t seed = 1;  ///< of the bootstrap
};

/// Mean, standard deviation, the adjusted skewness and excess kurtosis, with confidence intervals:
/// Student-t for the mean (exact for normal data, asymptotic otherwise), Bonett's (or χ²) for the
/// std, the delta method for the cov, and, with `bootstrap` > 0, BCa (or percentile) bootstrap
/// intervals of the mean, std and cov (spread_intervals.hpp).
class MomentsStatistic final : public Statistic {
 public:
  explicit MomentsStatistic(MomentsOptions options) : o_(options) {}
  explicit MomentsStatistic(double level) : o_{.level = level} {}
  static ComponentInfo info();
  static MomentsOptions options_from(const nlohmann::json& params);

  [[nodiscard]] nlohmann::json compute(std::span<const double> values) const override;
  /// The "moments" block alone.
  [[nodiscard]] nlohmann::json moments(std::span<const double> values) const;

 private:
  [[nodiscard]] nlohmann::json bootstrap_block(std::span<const double> values, double mean, double sd) const;
  MomentsOptions o_;
};

}  // namespace rdea::uq
