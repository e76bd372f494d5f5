#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "uq/metamodels/gaussian_process.hpp"

using rdea::uq::bayes::GaussianProcess;

namespace {

/// Radical inverse of i in `base`: the Halton sequence, a space-filling design without a seed.
double gp_halton(int i, int base) {
  double f = 1.0, r = 0.0;
  for (; i > 0; i /= base) {
    f /= base;
    r += f * (i % base);
  }
  return r;
}

/// Points first..first+n−1 of the 2-D Halton sequence (bases 2 and 3), one per row.
Eigen::MatrixXd gp_design(int n, int first = 1) {
  Eigen::MatrixXd x(n, 2);
  for (int i = 0; i < n; ++i) {
    x(i, 0) = gp_halton(first + i, 2);
    x(i, 1) = gp_halton(first + i, 3);
  }
  return x;
}

double gp_smooth(double a, double b) { return std::sin(3.0 * a) + std::cos(2.0 * b); }

Eigen::VectorXd gp_values(const Eigen::MatrixXd& x) {
  Eigen::VectorXd y(x.rows());
  for (Eigen::Index i = 0; i < x.rows(); ++i) y(i) = gp_smooth(x(i, 0), x(i, 1));
  return y;
}

/// 200 held-out points, uniform on the unit square (fixed seed).
Eigen::MatrixXd gp_held_out() {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::MatrixXd x(200, 2);
  for (Eigen::Index i = 0; i < x.rows(); ++i) {
    x(i, 0) = u(rng);
    x(i, 1) = u(rng);
  }
  return x;
}

}  // namespace

TEST_CASE("gaussian process: noise-free fit interpolates and predicts sin(3x) + cos(2y)") {
  const Eigen::MatrixXd x = gp_design(40);
  const Eigen::VectorXd y = gp_values(x);
  const GaussianProcess gp = GaussianProcess::fit(x, y, Eigen::VectorXd::Zero(40));
  // f spans [cos 2, 2] = [−0.416, 2] on the unit square: range 2.416.
  const double range = 2.0 - std::cos(2.0);
  // At a training point the mean misses y only by τ²(K⁻¹r)_i s_y, τ² ≥ 1e-8 (standardised), the
  // jitter being part of the latent covariance: 1e-6 of the range bounds that for |K⁻¹r| ≲ 400.
  for (Eigen::Index i = 0; i < x.rows(); ++i) {
    const GaussianProcess::Prediction p = gp.predict(x.row(i).transpose());
    CHECK(std::abs(p.mean - y(i)) < 1e-6 * range);
    CHECK(p.variance < 1e-6 * range * range);  // no noise: (almost) no uncertainty at a datum
  }
  // Held out: the RMSE within 5 % of the range (the brief's accuracy target for 40 points in 2-D).
  const Eigen::MatrixXd xt = gp_held_out();
  double ss = 0.0;
  for (Eigen::Index i = 0; i < xt.rows(); ++i) {
    const double e = gp.predict(xt.row(i).transpose()).mean - gp_smooth(xt(i, 0), xt(i, 1));
    ss += e * e;
  }
  CHECK(std::sqrt(ss / 200.0) < 0.05 * range);
  // Q² of the closed-form leave-one-out: a smooth function is predicted from the other 39 points.
  CHECK(gp.loo_q2() > 0.95);
  const nlohmann::json j = gp.to_json();
  CHECK(j["trend"] == "linear");  // 40 ≥ 2(d + 1) + 2 = 8
  CHECK(j["lengths"].size() == 2);
  CHECK(j["n"] == 40);
  CHECK(std::isfinite(j["log_marginal_likelihood"].get<double>()));
}

TEST_CASE("gaussian process: the linear trend reproduces y = 3 + 2 x1 - x2 exactly") {
  const Eigen::MatrixXd x = gp_design(12);
  Eigen::VectorXd y(12);
  for (Eigen::Index i = 0; i < 12; ++i) y(i) = 3.0 + 2.0 * x(i, 0) - x(i, 1);
  const GaussianProcess gp = GaussianProcess::fit(x, y, Eigen::VectorXd::Zero(12));
  // y is in the trend's span: the GLS residual is zero up to rounding, so the prediction is the
  // plane itself everywhere, also outside the design; 1e-6 allows rounding through K⁻¹.
  const Eigen::MatrixXd xt = gp_held_out();
  for (Eigen::Index i = 0; i < xt.rows(); ++i) {
    const double truth = 3.0 + 2.0 * xt(i, 0) - xt(i, 1);
    CHECK(gp.predict(xt.row(i).transpose()).mean == doctest::Approx(truth).epsilon(1e-6));
  }
  const Eigen::VectorXd far = Eigen::Vector2d(1.5, -0.5);
  CHECK(gp.predict(far).mean == doctest::Approx(3.0 + 3.0 + 0.5).epsilon(1e-6));
  const nlohmann::json j = gp.to_json();
  CHECK(j["trend_coefficients"][0].get<double>() == doctest::Approx(3.0).epsilon(1e-6));
  CHECK(j["trend_coefficients"][1].get<double>() == doctest::Approx(2.0).epsilon(1e-6));
  CHECK(j["trend_coefficients"][2].get<double>() == doctest::Approx(-1.0).epsilon(1e-6));
}

