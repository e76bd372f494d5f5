#include "uq/drivers/calibration_driver.hpp"

#include <cmath>
#include <cstdio>

#include "uq/calibration/calibration.hpp"
#include "uq/drivers/tables.hpp"
#include "uq/core/registry.hpp"

namespace rdea::uq {

namespace {

void print_parameters(const nlohmann::json& s) {
  const nlohmann::json* unc =
      s.contains("uncertainty") && s["uncertainty"].contains("parameters") ? &s["uncertainty"]["parameters"] : nullptr;
  for (const auto& [pointer, value] : s["best"]["parameters"].items()) {
    std::printf("  %-32s %14s", pointer.c_str(), format_number(value.get<double>()).c_str());
    if (unc != nullptr && unc->contains(pointer)) {
      const auto& u = (*unc)[pointer];
      if (u.contains("identified") && !u["identified"].get<bool>()) {
        std::printf("   95 %%: (-inf, inf): NOT identified, %s", u["warning"].get<std::string>().c_str());
      } else {
        std::printf("   95 %%: [%s, %s]", format_number(u["lower_95"].get<double>()).c_str(),
                    format_number(u["upper_95"].get<double>()).c_str());
        // With a pool: the range one fresh member (another packing) would need on its own.
        const auto& pool = s["uncertainty"].contains("pool") ? s["uncertainty"]["pool"] : nlohmann::json();
        if (pool.is_object() && pool["member_parameters"].contains(pointer) &&
            pool["member_parameters"][pointer]["lower_95"].is_number()) {
          const auto& mu = pool["member_parameters"][pointer];
          std::printf("   one packing: [%s, %s]", format_number(mu["lower_95"].get<double>()).c_str(),
                      format_number(mu["upper_95"].get<double>()).c_str());
        }
      }
    }
    std::printf("\n");
  }
}

void print_targets(const nlohmann::json& targets) {
  std::printf("  %-24s %14s %14s %10s %10s %10s\n", "target", "achieved", "wanted", "error", "noise 90%", "tolerance");
  for (const auto& t : targets) {
    std::string name = t["output"].get<std::string>();
    if (t["statistic"] != "mean") name.append(".").append(t["statistic"].get<std::string>());
    // The noise column: the equivalence test's margin t_0.95 se of the mean, relative to the target.
    const double margin = t.contains("margin_90") && t["margin_90"].is_number()
                              ? t["margin_90"].get<double>() / std::abs(t["target"].get<double>())
                              : std::nan("");
    const bool met = t["met"].get<bool>();
    const bool within = t.value("within_tolerance", met);
    std::printf("  %-24s %14s %14s %9.2f%% %9.2f%% %9.2f%% %s\n", name.c_str(),
                t["achieved"].is_number() ? format_number(t["achieved"].get<double>()).c_str() : "-",
                format_number(t["target"].get<double>()).c_str(),
                t["relative_error"].is_number() ? 100.0 * t["relative_error"].get<double>() : std::nan(""),
                100.0 * margin, 100.0 * t["tolerance"].get<double>(),
                met ? "met" : within ? "NOT met: within tolerance, but not confirmed by its noise" : "NOT met");
    if (t.contains("samples_used") && t["samples_used"] != t["samples_evaluated"]) {
      std::printf("  %-24s on %s of %s samples (the others failed)\n", "", t["samples_used"].dump().c_str(),
                  t["samples_evaluated"].dump().c_str());
    }
    if (t.contains("not_met_because")) {
      std::printf("  %-24s NOT met: %s\n", "", t["not_met_because"].get<std::string>().c_str());
    }
  }
}

void print_calibration(const CalibrationResult& result) {
  const auto& s = result.summary;
  std::printf("calibration %s: %s after %s evaluations (%s search), %.1f s of evaluations\n", result.dir.c_str(),
              s["status"].get<std::string>().c_str(), s["evaluations"]["total"].dump().c_str(),
              s["evaluations"]["search"].dump().c_str(), s["evaluation_wall_s"].get<double>());
  if (!s.contains("best")) return;
  std::printf("best: evaluation %s\n", s["best"]["evaluation"].dump().c_str());
  print_parameters(s);
  print_targets(s["best"]["targets"]);
  if (s.contains("diagnosis")) std::printf("NOT met together: %s.\n", s["diagnosis"]["message"].get<std::string>().c_str());
  std::printf("calibrated study: %s\n", s["calibrated_study"].get<std::string>().c_str());
}

}  // namespace

std::vector<SectionDoc> CalibrationDriver::sections() const {
  return {{"/calibration", "Run by `rdea calibrate` (docs/calibration.md).", &calibration_decl()},
          {"/calibration/parameters/N", "", &calibration_parameter_decl()},
          {"/calibration/targets/N", "", &calibration_target_decl()},
          {"/calibration/method", "", &calibration_method_decl()},
          {"/calibration/uncertainty", "", &calibration_uncertainty_decl()}};
}

void CalibrationDriver::resolve(nlohmann::json& resolved, const Registry& registry, const ResolveContext& context,
                                const StudyOverrides&, Diagnostics& diagnostics) const {
  if (!resolved.contains("calibration") || resolved["calibration"].is_null()) {
    resolved.erase("calibration");
    return;
  }
  resolve_calibration(resolved, registry, context, diagnostics);
}

std::string CalibrationDriver::refuse(const CommandLine& command) const {
  if (command.mpi) {
    return "runs as one process (each evaluation uses the cores of this machine); start it without mpirun";
  }
  return "";
}

std::string CalibrationDriver::describe(const Study& study) const {
  const auto& c = study.resolved["calibration"];
  return "calibration of " + std::to_string(c["parameters"].size()) + " parameters to " +
         std::to_string(c["targets"].size()) + " targets, model '" +
         study.resolved["model"]["type"].get<std::string>() + "', " + std::to_string(study.sampler->size()) +
         " samples per evaluation";
}

StudyOutcome CalibrationDriver::run(Study& study, const RunOptions& options) const {
  const CalibrationOptions copt = calibration_options_of(options);
  const CalibrationResult result = run_calibration(study, *study.registry, copt);
  print_calibration(result);
  return StudyOutcome::of(result.dir, result.summary, result.interrupted, result.summary.contains("best"));
}

}  // namespace rdea::uq
