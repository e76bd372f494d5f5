#pragma once

#include "uq/core/distribution.hpp"
#include "uq/core/registry.hpp"

namespace rdea::fields {

/// Beta(a, b) on [lower, upper], placed by its mean and coefficient of variation (the paper's
/// parametrisation): with B ~ Beta(a, b), μ_B = a/(a+b), σ_B² = ab/((a+b)²(a+b+1)),
/// width w = cov·mean/σ_B, lower = mean − w μ_B, upper = lower + w (docs/theory.md).
/// Beta(1.86, 3.78), mean 1, cov 0.3 gives [0.458, 2.102].
class BetaDistribution final : public uq::Distribution {
 public:
  BetaDistribution(double a, double b, double mean, double cov);
  static uq::ComponentInfo info();
  /// Largest cov with lower ≥ 0 for a positive mean: σ_B/μ_B.
  static double max_cov_nonnegative(double a, double b);

  [[nodiscard]] double quantile(double u) const override;
  [[nodiscard]] double quantile_complement(double q) const override;
  [[nodiscard]] double cdf(double x) const override;
  [[nodiscard]] double mean() const override { return mean_; }
  [[nodiscard]] double variance() const override { return sd_ * sd_; }
  [[nodiscard]] double lower() const { return lower_; }
  [[nodiscard]] double upper() const { return lower_ + width_; }

 private:
  /// Beta(a, b) quantile of the lower tail (p) or the upper tail (q = 1 − p), kept inside [0, 1].
  [[nodiscard]] double standard_quantile(double p, bool upper_tail) const;

  double a_, b_, mean_, sd_;
  double lower_, width_;
  double log_beta_;  ///< ln B(a, b)
};

}  // namespace rdea::fields
