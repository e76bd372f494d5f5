#pragma once
/// Polynomial chaos expansions by least squares (Blatman & Sudret 2010, 2011; Sudret 2008): y is
/// projected on products of orthonormal 1-D polynomials of the inputs' standard variables —
/// Legendre of ξ = 2F(x) − 1 for a uniform input, Hermite of ξ = Φ⁻¹(F(x)) for any other (a normal
/// one's own standardisation; the isoprobabilistic transform elsewhere) — over a hyperbolic
/// truncation of the multi-indices, the degree chosen by the leave-one-out error. The Sobol'
/// indices follow from the coefficients (Sudret 2008). No study in here.

#include <cstddef>
#include <span>
#include <vector>

#include <Eigen/Dense>

namespace rdea::uq {

enum class PolyFamily { legendre, hermite };

/// ψ_0..ψ_degree at ξ, orthonormal under the uniform density on [−1, 1] (Legendre) or the
/// standard normal (Hermite): E[ψ_a ψ_b] = δ_ab.
void orthonormal_values(PolyFamily family, int degree, double xi, std::span<double> out);

/// Multi-indices α ∈ ℕ^d with (Σ α_i^q)^{1/q} ≤ p (q = 1: total degree), the zero index first,
/// then by total degree.
std::vector<std::vector<int>> hyperbolic_indices(std::size_t dim, int degree, double q);

struct PceFit {
  std::vector<std::vector<int>> indices;
  Eigen::VectorXd coefficients;
  int degree = 0;
  double q = 1.0;
  double loo_q2 = 0.0;       ///< 1 − Σ(e_i/(1 − h_ii))² / Σ(y − ȳ)² (hat-matrix leave-one-out)
  std::size_t candidates = 0;  ///< the truncation's terms (= indices.size() unless a sparse fit chose among them)
  double corrected_loo_error = 0.0;  ///< sparse fits: the corrected leave-one-out error that chose the terms
  double r2 = 0.0;           ///< on the training data
  double mean = 0.0, variance = 0.0;  ///< c_0 and Σ_{α≠0} c_α²
  /// First-order and total Sobol' indices of each input, and the second-order ones (i < j,
  /// row-major upper triangle) from the coefficients.
  std::vector<double> first, total, second;
};

/// Least squares at one degree; `xi` is n × d standard variables. Throws std::invalid_argument
/// when the basis has as many terms as points or more, or is rank-deficient on them.
PceFit fit_pce(const Eigen::MatrixXd& xi, const Eigen::VectorXd& y, const std::vector<PolyFamily>& families, int degree,
               double q);

/// The design matrix of a basis at n points of standard variables: row i holds every term at point i.
Eigen::MatrixXd pce_design(const Eigen::MatrixXd& xi, const std::vector<PolyFamily>& families,
                           const std::vector<std::vector<int>>& indices, int degree);

/// Least squares on a design `a` of those indices (the constant first), with the hat-matrix
/// leave-one-out Q² and the Sobol' indices. Throws std::invalid_argument as fit_pce.
PceFit pce_least_squares(const Eigen::MatrixXd& a, const Eigen::VectorXd& y, std::vector<std::vector<int>> indices,
                         int degree, double q);

/// fit_pce at degrees 1..max_degree (those with fewer terms than points and a full-rank basis), the
/// best leave-one-out Q² kept. Throws std::invalid_argument when no degree can be fitted.
PceFit fit_pce_adaptive(const Eigen::MatrixXd& xi, const Eigen::VectorXd& y, const std::vector<PolyFamily>& families,
                        int max_degree, double q);

/// The expansion's value at one point of standard variables.
double evaluate_pce(const PceFit& fit, const std::vector<PolyFamily>& families, std::span<const double> xi);

}  // namespace rdea::uq
