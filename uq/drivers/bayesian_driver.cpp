#include "uq/drivers/bayesian_driver.hpp"

#include <cstdio>

#include "uq/bayes/bayesian.hpp"
#include "uq/drivers/tables.hpp"
#include "uq/core/registry.hpp"

namespace rdea::uq {

namespace {

void print_posterior(const nlohmann::json& s) {
  const auto& post = s["posterior"];
  const int level = static_cast<int>(100.0 * post["credible_level"].get<double>() + 0.5);
  std::printf("  %-36s %12s %12s %12s %12s %8s %8s\n", "parameter", "median", "mean",
              ("lower " + std::to_string(level) + "%").c_str(),
              ("upper " + std::to_string(level) + "%").c_str(), "R-hat", "ESS");
  for (const auto& [pointer, p] : post["parameters"].items()) {
    std::printf(
        "  %-36s %12s %12s %12s %12s %8.3f %8.0f\n", pointer.c_str(),
        format_number(p["median"].get<double>()).c_str(), format_number(p["mean"].get<double>()).c_str(),
        format_number(p["lower"].get<double>()).c_str(), format_number(p["upper"].get<double>()).c_str(),
        p["rhat"].get<double>(), p["ess"].get<double>());
  }
}

void print_predictive(const nlohmann::json& s) {
  std::printf("  %-24s %12s %12s %12s %12s %10s %10s\n", "posterior predictive", "data mean", "median",
              "lower", "upper", "KS p", "AD p");
  for (const auto& [output, p] : s["predictive"].items()) {
    std::printf("  %-24s %12s %12s %12s %12s %10.3f %10.3f\n", output.c_str(),
                format_number(s["data"][output]["mean"].get<double>()).c_str(),
                format_number(p["median"].get<double>()).c_str(),
                format_number(p["lower"].get<double>()).c_str(),
                format_number(p["upper"].get<double>()).c_str(), p["ks"]["p_value"].get<double>(),
                p["ad"]["p_value"].get<double>());
  }
  if (!s.contains("check") || !s["check"].is_object()) return;
  for (const auto& [output, c] : s["check"]["outputs"].items()) {
    std::printf("  check at the posterior median, %s: %s realizations, mean %s (data %s), std %s (data %s)",
                output.c_str(), c["n"].dump().c_str(), format_number(c["mean"].get<double>()).c_str(),
                format_number(c["data_mean"].get<double>()).c_str(),
                format_number(c["std"].get<double>()).c_str(),
                format_number(c["data_std"].get<double>()).c_str());
    if (c.contains("ks_two_sample"))
      std::printf(", two-sample KS p %.3f", c["ks_two_sample"]["p_value"].get<double>());
    std::printf("\n");
  }
}

}  // namespace

std::vector<SectionDoc> BayesianDriver::sections() const {
  return {{"/bayesian", "Run by `rdea calibrate` (docs/calibration.md, \"Bayesian calibration\").",
           &bayesian_decl()},
          {"/bayesian/parameters/N", "", &bayesian_parameter_decl()},
          {"/bayesian/data/N", "", &bayesian_data_decl()},
          {"/bayesian/design", "", &bayesian_design_decl()},
          {"/bayesian/mcmc", "", &bayesian_mcmc_decl()}};
}

void BayesianDriver::resolve(nlohmann::json& resolved, const Registry&, const ResolveContext& context,
                             const StudyOverrides&, Diagnostics& diagnostics) const {
  if (!resolved.contains("bayesian") || resolved["bayesian"].is_null()) {
    resolved.erase("bayesian");
    return;
  }
  resolve_bayesian(resolved, context, diagnostics);
}

void BayesianDriver::check_built(const Study& study, Diagnostics& diagnostics) const {
  if (study.resolved.contains("bayesian")) check_bayesian_outputs(study, diagnostics);
}

std::string BayesianDriver::refuse(const CommandLine& command) const {
  if (command.mpi)
    return "runs as one process (each design point uses the cores of this machine); start it without mpirun";
  return "";
}

std::string BayesianDriver::describe(const Study& study) const {
  const auto& b = study.resolved["bayesian"];
  std::size_t values = 0;
  for (const auto& d : b["data"]) values += d["values"].size();
  const std::size_t rounds = b["design"]["rounds"].get<std::size_t>();
  const std::size_t points = b["design"]["points"].get<std::size_t>() +
                             (rounds - 1) * b["design"]["refine_points"].get<std::size_t>();
  return "Bayesian calibration of " + std::to_string(b["parameters"].size()) + " parameters to " +
         std::to_string(values) + " measured values, model '" +
         study.resolved["model"]["type"].get<std::string>() + "', up to " + std::to_string(points) +
         " design points in " + std::to_string(rounds) + " rounds, " + std::to_string(study.sampler->size()) +
         " realizations each";
}

StudyOutcome BayesianDriver::run(Study& study, const RunOptions& options) const {
  const CalibrationOptions copt = calibration_options_of(options);
  const BayesianResult result = run_bayesian(study, *study.registry, copt);
  const auto& s = result.summary;
  std::printf("Bayesian calibration %s: %s, %s design points\n", result.dir.c_str(),
              s["status"].get<std::string>().c_str(), s["design_points"].dump().c_str());
  if (s.contains("posterior")) print_posterior(s);
  if (s.contains("predictive")) print_predictive(s);
  return StudyOutcome::of(result.dir, result.summary, result.interrupted, s.contains("posterior"));
}

}  // namespace rdea::uq
