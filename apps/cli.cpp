#include "apps/cli.hpp"

#include <cstdio>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "apps/cli_support.hpp"
#include "rdea_version.hpp"

namespace rdea::app {

namespace {

using Command = std::function<int(const CliArgs&)>;

// The options a study is run with: `rdea run` has them all.
void add_run_options(CLI::App& run, CliArgs& a) {
  run.add_option("study", a.study_path, "Study JSON file")->required();
  run.add_option("--out", a.out_dir, "Output directory (default: the study's /output/dir)");
  run.add_option("--samples", a.samples, "Number of samples (replaces /sampler/samples)");
  run.add_option("--samples-at-once,--threads", a.samples_at_once,
                 "Samples run at once, 0: automatic (replaces /execution/samples_at_once; --threads is its old name)");
  run.add_flag("--resume", a.resume, "Continue the study in the output directory; finished samples are kept");
  run.add_flag("--retry-failed", a.retry_failed,
               "With --resume: run the samples that failed again too (e.g. after a fix), not only the pending ones");
  run.add_option("--progress", a.progress, "Progress display: auto (bar on a terminal), bar, lines, none")
      ->check(CLI::IsMember({"auto", "bar", "lines", "none"}));
  run.add_flag("--no-figures", a.no_figures, "Do not write PNG figures");
  run.add_option("--max-wall", a.max_wall,
                 "Stop after this many seconds of wall time, the samples in flight too (they stay pending): exit 130, "
                 "--resume continues")
      ->check(CLI::PositiveNumber);
  run.add_option("--sample", a.only_sample,
                 "Run only this sample (0-based) again, into DIR/sample_K (or --out): the same realization, e.g. the "
                 "5th-percentile one, with --vtk");
  run.add_flag("--vtk", a.vtk, "Write the realizations' ParaView files into the output directory's vtk/ (sets /model/vtk_dir)");
  run.add_flag("--estimate", a.estimate,
               "Predict the study's wall time and memory on this machine from a short calibration, keep the "
               "prediction in the output directory and run nothing else (the next run compares)");
}

void add_calibrate_options(CLI::App& calibrate, CliArgs& a) {
  calibrate.add_option("study", a.study_path, "Study JSON file with a /calibration section")->required();
  calibrate.add_option("--out", a.out_dir, "Output directory (default: the study's /output/dir)");
  calibrate.add_flag("--resume", a.resume, "Continue the calibration in the output directory; finished evaluations are replayed");
  calibrate.add_option("--progress", a.progress, "Progress of each evaluation's samples: auto, bar, lines, none")
      ->check(CLI::IsMember({"auto", "bar", "lines", "none"}));
  calibrate.add_flag("--no-figures", a.no_figures, "Do not write PNG figures");
  calibrate.add_option("--max-wall", a.max_wall,
                       "Stop after this many seconds of wall time, the evaluation in flight too: exit 130, --resume "
                       "continues (/calibration/max_wall_s bounds the search instead)")
      ->check(CLI::PositiveNumber);
}

void add_info_options(CLI::App& list, CLI::App& describe, CLI::App& report, CLI::App& export_cmd, CliArgs& a) {
  list.add_option("--kind", a.kind_filter, "Only this kind")
      ->check(CLI::IsMember({"model", "sampler", "statistic", "distribution", "field generator", "kernel"}));
  describe.add_option("name", a.name, "Component name, or 'study'");
  describe.add_flag("--markdown", a.markdown, "Print the whole study reference (docs/study-reference.md)");
  report.add_option("dir", a.dir, "Output directory of a study or sweep (holds results.h5)")->required();
  export_cmd.add_option("dir", a.dir, "Output directory of a study or sweep (holds results.h5)")->required();
  export_cmd.add_flag("--csv", a.csv, "CSV files (the only format; the default)");
  export_cmd.add_option("--to", a.export_to, "Write the files here instead of DIR/csv (not for a sweep: each point gets its own)");
}

// Which of the options that have no "unset" value were given.
void note_given(CLI::App& sub, CliArgs& a) {
  const auto given = [&](const char* name) { return sub.get_option_no_throw(name) != nullptr && sub.count(name) > 0; };
  a.samples_given = given("--samples");
  a.samples_at_once_given = given("--samples-at-once");
  a.out_given = given("--out");
  a.sample_given = given("--sample");
}

}  // namespace

int run_cli(int argc, char** argv) {
  CLI::App app{"rdea: uncertainty quantification with random discrete element analysis.\n"
               "Exit codes: 0 success, 1 runtime error, 2 bad input or usage, 3 every sample failed, 4 aborted by failure_policy, "
               "130 interrupted."};
  app.set_version_flag("--version", std::string("rdea ") + RDEA_VERSION_STRING);
  app.require_subcommand(1);
  CliArgs a;
  auto* run = app.add_subcommand("run", "Run a study: writes DIR/results.h5 and DIR/summary.json.");
  add_run_options(*run, a);
  auto* validate = app.add_subcommand("validate", "Check a study without running it (exit 2 if bad).");
  validate->add_option("study", a.study_path, "Study JSON file")->required();
  auto* list = app.add_subcommand("list", "List every registered component with its one-line doc.");
  auto* describe = app.add_subcommand(
      "describe", "Describe a component's parameters and outputs; 'study' describes the file's own sections.");
  auto* calibrate = app.add_subcommand(
      "calibrate", "Calibrate a study's free parameters to targets (its /calibration section): DIR/calibration.json, "
                   "evaluations.csv, calibrated_study.json, figures/.");
  add_calibrate_options(*calibrate, a);
  auto* report = app.add_subcommand("report", "(Re)write the PNG figures of a study's output directory.");
  auto* export_cmd = app.add_subcommand("export", "Write a study's results as CSV: DIR/csv/samples.csv and DIR/csv/series/NAME.csv.");
  add_info_options(*list, *describe, *report, *export_cmd, a);
  const std::vector<std::pair<CLI::App*, Command>> commands{
      {run, study_command},     {validate, study_command}, {calibrate, study_command}, {list, list_command},
      {describe, describe_command}, {report, report_command}, {export_cmd, export_command}};

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? ok : bad_input;
  }
  try {
    for (const auto& [sub, command] : commands) {
      if (!sub->parsed()) continue;
      a.command = sub->get_name();
      note_given(*sub, a);
      return command(a);
    }
    return bad_input;  // require_subcommand(1) makes this unreachable
  } catch (const uq::InputError& e) {
    return report_input_error(e, a.study_path.empty() ? "input" : a.study_path);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rdea: error: %s\n", e.what());
    return runtime_error;
  }
}

}  // namespace rdea::app