TEST_CASE("gaussian process: with known noise the leave-one-out residuals are standard") {
  const int n = 60;
  const Eigen::MatrixXd x = gp_design(n);
  Eigen::VectorXd y = gp_values(x), noise(n);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int i = 0; i < n; ++i) {
    const double sd = 0.05 * (1 + i % 3);  // heteroscedastic: 0.05, 0.10, 0.15
    noise(i) = sd * sd;
    y(i) += sd * normal(rng);
  }
  const GaussianProcess gp = GaussianProcess::fit(x, y, noise);
  // (y − μ_loo)/√(var_loo + σ² + τ²) is N(0, 1) if the model is right (τ², the fitted extra
  // nugget, is 3e-9 here: the stated noise is right). The mean of 60 within 4/√60; the variance
  // within [0.6, 1.6]: its sampling sd is √(2/59) = 0.18, and hyperparameters fitted to the same
  // data shift it a little (over noise seeds 1–20 it spans 0.68–1.16).
  double sum = 0.0, sum2 = 0.0;
  for (int i = 0; i < n; ++i) {
    const double r =
        (y(i) - gp.loo_mean()(i)) / std::sqrt(gp.loo_variance()(i) + noise(i) + gp.extra_nugget());
    sum += r;
    sum2 += r * r;
  }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  CHECK(std::abs(mean) < 4.0 / std::sqrt(static_cast<double>(n)));
  CHECK(var > 0.6);
  CHECK(var < 1.6);
  // At a datum the latent function is known better than from its one noisy value alone:
  // Var(f_i | data) ≤ σ_f² σ_i'² / (σ_f² + σ_i'²) < σ_i'² = σ_i² + τ².
  for (int i = 0; i < n; ++i) CHECK(gp.predict(x.row(i).transpose()).variance < noise(i) + gp.extra_nugget());
  // Where the stated noise is right, REML adds no noise beyond the largest stated σ² = 0.0225.
  CHECK(gp.extra_nugget() < 0.0225);
}

TEST_CASE("gaussian process: bad input throws, a constant y gives a constant function") {
  const Eigen::MatrixXd x = gp_design(10);
  const Eigen::VectorXd y = gp_values(x), zero = Eigen::VectorXd::Zero(10);
  CHECK_THROWS_AS(GaussianProcess::fit(x.topRows(2), y.head(2), zero.head(2)), std::invalid_argument);
  CHECK_THROWS_AS(GaussianProcess::fit(x, y.head(9), zero), std::invalid_argument);
  CHECK_THROWS_AS(GaussianProcess::fit(x, y, zero.head(9)), std::invalid_argument);
  Eigen::VectorXd bad_y = y;
  bad_y(3) = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_AS(GaussianProcess::fit(x, bad_y, zero), std::invalid_argument);
  Eigen::MatrixXd bad_x = x;
  bad_x(4, 1) = std::numeric_limits<double>::infinity();
  CHECK_THROWS_AS(GaussianProcess::fit(bad_x, y, zero), std::invalid_argument);
  Eigen::VectorXd bad_noise = zero;
  bad_noise(0) = -1e-3;
  CHECK_THROWS_AS(GaussianProcess::fit(x, y, bad_noise), std::invalid_argument);
  CHECK_THROWS_AS(GaussianProcess::fit(x, y, zero, {0, 1, true}), std::invalid_argument);
  const GaussianProcess gp = GaussianProcess::fit(x, y, zero, {2, 1, true});
  CHECK_THROWS_AS(static_cast<void>(gp.predict(Eigen::VectorXd::Zero(3))), std::invalid_argument);

  const GaussianProcess flat = GaussianProcess::fit(x, Eigen::VectorXd::Constant(10, 2.5), zero);
  const GaussianProcess::Prediction p = flat.predict(Eigen::Vector2d(0.3, 0.9));
  CHECK(p.mean == 2.5);
  CHECK(p.variance == 0.0);
  CHECK(flat.loo_q2() == 1.0);
  CHECK((flat.loo_mean().array() == 2.5).all());
  CHECK(flat.to_json()["constant"] == true);
}
