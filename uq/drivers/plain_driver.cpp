#include "uq/drivers/plain_driver.hpp"

#include <algorithm>
#include <cstdio>

#include "uq/run/convergence.hpp"
#include "uq/study/copula_section.hpp"
#include "uq/drivers/estimate_report.hpp"
#include "uq/drivers/tables.hpp"
#include "uq/core/registry.hpp"

namespace rdea::uq {

StudyOutcome outcome_of(const RunResult& result) {
  StudyOutcome o;
  o.dir = result.dir;
  o.summary = result.summary;
  o.pending = result.n_pending;
  o.has_results = result.n_done > 0;
  o.end = result.aborted       ? RunEnd::aborted
          : result.interrupted ? RunEnd::interrupted
          : result.n_done == 0 && result.n_samples > 0 ? RunEnd::all_failed
                                                       : RunEnd::finished;
  return o;
}

namespace {

void print_outputs(const nlohmann::json& outputs) {
  const int width = name_width(outputs);  // dem.triaxial's confinement_error_step is the longest
  std::printf("%-*s %-6s %11s %11s %9s %11s %11s %11s %11s %11s\n", width, "output", "unit", "mean", "std", "cov",
              "min", "p5", "p50", "p95", "max");
  for (const auto& [name, entry] : outputs.items()) {
    using P = nlohmann::json::json_pointer;
    const DisplayUnit u = row_unit(entry);  // MPa, GPa, kN, ...: summary.json keeps SI
    const double k = u.scale;
    std::printf("%-*s %-6s %11s %11s %9s %11s %11s %11s %11s %11s\n", width, name.c_str(), u.unit.c_str(),
                cell(entry, P("/mean"), k).c_str(), cell(entry, P("/std"), k).c_str(), cell(entry, P("/cov")).c_str(),
                cell(entry, P("/min"), k).c_str(), cell(entry, P("/percentiles/5"), k).c_str(),
                cell(entry, P("/percentiles/50"), k).c_str(), cell(entry, P("/percentiles/95"), k).c_str(),
                cell(entry, P("/max"), k).c_str());
  }
}

/// The warnings the statistics and the last /convergence check left in the summary (a degenerate
/// or implausible control variate), one line each.
void print_warnings(const nlohmann::json& s) {
  if (s.contains("relations")) {
    for (const auto& [key, relation] : s["relations"].items()) {
      if (!relation.is_object() || !relation.contains("outputs") || !relation["outputs"].is_object()) continue;
      for (const auto& [output, entry] : relation["outputs"].items()) {
        if (entry.is_object() && entry.contains("warning")) {
          std::printf("warning: %s of '%s': %s\n", key.c_str(), output.c_str(), entry["warning"].get<std::string>().c_str());
        }
      }
    }
  }
  if (s.contains("convergence") && !s["convergence"]["trace"].empty()) {
    for (const auto& t : s["convergence"]["trace"].back()["targets"]) {
      if (t.contains("warning")) {
        std::printf("warning: /convergence target '%s' (control '%s'): %s\n", t["output"].get<std::string>().c_str(),
                    t["control"].get<std::string>().c_str(), t["warning"].get<std::string>().c_str());
      }
    }
  }
}

}  // namespace

void print_run(const RunResult& result) {
  const auto& s = result.summary;
  std::printf("\nstudy '%s': %zu samples, %zu done, %zu failed, %zu pending (%.3g s)\n",
              s.value("study", std::string()).c_str(), result.n_samples, result.n_done, result.n_failed,
              result.n_pending, result.wall_s);
  print_outputs(s["outputs"]);
  if (result.n_failed > 0) {
    std::printf("failures by reason:\n");
    for (const auto& [reason, count] : s["failure_reasons"].items()) {
      std::printf("  %5d  %s\n", count.get<int>(), reason.c_str());
    }
  }
  print_warnings(s);
  print_estimate_comparison(s);
  std::printf("results: %s/results.h5, %s/summary.json\n", result.dir.c_str(), result.dir.c_str());
  if (result.converged) {
    std::printf("converged: the targets of /convergence were met after %s samples (budget %zu)\n",
                s["convergence"]["samples_used"].dump().c_str(), result.n_samples);
  }
}

std::string PlainDriver::describe(const Study& study) const {
  return "study '" + study.name + "', model '" + study.resolved["model"]["type"].get<std::string>() + "', " +
         std::to_string(study.sampler->size()) + " samples, " + std::to_string(study.parameters.size()) +
         " parameters" + (study.copulas.empty() ? "" : " (dependent: " + describe_copulas(study.copulas, study.parameter_names) + ")") +
         ", " + std::to_string(study.fields.names().size()) + " fields";
}

int PlainDriver::estimate(Study& study) const {
  std::fprintf(stderr, "rdea: calibrating ...\n");
  return report_estimates({{study.output.dir, estimate_study(study)}}, std::nullopt);
}

StudyOutcome PlainDriver::run(Study& study, const RunOptions& options) const {
  const RunResult result = run_study(study, options);
  print_run(result);
  return outcome_of(result);
}

std::vector<SectionDoc> ConvergenceDriver::sections() const {
  return {{"/convergence", "", &convergence_decl()}, {"/convergence/targets/N", "", &convergence_target_decl()}};
}

void ConvergenceDriver::resolve(nlohmann::json& resolved, const Registry&, const ResolveContext& context,
                                const StudyOverrides&, Diagnostics& diagnostics) const {
  if (!resolved.contains("convergence") || resolved["convergence"].is_null()) {
    resolved.erase("convergence");
    return;
  }
  nlohmann::json c = convergence_decl().resolve(resolved["convergence"], "/convergence", context, diagnostics, {});
  if (c.contains("targets")) {
    for (std::size_t i = 0; i < c["targets"].size(); ++i) {
      c["targets"][i] = convergence_target_decl().resolve(c["targets"][i], pointer_append("/convergence/targets", i),
                                                         context, diagnostics, {});
    }
  }
  resolved["convergence"] = c;
}

void ConvergenceDriver::check_built(const Study& study, Diagnostics& diagnostics) const {
  if (!study.model || !study.resolved.contains("convergence")) return;  // targets must be scalar outputs
  const auto outputs = study.model->scalar_names();
  const auto& targets = study.resolved["convergence"]["targets"];
  for (std::size_t i = 0; i < targets.size(); ++i) {
    for (const char* key : {"output", "control"}) {
      if (!targets[i].contains(key) || targets[i][key].is_null()) continue;
      const std::string name = targets[i][key].get<std::string>();
      if (std::find(outputs.begin(), outputs.end(), name) == outputs.end()) {
        diagnostics.error(pointer_append(pointer_append("/convergence/targets", i), key),
                          "no scalar output named '" + name + "'" + did_you_mean(name, outputs) + "; outputs: " + join(outputs));
      }
    }
  }
}

}  // namespace rdea::uq
