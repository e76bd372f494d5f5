#pragma once
/// The multi-fidelity study: MFMC or MLMC over levels of one model (uq/multifidelity/multifidelity.hpp), each
/// run a whole study in DIR/level_K, and the table of the estimates beside the finest level's own.

#include "uq/core/driver.hpp"

namespace rdea::uq {

class MultifidelityDriver : public StudyDriver {
 public:
  [[nodiscard]] std::string_view kind() const override { return "multifidelity"; }
  [[nodiscard]] std::string_view section() const override { return "multifidelity"; }
  [[nodiscard]] std::vector<SectionDoc> sections() const override;
  void resolve(nlohmann::json& resolved, const Registry& registry, const ResolveContext& context,
               const StudyOverrides& overrides, Diagnostics& diagnostics) const override;
  [[nodiscard]] std::string refuse(const CommandLine& command) const override;
  [[nodiscard]] std::string describe(const Study& study) const override;
  /// The pilot, run by run: the counts after it follow from what it measures.
  int estimate(Study& study) const override;
  StudyOutcome run(Study& study, const RunOptions& options) const override;
};

}  // namespace rdea::uq
