#pragma once
/// The calibration, run by `rdea calibrate`: free parameters of a study fitted to targets on its
/// output statistics (uq/calibration/calibration.hpp), one whole study per evaluation in DIR/eval_KKK, and
/// the table of the best evaluation's parameters and targets.

#include "uq/core/driver.hpp"

namespace rdea::uq {

class CalibrationDriver : public StudyDriver {
 public:
  [[nodiscard]] std::string_view kind() const override { return "calibration"; }
  [[nodiscard]] std::string_view section() const override { return "calibration"; }
  [[nodiscard]] std::string_view command() const override { return "calibrate"; }
  [[nodiscard]] std::vector<SectionDoc> sections() const override;
  void resolve(nlohmann::json& resolved, const Registry& registry, const ResolveContext& context,
               const StudyOverrides& overrides, Diagnostics& diagnostics) const override;
  [[nodiscard]] std::string refuse(const CommandLine& command) const override;
  [[nodiscard]] std::string describe(const Study& study) const override;
  StudyOutcome run(Study& study, const RunOptions& options) const override;
  [[nodiscard]] std::string_view figures_script() const override { return "plot_calibration.py"; }
};

}  // namespace rdea::uq
