#include "uq/metamodels/gaussian_process.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlopt.hpp>

namespace rdea::uq::bayes {

namespace {

using Eigen::Index;

// A micro-scale nugget, 1e-10 σ_f², in the latent covariance at zero distance: it conditions K (a
// smooth response makes long length scales, and the Matérn matrix nearly singular) without
// smoothing the data, as measurement noise would: at a datum the mean still reproduces y.
constexpr double kGpJitter = 1e-10;
constexpr double kGpBad = 1e10;  // −REML at a trial point whose covariance has no Cholesky factor
constexpr double kGpLog2Pi = 1.8378770664093453;
// The search box in log space: lengths in unit-cube units, σ_f² and τ² in standardised-y units.
// 0.01 is finer than any design a calibration affords; 20 is a flat direction (the trend takes it).
const double kGpLogLenLo = std::log(0.01), kGpLogLenHi = std::log(20.0);
const double kGpLogSf2Lo = std::log(1e-3), kGpLogSf2Hi = std::log(1e3);
const double kGpLogTau2Lo = std::log(1e-8), kGpLogTau2Hi = std::log(1.0);

/// Matérn 5/2 correlation at scaled distance r: (1 + √5 r + 5r²/3) exp(−√5 r).
double gp_matern52(double r) {
  const double s = std::sqrt(5.0) * r;
  return (1.0 + s + s * s / 3.0) * std::exp(-s);
}

/// The latent correlation: Matérn 5/2 plus the micro-scale nugget where the points coincide.
double gp_correlation(double r) { return r > 0.0 ? gp_matern52(r) : 1.0 + kGpJitter; }

/// Scaled distance √Σ((a_k − b_k)/ℓ_k)² between row i of x and the point b.
double gp_distance(const Eigen::MatrixXd& x, Index i, const Eigen::VectorXd& b,
                   const Eigen::VectorXd& inv_len) {
  double r2 = 0.0;
  for (Index k = 0; k < x.cols(); ++k) {
    const double t = (x(i, k) - b(k)) * inv_len(k);
    r2 += t * t;
  }
  return std::sqrt(r2);
}

struct GpProblem {
  const Eigen::MatrixXd& x;
  Eigen::VectorXd z;  // standardised y
  Eigen::VectorXd s;  // known noise variances, standardised
  Eigen::MatrixXd h;  // n×p trend basis
};

/// Everything the restricted likelihood and the predictor need at one θ = (log ℓ, log σ_f², log τ²).
struct GpFactors {
  Eigen::MatrixXd l;         // K = L Lᵀ
  Eigen::MatrixXd w;         // L⁻¹H
  Eigen::MatrixXd la;        // HᵀK⁻¹H = La Laᵀ
  Eigen::VectorXd beta, wr;  // GLS coefficients, whitened residual L⁻¹(z − Hβ)
  double log_lik = 0;
};

/// Factorises at θ; false where a Cholesky factor fails or a value is not finite.
bool gp_factorise(const GpProblem& p, const Eigen::VectorXd& theta, GpFactors& f) {
  const Index n = p.z.size(), d = p.x.cols(), q = p.h.cols();
  const Eigen::VectorXd inv_len = (-theta.head(d)).array().exp();
  const double sf2 = std::exp(theta(d)), tau2 = std::exp(theta(d + 1));
  Eigen::MatrixXd k(n, n);
  Eigen::VectorXd xi(d);
  for (Index i = 0; i < n; ++i) {
    xi = p.x.row(i).transpose();
    for (Index j = 0; j < i; ++j) k(i, j) = sf2 * gp_correlation(gp_distance(p.x, j, xi, inv_len));
    k(i, i) = sf2 * gp_correlation(0.0) + p.s(i) + tau2;
  }
  const Eigen::LLT<Eigen::MatrixXd> llt(k);  // reads the lower triangle only
  if (llt.info() != Eigen::Success) return false;
  f.l = llt.matrixL();
  f.w = f.l.triangularView<Eigen::Lower>().solve(p.h);
  const Eigen::VectorXd wz = f.l.triangularView<Eigen::Lower>().solve(p.z);
  const Eigen::LLT<Eigen::MatrixXd> lla(f.w.transpose() * f.w);
  if (lla.info() != Eigen::Success) return false;
  f.la = lla.matrixL();
  f.beta = lla.solve(f.w.transpose() * wz);
  f.wr = wz - f.w * f.beta;
  const double log_det_k = 2.0 * f.l.diagonal().array().log().sum();
  const double log_det_a = 2.0 * f.la.diagonal().array().log().sum();
  // Restricted log likelihood (Harville 1974), without its θ-free ½ log|HᵀH|.
  f.log_lik = -0.5 * f.wr.squaredNorm() - 0.5 * log_det_k - 0.5 * log_det_a -
              0.5 * static_cast<double>(n - q) * kGpLog2Pi;
  return std::isfinite(f.log_lik) && f.beta.allFinite();
}

struct GpSearch {
  const GpProblem* problem;
  GpFactors scratch;
  Eigen::VectorXd best_theta;
  double best = -kGpBad;
};

double gp_objective(const std::vector<double>& theta, std::vector<double>& /*grad*/, void* data) {
  auto& s = *static_cast<GpSearch*>(data);
  const Eigen::VectorXd t = Eigen::Map<const Eigen::VectorXd>(theta.data(), static_cast<Index>(theta.size()));
  if (!gp_factorise(*s.problem, t, s.scratch)) return kGpBad;
  if (s.scratch.log_lik > s.best) {  // kept here: a search that ends in an NLopt exception loses nothing
    s.best = s.scratch.log_lik;
    s.best_theta = t;
  }
  return -s.scratch.log_lik;
}

/// A uniform double in [0, 1) from the top 53 bits: the same stream under every standard library.
double gp_uniform(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

void gp_check_input(const Eigen::MatrixXd& x, const Eigen::VectorXd& y, const Eigen::VectorXd& noise_var,
                    const GpOptions& options) {
  const auto fail = [](const std::string& what) {
    throw std::invalid_argument("GaussianProcess::fit: " + what);
  };
  if (x.rows() != y.size() || noise_var.size() != y.size())
    fail("x has " + std::to_string(x.rows()) + " rows, y " + std::to_string(y.size()) +
         " values and noise_var " + std::to_string(noise_var.size()) + "; they must agree");
  if (y.size() < 3) fail("needs at least 3 points, got " + std::to_string(y.size()));
  if (x.cols() < 1) fail("x has no columns (inputs)");
  if (!x.allFinite() || !y.allFinite() || !noise_var.allFinite()) fail("x, y and noise_var must be finite");
  if ((noise_var.array() < 0.0).any()) fail("noise_var must be >= 0");
  if (options.restarts < 1) fail("restarts must be >= 1");
}

/// The trend's basis H: a constant, or a linear trend where there are enough points beyond its
/// d + 1 coefficients for the kernel's d + 2 and the design spans every input (else HᵀK⁻¹H is singular).
Eigen::MatrixXd gp_trend_basis(const Eigen::MatrixXd& x, const GpOptions& options) {
  const Index n = x.rows(), d = x.cols();
  if (options.linear_trend && n >= 2 * (d + 1) + 2) {
    Eigen::MatrixXd hl(n, d + 1);
    hl << Eigen::VectorXd::Ones(n), x;
    if (Eigen::ColPivHouseholderQR<Eigen::MatrixXd>(hl).rank() == d + 1) return hl;
  }
  return Eigen::MatrixXd::Ones(n, 1);
}

/// REML: the log lengths, log σ_f² and log τ² maximising the restricted likelihood, by BOBYQA from
/// the box's centre and options.restarts − 1 uniform starts in it.
Eigen::VectorXd gp_reml_search(const GpProblem& problem, Index d, const GpOptions& options) {
  const Index dims = d + 2;
  std::vector<double> lo(static_cast<std::size_t>(dims), kGpLogLenLo),
      hi(static_cast<std::size_t>(dims), kGpLogLenHi);
  lo[static_cast<std::size_t>(d)] = kGpLogSf2Lo;
  hi[static_cast<std::size_t>(d)] = kGpLogSf2Hi;
  lo[static_cast<std::size_t>(d + 1)] = kGpLogTau2Lo;
  hi[static_cast<std::size_t>(d + 1)] = kGpLogTau2Hi;
  GpSearch search{&problem, {}, {}, -kGpBad};
  std::mt19937_64 rng(options.seed);
  for (std::size_t start = 0; start < options.restarts; ++start) {
    std::vector<double> theta(static_cast<std::size_t>(dims));
    for (std::size_t k = 0; k < theta.size(); ++k) {
      // The first start is the box's centre; the others are uniform over it (log space).
      const double u = start == 0 ? 0.5 : gp_uniform(rng);
      theta[k] = lo[k] + u * (hi[k] - lo[k]);
    }
    nlopt::opt opt(nlopt::LN_BOBYQA, static_cast<unsigned>(dims));
    opt.set_lower_bounds(lo);
    opt.set_upper_bounds(hi);
    opt.set_initial_step(1.0);  // e-fold in every log parameter
    opt.set_xtol_abs(1e-4);     // relative 1e-4 in ℓ, σ_f², τ²: far below their uncertainty
    opt.set_ftol_abs(1e-7);
    opt.set_maxeval(static_cast<int>(200 * dims));
    opt.set_min_objective(gp_objective, &search);
    double value = 0.0;
    try {
      opt.optimize(theta, value);
    } catch (const nlopt::roundoff_limited&) {
      // the best point so far is in `search`
    } catch (const std::runtime_error&) {
      // NLopt's generic failure; likewise
    }
  }
  if (search.best_theta.size() == 0)
    throw std::runtime_error("GaussianProcess::fit: no hyperparameters gave a positive-definite covariance");
  return search.best_theta;
}

struct GpLeaveOneOut {
  Eigen::VectorXd mean, variance;
  double q2 = 0.0;
};

GpLeaveOneOut gp_leave_one_out(const GpFactors& f, const GpProblem& problem, const Eigen::VectorXd& y,
                               const Eigen::VectorXd& gamma, double tau2, double y_mean, double y_scale) {
  const Index n = y.size();
  GpLeaveOneOut loo;
  // Leave-one-out through P = K⁻¹ − G A⁻¹ Gᵀ, G = K⁻¹H: diag(K⁻¹) from the columns of L⁻¹,
  // diag(G A⁻¹ Gᵀ) from those of La⁻¹Gᵀ. O(n³), once.
  const Eigen::MatrixXd l_inv = f.l.triangularView<Eigen::Lower>().solve(Eigen::MatrixXd::Identity(n, n));
  const Eigen::MatrixXd g = f.l.transpose().triangularView<Eigen::Upper>().solve(f.w);
  const Eigen::MatrixXd m = f.la.triangularView<Eigen::Lower>().solve(g.transpose());
  loo.mean.resize(n);
  loo.variance.resize(n);
  double ss_loo = 0.0, ss_tot = 0.0;
  for (Index i = 0; i < n; ++i) {
    const double p_ii = l_inv.col(i).squaredNorm() - m.col(i).squaredNorm();
    if (!(p_ii > 0.0)) throw std::runtime_error("GaussianProcess::fit: leave-one-out precision not positive");
    const double noise = problem.s(i) + tau2;
    loo.mean(i) = y_mean + y_scale * (problem.z(i) - gamma(i) / p_ii);
    loo.variance(i) = y_scale * y_scale * std::max(0.0, 1.0 / p_ii - noise);
    ss_loo += (y(i) - loo.mean(i)) * (y(i) - loo.mean(i));
    ss_tot += (y(i) - y_mean) * (y(i) - y_mean);
  }
  loo.q2 = 1.0 - ss_loo / ss_tot;
  return loo;
}

}  // namespace

GaussianProcess GaussianProcess::fit(const Eigen::MatrixXd& x, const Eigen::VectorXd& y,
                                     const Eigen::VectorXd& noise_var, const GpOptions& options) {
  gp_check_input(x, y, noise_var, options);
  const Index n = y.size(), d = x.cols();
  GaussianProcess gp;
  gp.x_ = x;
  if ((y.array() == y(0)).all()) {  // exactly constant: no scale to standardise by
    gp.constant_ = true;
    gp.y_mean_ = y(0);
    gp.lengths_ = Eigen::VectorXd::Zero(d);
    gp.loo_mean_ = y;
    gp.loo_variance_ = Eigen::VectorXd::Zero(n);
    return gp;
  }
  gp.y_mean_ = y.mean();
  gp.y_scale_ = std::sqrt((y.array() - gp.y_mean_).square().sum() / static_cast<double>(n - 1));
  const Eigen::MatrixXd h = gp_trend_basis(x, options);
  gp.linear_ = h.cols() > 1;
  GpProblem problem{x, (y.array() - gp.y_mean_) / gp.y_scale_, noise_var / (gp.y_scale_ * gp.y_scale_), h};

  const Eigen::VectorXd theta = gp_reml_search(problem, d, options);
  GpFactors f;
  if (!gp_factorise(problem, theta, f))
    throw std::runtime_error("GaussianProcess::fit: the best hyperparameters do not factorise again");
  gp.lengths_ = theta.head(d).array().exp();
  gp.sf2_ = std::exp(theta(d));
  gp.tau2_ = std::exp(theta(d + 1));
  gp.log_lik_ = f.log_lik;
  gp.beta_ = f.beta;
  gp.gamma_ = f.l.transpose().triangularView<Eigen::Upper>().solve(f.wr);  // K⁻¹(z − Hβ)

  const GpLeaveOneOut loo = gp_leave_one_out(f, problem, y, gp.gamma_, gp.tau2_, gp.y_mean_, gp.y_scale_);
  gp.loo_mean_ = loo.mean;
  gp.loo_variance_ = loo.variance;
  gp.q2_ = loo.q2;
  gp.chol_l_ = std::move(f.l);
  gp.w_ = std::move(f.w);
  gp.chol_a_ = std::move(f.la);
  return gp;
}

Eigen::VectorXd GaussianProcess::basis(const Eigen::VectorXd& x) const {
  Eigen::VectorXd h(linear_ ? x.size() + 1 : 1);
  h(0) = 1.0;
  if (linear_) h.tail(x.size()) = x;
  return h;
}

GaussianProcess::Prediction GaussianProcess::predict(const Eigen::VectorXd& x) const {
  if (x.size() != x_.cols())
    throw std::invalid_argument("GaussianProcess::predict: x has " + std::to_string(x.size()) +
                                " values, the fit " + std::to_string(x_.cols()));
  if (constant_) return {y_mean_, 0.0};
  const Index n = x_.rows();
  const Eigen::VectorXd inv_len = lengths_.cwiseInverse();
  Eigen::VectorXd k(n);
  for (Index i = 0; i < n; ++i) k(i) = sf2_ * gp_correlation(gp_distance(x_, i, x, inv_len));
  const Eigen::VectorXd h = basis(x);
  const double mean = h.dot(beta_) + k.dot(gamma_);
  // Universal kriging: σ_f²(1 + jitter) − kᵀK⁻¹k + uᵀ(HᵀK⁻¹H)⁻¹u, u = h − HᵀK⁻¹k (the trend's uncertainty).
  const Eigen::VectorXd v = chol_l_.triangularView<Eigen::Lower>().solve(k);
  const Eigen::VectorXd u = h - w_.transpose() * v;
  const Eigen::VectorXd t = chol_a_.triangularView<Eigen::Lower>().solve(u);
  const double variance = std::max(0.0, sf2_ * gp_correlation(0.0) - v.squaredNorm() + t.squaredNorm());
  return {y_mean_ + y_scale_ * mean, y_scale_ * y_scale_ * variance};
}

double GaussianProcess::predict_mean(const Eigen::VectorXd& x) const {
  if (x.size() != x_.cols())
    throw std::invalid_argument("GaussianProcess::predict_mean: x has " + std::to_string(x.size()) +
                                " values, the fit " + std::to_string(x_.cols()));
  if (constant_) return y_mean_;
  const Index n = x_.rows();
  const Eigen::VectorXd inv_len = lengths_.cwiseInverse();
  double mean = basis(x).dot(beta_);
  for (Index i = 0; i < n; ++i) mean += gamma_(i) * sf2_ * gp_correlation(gp_distance(x_, i, x, inv_len));
  return y_mean_ + y_scale_ * mean;
}

nlohmann::json GaussianProcess::to_json() const {
  nlohmann::json coefficients = nlohmann::json::array();
  if (constant_) {
    coefficients.push_back(y_mean_);
  } else {
    for (Index k = 0; k < beta_.size(); ++k)
      coefficients.push_back(y_scale_ * beta_(k) + (k == 0 ? y_mean_ : 0.0));
  }
  return {{"kernel", "matern52_ard"},
          {"lengths", std::vector<double>(lengths_.data(), lengths_.data() + lengths_.size())},
          {"signal_variance", sf2_ * y_scale_ * y_scale_},
          {"extra_nugget", extra_nugget()},
          {"trend", linear_ ? "linear" : "constant"},
          {"trend_coefficients", coefficients},
          {"likelihood", "restricted"},
          {"log_marginal_likelihood", constant_ ? nlohmann::json(nullptr) : nlohmann::json(log_lik_)},
          {"constant", constant_},
          {"loo_q2", q2_},
          {"n", x_.rows()},
          {"d", x_.cols()}};
}

}  // namespace rdea::uq::bayes
