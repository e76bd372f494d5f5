#pragma once

#include "uq/core/distribution.hpp"
#include "uq/core/registry.hpp"

namespace rdea::fields {

/// Normal N(μ, σ²) truncated to [lower, upper] (either may be absent). Quantiles use the lower-tail
/// form Φ⁻¹(Φ(α) + u Z) when the interval lies below the mean and the upper-tail form with Q = 1 − Φ
/// above it, so truncation far in a tail keeps full precision (α, β: standardised bounds).
class TruncatedNormalDistribution final : public uq::Distribution {
 public:
  TruncatedNormalDistribution(double mean, double std, double lower, double upper);
  static uq::ComponentInfo info();

  [[nodiscard]] double quantile(double u) const override;
  [[nodiscard]] double quantile_complement(double q) const override;
  [[nodiscard]] double cdf(double x) const override;
  [[nodiscard]] double mean() const override;
  [[nodiscard]] double variance() const override;

 private:
  double mu_, sigma_, alpha_, beta_;  ///< α = (lower − μ)/σ, β = (upper − μ)/σ (±∞ if absent)
  double p_alpha_, p_beta_;           ///< Φ(α), Φ(β)
  double q_alpha_, q_beta_;           ///< Q(α), Q(β)
};

}  // namespace rdea::fields
