#pragma once
/// What the commands of apps/cli.cpp share: the parsed command line, the interrupt handler, the
/// figures, the report of a bad study.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "uq/core/diagnostics.hpp"
#include "uq/core/driver.hpp"
#include "uq/core/registry.hpp"
#include "uq/run/runner.hpp"

namespace rdea::app {

/// Every option of every command; each command reads its own.
struct CliArgs {
  std::string command;  ///< the subcommand given: run, validate, calibrate, list, describe, report, export
  std::string study_path, out_dir, progress = "auto";
  std::int64_t samples = 0, samples_at_once = 0;
  bool samples_given = false, samples_at_once_given = false, out_given = false, sample_given = false;
  bool resume = false, retry_failed = false, no_figures = false, estimate = false, vtk = false;
  std::size_t only_sample = 0;
  double max_wall = 0;            ///< run/calibrate --max-wall SECONDS (0: none)
  std::string kind_filter, name;  ///< list --kind, describe NAME
  bool markdown = false;          ///< describe --markdown
  std::string dir, export_to;     ///< report DIR, export DIR --to
  bool csv = false;               ///< export --csv (the only format)
};

/// Options of an interactive run: Ctrl-C handled (first: finish the samples in flight), progress as asked.
uq::RunOptions interactive_options(const CliArgs& args);
/// The exit code of a run that ended so (apps/cli.hpp): 0, 130, 4 or 3.
int exit_code_of(uq::RunEnd end);
/// Prints every problem of a bad study with its JSON path; returns exit code 2.
int report_input_error(const uq::InputError& e, const std::string& source);
/// Runs scripts/SCRIPT on an output directory with Debian's python3 (matplotlib); a missing
/// interpreter or library is a warning, never a failed study.
void write_figures(const std::filesystem::path& dir, std::string_view script = "plot_study.py");

int study_command(const CliArgs& args);   ///< run, validate, calibrate (apps/study_command.cpp)
int run_under_mpi(const CliArgs& args, const uq::Registry& registry, const uq::StudyOverrides& overrides);
int list_command(const CliArgs& args);      ///< apps/info_commands.cpp
int describe_command(const CliArgs& args);
int report_command(const CliArgs& args);
int export_command(const CliArgs& args);

}  // namespace rdea::app
