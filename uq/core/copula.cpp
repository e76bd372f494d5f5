#include "uq/core/copula.hpp"

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_sf_debye.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include <Eigen/Dense>

namespace rdea::uq {

namespace {

/// Probabilities handed to Φ⁻¹ and the conditional inverses stay inside (0, 1): a score beyond
/// ±8.2 (probability 1e-16) is cut to the largest double below 1 rather than becoming ±∞.
constexpr double kLowest = std::numeric_limits<double>::min();
constexpr double kHighest = 1.0 - std::numeric_limits<double>::epsilon() / 2.0;

double clamp_probability(double p) { return std::clamp(p, kLowest, kHighest); }

/// log(1 + eᵗ) without overflow.
double log1p_exp(double t) { return t > 0.0 ? t + std::log1p(std::exp(-t)) : std::log1p(std::exp(t)); }
/// log(eˣ − 1) for x > 0 without overflow.
double log_expm1(double x) { return x > 30.0 ? x + std::log1p(-std::exp(-x)) : std::log(std::expm1(x)); }
/// log(eᵃ + eᵇ).
double log_sum_exp(double a, double b) {
  const double hi = std::max(a, b), lo = std::min(a, b);
  return hi + std::log1p(std::exp(lo - hi));
}

/// Debye function D₁(θ) = (1/θ)∫₀^θ t/(eᵗ − 1) dt for either sign (D₁(−x) = D₁(x) + x/2).
double debye1(double theta) { return theta >= 0.0 ? gsl_sf_debye_1(theta) : gsl_sf_debye_1(-theta) - theta / 2.0; }

// Clayton: C(u,v) = (u^−θ + v^−θ − 1)^(−1/θ). Its conditional inverse in log space, so that
// large θ or tiny u (u^−θ beyond 1e308) neither overflow nor lose v.
double clayton_conditional_quantile(double p, double u, double theta) {
  const double a = -theta * std::log(u);                          // log u^−θ
  const double b = log_expm1(-theta / (1.0 + theta) * std::log(p));  // log(p^(−θ/(1+θ)) − 1)
  return std::exp(-log1p_exp(a + b) / theta);
}

// Frank: v = −(1/θ)·log[(p e^−θ + (1−p) e^−θu) / (p + (1−p) e^−θu)], each sum in log space.
double frank_conditional_quantile(double p, double u, double theta) {
  const double lp = std::log(p), lq = std::log1p(-p);
  const double a = log_sum_exp(lp - theta, lq - theta * u);
  const double b = log_sum_exp(lp, lq - theta * u);
  return -(a - b) / theta;
}

// Gumbel: with x = −log u, y = −log v and s = (x^θ + y^θ)^(1/θ) ≥ x, log C(v|u) = (x − s) +
// (θ − 1)·log(x/s), which falls monotonically in s. Solve g(s) = s − x + (θ−1)·log(s/x) = −log p
// on [x, x − log p] (g(s) ≥ s − x): g is concave, so Newton's iterates from the right end
// approach the root from below after the first step; a bisection bracket guards them.
double gumbel_conditional_quantile(double p, double u, double theta) {
  const double x = -std::log(u), c = -std::log(p);
  double lo = x, hi = x + c, s = hi;
  for (int it = 0; it < 200; ++it) {
    const double g = s - x + (theta - 1.0) * std::log(s / x) - c;
    if (g > 0.0) hi = s; else lo = s;
    double next = s - g / (1.0 + (theta - 1.0) / s);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - s) <= 1e-15 * s || hi - lo <= 1e-15 * hi) {
      s = next;
      break;
    }
    s = next;
  }
  // y = s·(1 − (x/s)^θ)^(1/θ), with (x/s)^θ = exp(θ log(x/s)) kept precise near 1 by expm1.
  const double y = s * std::exp(std::log(-std::expm1(theta * std::log(x / s))) / theta);
  return std::exp(-y);
}

// Frank for θ > 0, with m = min(u, v), M = max(u, v): 1 + (e^−θu − 1)(e^−θv − 1)/(e^−θ − 1) =
// e^−θm·D/(1 − e^−θ), D = 1 + e^−θ(M−m) − e^−θM − e^−θ(1−m) ∈ (0, 2]; θ < 0 through
// C_θ(u, v) = u − C_−θ(u, 1 − v), so no exponential grows.
double frank_cdf(double u, double v, double theta) {
  if (theta < 0.0) return u - frank_cdf(u, 1.0 - v, -theta);
  const double m = std::min(u, v), big = std::max(u, v);
  const double d = std::exp(-theta * (big - m)) - std::exp(-theta * big) - std::exp(-theta * (1.0 - m));
  return m - (std::log1p(d) - std::log1p(-std::exp(-theta))) / theta;
}

