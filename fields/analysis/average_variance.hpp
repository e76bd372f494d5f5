#pragma once
/// The variance of a field's spatial average over a set of points, from theory: what drives the
/// scatter of a specimen's strength between realizations, and the yardstick of the generators'
/// bias (docs/accuracy-cost.md "Variance of the field average"; docs/theory.md).
///
/// For a translation field x_p = T(g_p), T = F⁻¹∘Φ, of a standard Gaussian field g with
/// correlation ρ_pq, Mehler's expansion gives Cov(T(g_p), T(g_q)) = Σ_{k≥1} b_k ρ_pq^k with
/// b_k = E[T(Z) He_k(Z)]² / k! (He_k the probabilists' Hermite polynomials, Σ_k b_k = Var X), so
///   Var(x̄) = Σ_k b_k S_k,   S_k = (1/n²) Σ_p Σ_q ρ_pq^k.
/// S_1 is the variance of the Gaussian average ḡ itself.

#include <span>
#include <vector>

#include "uq/core/distribution.hpp"
#include "uq/core/field.hpp"

namespace rdea::fields {

struct AverageVariance {
  std::vector<double> pair_sums;  ///< S_1 .. S_K
  std::vector<double> hermite;    ///< b_1 .. b_K of the marginal's transform
  double gaussian = 0.0;          ///< Var(ḡ) = S_1
  double translated = 0.0;        ///< Var(x̄) = Σ b_k S_k
  double truncation = 0.0;        ///< Var X − Σ_{k ≤ K} b_k: the variance the K terms miss (bounds the error of `translated`)
  double mean = 0.0;              ///< E x
};

/// b_1 .. b_K of T = F⁻¹∘Φ for `marginal`, by the trapezoid rule on [−10, 10] (spectrally
/// accurate for the Gaussian weight).
std::vector<double> hermite_variance_terms(const uq::Distribution& marginal, int terms);

/// S_1 .. S_K over all pairs of `points` (O(n²) kernel evaluations: ~1e9 per second-ish, so the
/// paper's 31,400 points take seconds) and the variances above.
AverageVariance average_variance(std::span<const uq::Point3> points, const uq::CorrelationKernel& kernel,
                                 const uq::Distribution& marginal, int terms = 8);

}  // namespace rdea::fields
