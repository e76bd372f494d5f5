#pragma once
/// Copulas: dependence between a study's uncertain scalar parameters, each keeping its own
/// marginal (Sklar). A sample's independent coordinates become dependent ones by the inverse
/// Rosenblatt transform, so every sampler (mc, lhs, sobol) and the reliability analysis's germ
/// space work unchanged: the germs stay independent standard normals, and the copula is part of
/// the map from germ to parameters (for the Gaussian copula that map is the Nataf transform).
/// Formulas, tails and sources: docs/theory.md "Dependent parameters: copulas".

#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace rdea::uq {

class Copula {
 public:
  virtual ~Copula() = default;
  /// Indices into the study's parameters of the members, in the order the block names them.
  [[nodiscard]] const std::vector<std::size_t>& members() const { return members_; }
  /// z holds every parameter's independent standard-normal coordinate; the members' become
  /// their dependent normal scores Φ⁻¹(u_k), whose joint law is this copula's. Others untouched.
  virtual void correlate(std::span<double> z) const = 0;
  /// Kendall's τ between members a and b (indices into members()).
  [[nodiscard]] virtual double kendall_tau(std::size_t a, std::size_t b) const = 0;

 protected:
  explicit Copula(std::vector<std::size_t> members) : members_(std::move(members)) {}

 private:
  std::vector<std::size_t> members_;
};

/// The Gaussian (normal) copula of a correlation matrix R of the normal scores: y = M z with
/// M Mᵀ = R — the Cholesky factor when R is positive definite (so the first member keeps its own
/// coordinate, and an lhs stratification), else the symmetric square root of a positive
/// semidefinite R (e.g. ρ = 1). Throws std::invalid_argument if R has a negative eigenvalue.
class GaussianCopula final : public Copula {
 public:
  GaussianCopula(std::vector<std::size_t> members, const std::vector<double>& correlation);
  void correlate(std::span<double> z) const override;
  [[nodiscard]] double kendall_tau(std::size_t a, std::size_t b) const override;

 private:
  std::size_t m_;
  std::vector<double> r_;       ///< R, row-major m × m
  std::vector<double> factor_;  ///< M, row-major m × m
};

/// One-parameter bivariate Archimedean families (as OpenTURNS' ClaytonCopula, GumbelCopula and
/// FrankCopula): Clayton θ > 0 (lower-tail dependence), Gumbel θ ≥ 1 (upper-tail dependence),
/// Frank θ ≠ 0 (none; θ < 0 is negative dependence).
enum class ArchimedeanFamily { clayton, gumbel, frank };

class ArchimedeanCopula final : public Copula {
 public:
  ArchimedeanCopula(ArchimedeanFamily family, std::size_t first, std::size_t second, double theta);
  void correlate(std::span<double> z) const override;
  [[nodiscard]] double kendall_tau(std::size_t a, std::size_t b) const override;

  [[nodiscard]] double cdf(double u, double v) const;
  /// C(v | u) = ∂C/∂u, the law of the second member given the first.
  [[nodiscard]] double conditional_cdf(double v, double u) const;
  /// Its inverse in v: the inverse Rosenblatt transform's second coordinate, in (0, 1).
  [[nodiscard]] double conditional_quantile(double p, double u) const;

 private:
  ArchimedeanFamily family_;
  double theta_;
};

/// Kendall's τ of a family at θ (closed forms; Frank's through the Debye function D₁).
double archimedean_kendall_tau(ArchimedeanFamily family, double theta);
/// θ of a family from Kendall's τ (Clayton 2τ/(1−τ), Gumbel 1/(1−τ), Frank by bisection).
double archimedean_theta(ArchimedeanFamily family, double tau);
ArchimedeanFamily archimedean_family(const std::string& name);

/// The normal-score correlation of a Gaussian copula with Kendall's τ (sin(πτ/2)) or with
/// Spearman's ρ_S (2 sin(πρ_S/6)).
double gaussian_rho_from_kendall(double tau);
double gaussian_rho_from_spearman(double rho_s);

}  // namespace rdea::uq
