#pragma once
/// The sweep: one whole study per design point of /sweep (uq/sweep/sweep.hpp), each in DIR/point_KKK,
/// and the table of every output over the points.

#include "uq/core/driver.hpp"
#include "uq/sweep/sweep.hpp"

namespace rdea::uq {

/// The sweep's table: each output's mean, std and cov per design point (also under MPI).
void print_sweep(const SweepResult& swept);

class SweepDriver : public StudyDriver {
 public:
  [[nodiscard]] std::string_view kind() const override { return "sweep"; }
  [[nodiscard]] std::string_view section() const override { return "sweep"; }
  [[nodiscard]] std::vector<SectionDoc> sections() const override;
  /// A /sweep without parameters is a plain study.
  [[nodiscard]] bool claims(const nlohmann::json& resolved) const override;
  void resolve(nlohmann::json& resolved, const Registry& registry, const ResolveContext& context,
               const StudyOverrides& overrides, Diagnostics& diagnostics) const override;
  [[nodiscard]] std::string refuse(const CommandLine& command) const override;
  [[nodiscard]] std::string describe(const Study& study) const override;
  int estimate(Study& study) const override;
  StudyOutcome run(Study& study, const RunOptions& options) const override;
};

}  // namespace rdea::uq
