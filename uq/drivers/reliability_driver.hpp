#pragma once
/// The reliability study kind (uq/reliability/reliability.hpp): P(failure) of a study's output by
/// subset simulation, FORM/SORM or importance sampling, run by `rdea run`, each batch of
/// evaluations a whole study in DIR/<batch>, and the table of the estimate.

#include "uq/core/driver.hpp"

namespace rdea::uq {

class ReliabilityDriver : public StudyDriver {
 public:
  [[nodiscard]] std::string_view kind() const override { return "reliability"; }
  [[nodiscard]] std::string_view section() const override { return "reliability"; }
  [[nodiscard]] std::vector<SectionDoc> sections() const override;
  void resolve(nlohmann::json& resolved, const Registry& registry, const ResolveContext& context,
               const StudyOverrides& overrides, Diagnostics& diagnostics) const override;
  void check_built(const Study& study, Diagnostics& diagnostics) const override;
  [[nodiscard]] std::string refuse(const CommandLine& command) const override;
  [[nodiscard]] std::string describe(const Study& study) const override;
  int estimate(Study& study) const override;
  StudyOutcome run(Study& study, const RunOptions& options) const override;
  [[nodiscard]] std::string_view figures_script() const override { return "plot_reliability.py"; }
};

}  // namespace rdea::uq
