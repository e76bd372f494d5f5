#pragma once
/// Multi-fidelity estimators of the mean of the finest model's output (docs/theory.md,
/// "Multi-fidelity Monte Carlo"):
/// - MFMC (Peherstorfer, Willcox & Gunzburger, SIAM J. Sci. Comput. 2016): model 0 is the high
///   fidelity; model k runs on the first N_k samples (N_0 ≤ N_1 ≤ ...), all on one germ, and
///   ŷ = ȳ_0(N_0) + Σ_k α_k (ȳ_k(N_k) − ȳ_k(N_{k−1})), α_k = ρ_k σ_0 / σ_k;
/// - MLMC (Giles, Acta Numerica 2015): level 0 the coarsest, level L the finest; the difference
///   Y_l = P_l − P_{l−1} (Y_0 = P_0) of two models on one germ, on its own samples, and
///   ŷ = Σ_l Ȳ_l(N_l).
/// Pure arithmetic on numbers: the driver (uq/multifidelity/multifidelity.hpp) runs the models.

#include <cstddef>
#include <span>
#include <vector>

namespace rdea::uq::mf {

/// MFMC's choice of models and sample ratios from pilot costs w_k > 0 [s per sample] and
/// correlations ρ_k with the high fidelity (ρ_0 = 1), both high fidelity first.
struct MfmcAllocation {
  std::vector<std::size_t> models;  ///< the models used, high fidelity first, by decreasing ρ²
  std::vector<double> ratios;       ///< r = N_k / N_0 for each used model (r_0 = 1, increasing)
  /// Var(ŷ) = σ_0² / N_0 × variance_factor at the optimal α
  double variance_factor = 1.0;
  /// The cost × variance product in units of σ_0²: (Σ_k √(w_k (ρ_k² − ρ_{k+1}²)))²; plain Monte
  /// Carlo of the high fidelity has w_0. Its ratio to w_0 is the predicted cost ratio.
  double work = 0.0;
  [[nodiscard]] double cost_per_sample() const;  ///< Σ_k w_k r_k (cost of one N_0 step)
  std::vector<double> costs;  ///< w_k of the used models
};

/// The best subset of models (Peherstorfer's conditions: ρ² strictly decreasing, and
/// w_{k−1}/w_k > (ρ_{k−1}² − ρ_k²)/(ρ_k² − ρ_{k+1}²)), searched exhaustively (≤ 12 models); the
/// high fidelity alone if no subset beats it. Throws std::invalid_argument for bad input.
MfmcAllocation mfmc_allocation(std::span<const double> costs, std::span<const double> correlations);

/// MLMC's samples per level for a target variance ε² of the mean: N_l = ε⁻² √(V_l/C_l) Σ_j √(V_j C_j),
/// with V_l the variance of Y_l and C_l its cost per sample (both models of the difference).
std::vector<double> mlmc_allocation(std::span<const double> variances, std::span<const double> costs,
                                    double target_variance);

/// An estimate of a mean with its own variance and a Student-t interval.
struct MeanEstimate {
  double mean = 0.0;
  double variance = 0.0;  ///< of the estimator (sample estimate)
  double dof = 0.0;       ///< degrees of freedom of the interval
  double half_width = 0.0;
  std::size_t used = 0;  ///< samples that entered (all models counted)
};

/// One model's part of an MFMC estimate.
struct MfmcTerm {
  double alpha = 0.0;        ///< the control-variate weight used
  double correlation = 0.0;  ///< ρ_k with the high fidelity over its first N_0 samples
  double variance = 0.0;     ///< σ_k² over the same samples
};

struct MfmcEstimate : MeanEstimate {
  std::vector<MfmcTerm> terms;  ///< one per model (terms[0]: the high fidelity itself, α = 1)
};

/// `values[k]`: model k's output on its samples, nested (values[k][i] and values[k−1][i] come from
/// the same germ i), sizes non-decreasing, values[0].size() ≥ 2. α, σ and ρ are estimated on the
/// first N_0 samples, where every model ran; the variance is
/// σ_0²/N_0 + Σ_k (1/N_{k−1} − 1/N_k)(α_k² σ_k² − 2 α_k C_0k) with those estimates; the interval
/// has N_0 − 1 degrees of freedom. `level`: its confidence.
MfmcEstimate mfmc_estimate(const std::vector<std::vector<double>>& values, double level);

/// `differences[l]`: the samples of Y_l (independent between levels), each of size ≥ 2. The
/// variance is Σ_l s_l²/N_l; the interval's degrees of freedom are Welch–Satterthwaite's.
MeanEstimate mlmc_estimate(const std::vector<std::vector<double>>& differences, double level);

/// Sample mean and covariance (n − 1) over the first n values (GSL's).
double mean_of(std::span<const double> x, std::size_t n);
double covariance_of(std::span<const double> x, std::span<const double> y, std::size_t n);

}  // namespace rdea::uq::mf
