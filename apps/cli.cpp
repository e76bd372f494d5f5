#include "apps/cli.hpp"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <optional>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

#include "apps/components.hpp"
#include "apps/display_units.hpp"
#include "apps/export_csv.hpp"
#include "rdea_version.hpp"
#include "uq/calibration.hpp"
#include "uq/estimate.hpp"
#include "uq/mpi_executor.hpp"
#include "uq/multifidelity.hpp"
#include "uq/results.hpp"
#include "uq/reference_docs.hpp"
#include "uq/runner.hpp"
#include "uq/study.hpp"
#include "uq/sweep.hpp"

namespace rdea::app {

namespace {

std::atomic<bool> g_stop{false};

static_assert(std::atomic<bool>::is_always_lock_free, "the interrupt handler needs a lock-free flag");

extern "C" void on_interrupt(int) {
  // Only async-signal-safe calls here: a lock-free exchange and write(2). A paper-size sample runs
  // for minutes, so say at once what the first Ctrl-C does.
  static constexpr char kMessage[] =
      "\nrdea: stopping after the samples in flight (every finished sample is kept; --resume continues); "
      "Ctrl-C again to stop now\n";
  if (!g_stop.exchange(true)) {
    [[maybe_unused]] const ssize_t written = ::write(STDERR_FILENO, kMessage, sizeof kMessage - 1);
  }
}

/// First Ctrl-C: say so, finish the samples in flight, write the results, exit 130. A second one
/// kills (SA_RESETHAND restores the default action); nothing finished is lost either way.
void install_interrupt_handler() {
  struct sigaction action {};
  action.sa_handler = on_interrupt;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESETHAND;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

std::string format_number(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.5g", v);
  return buffer;
}

std::string cell(const nlohmann::json& entry, const nlohmann::json::json_pointer& pointer, double scale = 1.0) {
  if (!entry.contains(pointer) || !entry[pointer].is_number()) return "-";
  return format_number(entry[pointer].get<double>() / scale);
}

// The unit a row of statistics is printed in: by the largest magnitude among its mean and extremes.
DisplayUnit row_unit(const nlohmann::json& entry) {
  double magnitude = 0.0;
  for (const char* key : {"mean", "min", "max"}) {
    if (entry.contains(key) && entry[key].is_number()) magnitude = std::max(magnitude, std::abs(entry[key].get<double>()));
  }
  return display_unit(entry.value("unit", std::string()), magnitude);
}

// "estimate: predicted X, took Y (ratio), memory predicted M MB, peak P MB" when the run had one.
void print_estimate_comparison(const nlohmann::json& summary) {
  if (!summary.contains("estimate")) return;
  const auto& e = summary["estimate"];
  std::printf("estimate (rdea run --estimate): predicted %s, took %s (actual/predicted %.2f); memory predicted %.0f MB, "
              "peak %.0f MB\n",
              uq::format_duration(e["predicted_wall_s"].get<double>()).c_str(),
              uq::format_duration(e["actual_wall_s"].get<double>()).c_str(), e["ratio"].get<double>(),
              e["predicted_memory_mb"].get<double>(), e["peak_rss_mb"].get<double>());
}

// `rdea run --estimate`: calibrates each study (each design point of a sweep), prints the
// prediction and keeps it in the output directory for the comparison after the real run.
int estimate_command(uq::Study& study, const std::optional<uq::Sweep>& sweep, const uq::Registry& registry) {
  std::vector<std::pair<std::string, uq::StudyEstimate>> parts;
  if (sweep) {
    for (std::size_t k = 0; k < sweep->points.size(); ++k) {
      uq::Study point = uq::build_study(sweep->points[k].document, registry);
      std::fprintf(stderr, "rdea: calibrating sweep point %zu/%zu ...\n", k + 1, sweep->points.size());
      parts.emplace_back(point.output.dir, uq::estimate_study(point));
    }
  } else {
    std::fprintf(stderr, "rdea: calibrating ...\n");
    parts.emplace_back(study.output.dir, uq::estimate_study(study));
  }
  double wall = 0, memory = 0, calibration = 0;
  std::printf("estimate on this machine (%u cores):\n", parts.front().second.parallel.cores);
  for (const auto& [dir, e] : parts) {
    std::filesystem::create_directories(dir);
    uq::write_summary_json(uq::estimate_path(dir), e.to_json());
    std::printf("  %s: %zu samples, %s; %s per sample; %s, %.0f MB\n    calibration: %s\n", e.name.c_str(), e.samples,
                e.parallel.describe(e.samples).c_str(), uq::format_duration(e.seconds_per_sample).c_str(),
                uq::format_duration(e.wall_s()).c_str(), e.memory_mb(), e.method.c_str());
    wall += e.wall_s();
    memory = std::max(memory, e.memory_mb());
    calibration += e.calibration_s;
  }
  std::printf("predicted: %s wall time, %.0f MB peak memory (calibration took %s)\n", uq::format_duration(wall).c_str(),
              memory, uq::format_duration(calibration).c_str());
  // The machine's memory: a study predicted above it would swap or be killed part way.
  const double machine_mb = static_cast<double>(::sysconf(_SC_PHYS_PAGES)) * static_cast<double>(::sysconf(_SC_PAGE_SIZE)) /
                            (1024.0 * 1024.0);
  if (machine_mb > 0 && memory > 0.8 * machine_mb) {
    std::printf("warning: %.0f MB is %s this machine's %.0f MB of memory: run fewer samples (--samples, or split the "
                "study), fewer at once (--threads) or smaller ones\n",
                memory, memory > machine_mb ? "more than" : "over 80 % of", machine_mb);
  }
  if (sweep) {
    uq::write_summary_json(uq::estimate_path(sweep->dir),
                           {{"predicted_wall_s", wall}, {"predicted_memory_mb", memory}, {"points", parts.size()}});
  }
  std::printf("kept in %s; the next `rdea run` of this study compares it with what happens\n",
              uq::estimate_path(sweep ? std::filesystem::path(sweep->dir) : std::filesystem::path(study.output.dir)).c_str());
  return 0;
}

// `rdea run --estimate` of a multi-fidelity study: its pilot, run by run (the counts after it are
// chosen from what the pilot measures).
int estimate_multifidelity(const uq::Multifidelity& mf, const uq::Registry& registry) {
  double wall = 0;
  std::printf("estimate of the multi-fidelity pilot on this machine (%zu samples per run):\n", mf.pilot);
  double finest = 0;
  for (const auto& run : mf.runs) {
    uq::Study study = uq::build_run_study(mf, run, mf.pilot, registry);
    std::fprintf(stderr, "rdea: calibrating %s ...\n", run.name.c_str());
    const uq::StudyEstimate e = uq::estimate_study(study);
    std::printf("  %s (level %zu): %s per sample, %s\n", run.name.c_str(), run.level,
                uq::format_duration(e.seconds_per_sample).c_str(), uq::format_duration(e.wall_s()).c_str());
    if (run.level + 1 == mf.sets.size()) finest = e.seconds_per_sample;
    wall += e.wall_s();
  }
  std::printf("pilot: %s wall time; the finest level takes %s per sample. The counts after the pilot follow from the "
              "costs, variances and correlations it measures: `rdea run` prints them and keeps them in %s/allocation.json\n",
              uq::format_duration(wall).c_str(), uq::format_duration(finest).c_str(), mf.dir.c_str());
  return 0;
}

void print_multifidelity(const uq::MultifidelityResult& result) {
  const auto& s = result.summary;
  const auto& m = s["multifidelity"];
  std::printf("\nmulti-fidelity study '%s' (%s, %.0f %% intervals)\n", s["study"].get<std::string>().c_str(),
              m["estimator"].get<std::string>().c_str(), 100 * m["level"].get<double>());
  std::printf("%-18s %6s %9s %9s %10s %12s\n", "run", "level", "samples", "failed", "s/sample", "model time");
  for (const auto& r : s["runs"]) {
    std::printf("%-18s %6zu %9zu %9zu %10.4g %12s\n", r["name"].get<std::string>().c_str(), r["level"].get<std::size_t>(),
                r["samples"].get<std::size_t>(), r["failed"].get<std::size_t>(), r["cost_s"].get<double>(),
                uq::format_duration(r["model_s"].get<double>()).c_str());
  }
  int width = 16;
  for (const auto& item : s["outputs"].items()) width = std::max(width, static_cast<int>(item.key().size()));
  std::printf("%-*s %-6s %11s %11s %11s %11s %12s\n", width, "output", "unit", "estimate", "+-", "finest only", "+-",
              "equiv. plain");
  for (const auto& [name, e] : s["outputs"].items()) {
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
  const auto& c = s["cost"];
  if (c["plain_model_s"].is_number()) {
    std::printf("cost: %s of model time; plain Monte Carlo of the finest level needs %s for the same variance of '%s' "
                "(ratio %.3g)\n", uq::format_duration(c["model_s"].get<double>()).c_str(),
                uq::format_duration(c["plain_model_s"].get<double>()).c_str(), c["output"].get<std::string>().c_str(),
                c["ratio"].get<double>());
  }
  std::printf("results: %s/summary.json, %s/results.h5, one study per run in %s/level_*\n", result.dir.c_str(),
              result.dir.c_str(), result.dir.c_str());
}

void print_summary(const uq::RunResult& result) {
  const auto& s = result.summary;
  std::printf("\nstudy '%s': %zu samples, %zu done, %zu failed, %zu pending (%.3g s)\n",
              s.value("study", std::string()).c_str(), result.n_samples, result.n_done, result.n_failed,
              result.n_pending, result.wall_s);
  // The name column is as wide as the longest output name (dem.triaxial's confinement_error_step).
  int width = 16;
  for (const auto& item : s["outputs"].items()) width = std::max(width, static_cast<int>(item.key().size()));
  std::printf("%-*s %-6s %11s %11s %9s %11s %11s %11s %11s %11s\n", width, "output", "unit", "mean", "std", "cov",
              "min", "p5", "p50", "p95", "max");
  for (const auto& [name, entry] : s["outputs"].items()) {
    using P = nlohmann::json::json_pointer;
    const DisplayUnit u = row_unit(entry);  // MPa, GPa, kN, ...: summary.json keeps SI
    const double k = u.scale;
    std::printf("%-*s %-6s %11s %11s %9s %11s %11s %11s %11s %11s\n", width, name.c_str(), u.unit.c_str(),
                cell(entry, P("/mean"), k).c_str(), cell(entry, P("/std"), k).c_str(), cell(entry, P("/cov")).c_str(),
                cell(entry, P("/min"), k).c_str(), cell(entry, P("/percentiles/5"), k).c_str(),
                cell(entry, P("/percentiles/50"), k).c_str(), cell(entry, P("/percentiles/95"), k).c_str(),
                cell(entry, P("/max"), k).c_str());
  }
  if (result.n_failed > 0) {
    std::printf("failures by reason:\n");
    for (const auto& [reason, count] : s["failure_reasons"].items()) {
      std::printf("  %5d  %s\n", count.get<int>(), reason.c_str());
    }
  }
  print_estimate_comparison(s);
  std::printf("results: %s/results.h5, %s/summary.json\n", result.dir.c_str(), result.dir.c_str());
}

void print_sweep(const uq::SweepResult& swept) {
  const auto& sweep = swept.summary["sweep"];
  std::printf("\nsweep over %s: %zu design points\n", uq::join(sweep["parameters"].get<std::vector<std::string>>()).c_str(),
              sweep["points"].size());
  if (sweep["points"].empty()) return;
  // Points need not have the same outputs (the uniform sample has no damage-zone Beta fit): every
  // output any point has, in the order of first appearance, and "-" where a point has none. (A
  // const json's operator[] on a missing key is undefined behaviour: it crashed this table.)
  std::vector<std::string> names;
  for (const auto& point : sweep["points"]) {
    for (const auto& item : point["outputs"].items()) {
      if (std::find(names.begin(), names.end(), item.key()) == names.end()) names.push_back(item.key());
    }
  }
  static const nlohmann::json kNone = nlohmann::json::object();
  auto output_of = [](const nlohmann::json& point, const std::string& name) -> const nlohmann::json& {
    const auto& outputs = point["outputs"];
    const auto it = outputs.find(name);
    return it == outputs.end() ? kNone : *it;
  };
  for (const std::string& output : names) {
    std::printf("%-6s", "point");
    for (const auto& p : sweep["parameters"]) std::printf(" %24s", p.get<std::string>().c_str());
    // One unit per output over all points (MPa, GPa, ...; summary.json keeps SI).
    double magnitude = 0.0;
    std::string unit;
    for (const auto& point : sweep["points"]) {
      const auto& e = output_of(point, output);
      if (e.contains("mean") && e["mean"].is_number()) magnitude = std::max(magnitude, std::abs(e["mean"].get<double>()));
      if (unit.empty()) unit = e.value("unit", std::string());
    }
    const DisplayUnit u = display_unit(unit, magnitude);
    std::printf(" %6s %12s %12s %10s   (%s%s)\n", "done", "mean", "std", "cov", output.c_str(),
                u.unit.empty() ? "" : (", " + u.unit).c_str());
    for (const auto& point : sweep["points"]) {
      std::printf("%-6d", point["index"].get<int>());
      for (const auto& p : sweep["parameters"]) std::printf(" %24s", point["values"][p.get<std::string>()].dump().c_str());
      const auto& e = output_of(point, output);
      using P = nlohmann::json::json_pointer;
      std::printf(" %6d %12s %12s %10s\n", point["n_done"].get<int>(), cell(e, P("/mean"), u.scale).c_str(),
                  cell(e, P("/std"), u.scale).c_str(), cell(e, P("/cov")).c_str());
    }
  }
  print_estimate_comparison(swept.summary);
}

/// Runs scripts/plot_study.py with Debian's python3 (which has matplotlib); a missing
/// interpreter or library is a warning, never a failed study.
void write_figures(const std::filesystem::path& dir) {
  const std::filesystem::path script = std::filesystem::path(RDEA_SOURCE_DIR) / "scripts" / "plot_study.py";
  const char* python = std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  if (!std::filesystem::exists(script)) {
    std::fprintf(stderr, "rdea: warning: no figures: %s not found\n", script.c_str());
    return;
  }
  const std::string command = std::string(python) + " '" + script.string() + "' '" + dir.string() + "'";
  if (std::system(command.c_str()) != 0) {
    std::fprintf(stderr, "rdea: warning: figures were not written (install python3-matplotlib python3-h5py, "
                         "then run: %s)\n", command.c_str());
  }
}

/// Options of an interactive run: Ctrl-C handled, progress as asked.
uq::RunOptions interactive_options(bool resume, bool retry_failed, const std::string& progress) {
  install_interrupt_handler();
  uq::RunOptions options;
  options.resume = resume;
  options.retry_failed = retry_failed;
  options.stop = &g_stop;
  options.progress = progress == "bar"     ? uq::ProgressMode::bar
                     : progress == "lines" ? uq::ProgressMode::lines
                     : progress == "none"  ? uq::ProgressMode::none
                                           : uq::ProgressMode::automatic;
  return options;
}

int report_input_error(const uq::InputError& e, const std::string& source);

/// `mpirun -np K rdea run STUDY`: every rank checks the study (a bad study ends all ranks with the
/// message from rank 0), rank 0 runs it with the others as workers (uq/mpi_executor.hpp).
int run_under_mpi(const std::string& study_path, const uq::Registry& registry, const uq::StudyOverrides& overrides,
                  bool resume, bool retry_failed, const std::string& progress) {
  uq::MpiSession mpi;
  uq::Study study;
  std::optional<uq::Sweep> sweep;
  std::optional<uq::InputError> problem;
  try {
    study = uq::load_study(study_path, registry, overrides);
    if (study.resolved.contains("multifidelity")) {
      throw uq::InputError("/multifidelity", "a multi-fidelity study runs as one process for now (its levels one after "
                                             "another, each on this machine's cores); start it without mpirun");
    }
    if (study.resolved.contains("sweep") && !study.resolved["sweep"]["parameters"].empty()) {
      sweep = uq::expand_sweep(study.resolved, registry, overrides);
    }
  } catch (const uq::InputError& e) {
    problem = e;
  }
  if (!mpi.all(!problem)) {
    if (mpi.rank() == 0) {
      if (problem) return report_input_error(*problem, study_path);
      std::fprintf(stderr, "rdea: %s: the study could not be loaded on another rank (is the file visible to every node?)\n",
                   study_path.c_str());
    }
    return bad_input;
  }
  if (mpi.rank() != 0) {
    try {
      if (!sweep) {
        uq::serve_samples(study, mpi);
        return ok;
      }
      // A sweep: serve each design point's study in turn while rank 0 says to go on.
      for (const auto& point : sweep->points) {
        if (!mpi.all(true)) break;
        uq::Study point_study = uq::build_study(point.document, registry);
        uq::serve_samples(point_study, mpi);
      }
      return ok;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "rdea (rank %d): error: %s\n", mpi.rank(), e.what());
      return runtime_error;
    }
  }
  const uq::RunOptions options = interactive_options(resume, retry_failed, progress);
  if (sweep) {
    uq::SweepResult swept;
    std::size_t started = 0;
    try {
      swept = uq::run_sweep(*sweep, registry, options, [&](uq::Study& point, const uq::RunOptions& o) {
        (void)mpi.all(true);  // the workers build this point's study and serve it
        ++started;
        return uq::run_study_mpi(point, o, mpi);
      });
    } catch (const uq::OutputDirError& e) {
      std::fprintf(stderr, "rdea: %s\n", e.what());
      std::fflush(stderr);
      mpi.abort(bad_input);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "rdea: error: %s\n", e.what());
      std::fflush(stderr);
      mpi.abort(runtime_error);
    }
    if (started < sweep->points.size()) (void)mpi.all(false);  // interrupted: release the workers
    std::printf("(MPI: %d ranks, %d evaluating)\n", mpi.size(), std::max(1, mpi.size() - 1));
    print_sweep(swept);
    return swept.interrupted ? interrupted : ok;
  }
  uq::RunResult result;
  try {
    result = uq::run_study_mpi(study, options, mpi);
  } catch (const uq::OutputDirError& e) {  // refused before any work was handed out
    std::fprintf(stderr, "rdea: %s\n", e.what());
    return bad_input;
  } catch (const std::exception& e) {  // a rank may be mid-sample: end them all
    std::fprintf(stderr, "rdea: error: %s\n", e.what());
    std::fflush(stderr);
    mpi.abort(runtime_error);
  }
  std::printf("(MPI: %d ranks, %d evaluating)\n", mpi.size(), std::max(1, mpi.size() - 1));
  print_summary(result);
  if (result.interrupted) return interrupted;
  if (result.aborted) return aborted;
  return result.n_done == 0 && result.n_samples > 0 ? all_failed : ok;
}

/// Runs scripts/plot_calibration.py on a calibration's directory (a warning if it cannot).
void write_calibration_figures(const std::filesystem::path& dir) {
  const std::filesystem::path script = std::filesystem::path(RDEA_SOURCE_DIR) / "scripts" / "plot_calibration.py";
  const char* python = std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  const std::string command = std::string(python) + " '" + script.string() + "' '" + dir.string() + "'";
  if (!std::filesystem::exists(script) || std::system(command.c_str()) != 0) {
    std::fprintf(stderr, "rdea: warning: calibration figures were not written (install python3-matplotlib, then run: %s)\n",
                 command.c_str());
  }
}

void print_calibration(const uq::CalibrationResult& result) {
  const auto& s = result.summary;
  std::printf("calibration %s: %s after %s evaluations (%s search), %.1f s of evaluations\n", result.dir.c_str(),
              s["status"].get<std::string>().c_str(), s["evaluations"]["total"].dump().c_str(),
              s["evaluations"]["search"].dump().c_str(), s["evaluation_wall_s"].get<double>());
  if (!s.contains("best")) return;
  std::printf("best: evaluation %s\n", s["best"]["evaluation"].dump().c_str());
  const nlohmann::json* unc = s.contains("uncertainty") && s["uncertainty"].contains("parameters") ? &s["uncertainty"]["parameters"] : nullptr;
  for (const auto& [pointer, value] : s["best"]["parameters"].items()) {
    std::printf("  %-32s %14s", pointer.c_str(), format_number(value.get<double>()).c_str());
    if (unc != nullptr && unc->contains(pointer)) {
      const auto& u = (*unc)[pointer];
      std::printf("   95 %%: [%s, %s]", format_number(u["lower_95"].get<double>()).c_str(),
                  format_number(u["upper_95"].get<double>()).c_str());
    }
    std::printf("\n");
  }
  std::printf("  %-24s %14s %14s %10s %10s\n", "target", "achieved", "wanted", "error", "tolerance");
  for (const auto& t : s["best"]["targets"]) {
    const std::string name = t["output"].get<std::string>() + (t["statistic"] == "mean" ? "" : "." + t["statistic"].get<std::string>());
    std::printf("  %-24s %14s %14s %9.2f%% %9.2f%% %s\n", name.c_str(),
                t["achieved"].is_number() ? format_number(t["achieved"].get<double>()).c_str() : "-",
                format_number(t["target"].get<double>()).c_str(),
                t["relative_error"].is_number() ? 100.0 * t["relative_error"].get<double>() : std::nan(""),
                100.0 * t["tolerance"].get<double>(), t["met"].get<bool>() ? "met" : "NOT met");
  }
  std::printf("calibrated study: %s\n", s["calibrated_study"].get<std::string>().c_str());
}

int report_input_error(const uq::InputError& e, const std::string& source) {
  std::fprintf(stderr, "rdea: %s: %zu problem%s:\n", source.c_str(), e.issues().size(),
               e.issues().size() == 1 ? "" : "s");
  for (const auto& issue : e.issues()) {
    std::fprintf(stderr, "  %s: %s\n", issue.path.empty() ? "/" : issue.path.c_str(), issue.message.c_str());
  }
  return bad_input;
}

}  // namespace

int run_cli(int argc, char** argv) {
  CLI::App app{"rdea: uncertainty quantification with random discrete element analysis.\n"
               "Exit codes: 0 success, 1 runtime error, 2 bad input or usage, 3 every sample failed, 4 aborted by failure_policy, "
               "130 interrupted."};
  app.set_version_flag("--version", std::string("rdea ") + RDEA_VERSION_STRING);
  app.require_subcommand(1);

  std::string study_path;
  std::string out_dir;
  std::int64_t samples = 0, threads = 0;
  bool resume = false, retry_failed = false, no_figures = false, estimate = false;
  std::string progress = "auto";
  auto* run = app.add_subcommand("run", "Run a study: writes DIR/results.h5 and DIR/summary.json.");
  run->add_option("study", study_path, "Study JSON file")->required();
  auto* out_option = run->add_option("--out", out_dir, "Output directory (default: the study's /output/dir)");
  auto* samples_option = run->add_option("--samples", samples, "Number of samples (replaces /sampler/samples)");
  auto* threads_option = run->add_option("--threads", threads, "Samples run at once, 0: automatic (replaces /execution/threads)");
  run->add_flag("--resume", resume, "Continue the study in the output directory; finished samples are kept");
  run->add_flag("--retry-failed", retry_failed,
                "With --resume: run the samples that failed again too (e.g. after a fix), not only the pending ones");
  run->add_option("--progress", progress, "Progress display: auto (bar on a terminal), bar, lines, none")
      ->check(CLI::IsMember({"auto", "bar", "lines", "none"}));
  run->add_flag("--no-figures", no_figures, "Do not write PNG figures");
  std::size_t only_sample = 0;
  bool vtk = false;
  auto* sample_option = run->add_option("--sample", only_sample,
                                        "Run only this sample (0-based) again, into DIR/sample_K (or --out): the same "
                                        "realization, e.g. the 5th-percentile one, with --vtk");
  run->add_flag("--vtk", vtk, "Write the realizations' ParaView files into the output directory's vtk/ (sets /model/vtk_dir)");
  run->add_flag("--estimate", estimate,
                "Predict the study's wall time and memory on this machine from a short calibration, keep the "
                "prediction in the output directory and run nothing else (the next run compares)");

  auto* validate = app.add_subcommand("validate", "Check a study without running it (exit 2 if bad).");
  validate->add_option("study", study_path, "Study JSON file")->required();

  std::string kind_filter;
  auto* list = app.add_subcommand("list", "List every registered component with its one-line doc.");
  list->add_option("--kind", kind_filter, "Only this kind")
      ->check(CLI::IsMember({"model", "sampler", "statistic", "distribution", "field generator", "kernel"}));

  std::string name;
  bool markdown = false;
  auto* describe = app.add_subcommand(
      "describe", "Describe a component's parameters and outputs; 'study' describes the file's own sections.");
  describe->add_option("name", name, "Component name, or 'study'");
  describe->add_flag("--markdown", markdown, "Print the whole study reference (docs/study-reference.md)");

  auto* calibrate = app.add_subcommand(
      "calibrate", "Calibrate a study's free parameters to targets (its /calibration section): DIR/calibration.json, "
                   "evaluations.csv, calibrated_study.json, figures/.");
  calibrate->add_option("study", study_path, "Study JSON file with a /calibration section")->required();
  auto* calibrate_out = calibrate->add_option("--out", out_dir, "Output directory (default: the study's /output/dir)");
  calibrate->add_flag("--resume", resume, "Continue the calibration in the output directory; finished evaluations are replayed");
  calibrate->add_option("--progress", progress, "Progress of each evaluation's samples: auto, bar, lines, none")
      ->check(CLI::IsMember({"auto", "bar", "lines", "none"}));
  calibrate->add_flag("--no-figures", no_figures, "Do not write PNG figures");

  std::string report_dir;
  auto* report = app.add_subcommand("report", "(Re)write the PNG figures of a study's output directory.");
  report->add_option("dir", report_dir, "Output directory of a study or sweep (holds results.h5)")->required();

  std::string export_dir, export_to;
  bool export_as_csv = false;
  auto* export_cmd = app.add_subcommand("export", "Write a study's results as CSV: DIR/csv/samples.csv and DIR/csv/series/NAME.csv.");
  export_cmd->add_option("dir", export_dir, "Output directory of a study or sweep (holds results.h5)")->required();
  export_cmd->add_flag("--csv", export_as_csv, "CSV files (the only format; the default)");
  export_cmd->add_option("--to", export_to, "Write the files here instead of DIR/csv (not for a sweep: each point gets its own)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? ok : bad_input;
  }

  try {
    if (export_cmd->parsed()) {
      if (!std::filesystem::is_regular_file(std::filesystem::path(export_dir) / "results.h5")) {
        std::fprintf(stderr, "rdea export: %s/results.h5 not found (give the output directory of a study)\n",
                     export_dir.c_str());
        return bad_input;
      }
      for (const auto& written : export_csv(export_dir, export_to)) std::printf("csv: %s\n", written.c_str());
      return ok;
    }
    if (report->parsed()) {
      if (!std::filesystem::exists(std::filesystem::path(report_dir) / "results.h5")) {
        std::fprintf(stderr, "rdea report: %s/results.h5 not found (give the output directory of a study)\n",
                     report_dir.c_str());
        return bad_input;
      }
      write_figures(report_dir);
      return ok;
    }
    const uq::Registry registry = make_registry();
    if (list->parsed()) {
      for (const auto* info : registry.all()) {
        if (!kind_filter.empty() && uq::kind_name(info->kind) != kind_filter) continue;
        std::printf("%-16s %-22s %s\n", uq::kind_name(info->kind).c_str(), info->name.c_str(), info->summary.c_str());
      }
      return ok;
    }
    if (describe->parsed()) {
      if (markdown) {
        std::fputs(uq::study_reference_markdown(registry).c_str(), stdout);
        return ok;
      }
      if (name.empty()) {
        std::fprintf(stderr, "rdea describe: give a component name (see `rdea list`) or 'study'\n");
        return bad_input;
      }
      if (name == "study") {
        std::fputs(uq::describe_study_sections().c_str(), stdout);
        return ok;
      }
      std::vector<std::string> all_names;
      bool found = false;
      for (const auto* info : registry.all()) {
        all_names.push_back(info->name);
        if (info->name == name) {
          std::fputs(uq::describe_component(*info).c_str(), stdout);
          found = true;
        }
      }
      if (!found) {
        std::fprintf(stderr, "rdea describe: unknown component '%s'%s; registered: %s\n", name.c_str(),
                     uq::did_you_mean(name, all_names).c_str(), uq::join(all_names).c_str());
        return bad_input;
      }
      return ok;
    }

    uq::StudyOverrides overrides;
    if (*samples_option) overrides.samples = samples;
    if (*threads_option) overrides.threads = threads;
    if (*out_option || *calibrate_out) overrides.out_dir = out_dir;
    if (vtk) overrides.vtk_dir = "vtk";
    if (*sample_option && (resume || estimate || uq::launched_by_mpi())) {
      std::fprintf(stderr, "rdea run: --sample reruns one sample into a directory of its own; it does not combine with "
                           "--resume, --estimate or mpirun\n");
      return bad_input;
    }
    if (*sample_option && !*out_option) {
      // The study's own directory is the default's parent: find it, then build the study for out/NAME/sample_K.
      try {
        const uq::Study plain = uq::load_study(study_path, registry, overrides);
        overrides.out_dir = (std::filesystem::path(plain.output.dir) / ("sample_" + std::to_string(only_sample))).string();
      } catch (const uq::InputError& e) {
        return report_input_error(e, study_path);
      }
    }
    if (calibrate->parsed() && uq::launched_by_mpi()) {
      std::fprintf(stderr, "rdea calibrate: runs as one process (each evaluation uses the cores of this machine); "
                           "start it without mpirun\n");
      return bad_input;
    }
    if (run->parsed() && !estimate && uq::launched_by_mpi()) {
      return run_under_mpi(study_path, registry, overrides, resume, retry_failed, progress);
    }
    uq::Study study;
    try {
      study = uq::load_study(study_path, registry, overrides);
    } catch (const uq::InputError& e) {
      return report_input_error(e, study_path);
    }
    std::optional<uq::Sweep> sweep;
    if (study.resolved.contains("sweep") && !study.resolved["sweep"]["parameters"].empty()) {
      try {
        sweep = uq::expand_sweep(study.resolved, registry, overrides);
      } catch (const uq::InputError& e) {
        return report_input_error(e, study_path);
      }
    }
    std::optional<uq::Multifidelity> multifidelity;
    if (study.resolved.contains("multifidelity")) {
      if (*samples_option || *sample_option) {
        std::fprintf(stderr, "rdea run: a multi-fidelity study chooses its own sample counts: set "
                             "/multifidelity/pilot_samples or /multifidelity/target instead of --samples or --sample\n");
        return bad_input;
      }
      try {
        multifidelity = uq::expand_multifidelity(study.resolved, registry, overrides);
      } catch (const uq::InputError& e) {
        return report_input_error(e, study_path);
      }
    }
    const bool is_calibration = study.resolved.contains("calibration");
    if (calibrate->parsed() && !is_calibration) {
      std::fprintf(stderr, "rdea calibrate: %s has no /calibration section (docs/calibration.md)\n", study_path.c_str());
      return bad_input;
    }
    if (validate->parsed() && is_calibration) {
      std::printf("%s: ok — calibration of %zu parameters to %zu targets, model '%s', %zu samples per evaluation\n",
                  study_path.c_str(), study.resolved["calibration"]["parameters"].size(),
                  study.resolved["calibration"]["targets"].size(), study.resolved["model"]["type"].get<std::string>().c_str(),
                  study.sampler->size());
      return ok;
    }
    if (run->parsed() && is_calibration) {
      std::fprintf(stderr, "rdea run: %s is a calibration (it has /calibration); run it with: rdea calibrate %s\n",
                   study_path.c_str(), study_path.c_str());
      return bad_input;
    }
    if (calibrate->parsed()) {
      uq::CalibrationOptions copt;
      const uq::RunOptions ro = interactive_options(resume, false, progress);
      copt.resume = resume;
      copt.stop = ro.stop;
      copt.progress = progress == "auto" ? uq::ProgressMode::none : ro.progress;
      uq::CalibrationResult result;
      try {
        result = uq::run_calibration(study, registry, copt);
      } catch (const uq::OutputDirError& e) {
        std::fprintf(stderr, "rdea: %s\n", e.what());
        return bad_input;
      }
      print_calibration(result);
      std::fflush(stdout);
      if (study.output.figures && !no_figures && result.summary.contains("best")) write_calibration_figures(result.dir);
      if (result.interrupted) {
        std::fprintf(stderr, "rdea: interrupted; continue with: rdea calibrate %s --resume%s\n", study_path.c_str(),
                     *calibrate_out ? (" --out " + out_dir).c_str() : "");
        return interrupted;
      }
      return ok;
    }
    if (validate->parsed() && sweep) {
      // The points' own sample counts: a sweep may set /sampler/samples per point.
      std::vector<std::string> counts;
      std::size_t total = 0;
      for (const auto& point : sweep->points) {
        counts.push_back(std::to_string(point.samples));
        total += point.samples;
      }
      const bool same = std::all_of(sweep->points.begin(), sweep->points.end(),
                                    [&](const uq::SweepPoint& p) { return p.samples == sweep->points.front().samples; });
      const std::string per_point =
          same && !counts.empty()
              ? "each " + counts.front() + (counts.front() == "1" ? " sample" : " samples")
              : "samples per point " + uq::join(counts) + " (" + std::to_string(total) + " in all)";
      std::printf("%s: ok — sweep of %zu design points over %s, model '%s', %s\n", study_path.c_str(),
                  sweep->points.size(), uq::join(sweep->pointers).c_str(),
                  study.resolved["model"]["type"].get<std::string>().c_str(), per_point.c_str());
      return ok;
    }
    if (validate->parsed() && multifidelity) {
      std::printf("%s: ok — multi-fidelity study (%s) over %zu levels of model '%s' in %zu runs, %zu pilot samples each, "
                  "counts chosen for '%s'\n", study_path.c_str(), study.resolved["multifidelity"]["estimator"].get<std::string>().c_str(),
                  multifidelity->sets.size(), study.resolved["model"]["type"].get<std::string>().c_str(),
                  multifidelity->runs.size(), multifidelity->pilot, multifidelity->target.output.c_str());
      return ok;
    }
    if (validate->parsed()) {
      std::printf("%s: ok — study '%s', model '%s', %zu samples, %zu parameters, %zu fields\n", study_path.c_str(),
                  study.name.c_str(), study.resolved["model"]["type"].get<std::string>().c_str(), study.sampler->size(),
                  study.parameters.size(), study.fields.names().size());
      return ok;
    }

    if (estimate && multifidelity) return estimate_multifidelity(*multifidelity, registry);
    if (estimate) return estimate_command(study, sweep, registry);
    if (retry_failed && !resume) {
      std::fprintf(stderr, "rdea run: --retry-failed needs --resume (it reruns the failed samples of the study in DIR)\n");
      return bad_input;
    }
    uq::RunOptions options = interactive_options(resume, retry_failed, progress);
    if (*sample_option) {
      if (sweep) {
        std::fprintf(stderr, "rdea run: --sample picks a sample of one study; a sweep has one study per design point "
                             "(run its point with /sweep removed and the point's values set)\n");
        return bad_input;
      }
      if (only_sample >= study.sampler->size()) {
        std::fprintf(stderr, "rdea run: --sample %zu: the study has samples 0 to %zu\n", only_sample, study.sampler->size() - 1);
        return bad_input;
      }
      options.only = only_sample;
    }
    if (multifidelity) {
      uq::MultifidelityResult mf;
      try {
        mf = uq::run_multifidelity(*multifidelity, registry, options);
      } catch (const uq::OutputDirError& e) {
        std::fprintf(stderr, "rdea: %s\n", e.what());
        return bad_input;
      }
      if (mf.interrupted) {
        std::fprintf(stderr, "rdea: interrupted; continue with: rdea run %s --resume%s\n", study_path.c_str(),
                     *out_option ? (" --out " + out_dir).c_str() : "");
        return interrupted;
      }
      print_multifidelity(mf);
      std::fflush(stdout);
      if (study.output.figures && !no_figures) write_figures(mf.dir);
      return ok;
    }
    if (sweep) {
      uq::SweepResult swept;
      try {
        swept = uq::run_sweep(*sweep, registry, options);
      } catch (const uq::OutputDirError& e) {
        std::fprintf(stderr, "rdea: %s\n", e.what());
        return bad_input;
      }
      print_sweep(swept);
      std::fflush(stdout);
      if (study.output.figures && !no_figures) write_figures(sweep->dir);
      if (swept.interrupted) {
        std::fprintf(stderr, "rdea: interrupted; continue with: rdea run %s --resume\n", study_path.c_str());
        return interrupted;
      }
      return ok;
    }
    uq::RunResult result;
    try {
      result = uq::run_study(study, options);
    } catch (const uq::OutputDirError& e) {
      std::fprintf(stderr, "rdea: %s\n", e.what());
      return bad_input;
    }
    print_summary(result);
    std::fflush(stdout);
    if (study.output.figures && !no_figures && result.n_done > 0) write_figures(result.dir);
    if (result.converged) {
      std::printf("converged: the targets of /convergence were met after %s samples (budget %zu)\n",
                  result.summary["convergence"]["samples_used"].dump().c_str(), result.n_samples);
    }
    if (result.aborted) {
      std::fprintf(stderr, "rdea: stopped by failure_policy 'abort' after a failed sample (%zu pending); "
                           "results so far are in %s\n", result.n_pending, result.dir.c_str());
      return aborted;
    }
    if (result.interrupted) {
      std::fprintf(stderr, "rdea: interrupted with %zu samples pending; continue with: rdea run %s --resume%s\n",
                   result.n_pending, study_path.c_str(), *out_option ? (" --out " + out_dir).c_str() : "");
      return interrupted;
    }
    return result.n_done == 0 && result.n_samples > 0 ? all_failed : ok;
  } catch (const uq::InputError& e) {
    return report_input_error(e, study_path.empty() ? "input" : study_path);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rdea: error: %s\n", e.what());
    return runtime_error;
  }
}

}  // namespace rdea::app
