#pragma once

#include "uq/core/distribution.hpp"
#include "uq/core/registry.hpp"

namespace rdea::uq {

/// Normal N(mean, std²) — the exemplary distribution: copy this file pair to add one.
class NormalDistribution final : public Distribution {
 public:
  NormalDistribution(double mean, double std) : mean_(mean), std_(std) {}
  static ComponentInfo info();

  [[nodiscard]] double quantile(double u) const override;
  [[nodiscard]] double quantile_complement(double q) const override;
  [[nodiscard]] double cdf(double x) const override;
  [[nodiscard]] double mean() const override { return mean_; }
  [[nodiscard]] double variance() const override { return std_ * std_; }

 private:
  double mean_;  ///< [unit of the variable]
  double std_;   ///< standard deviation > 0 [unit of the variable]
};

}  // namespace rdea::uq
