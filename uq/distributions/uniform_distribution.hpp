#pragma once

#include "uq/core/distribution.hpp"
#include "uq/core/registry.hpp"

namespace rdea::uq {

/// Uniform on [lower, upper].
class UniformDistribution final : public Distribution {
 public:
  UniformDistribution(double lower, double upper) : lower_(lower), upper_(upper) {}
  static ComponentInfo info();

  [[nodiscard]] double quantile(double u) const override { return lower_ + u * (upper_ - lower_); }
  [[nodiscard]] double quantile_complement(double q) const override {
    return upper_ - q * (upper_ - lower_);
  }
  [[nodiscard]] double cdf(double x) const override;
  [[nodiscard]] double mean() const override { return 0.5 * (lower_ + upper_); }
  /// (upper − lower)² / 12
  [[nodiscard]] double variance() const override {
    return (upper_ - lower_) * (upper_ - lower_) / 12.0;
  }

 private:
  double lower_, upper_;  ///< bounds, lower < upper [unit of the variable]
};

}  // namespace rdea::uq
