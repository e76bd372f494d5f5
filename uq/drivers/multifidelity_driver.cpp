#include "uq/drivers/multifidelity_driver.hpp"

#include <cmath>
#include <cstdio>

#include "uq/drivers/tables.hpp"
#include "uq/run/estimate.hpp"
#include "uq/multifidelity/multifidelity.hpp"
#include "uq/core/registry.hpp"

namespace rdea::uq {

namespace {

void print_runs(const nlohmann::json& runs) {
  std::printf("%-18s %6s %9s %9s %10s %12s\n", "run", "level", "samples", "failed", "s/sample", "model time");
  for (const auto& r : runs) {
    std::printf("%-18s %6zu %9zu %9zu %10.4g %12s\n", r["name"].get<std::string>().c_str(), r["level"].get<std::size_t>(),
                r["samples"].get<std::size_t>(), r["failed"].get<std::size_t>(), r["cost_s"].get<double>(),
                format_duration(r["model_s"].get<double>()).c_str());
  }
}

void print_estimates(const nlohmann::json& outputs) {
  const int width = name_width(outputs);
  std::printf("%-*s %-6s %11s %11s %11s %11s %12s\n", width, "output", "unit", "estimate", "+-", "finest only", "+-",
              "equiv. plain");
  for (const auto& [name, e] : outputs.items()) {
    if (e.contains("error")) {
      std::printf("%-*s %s\n", width, name.c_str(), e["error"].get<std::string>().c_str());
      continue;
    }
    using P = nlohmann::json::json_pointer;
    const double mean = e["mean"].is_number() ? e["mean"].get<double>() : 0.0;
    const DisplayUnit u = display_unit(e.value("unit", std::string()), std::abs(mean));
    std::printf("%-*s %-6s %11s %11s %11s %11s %12s\n", width, name.c_str(), u.unit.c_str(),
                cell(e, P("/mean"), u.scale).c_str(), cell(e, P("/half_width"), u.scale).c_str(),
                cell(e, P("/plain/mean"), u.scale).c_str(), cell(e, P("/plain/half_width"), u.scale).c_str(),
                cell(e, P("/equivalent_plain_samples")).c_str());
  }
  // What each run lost to failures, for every output whose estimate used fewer samples than asked.
  for (const auto& [name, e] : outputs.items()) {
    if (!e.contains("lost")) continue;
    std::string line;
    for (const auto& l : e["lost"]) {
      if (l["lost"].get<std::size_t>() == 0) continue;
      line += (line.empty() ? "" : ", ") + l["run"].get<std::string>() + " " + l["lost"].dump() + " of " + l["of"].dump();
    }
    if (!line.empty()) std::printf("%-*s lost to failed samples: %s\n", width, name.c_str(), line.c_str());
  }
}

void print_multifidelity(const MultifidelityResult& result) {
  const auto& s = result.summary;
  const auto& m = s["multifidelity"];
  std::printf("\nmulti-fidelity study '%s' (%s, %.0f %% intervals)\n", s["study"].get<std::string>().c_str(),
              m["estimator"].get<std::string>().c_str(), 100 * m["level"].get<double>());
  print_runs(s["runs"]);
  print_estimates(s["outputs"]);
  const auto& c = s["cost"];
  if (c["plain_model_s"].is_number()) {
    std::printf("cost: %s of model time; plain Monte Carlo of the finest level needs %s for the same variance of '%s' "
                "(ratio %.3g)\n", format_duration(c["model_s"].get<double>()).c_str(),
                format_duration(c["plain_model_s"].get<double>()).c_str(), c["output"].get<std::string>().c_str(),
                c["ratio"].get<double>());
  }
  std::printf("results: %s/summary.json, %s/results.h5, one study per run in %s/level_*\n", result.dir.c_str(),
              result.dir.c_str(), result.dir.c_str());
}

}  // namespace

std::vector<SectionDoc> MultifidelityDriver::sections() const {
  return {{"/multifidelity", "Multi-fidelity Monte Carlo (docs/theory.md \"Multi-fidelity Monte Carlo\").",
           &multifidelity_decl()},
          {"/multifidelity/levels/N", "", &multifidelity_level_decl()},
          {"/multifidelity/target", "", &multifidelity_target_decl()}};
}

void MultifidelityDriver::resolve(nlohmann::json& resolved, const Registry&, const ResolveContext&,
                                  const StudyOverrides&, Diagnostics& diagnostics) const {
  if (!resolved.contains("multifidelity") || resolved["multifidelity"].is_null()) {
    resolved.erase("multifidelity");
    return;
  }
  resolve_multifidelity(resolved, diagnostics);
}

std::string MultifidelityDriver::refuse(const CommandLine& command) const {
  if (command.mpi) {
    return "a multi-fidelity study runs as one process for now (its levels one after another, each on this machine's "
           "cores); start it without mpirun";
  }
  if ((command.samples || command.sample) && command.command == "run") {
    return "a multi-fidelity study chooses its own sample counts: set /multifidelity/pilot_samples or "
           "/multifidelity/target instead of --samples or --sample";
  }
  return "";
}

std::string MultifidelityDriver::describe(const Study& study) const {
  const Multifidelity mf = expand_multifidelity(study.resolved, *study.registry, study.overrides);
  return "multi-fidelity study (" + study.resolved["multifidelity"]["estimator"].get<std::string>() + ") over " +
         std::to_string(mf.sets.size()) + " levels of model '" + study.resolved["model"]["type"].get<std::string>() +
         "' in " + std::to_string(mf.runs.size()) + " runs, " + std::to_string(mf.pilot) +
         " pilot samples each, counts chosen for '" + mf.target.output + "'";
}

int MultifidelityDriver::estimate(Study& study) const {
  const Multifidelity mf = expand_multifidelity(study.resolved, *study.registry, study.overrides);
  double wall = 0, finest = 0;
  std::printf("estimate of the multi-fidelity pilot on this machine (%zu samples per run):\n", mf.pilot);
  for (const auto& run : mf.runs) {
    Study level = build_run_study(mf, run, mf.pilot, *study.registry);
    std::fprintf(stderr, "rdea: calibrating %s ...\n", run.name.c_str());
    const StudyEstimate e = estimate_study(level);
    std::printf("  %s (level %zu): %s per sample, %s\n", run.name.c_str(), run.level,
                format_duration(e.seconds_per_sample).c_str(), format_duration(e.wall_s()).c_str());
    if (run.level + 1 == mf.sets.size()) finest = e.seconds_per_sample;
    wall += e.wall_s();
  }
  std::printf("pilot: %s wall time; the finest level takes %s per sample. The counts after the pilot follow from the "
              "costs, variances and correlations it measures: `rdea run` prints them and keeps them in %s/allocation.json\n",
              format_duration(wall).c_str(), format_duration(finest).c_str(), mf.dir.c_str());
  return 0;
}

StudyOutcome MultifidelityDriver::run(Study& study, const RunOptions& options) const {
  const Multifidelity mf = expand_multifidelity(study.resolved, *study.registry, study.overrides);
  const MultifidelityResult result = run_multifidelity(mf, *study.registry, options);
  // An interrupted run has no estimates to print; the CLI says how to continue.
  if (!result.interrupted) print_multifidelity(result);
  return StudyOutcome::of(result.dir, result.summary, result.interrupted, !result.interrupted);
}

}  // namespace rdea::uq
