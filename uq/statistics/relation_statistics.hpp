#pragma once
/// Statistics that relate variables of a study (outputs and parameters): correlation matrices
/// and linear regression, with confidence intervals (docs/theory.md).

#include <string>
#include <vector>

#include "uq/core/registry.hpp"
#include "uq/core/statistic.hpp"

namespace rdea::uq {

/// Pearson and Spearman (rank) correlation of each pair of variables over the samples where both
/// are known, with Fisher-z intervals: tanh(atanh(r) ± z_{1−α/2} / √(n − 3)) (for Spearman with the
/// Fieller–Hartley–Pearson variance 1.06/(n − 3)).
class CorrelationStatistic final : public Statistic {
 public:
  CorrelationStatistic(std::vector<std::string> variables, double level) : variables_(std::move(variables)), level_(level) {}
  static ComponentInfo info();
  [[nodiscard]] nlohmann::json compute(std::span<const double>) const override { return nlohmann::json::object(); }
  [[nodiscard]] bool per_output() const override { return false; }
  [[nodiscard]] std::vector<std::string> variables() const override { return variables_; }
  [[nodiscard]] std::string relation_key() const override { return "correlation"; }
  /// At most kMaxPairs pairs (docs/study-reference.md): every pair is a Pearson and a Spearman
  /// block of summary.json, ~0.4 KB together — 1,500 variables gave 1.1e6 pairs, 2.8 GB in memory
  /// and a 417 MB summary.json.
  static constexpr std::size_t kMaxPairs = 50000;
  [[nodiscard]] std::string size_problem(std::size_t n_variables) const override;
  [[nodiscard]] nlohmann::json compute_variables(
      const std::vector<std::pair<std::string, std::vector<double>>>& columns) const override;

 private:
  std::vector<std::string> variables_;  ///< empty: every output and parameter
  double level_;
};

/// Least-squares line y = intercept + slope·x with standard errors, Student-t intervals of both
/// coefficients and R² (e.g. UCS against the strain at UCS, the paper's Fig. 4).
class RegressionStatistic final : public Statistic {
 public:
  RegressionStatistic(std::string x, std::string y, double level) : x_(std::move(x)), y_(std::move(y)), level_(level) {}
  static ComponentInfo info();
  [[nodiscard]] nlohmann::json compute(std::span<const double>) const override { return nlohmann::json::object(); }
  [[nodiscard]] bool per_output() const override { return false; }
  [[nodiscard]] std::vector<std::string> variables() const override { return {x_, y_}; }
  [[nodiscard]] std::string relation_key() const override { return "regression_" + y_ + "_on_" + x_; }
  [[nodiscard]] nlohmann::json compute_variables(
      const std::vector<std::pair<std::string, std::vector<double>>>& columns) const override;

 private:
  std::string x_, y_;
  double level_;
};

}  // namespace rdea::uq
