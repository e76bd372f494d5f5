#pragma once
/// Control-variate estimate of a mean: E[y] from samples of (x, y) where E[x] = μ is known
/// exactly (e.g. the spatial mean of a random field whose marginal mean is given). The
/// regression estimator ŷ = ȳ − b (x̄ − μ), b = S_xy / S_xx, is the least-squares line's value at
/// x = μ; its standard error s √(1/n + (x̄ − μ)²/S_xx), s² = SSE/(n − 2), with a Student-t interval
/// of n − 2 degrees of freedom (docs/theory.md, "Control variates"). It cuts the variance of the
/// plain mean by about 1/(1 − r²), r the correlation of x and y.

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "uq/registry.hpp"
#include "uq/statistic.hpp"

namespace rdea::uq {

struct ControlVariateEstimate {
  std::size_t n = 0;
  double plain_mean = 0.0;           ///< ȳ
  double plain_half_width = 0.0;     ///< t_{n−1} s_y / √n (INFINITY below 2 samples)
  double estimate = 0.0;             ///< ŷ (ȳ when the control does not vary)
  double se = 0.0;                   ///< standard error of ŷ
  double half_width = 0.0;           ///< t × se (INFINITY below 3 samples)
  double slope = 0.0;                ///< b
  double correlation = 0.0;          ///< r(x, y) (0 when either does not vary)
  bool control_varies = true;        ///< false: S_xx = 0, the plain mean is returned
};

/// Pairs where both x and y are known (not NaN) only. `level`: confidence of the intervals.
ControlVariateEstimate control_variate_mean(std::span<const double> x, std::span<const double> y, double control_mean,
                                            double level);

/// The statistic: {"type": "control_variate", "outputs": [y, ...], "control": x, "control_mean": μ}.
class ControlVariateStatistic final : public Statistic {
 public:
  ControlVariateStatistic(std::vector<std::string> outputs, std::string control, double control_mean, double level)
      : outputs_(std::move(outputs)), control_(std::move(control)), control_mean_(control_mean), level_(level) {}
  static ComponentInfo info();
  [[nodiscard]] nlohmann::json compute(std::span<const double>) const override { return nlohmann::json::object(); }
  [[nodiscard]] bool per_output() const override { return false; }
  [[nodiscard]] std::vector<std::string> variables() const override;
  [[nodiscard]] std::string relation_key() const override { return "control_variate_" + control_; }
  [[nodiscard]] nlohmann::json compute_variables(
      const std::vector<std::pair<std::string, std::vector<double>>>& columns) const override;

 private:
  std::vector<std::string> outputs_;
  std::string control_;
  double control_mean_, level_;
};

}  // namespace rdea::uq
