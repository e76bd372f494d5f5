#pragma once

#include "uq/core/distribution.hpp"
#include "uq/core/registry.hpp"

namespace rdea::fields {

/// Every value equal to `value`: as a field marginal, the uniform sample of traditional DEM
/// (its field is never generated: see FieldSet).
class ConstantDistribution final : public uq::Distribution {
 public:
  explicit ConstantDistribution(double value) : value_(value) {}
  static uq::ComponentInfo info();

  [[nodiscard]] double quantile(double) const override { return value_; }
  [[nodiscard]] double quantile_complement(double) const override { return value_; }
  [[nodiscard]] double cdf(double x) const override { return x < value_ ? 0.0 : 1.0; }
  [[nodiscard]] double mean() const override { return value_; }
  [[nodiscard]] double variance() const override { return 0.0; }

 private:
  double value_;
};

}  // namespace rdea::fields
