#pragma once
/// The plain study: every sample of its sampler through the runner (uq/run/runner.hpp), and its
/// summary table. It claims every study no other driver claims. The convergence driver is the
/// same run with /convergence's batch-wise stop rule (the runner applies it).

#include "uq/core/driver.hpp"
#include "uq/run/runner.hpp"

namespace rdea::uq {

/// A runner's result as a driver's outcome (its end, pending count and summary).
StudyOutcome outcome_of(const RunResult& result);
/// The summary table of one study run (also the MPI executor's, apps/cli.cpp).
void print_run(const RunResult& result);

class PlainDriver : public StudyDriver {
 public:
  [[nodiscard]] std::string_view kind() const override { return "plain"; }
  [[nodiscard]] std::string_view section() const override { return ""; }
  [[nodiscard]] bool claims(const nlohmann::json&) const override { return true; }
  [[nodiscard]] std::string describe(const Study& study) const override;
  int estimate(Study& study) const override;
  StudyOutcome run(Study& study, const RunOptions& options) const override;
};

class ConvergenceDriver : public PlainDriver {
 public:
  [[nodiscard]] std::string_view kind() const override { return "convergence"; }
  [[nodiscard]] std::string_view section() const override { return "convergence"; }
  [[nodiscard]] bool claims(const nlohmann::json& resolved) const override { return StudyDriver::claims(resolved); }
  [[nodiscard]] std::vector<SectionDoc> sections() const override;
  void resolve(nlohmann::json& resolved, const Registry& registry, const ResolveContext& context,
               const StudyOverrides& overrides, Diagnostics& diagnostics) const override;
  void check_built(const Study& study, Diagnostics& diagnostics) const override;
};

}  // namespace rdea::uq
