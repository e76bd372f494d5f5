#pragma once
/// Runs a study: samples pulled by a serial loop or a thread pool, each recorded in the journal
/// before and after it runs, results.h5 rewritten at checkpoints, summary at the end.

#include <atomic>
#include <chrono>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "uq/store/journal.hpp"
#include "uq/run/parallelism.hpp"
#include "uq/run/progress.hpp"
#include "uq/run/resume_check.hpp"
#include "uq/study/study.hpp"

namespace rdea::uq {

struct RunOptions {
  bool resume = false;  ///< continue the study in the output directory
  /// With resume: run the samples the journal records as failed again (e.g. after a fix), not
  /// only the pending ones; their new records replace the failures.
  bool retry_failed = false;
  ProgressMode progress = ProgressMode::automatic;
  /// Set (e.g. by a SIGINT handler) to stop taking new samples; the run then writes what it has.
  const std::atomic<bool>* stop = nullptr;
  /// Set (a second SIGINT or SIGTERM) to stop the samples in flight too: a model that reads its
  /// SampleProgress::halt_flag() (the DEM lab tests, once per step) stops within a step and the
  /// sample stays pending — neither a failure nor a result; --resume runs it again. Seen by the
  /// runner's supervising loop every 100 ms.
  const std::atomic<bool>* stop_now = nullptr;
  /// Wall-clock deadline (`rdea run --max-wall S`: S after the command started; shared by the
  /// runs of a calibration or multi-fidelity study): reached, the run stops as with stop_now and
  /// is interrupted (resumable).
  std::optional<std::chrono::steady_clock::time_point> deadline;
  /// If set, samples are evaluated elsewhere (MPI ranks): worker thread `slot` < remote_workers
  /// calls remote(record, slot, halt), which fills `record` like evaluate_sample() or throws to stop
  /// the study. `halt` is the runner's stop-in-flight flag (stop_now, the deadline): once it is set
  /// the remote sample should stop and come back pending, as a local one does.
  std::function<void(SampleRecord& record, std::size_t slot, const std::atomic<bool>& halt)> remote;
  std::size_t remote_workers = 0;
  /// Run this one sample of the study and leave the others pending (`rdea run --sample K`: one
  /// realization again, e.g. with VTK output, in a directory of its own).
  std::optional<std::size_t> only;
  /// Called on the calling thread about every 100 ms while samples run, with no lock held, with the
  /// samples finished (done or failed, earlier runs' included), failed and in the study: an embedding's
  /// progress display and its own interrupt check (the Python module's Ctrl-C). Empty: nothing is called.
  std::function<void(std::size_t finished, std::size_t failed, std::size_t total)> on_tick;

  /// No progress display, nothing else set: for tests, benchmarks and embedding.
  static RunOptions quiet(bool resume_study = false) {
    RunOptions o;
    o.resume = resume_study;
    o.progress = ProgressMode::none;
    return o;
  }
};

struct RunResult {
  std::filesystem::path dir;
  std::string parallelism;  ///< Parallelism::describe() of this run
  std::size_t n_samples = 0, n_done = 0, n_failed = 0, n_pending = 0;
  std::size_t evaluated = 0;  ///< samples run by this call
  bool interrupted = false;  ///< stopped with samples pending (resume continues)
  bool aborted = false;      ///< stopped by failure_policy 'abort' after a failed sample
  bool converged = false;    ///< stopped by convergence control: the remaining samples were not needed
  double wall_s = 0.0;
  nlohmann::json summary;
};

RunResult run_study(Study& study, const RunOptions& options);

/// Inputs, fields and model of one sample into `record` (index set); a problem with this sample (a
/// non-finite input, a field or model error) becomes a recorded failure, never an exception.
/// The study's sampler and fields must be prepared (run_study does it; MPI workers too).
void evaluate_sample(const Study& study, SampleRecord& record, FieldValues& fields, unsigned threads = 1,
                     SampleProgress* progress = nullptr);

/// The model input of sample `index`: parameters (into `inputs`, which it points at), fields
/// (into `fields`, their report into `report`). Throws for a non-finite parameter value.
SampleInput sample_input(const Study& study, std::size_t index, std::vector<double>& inputs, FieldValues& fields,
                         FieldReport& report, unsigned threads);

/// The standard-normal coordinates of the study's parameters at `germ`: shift + Σ weight·Φ⁻¹(u(base)),
/// u(base) the sampler's coordinates of sample `base` (uq/core/germ.hpp).
std::vector<double> germ_coordinates(const Study& study, const Germ& germ);

/// Prepares the sampler and fields of a study for evaluate_sample(); returns the fields' set-up report.
nlohmann::json prepare_study(Study& study);

}  // namespace rdea::uq
