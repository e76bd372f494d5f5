#include "uq/drivers/reliability_driver.hpp"

#include <cmath>
#include <cstdio>

#include "uq/drivers/tables.hpp"
#include "uq/run/estimate.hpp"
#include "uq/reliability/reliability.hpp"
#include "uq/run/runner.hpp"
#include "uq/study/study.hpp"

namespace rdea::uq {

namespace {

std::string g_or_null(const nlohmann::json& v) { return v.is_number() ? format_number(v.get<double>()) : "-"; }

void print_subset(const nlohmann::json& s) {
  std::printf("  %5s %14s %10s %8s %6s %8s %10s %8s %8s\n", "level", "threshold", "p", "samples", "hits",
              "failed", "acceptance", "gamma", "cov");
  const auto& levels = s["levels"];
  for (std::size_t l = 0; l < levels.size(); ++l) {
    const auto& v = levels[l];
    std::printf("  %5zu %14s %10.4g %8s %6s %8s %10s %8.3g %8s\n", l, format_number(v["threshold"].get<double>()).c_str(),
                v["probability"].get<double>(), v["samples"].dump().c_str(), v["hits"].dump().c_str(),
                v["failed"].dump().c_str(), g_or_null(v["acceptance"]).c_str(), v["gamma"].get<double>(),
                g_or_null(v["cov"]).c_str());
  }
}

void print_form(const nlohmann::json& f) {
  std::printf("  FORM: beta %.6g, P %.4g, %s in %s iterations (%s evaluations)\n", f["beta"].get<double>(),
              f["probability"].get<double>(), f["converged"].get<bool>() ? "converged" : "NOT converged",
              f["iterations"].dump().c_str(), f["evaluations"].dump().c_str());
  std::printf("  %-28s %12s %12s\n", "design point", "value", "alpha^2");
  for (const auto& [name, v] : f["design_values"].items()) {
    std::printf("  %-28s %12s %12.4g\n", name.c_str(), format_number(v.get<double>()).c_str(),
                f["importance_factors"][name].get<double>());
  }
  for (const auto& [name, v] : f["field_importance"].items()) {
    std::printf("  %-28s %12s %12.4g\n", ("field " + name).c_str(), "-", v.get<double>());
  }
  if (f.contains("sorm")) {
    const auto& s = f["sorm"];
    std::printf("  SORM: Breitung %s, Hohenbichler-Rackwitz %s%s%s\n", g_or_null(s["breitung"]).c_str(),
                g_or_null(s["hohenbichler_rackwitz"]).c_str(), s["note"].get<std::string>().empty() ? "" : " — ",
                s["note"].get<std::string>().c_str());
  }
}

}  // namespace

std::vector<SectionDoc> ReliabilityDriver::sections() const {
  return {{"/reliability", "Reliability analysis: P(failure) by subset simulation, FORM/SORM or importance sampling "
                           "(docs/reliability-analysis.md).", &reliability_decl()}};
}

void ReliabilityDriver::resolve(nlohmann::json& resolved, const Registry&, const ResolveContext&, const StudyOverrides&,
                                Diagnostics& diagnostics) const {
  if (!resolved.contains("reliability") || resolved["reliability"].is_null()) {
    resolved.erase("reliability");
    return;
  }
  resolve_reliability(resolved, diagnostics);
}

void ReliabilityDriver::check_built(const Study& study, Diagnostics& diagnostics) const {
  if (study.resolved.contains("reliability")) check_reliability_output(study, diagnostics);
}

std::string ReliabilityDriver::refuse(const CommandLine& command) const {
  if (command.mpi) return "a reliability study runs as one process (each batch on this machine's cores); start it without mpirun";
  if (command.command == "run" && (command.samples || command.sample)) {
    return "a reliability study chooses its own samples: set /reliability/samples_per_level (subset) or "
           "/reliability/samples (importance) instead of --samples or --sample";
  }
  return "";
}

std::string ReliabilityDriver::describe(const Study& study) const {
  const auto& r = study.resolved["reliability"];
  const std::string method = r["method"].get<std::string>();
  std::string what = "reliability study (" + method + ") of P(" + r["output"].get<std::string>() + " " +
                     (r["failure"].get<std::string>() == "below" ? "<=" : ">=") + " " +
                     format_number(r["threshold"].get<double>()) + "), model '" +
                     study.resolved["model"]["type"].get<std::string>() + "'";
  if (method == "subset") {
    what += ", " + r["samples_per_level"].dump() + " samples per level at p0 = " + format_number(r["p0"].get<double>()) +
            ", up to " + r["max_levels"].dump() + " levels";
  } else if (method == "importance") {
    what += ", " + r["samples"].dump() + " samples around " +
            (r["design_point"].is_null() ? std::string("FORM's design point") : std::string("the given design point"));
  }
  return what;
}

int ReliabilityDriver::estimate(Study& study) const {
  const auto& r = study.resolved["reliability"];
  const std::string method = r["method"].get<std::string>();
  const std::size_t n = method == "subset" ? r["samples_per_level"].get<std::size_t>()
                                          : method == "importance" ? r["samples"].get<std::size_t>()
                                                                   : study.parameters.size() + 1;
  nlohmann::json doc = study.resolved;
  doc.erase("reliability");
  doc["sampler"]["samples"] = n;
  Study plain = build_study(doc, *study.registry);
  std::fprintf(stderr, "rdea: calibrating the cost of one realization ...\n");
  const StudyEstimate e = estimate_study(plain);
  const double s = e.seconds_per_sample;
  const double at_once = static_cast<double>(std::max<std::size_t>(1, e.parallel.samples_at_once));
  std::printf("estimate of the reliability study on this machine: %s per realization, %zu at once\n",
              format_duration(s).c_str(), e.parallel.samples_at_once);
  if (method == "subset") {
    const double p0 = r["p0"].get<double>();
    const auto nc = static_cast<double>(std::max<long long>(1, std::llround(p0 * static_cast<double>(n))));
    const double steps = std::ceil(static_cast<double>(n) / nc) - 1.0;
    const double level0 = e.wall_s(), per_level = steps * std::ceil(nc / at_once) * s;
    std::printf("  level 0: %zu realizations, %s; each further level: %.0f realizations in %.0f steps, %s\n", n,
                format_duration(level0).c_str(), static_cast<double>(n) - nc, steps, format_duration(per_level).c_str());
    std::printf("  %10s %8s %14s %12s\n", "P", "levels", "realizations", "wall time");
    for (double p : {1e-2, 1e-3, 1e-4, 1e-5, 1e-6}) {
      const double levels = std::max(1.0, std::ceil(std::log(p) / std::log(p0) - 1e-9));
      std::printf("  %10.0e %8.0f %14.0f %12s\n", p, levels, static_cast<double>(n) + (levels - 1) * (static_cast<double>(n) - nc),
                  format_duration(level0 + (levels - 1) * per_level).c_str());
    }
  } else if (method == "importance") {
    std::printf("  %zu realizations around the design point: %s%s\n", n, format_duration(e.wall_s()).c_str(),
                r["design_point"].is_null() ? ", after FORM's search (below)" : "");
  }
  if (method != "subset" && (method != "importance" || r["design_point"].is_null())) {
    const std::size_t d = study.parameters.size();
    std::printf("  FORM: %zu realizations per iteration (a gradient), typically 3-10 iterations: %s each%s\n", d + 1,
                format_duration(std::ceil(static_cast<double>(d + 1) / at_once) * s).c_str(),
                method == "sorm" ? "; SORM then 2d^2 + 1 more for the curvatures" : "");
  }
  return 0;
}

StudyOutcome ReliabilityDriver::run(Study& study, const RunOptions& options) const {
  const ReliabilityResult result = run_reliability(study, options);
  if (result.interrupted) return StudyOutcome::of(result.dir, result.summary, true, false);
  const auto& s = result.summary;
  std::printf("\nreliability study '%s' (%s): P(%s %s %s)\n", s["study"].get<std::string>().c_str(),
              s["method"].get<std::string>().c_str(), s["output"].get<std::string>().c_str(),
              s["failure"].get<std::string>() == "below" ? "<=" : ">=",
              format_number(s["threshold"].get<double>()).c_str());
  const std::string method = s["method"].get<std::string>();
  if (method == "subset") print_subset(s);
  if (method == "form" || method == "sorm") print_form(s);
  if (method == "importance" && s["form"].is_object()) print_form(s["form"]);
  if (s.contains("interval")) {
    std::printf("  P = %.4g, cov %s, %.0f %% interval [%.4g, %.4g], %s evaluations", s["probability"].get<double>(),
                g_or_null(s["cov"]).c_str(), 100 * s["level"].get<double>(), s["interval"][0].get<double>(),
                s["interval"][1].get<double>(), s["evaluations"].dump().c_str());
    if (s["plain_mc_equivalent"].is_number()) {
      std::printf(" (plain Monte Carlo needs %.3g for this cov)", s["plain_mc_equivalent"].get<double>());
    }
    std::printf("\n");
  }
  std::printf("results: %s/reliability.json, one study per batch in %s/\n", result.dir.c_str(), result.dir.c_str());
  return StudyOutcome::of(result.dir, result.summary, false, true);
}

}  // namespace rdea::uq
