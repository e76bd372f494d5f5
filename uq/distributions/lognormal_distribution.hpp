#pragma once

#include "uq/core/distribution.hpp"
#include "uq/core/registry.hpp"

namespace rdea::uq {

/// Lognormal given by its mean and coefficient of variation (the engineer's parameters):
/// ln X ~ N(μ, σ²) with σ² = ln(1 + cov²), μ = ln(mean) − σ²/2.
class LognormalDistribution final : public Distribution {
 public:
  LognormalDistribution(double mean, double cov);
  static ComponentInfo info();

  [[nodiscard]] double quantile(double u) const override;
  [[nodiscard]] double quantile_complement(double q) const override;
  [[nodiscard]] double cdf(double x) const override;
  [[nodiscard]] double mean() const override { return mean_; }
  [[nodiscard]] double variance() const override { return mean_ * mean_ * cov_ * cov_; }

 private:
  double mean_, cov_;
  double mu_, sigma_;  ///< of ln X
};

}  // namespace rdea::uq
