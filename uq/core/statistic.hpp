#pragma once
/// Statistics computed over the successful samples of each scalar output, written to
/// summary.json and results.h5 into that output's entry.

#include <cmath>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace rdea::uq {

class Statistic {
 public:
  virtual ~Statistic() = default;
  /// Blocks to merge into the output's summary entry, e.g. {"moments": {...}}; a block whose key
  /// already holds an object is merged into it (requested percentiles join the base 5/50/95).
  /// `values` are the successful samples of one output, in sample order; may be empty.
  [[nodiscard]] virtual nlohmann::json compute(std::span<const double> values) const = 0;
  /// The same from every sample of the study in index order, NaN where a sample failed or is
  /// pending. Statistics tied to a sampling design (Sobol' indices) override this to see which
  /// rows are incomplete; the default drops the NaNs and calls compute().
  [[nodiscard]] virtual nlohmann::json compute_samples(std::span<const double> by_sample) const;

  /// Statistics that relate several variables (correlation, regression) return false and are
  /// computed once per study by compute_variables() into summary.json's "relations".
  [[nodiscard]] virtual bool per_output() const { return true; }
  /// Names of the outputs or parameters this statistic needs (checked against the model's).
  [[nodiscard]] virtual std::vector<std::string> variables() const { return {}; }
  /// `columns`: every scalar output and parameter by name, one value per sample, NaN where the sample
  /// is not done.
  [[nodiscard]] virtual nlohmann::json compute_variables(
      const std::vector<std::pair<std::string, std::vector<double>>>& columns) const {
    (void)columns;
    return nullptr;
  }
  /// What is wrong with this statistic's size over a study of `n_variables` scalar outputs and
  /// parameters (empty: nothing); checked when the study is built, so validate refuses a statistic
  /// that would exhaust memory after the samples have run.
  [[nodiscard]] virtual std::string size_problem(std::size_t n_variables) const {
    (void)n_variables;
    return {};
  }
  /// Key of this statistic's block in "relations" (its type and variables).
  [[nodiscard]] virtual std::string relation_key() const { return {}; }
};

inline nlohmann::json Statistic::compute_samples(std::span<const double> by_sample) const {
  std::vector<double> values;
  values.reserve(by_sample.size());
  for (const double v : by_sample) {
    if (!std::isnan(v)) values.push_back(v);
  }
  return compute(values);
}

}  // namespace rdea::uq
