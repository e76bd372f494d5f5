#pragma once
/// Univariate distributions: the laws of a study's uncertain scalar parameters (and, from the
/// fields issue on, the marginals of random fields). Called per sample: virtual is fine.

namespace rdea::uq {

class Distribution {
 public:
  virtual ~Distribution() = default;
  /// Inverse CDF at probability u ∈ (0, 1); finite for every u in the open interval.
  [[nodiscard]] virtual double quantile(double u) const = 0;
  /// Inverse of the upper tail: the x with P(X > x) = q. Distributions override it where
  /// quantile(1 − q) would lose the upper tail to rounding (q below ~1e-16).
  [[nodiscard]] virtual double quantile_complement(double q) const { return quantile(1.0 - q); }
  [[nodiscard]] virtual double cdf(double x) const = 0;
  [[nodiscard]] virtual double mean() const = 0;
  [[nodiscard]] virtual double variance() const = 0;
};

/// x = F⁻¹(Φ(z)) of a standard normal z, the translation of a Gaussian field value to its
/// marginal: through the tail nearer to z (Φ(z) below 0, Φ(−z) = 1 − Φ(z) above), so both tails
/// keep their precision instead of rounding Φ(z) to 1 for large z.
double from_standard_normal(const Distribution& marginal, double z);

}  // namespace rdea::uq
