#pragma once
/// Estimators of an output's shape and intervals of its spread that hold beyond normal data
/// (docs/theory.md "Statistics"): the adjusted sample skewness and excess kurtosis, Bonett's
/// distribution-free interval of the standard deviation, the χ² one (exact for normal data only),
/// a delta-method interval of the coefficient of variation, and the BCa bootstrap interval.

#include <array>
#include <functional>
#include <optional>
#include <span>
#include <vector>

namespace rdea::uq {

/// G₁ = g₁ √(n(n−1))/(n−2), g₁ = m₃/m₂^{3/2} with the central moments m_k = Σ(x−x̄)^k/n: the
/// adjusted Fisher–Pearson skewness (scipy bias=False, OpenTURNS, Excel SKEW). nullopt for n < 3
/// or no spread.
std::optional<double> adjusted_skewness(std::span<const double> x, double mean);
/// G₂ = ((n+1) g₂ + 6)(n−1)/((n−2)(n−3)), g₂ = m₄/m₂² − 3: the adjusted excess kurtosis, unbiased
/// for normal data (scipy bias=False; OpenTURNS' kurtosis − 3). nullopt for n < 4 or no spread.
std::optional<double> adjusted_excess_kurtosis(std::span<const double> x, double mean);

/// [lower, upper] of σ at `level` for n ≥ 2 values with sample std `sd`: s √((n−1)/χ²).
std::array<double, 2> chi2_std_interval(std::size_t n, double sd, double level);
/// Bonett (2006), Comput. Stat. Data Anal. 50:775: exp(ln(c s²) ∓ z se)^{1/2}, se = c √((γ̂₄ −
/// (n−3)/n)/(n−1)), c = n/(n − z), γ̂₄ = n Σ(x − m)⁴/(Σ(x − x̄)²)² with m the mean trimmed by
/// 1/(2√(n−4)) at each end. No normality assumed; nullopt for n < 5 (no trimmed kurtosis).
std::optional<std::array<double, 2>> bonett_std_interval(std::span<const double> x, double mean, double sd,
                                                         double level);
/// The coefficient of variation c = s/|x̄| by the delta method with the sample's own skewness and
/// kurtosis: Var ĉ ≈ (c²/n)(c² − sgn(x̄) G₁ c + (G₂ + 2)/4), the interval ĉ exp(∓ z √Var/ĉ). Normal
/// data give the textbook c²(c² + 1/2)/n. nullopt for n < 4, x̄ = 0 or no spread.
std::optional<std::array<double, 2>> cov_delta_interval(std::span<const double> x, double mean, double sd,
                                                        double level);

/// Efron's bias-corrected and accelerated bootstrap interval of `stat` at `level` from the sorted
/// bootstrap replicates, the statistic of the data `theta` and its n jackknife values (the
/// acceleration). nullopt where the replicates are all on one side of theta (no bias correction).
std::optional<std::array<double, 2>> bca_interval(std::span<const double> sorted_replicates, double theta,
                                                  std::span<const double> jackknife, double level);

}  // namespace rdea::uq
