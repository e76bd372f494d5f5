#pragma once
/// The Bayesian calibration, run by `rdea calibrate`: the posterior of free parameters of a study
/// given measured values of its outputs (uq/bayes/bayesian.hpp), one sweep of whole studies per round of
/// design in DIR/round_R, and the table of the posterior and its predictive check.

#include "uq/core/driver.hpp"

namespace rdea::uq {

class BayesianDriver : public StudyDriver {
 public:
  [[nodiscard]] std::string_view kind() const override { return "bayesian calibration"; }
  [[nodiscard]] std::string_view section() const override { return "bayesian"; }
  [[nodiscard]] std::string_view command() const override { return "calibrate"; }
  [[nodiscard]] std::vector<SectionDoc> sections() const override;
  void resolve(nlohmann::json& resolved, const Registry& registry, const ResolveContext& context,
               const StudyOverrides& overrides, Diagnostics& diagnostics) const override;
  void check_built(const Study& study, Diagnostics& diagnostics) const override;
  [[nodiscard]] std::string refuse(const CommandLine& command) const override;
  [[nodiscard]] std::string describe(const Study& study) const override;
  StudyOutcome run(Study& study, const RunOptions& options) const override;
  [[nodiscard]] std::string_view figures_script() const override { return "plot_bayesian.py"; }
};

}  // namespace rdea::uq
