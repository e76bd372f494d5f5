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

#include "uq/core/registry.hpp"
#include "uq/core/statistic.hpp"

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
  double control_sample_mean = NAN;  ///< x̄
  bool control_varies = true;        ///< false: S_xx = 0, the plain mean is returned
  /// y is an exact linear function of x (|r| = 1 to 1e-12 in SSE / S_yy, e.g. the control is the
  /// output itself): the regression would return the line's value at the typed control_mean with a
  /// zero-width interval, an estimate the samples do not measure; the plain mean is returned instead.
  bool degenerate = false;
  /// How far control_mean lies from the control's sample mean, in standard errors s_x / √n
  /// (NaN below 2 samples; ±∞ for a control that does not vary away from control_mean).
  double control_z = NAN;
  /// control_mean is implausible against the sample: |control_z| above the Student-t quantile of
  /// two-sided probability 1e-6 with n − 1 degrees of freedom (≈ 4.9 at large n).
  bool control_mean_implausible = false;
};

/// What is wrong with an estimate, for the tables and summary.json ("" when nothing is):
/// a degenerate regression, a control that does not vary, an implausible control_mean.
std::string control_variate_warning(const ControlVariateEstimate& e, double control_mean);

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
