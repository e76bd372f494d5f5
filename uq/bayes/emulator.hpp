#pragma once
/// What the Bayesian calibration evaluates instead of the model: a regression of one design
/// quantity (an output's mean or log std, or a pair's Fisher z) over the parameters scaled to
/// [0, 1]^d, with the variance of its prediction. Kriging (uq/metamodels/gaussian_process.hpp) or a
/// sparse polynomial chaos (uq/metamodels/sparse_chaos.hpp), chosen by /bayesian/emulator.

#include <memory>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include "uq/metamodels/gaussian_process.hpp"

namespace rdea::uq::bayes {

class Emulator {
 public:
  virtual ~Emulator() = default;
  /// Mean and variance of the latent function at x (d values in [0, 1]).
  [[nodiscard]] virtual GaussianProcess::Prediction predict(const Eigen::VectorXd& x) const = 0;
  [[nodiscard]] virtual double loo_q2() const = 0;
  [[nodiscard]] virtual nlohmann::json to_json() const = 0;
};

enum class EmulatorKind { kriging, pce };

struct EmulatorOptions {
  EmulatorKind kind = EmulatorKind::kriging;
  GpOptions gp;            ///< kriging's
  int pce_max_degree = 6;  ///< the sparse chaos's highest total degree
};

/// Fits the chosen emulator to y at x (n × d in [0, 1]) with y's known noise variances. The PCE's
/// prediction variance is its own error, one value everywhere: the leave-one-out mean squared
/// residual less the mean noise variance (what the noise explains), floored at 0.
std::unique_ptr<Emulator> fit_emulator(const Eigen::MatrixXd& x, const Eigen::VectorXd& y,
                                       const Eigen::VectorXd& noise_var, const EmulatorOptions& options);

}  // namespace rdea::uq::bayes
