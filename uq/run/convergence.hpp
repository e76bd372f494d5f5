#pragma once
/// Convergence control: a study stops once the confidence-interval half-width of chosen
/// statistics is below a tolerance, checked after batches of samples in index order (so the
/// answer does not depend on threads or resumption). The sampler's sample count is the budget.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "uq/store/journal.hpp"
#include "uq/core/params.hpp"

namespace rdea::uq {

struct ConvergenceTarget {
  std::string output;       ///< a scalar output
  std::string statistic;    ///< "mean" or "percentile"
  double level = 50.0;      ///< percentile level [%] for "percentile"
  double half_width = 0.0;  ///< tolerance on the CI half-width
  bool relative = true;     ///< tolerance relative to |estimate|
  std::string control;      ///< "mean" only: a scalar output with a known expectation (empty: none)
  double control_mean = 0.0;  ///< its exact expectation
};

struct ConvergenceSettings {
  std::vector<ConvergenceTarget> targets;  ///< empty: no convergence control
  std::size_t min_samples = 0;
  std::size_t batch = 0;
  double confidence = 0.95;
  [[nodiscard]] bool enabled() const { return !targets.empty(); }
};

const ParamDecl& convergence_decl();
const ParamDecl& convergence_target_decl();

/// Settings from a resolved /convergence section (absent or null: disabled).
ConvergenceSettings convergence_settings(const nlohmann::json& resolved_study);

/// Checks the targets on the done samples with index < boundary: one trace entry
/// {"n": boundary, "targets": [{output, statistic, estimate, half_width, tolerance, met}], "met": bool}.
nlohmann::json check_convergence(const ConvergenceSettings& settings, const std::vector<std::string>& scalar_outputs,
                                 const std::vector<SampleRecord>& records, std::size_t boundary);

}  // namespace rdea::uq
