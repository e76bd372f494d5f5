#pragma once
/// Gaussian-process regression (universal kriging) of a scalar output over d scaled inputs: the
/// emulator a Bayesian calibration evaluates instead of the DEM model. Matérn 5/2 kernel with one
/// length scale per input, a linear (or constant) trend estimated by generalised least squares, the
/// caller's known per-point noise variances plus one fitted extra nugget. Hyperparameters maximise
/// the restricted (REML) likelihood. Cannot extrapolate far outside the design: there the
/// prediction returns to the trend with the prior variance.

#include <cstddef>
#include <cstdint>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

namespace rdea::uq::bayes {

struct GpOptions {
  /// Starts of the hyperparameter search (≥ 1): the first at the centre of the box, the rest random.
  std::size_t restarts = 8;
  std::uint64_t seed = 1;  ///< of the random starts (std::mt19937_64)
  /// Trend 1, x_1..x_d where n ≥ 2(d + 1) + 2 and the design spans every input, else a constant.
  bool linear_trend = true;
};

class GaussianProcess {
 public:
  /// x: n×d inputs (the caller scales them to [0,1]^d), y: n values, noise_var: n known noise
  /// variances of y (≥ 0, y's units squared). Throws std::invalid_argument on mismatched sizes,
  /// n < 3, d < 1, non-finite values, negative noise or restarts = 0; std::runtime_error if no
  /// hyperparameters give a positive-definite covariance. A constant y gives a constant function
  /// with zero variance (no fit).
  static GaussianProcess fit(const Eigen::MatrixXd& x, const Eigen::VectorXd& y,
                             const Eigen::VectorXd& noise_var, const GpOptions& options = {});

  /// Of the latent function (not including observation noise), in y's units.
  struct Prediction {
    double mean = 0, variance = 0;
  };

  /// Universal-kriging mean and variance at x (d values; std::invalid_argument otherwise); the
  /// variance includes the trend coefficients' uncertainty. O(n d) + O(n²).
  [[nodiscard]] Prediction predict(const Eigen::VectorXd& x) const;
  /// The mean of predict() alone, O(n d): for Monte Carlo on the emulator (Sobol' indices).
  [[nodiscard]] double predict_mean(const Eigen::VectorXd& x) const;

  /// Closed-form leave-one-out of each training point with the hyperparameters fixed and the trend
  /// re-estimated without the point (Dubrule 1983: residual (P z)_i / P_ii, conditional variance
  /// 1/P_ii with P = K⁻¹ − K⁻¹H(HᵀK⁻¹H)⁻¹HᵀK⁻¹). The variance is of the latent function: add
  /// noise_var_i + extra_nugget() for that of y_i.
  [[nodiscard]] const Eigen::VectorXd& loo_mean() const { return loo_mean_; }
  [[nodiscard]] const Eigen::VectorXd& loo_variance() const { return loo_variance_; }
  /// 1 − Σ(y − μ_loo)² / Σ(y − ȳ)²; 1 for a constant y.
  [[nodiscard]] double loo_q2() const { return q2_; }
  /// The fitted homoscedastic noise variance added to every noise_var_i [y's units squared].
  [[nodiscard]] double extra_nugget() const { return tau2_ * y_scale_ * y_scale_; }

  /// kernel, lengths (unit-cube units), signal_variance and extra_nugget (y's units squared), trend
  /// and trend_coefficients (y's units, intercept first), log_marginal_likelihood (restricted, of
  /// the standardised y), loo_q2, n, d.
  [[nodiscard]] nlohmann::json to_json() const;

 private:
  GaussianProcess() = default;
  [[nodiscard]] Eigen::VectorXd basis(const Eigen::VectorXd& x) const;

  Eigen::MatrixXd x_;                // n×d training inputs
  Eigen::VectorXd lengths_;          // d ARD length scales
  double sf2_ = 0, tau2_ = 0;        // signal variance, extra nugget (standardised y)
  double y_mean_ = 0, y_scale_ = 1;  // y = y_mean_ + y_scale_ z
  bool constant_ = false, linear_ = false;
  Eigen::MatrixXd chol_l_;  // lower Cholesky factor of K (standardised)
  Eigen::MatrixXd w_;       // L⁻¹H
  Eigen::MatrixXd chol_a_;  // lower Cholesky factor of HᵀK⁻¹H
  Eigen::VectorXd beta_;    // GLS trend coefficients (standardised)
  Eigen::VectorXd gamma_;   // K⁻¹(z − Hβ)
  Eigen::VectorXd loo_mean_, loo_variance_;
  double q2_ = 1, log_lik_ = 0;
};

}  // namespace rdea::uq::bayes