// ∂/∂u of the above: e^−θ(u−m)·(1 − e^−θv)/D; θ < 0 through C(v|u) = 1 − C_−θ(1 − v | u).
double frank_conditional_cdf(double v, double u, double theta) {
  if (theta < 0.0) return 1.0 - frank_conditional_cdf(1.0 - v, u, -theta);
  const double m = std::min(u, v), big = std::max(u, v);
  const double d = 1.0 + std::exp(-theta * (big - m)) - std::exp(-theta * big) - std::exp(-theta * (1.0 - m));
  return std::exp(-theta * (u - m)) * -std::expm1(-theta * v) / d;
}

}  // namespace

GaussianCopula::GaussianCopula(std::vector<std::size_t> members, const std::vector<double>& correlation)
    : Copula(std::move(members)), m_(this->members().size()), r_(correlation), factor_(m_ * m_, 0.0) {
  if (r_.size() != m_ * m_) throw std::invalid_argument("a Gaussian copula's matrix must be m x m");
  const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> r(r_.data(),
                                                                                                   m_, m_);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(r);
  const double smallest = eigen.eigenvalues().minCoeff();
  if (!(smallest >= -1e-12)) {
    throw std::invalid_argument("is not positive semidefinite (smallest eigenvalue " +
                                std::to_string(smallest) +
                                "): no set of parameters can have these correlations");
  }
  Eigen::MatrixXd m;
  const Eigen::LLT<Eigen::MatrixXd> llt(r);
  if (llt.info() == Eigen::Success && smallest > 1e-12) {
    m = llt.matrixL();
  } else {
    // Singular R (a member is a combination of others): V √Λ, with the rounding negatives at 0.
    m = eigen.eigenvectors() * eigen.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
  }
  for (std::size_t i = 0; i < m_; ++i) {
    for (std::size_t j = 0; j < m_; ++j) factor_[i * m_ + j] = m(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
  }
}

void GaussianCopula::correlate(std::span<double> z) const {
  const auto& idx = members();
  std::vector<double> zin(m_);  // once per sample, beside a whole model evaluation
  for (std::size_t k = 0; k < m_; ++k) zin[k] = z[idx[k]];
  for (std::size_t i = 0; i < m_; ++i) {
    double y = 0.0;
    for (std::size_t j = 0; j < m_; ++j) y += factor_[i * m_ + j] * zin[j];
    z[idx[i]] = y;
  }
}

double GaussianCopula::kendall_tau(std::size_t a, std::size_t b) const {
  return 2.0 / std::numbers::pi * std::asin(r_[a * m_ + b]);
}

ArchimedeanCopula::ArchimedeanCopula(ArchimedeanFamily family, std::size_t first, std::size_t second, double theta)
    : Copula({first, second}), family_(family), theta_(theta) {
  const bool ok = family == ArchimedeanFamily::clayton  ? theta > 0.0
                  : family == ArchimedeanFamily::gumbel ? theta >= 1.0
                                                        : theta != 0.0;
  if (!ok || !std::isfinite(theta)) throw std::invalid_argument("theta out of the family's range");
}

// The CDFs and conditional CDFs below are evaluated in logarithms, factored so that nothing
// cancels for strong dependence (θ = 50: u^−θ beyond 1e308, e^−θu all but 1 − 1): they are the
// oracle the conditional quantiles are tested against.
double ArchimedeanCopula::cdf(double u, double v) const {
  switch (family_) {
    case ArchimedeanFamily::clayton:
      // (u^−θ + v^−θ − 1)^(−1/θ), with L = log(u^−θ + v^−θ) ≥ log 2.
      return std::exp(-log_expm1(log_sum_exp(-theta_ * std::log(u), -theta_ * std::log(v))) / theta_);
    case ArchimedeanFamily::gumbel: {
      const double x = -std::log(u), y = -std::log(v), hi = std::max(x, y), lo = std::min(x, y);
      return std::exp(-hi * std::exp(std::log1p(std::exp(theta_ * std::log(lo / hi))) / theta_));
    }
    case ArchimedeanFamily::frank: return frank_cdf(u, v, theta_);
  }
  return 0.0;
}

double ArchimedeanCopula::conditional_cdf(double v, double u) const {
  switch (family_) {
    case ArchimedeanFamily::clayton: {
      const double l = log_expm1(log_sum_exp(-theta_ * std::log(u), -theta_ * std::log(v)));
      return std::exp(-(theta_ + 1.0) * std::log(u) - (1.0 / theta_ + 1.0) * l);
    }
    case ArchimedeanFamily::gumbel: {
      // C(v|u) = exp((x − s) + (θ − 1) log(x/s)), s = (x^θ + y^θ)^(1/θ).
      const double x = -std::log(u), y = -std::log(v), hi = std::max(x, y), lo = std::min(x, y);
      const double s = hi * std::exp(std::log1p(std::exp(theta_ * std::log(lo / hi))) / theta_);
      return std::exp((x - s) + (theta_ - 1.0) * std::log(x / s));
    }
    case ArchimedeanFamily::frank: return frank_conditional_cdf(v, u, theta_);
  }
  return 0.0;
}

double ArchimedeanCopula::conditional_quantile(double p, double u) const {
  p = clamp_probability(p);
  u = clamp_probability(u);
  double v = 0.0;
  switch (family_) {
    case ArchimedeanFamily::clayton: v = clayton_conditional_quantile(p, u, theta_); break;
    case ArchimedeanFamily::gumbel: v = theta_ == 1.0 ? p : gumbel_conditional_quantile(p, u, theta_); break;
    case ArchimedeanFamily::frank: v = frank_conditional_quantile(p, u, theta_); break;
  }
  return clamp_probability(v);
}

void ArchimedeanCopula::correlate(std::span<double> z) const {
  const auto& idx = members();
  const double u = gsl_cdf_ugaussian_P(z[idx[0]]);
  const double v = conditional_quantile(gsl_cdf_ugaussian_P(z[idx[1]]), u);
  z[idx[1]] = gsl_cdf_ugaussian_Pinv(v);
}

double ArchimedeanCopula::kendall_tau(std::size_t a, std::size_t b) const {
  return a == b ? 1.0 : archimedean_kendall_tau(family_, theta_);
}

double archimedean_kendall_tau(ArchimedeanFamily family, double theta) {
  switch (family) {
    case ArchimedeanFamily::clayton: return theta / (theta + 2.0);
    case ArchimedeanFamily::gumbel: return 1.0 - 1.0 / theta;
    case ArchimedeanFamily::frank:
      // Near 0 the closed form cancels; its series τ = θ/9 − θ³/900 + … is exact to 1e-12 there.
      if (std::abs(theta) < 1e-3) return theta / 9.0 - theta * theta * theta / 900.0;
      return 1.0 - 4.0 / theta * (1.0 - debye1(theta));
  }
  return 0.0;
}

double archimedean_theta(ArchimedeanFamily family, double tau) {
  switch (family) {
    case ArchimedeanFamily::clayton: return 2.0 * tau / (1.0 - tau);
    case ArchimedeanFamily::gumbel: return 1.0 / (1.0 - tau);
    case ArchimedeanFamily::frank: {
      // τ(θ) rises monotonically from −1 to 1; |θ| ≈ 4/(1 − |τ|) for strong dependence.
      const double sign = tau < 0.0 ? -1.0 : 1.0, target = std::abs(tau);
      double lo = 0.0, hi = 4.0 / (1.0 - target) + 10.0;
      for (int it = 0; it < 200 && hi - lo > 1e-14 * hi; ++it) {
        const double mid = 0.5 * (lo + hi);
        (archimedean_kendall_tau(family, mid) < target ? lo : hi) = mid;
      }
      return sign * 0.5 * (lo + hi);
    }
  }
  return 0.0;
}

ArchimedeanFamily archimedean_family(const std::string& name) {
  if (name == "clayton") return ArchimedeanFamily::clayton;
  if (name == "gumbel") return ArchimedeanFamily::gumbel;
  if (name == "frank") return ArchimedeanFamily::frank;
  throw std::invalid_argument("unknown Archimedean copula '" + name + "'");
}

double gaussian_rho_from_kendall(double tau) { return std::sin(std::numbers::pi * tau / 2.0); }
double gaussian_rho_from_spearman(double rho_s) { return 2.0 * std::sin(std::numbers::pi * rho_s / 6.0); }

}  // namespace rdea::uq
