// `rdea run`, `rdea validate` and `rdea calibrate`: load the study, let the registry pick its
// kind's driver (uq/core/driver.hpp), and hand it the command.
#include <cstdio>
#include <filesystem>
#include <optional>

#include "apps/exit_codes.hpp"
#include "apps/cli_support.hpp"
#include "apps/components.hpp"
#include "uq/core/driver.hpp"
#include "uq/run/mpi_executor.hpp"
#include "uq/study/study.hpp"

namespace rdea::app {

namespace {

uq::StudyOverrides overrides_of(const CliArgs& a) {
  uq::StudyOverrides overrides;
  if (a.samples_given) overrides.samples = a.samples;
  if (a.samples_at_once_given) overrides.samples_at_once = a.samples_at_once;
  if (a.out_given) overrides.out_dir = a.out_dir;
  if (a.vtk) overrides.vtk_dir = "vtk";
  return overrides;
}

uq::CommandLine command_line_of(const CliArgs& a) {
  return {a.command, a.samples_given, a.sample_given, uq::launched_by_mpi()};
}

// What the command line asks that no study can do, before the study is loaded ("" if fine).
std::string refuse_options(const CliArgs& a) {
  if (a.sample_given && (a.resume || a.estimate || uq::launched_by_mpi())) {
    return "--sample reruns one sample into a directory of its own; it does not combine with --resume, --estimate or "
           "mpirun";
  }
  if (a.retry_failed && !a.resume) return "--retry-failed needs --resume (it reruns the failed samples of the study in DIR)";
  return "";
}

// The driver refuses what its kind cannot do, and each command takes only its own kinds.
std::string refuse_kind(const CliArgs& a, const uq::StudyDriver& driver) {
  return uq::refuse_command(driver, command_line_of(a), a.study_path,
                            "rdea " + std::string(driver.command()) + " " + a.study_path);
}

// --sample K without --out runs into the study's own directory's sample_K.
std::optional<int> place_single_sample(const CliArgs& a, const uq::Registry& registry, uq::StudyOverrides& overrides) {
  if (!a.sample_given || a.out_given) return std::nullopt;
  try {
    const uq::Study plain = uq::load_study(a.study_path, registry, overrides);
    overrides.out_dir = (std::filesystem::path(plain.output.dir) / ("sample_" + std::to_string(a.only_sample))).string();
  } catch (const uq::InputError& e) {
    return report_input_error(e, a.study_path);
  }
  return std::nullopt;
}

// How the run ended, said on stderr with the way to go on; the exit code.
int finish(const CliArgs& a, const uq::StudyOutcome& outcome) {
  const std::string out = a.out_given ? " --out '" + a.out_dir + "'" : "";
  if (outcome.end == uq::RunEnd::aborted) {
    std::fprintf(stderr, "rdea: stopped by failure_policy 'abort' after a failed sample (%zu pending); results so far "
                         "are in %s\n", outcome.pending, outcome.dir.c_str());
  } else if (outcome.end == uq::RunEnd::interrupted) {
    const std::string pending = outcome.pending > 0 ? " with " + std::to_string(outcome.pending) + " samples pending" : "";
    std::fprintf(stderr, "rdea: interrupted%s; continue with: rdea %s '%s' --resume%s\n", pending.c_str(),
                 a.command.c_str(), a.study_path.c_str(), out.c_str());
  }
  return exit_code_of(outcome.end);
}

int run_with_driver(const CliArgs& a, uq::Study& study, const uq::StudyDriver& driver) {
  uq::RunOptions options = interactive_options(a);
  if (a.sample_given) {
    if (a.only_sample >= study.sampler->size()) {
      std::fprintf(stderr, "rdea run: --sample %zu: the study has samples 0 to %zu\n", a.only_sample,
                   study.sampler->size() - 1);
      return bad_input;
    }
    options.only = a.only_sample;
  }
  // A calibration's evaluations show no bar unless asked: its own lines say where it is.
  if (a.command == "calibrate" && a.progress == "auto") options.progress = uq::ProgressMode::none;
  uq::StudyOutcome outcome;
  try {
    outcome = driver.run(study, options);
  } catch (const uq::OutputDirError& e) {
    std::fprintf(stderr, "rdea: %s\n", e.what());
    return bad_input;
  }
  std::fflush(stdout);
  if (study.output.figures && !a.no_figures && outcome.has_results) write_figures(outcome.dir, driver.figures_script());
  return finish(a, outcome);
}

}  // namespace

int study_command(const CliArgs& a) {
  const uq::Registry registry = make_registry();
  if (const std::string why = refuse_options(a); !why.empty()) {
    std::fprintf(stderr, "rdea %s: %s\n", a.command.c_str(), why.c_str());
    return bad_input;
  }
  uq::StudyOverrides overrides = overrides_of(a);
  if (const auto code = place_single_sample(a, registry, overrides)) return *code;
  if (a.command == "run" && !a.estimate && uq::launched_by_mpi()) return run_under_mpi(a, registry, overrides);
  uq::Study study;
  try {
    study = uq::load_study(a.study_path, registry, overrides);
  } catch (const uq::InputError& e) {
    return report_input_error(e, a.study_path);
  }
  const uq::StudyDriver& driver = registry.driver_for(study.resolved);
  for (const std::string& w : study.warnings) std::fprintf(stderr, "rdea: warning: %s\n", w.c_str());
  if (const std::string why = refuse_kind(a, driver); !why.empty()) {
    std::fprintf(stderr, "rdea %s: %s\n", a.command.c_str(), why.c_str());
    return bad_input;
  }
  if (a.command == "validate") {
    std::printf("%s: ok — %s\n", a.study_path.c_str(), driver.describe(study).c_str());
    return ok;
  }
  if (a.estimate) return driver.estimate(study);
  return run_with_driver(a, study, driver);
}

}  // namespace rdea::app
