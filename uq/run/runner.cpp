#include "uq/run/runner.hpp"

#include <fcntl.h>
#include <sched.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <unistd.h>

#include <gsl/gsl_cdf.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <exception>
#include <mutex>
#include <optional>
#include <thread>

#include "rdea_version.hpp"
#include "uq/run/convergence.hpp"
#include "uq/core/copula.hpp"
#include "uq/run/estimate_record.hpp"
#include "uq/store/journal.hpp"
#include "uq/store/results.hpp"
#include "uq/store/series_store.hpp"
#include "uq/core/diagnostics.hpp"

namespace rdea::uq {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

/// An exclusive advisory lock on DIR/.lock held for the whole run: two runs never write one
/// directory. The kernel drops it when the process dies, so a killed run leaves no stale lock.
class DirectoryLock {
 public:
  explicit DirectoryLock(const fs::path& dir) {
    const fs::path path = dir / ".lock";
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);  // not a planted symlink
    if (fd_ < 0) {
      throw std::runtime_error("cannot create lock file '" + path.string() + "': " + std::strerror(errno));
    }
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd_);
      throw OutputDirError("another rdea run is writing '" + dir.string() +
                           "'; wait for it to finish or choose another --out");
    }
  }
  ~DirectoryLock() { ::close(fd_); }
  DirectoryLock(const DirectoryLock&) = delete;
  DirectoryLock& operator=(const DirectoryLock&) = delete;

 private:
  int fd_ = -1;
};

json journal_header(const Study& study) {
  json header;
  header["rdea_journal"] = 1;
  header["rdea_version"] = RDEA_VERSION_STRING;
  header["study"] = study.resolved;
  header["parameters"] = study.parameter_names;
  json outputs = json::array();
  for (const auto& o : study.model->outputs()) outputs.push_back(o.name);
  header["outputs"] = outputs;
  return header;
}

std::vector<const Statistic*> statistic_views(const Study& study) {
  std::vector<const Statistic*> views;
  for (const auto& s : study.statistics) views.push_back(s.get());
  return views;
}

/// Opens series.bin for the records read from the journal. Curves a journal of an older rdea
/// holds inline move there; a sample whose curves the store no longer has (a damaged or deleted
/// series.bin) becomes pending again and reruns — its outputs are reproducible.
void open_series_store(const fs::path& path, std::vector<SampleRecord>& records, std::optional<SeriesStore>& store) {
  std::error_code ec;
  const auto bytes = fs::exists(path) ? fs::file_size(path, ec) : 0;
  const std::uint64_t have = ec ? 0 : bytes / sizeof(double);
  std::uint64_t keep = 0;
  for (auto& r : records) {
    bool lost = false;
    for (const auto& ref : r.series_at) lost = lost || ref.offset + ref.length > have;
    if (lost) {
      const std::uint32_t evaluations = r.evaluations;
      r = SampleRecord{};
      r.index = static_cast<std::size_t>(&r - records.data());
      r.evaluations = evaluations;
      continue;
    }
    for (const auto& ref : r.series_at) keep = std::max(keep, ref.offset + ref.length);
  }
  store.emplace(path, keep);
  // A block changed on disk (its bytes no longer match the CRC-32 its journal line holds) is not
  // used: that sample runs again and its new curves are appended.
  for (auto& r : records) {
    const bool damaged = std::any_of(r.series_at.begin(), r.series_at.end(), [&](const SeriesRef& ref) { return !store->intact(ref); });
    if (!damaged) continue;
    std::fprintf(stderr, "rdea: the curves of sample %zu in '%s' do not match their checksum (changed on disk): it runs again\n",
                 r.index, path.c_str());
    const std::uint32_t evaluations = r.evaluations;
    const std::size_t index = r.index;
    r = SampleRecord{};
    r.index = index;
    r.evaluations = evaluations;
  }
  for (auto& r : records) {
    if (r.series.empty()) continue;
    r.series_at = store->append(r.series);
    r.series = {};
  }
}

StudyResults make_results(const Study& study, std::vector<SampleRecord> records) {
  StudyResults results;
  results.study = study.resolved;
  results.seed = study.seed;
  results.parameter_names = study.parameter_names;
  results.outputs = study.model->outputs();
  results.records = std::move(records);
  results.summary = summarize(study.name, study.parameter_names, results.outputs, results.records,
                              statistic_views(study));
  return results;
}

}  // namespace

std::vector<double> germ_coordinates(const Study& study, const Germ& germ) {
  const std::size_t dim = study.parameters.size();
  std::vector<double> z(germ.shift.empty() ? std::vector<double>(dim, 0.0) : germ.shift), u(dim);
  for (const GermTerm& t : germ.terms) {
    study.sampler->coordinates(study.seed, t.base, u);
    for (std::size_t j = 0; j < dim; ++j) z[j] += t.weight * gsl_cdf_ugaussian_Pinv(u[j]);
  }
  return z;
}

namespace {

/// The parameters at an explicit germ: x = F⁻¹(Φ(z)) at its coordinates z, made dependent by
/// the copulas first (z stays the independent germ; the copulas are part of the map to x).
void germ_parameters(const Study& study, const Germ& germ, std::vector<double>& inputs) {
  const std::size_t dim = inputs.size();
  std::vector<double> z = germ_coordinates(study, germ);
  for (const auto& copula : study.copulas) copula->correlate(z);
  for (std::size_t j = 0; j < dim; ++j) {
    inputs[j] = from_standard_normal(*study.parameters[j], z[j]);
    if (!std::isfinite(inputs[j])) {
      throw std::runtime_error("parameter '" + study.parameter_names[j] + "' is " + std::to_string(inputs[j]) +
                               " at the standard-normal coordinate " + uq::format_g(z[j]));
    }
  }
}

/// The copulas' members at independent coordinates u: their normal scores Φ⁻¹(u) made
/// dependent, then x = F⁻¹(Φ(z)); the other parameters keep F⁻¹(u) as without copulas.
void dependent_parameters(const Study& study, const std::vector<double>& u, std::vector<double>& inputs) {
  std::vector<double> z(u.size());
  for (std::size_t j = 0; j < u.size(); ++j) z[j] = gsl_cdf_ugaussian_Pinv(u[j]);
  for (const auto& copula : study.copulas) {
    copula->correlate(z);
    for (std::size_t j : copula->members()) {
      inputs[j] = from_standard_normal(*study.parameters[j], z[j]);
      if (!std::isfinite(inputs[j])) {
        throw std::runtime_error("parameter '" + study.parameter_names[j] + "' is " + std::to_string(inputs[j]) +
                                 " at the dependent normal score " + uq::format_g(z[j]));
      }
    }
  }
}

}  // namespace

SampleInput sample_input(const Study& study, std::size_t index, std::vector<double>& inputs, FieldValues& fields,
                         FieldReport& report, unsigned threads) {
  const std::size_t dim = study.parameters.size();
  inputs.resize(dim);
  const Germ* germ = study.germs ? &study.germs->at(index) : nullptr;
  const std::size_t base = germ != nullptr && germ->is_plain() ? germ->terms[0].base : index;
  if (germ != nullptr && !germ->is_plain()) {
    germ_parameters(study, *germ, inputs);
  } else if (!study.sampler->values(base, inputs)) {
    std::vector<double> u(dim);
    study.sampler->coordinates(study.seed, base, u);
    for (std::size_t j = 0; j < dim; ++j) {
      inputs[j] = study.parameters[j]->quantile(u[j]);
      if (!std::isfinite(inputs[j])) {
        throw std::runtime_error("parameter '" + study.parameter_names[j] + "' is " + std::to_string(inputs[j]) +
                                 " at u = " + uq::format_g(u[j]));
      }
    }
    if (!study.copulas.empty()) dependent_parameters(study, u, inputs);
  }
  SampleInput input;
  input.index = index;
  input.study_seed = study.seed;
  input.parameters = inputs;
  input.threads = std::max(1U, threads);
  if (!study.fields.empty()) {
    if (germ != nullptr) {
      study.fields.realize_germ(study.seed, *germ, fields, report);
    } else {
      study.fields.realize(study.seed, index, fields, report);
    }
    input.fields = &fields;
  }
  return input;
}

void evaluate_sample(const Study& study, SampleRecord& record, FieldValues& fields, unsigned threads,
                     SampleProgress* progress) {
  try {
    FieldReport report;
    SampleInput input = sample_input(study, record.index, record.inputs, fields, report, threads);
    input.progress = progress;
    Evaluation evaluation = study.model->evaluate(input);
    record.status = evaluation.ok ? SampleStatus::done : SampleStatus::failed;
    record.error = std::move(evaluation.error);
    record.scalars = std::move(evaluation.scalars);
    record.series = std::move(evaluation.series);
    record.diagnostics = std::move(evaluation.diagnostics);
    record.diagnostics.insert(record.diagnostics.end(), report.begin(), report.end());
    record.wall_s = evaluation.wall_s;
  } catch (const SampleHalted&) {
    record.status = SampleStatus::pending;  // stopped in flight: run again by --resume
  } catch (const std::exception& e) {
    record.status = SampleStatus::failed;
    record.error = e.what();
  }
}

json prepare_study(Study& study) {
  study.sampler->prepare(study.seed, study.parameters.size());
  json field_setup = json::object();
  if (!study.fields.empty()) {
    const FieldReport report = study.shared_field_points.empty()
                                   ? study.fields.prepare(study.model->field_points())
                                   : study.fields.prepare_shared(study.shared_field_points, study.shared_field_rows);
    for (const auto& [name, value] : report) field_setup[name] = value;
  }
  return field_setup;
}

namespace {

/// Which pending samples the workers may take: all of them, or with /convergence one batch at a
/// time, so every check sees exactly the samples below its boundary, whatever the threads.
class BatchGate {
 public:
  BatchGate(const Study& study, const std::vector<std::size_t>& pending)
      : settings_(convergence_settings(study.resolved)), n_(study.sampler->size()), pending_(pending) {
    if (settings_.enabled()) boundary_ = std::min(n_, std::max(settings_.min_samples, settings_.batch));
    limit_ = pending_below(boundary_);
  }
  [[nodiscard]] bool enabled() const { return settings_.enabled(); }
  /// Workers take pending samples k < limit().
  [[nodiscard]] std::size_t limit() const { return limit_; }
  [[nodiscard]] bool converged() const { return converged_; }
  /// Once `evaluated` == limit(), every sample below the boundary is in: checks the targets and
  /// opens the next batch; true when the study stops here (targets met or budget spent).
  bool check(const Study& study, const std::vector<SampleRecord>& records, std::size_t evaluated) {
    json entry = check_convergence(settings_, study.model->scalar_names(), records, boundary_);
    const bool met = entry["met"].get<bool>();
    trace_.push_back(std::move(entry));
    if (met || boundary_ >= n_) {
      converged_ = met;
      limit_ = evaluated;  // take nothing more
      return true;
    }
    boundary_ = std::min(n_, boundary_ + settings_.batch);
    limit_ = pending_below(boundary_);
    return false;
  }
  [[nodiscard]] json summary() const {
    return {{"converged", converged_}, {"samples_used", boundary_}, {"budget", n_}, {"trace", trace_}};
  }

 private:
  [[nodiscard]] std::size_t pending_below(std::size_t b) const {
    return static_cast<std::size_t>(std::lower_bound(pending_.begin(), pending_.end(), b) - pending_.begin());
  }

  ConvergenceSettings settings_;
  std::size_t n_;
  const std::vector<std::size_t>& pending_;
  std::size_t boundary_ = n_;
  std::size_t limit_ = 0;
  bool converged_ = false;
  json trace_ = json::array();
};

/// One run of a study: the records, the journal and series store, the worker threads that pull
/// pending samples, and the calling thread that shows progress, applies the batch gate and
/// writes checkpoints. run_study is its execute().
class StudyRun {
 public:
  StudyRun(Study& study, const RunOptions& options)
      : study_(study), options_(options), dir_(study.output.dir), n_(study.sampler->size()) {}
  RunResult execute();

 private:
  void open_records(std::optional<JournalContents> previous);
  void list_pending();
  void worker(std::size_t slot);
  /// Runs one sample, its retries under failure_policy 'retry' journaled; `started` counts the attempts.
  void attempt_sample(SampleRecord& record, std::size_t slot, FieldValues& fields, unsigned threads, unsigned& started);
  void record_finished(SampleRecord record, unsigned started);
  void supervise();
  void write_checkpoint(std::unique_lock<std::mutex>& guard);
  StudyResults final_results();
  RunResult result(json summary) const;
  [[nodiscard]] bool stop_requested() const {
    return abort_.load() || halt_.load() || (options_.stop != nullptr && options_.stop->load());
  }
  /// A second signal or the deadline: sets halt_, which the samples in flight read (their boards).
  void check_halt();
  /// Calls options_.on_tick with the lock released.
  void tick(std::unique_lock<std::mutex>& guard);

  Study& study_;
  const RunOptions& options_;
  const fs::path dir_;
  const std::size_t n_;
  const std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::vector<SampleRecord> records_;
  json field_setup_;
  std::optional<Journal> journal_;
  std::optional<SeriesStore> series_store_;
  std::vector<std::size_t> pending_;
  std::size_t finished_ = 0, failed_ = 0, evaluated_ = 0;
  std::size_t next_ = 0;  // the next pending sample to take
  std::optional<BatchGate> gate_;
  Parallelism parallel_;
  unsigned attempts_ = 1;
  std::vector<SampleProgress> boards_;  // one per worker: what its sample says about itself
  std::size_t n_threads_ = 1;
  std::string parallel_text_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::exception_ptr fatal_;
  std::atomic<bool> abort_{false}, aborted_by_policy_{false};
  std::atomic<bool> halt_{false};  ///< stop the samples in flight (every board points here)
  std::size_t active_workers_ = 0;  ///< worker threads not yet left (guarded by mutex_)
};

void StudyRun::open_records(std::optional<JournalContents> previous) {
  records_.resize(n_);
  for (std::size_t i = 0; i < n_; ++i) records_[i].index = i;
  const fs::path journal_path = dir_ / "journal.jsonl";
  if (previous) {
    for (std::size_t i = 0; i < std::min(n_, previous->records.size()); ++i) records_[i] = std::move(previous->records[i]);
    journal_.emplace(Journal::reopen(journal_path, previous->valid_bytes, study_.output.fsync_always));
  } else {
    journal_.emplace(Journal::create(journal_path, journal_header(study_), study_.output.fsync_always));
  }
  open_series_store(dir_ / "series.bin", records_, series_store_);
}

void StudyRun::list_pending() {
  for (auto& r : records_) {
    if (options_.retry_failed && r.status == SampleStatus::failed) {
      r.status = SampleStatus::pending;
      r.error.clear();
    }
    if (r.status == SampleStatus::pending) {
      if (!options_.only || *options_.only == r.index) pending_.push_back(r.index);
    } else {
      ++finished_;
      if (r.status == SampleStatus::failed) ++failed_;
    }
  }
}

void StudyRun::attempt_sample(SampleRecord& record, std::size_t slot, FieldValues& fields, unsigned threads,
                              unsigned& started) {
  const std::size_t index = record.index;
  SampleProgress& board = boards_[std::min(slot, boards_.size() - 1)];
  for (unsigned attempt = 0; attempt < attempts_; ++attempt) {
    if (attempt > 0) {
      journal_->finished(record);  // the failed attempt stays on record
      record = SampleRecord{};
      record.index = index;
    }
    journal_->started(record.index);
    ++started;
    if (options_.remote) {
      options_.remote(record, slot, halt_);
    } else {
      board.start(record.index);
      evaluate_sample(study_, record, fields, threads, &board);
      board.start(record.index);  // finished: nothing more to say
    }
    // Halted in flight: no journal line, so --resume runs it again (its "started" line says only
    // that it began).
    if (record.status == SampleStatus::pending) return;
    if (record.status == SampleStatus::done) break;
  }
  if (!record.series.empty()) {
    // The curves go to series.bin before the journal line that names them.
    record.series_at = series_store_->append(record.series);
    record.series = {};
    if (study_.output.fsync_always) series_store_->sync();
  }
  journal_->finished(record);
}

void StudyRun::record_finished(SampleRecord record, unsigned started) {
  std::lock_guard guard(mutex_);
  record.evaluations = records_[record.index].evaluations + started;
  const bool sample_failed = record.status == SampleStatus::failed;
  records_[record.index] = std::move(record);
  ++finished_;
  ++evaluated_;
  if (sample_failed) {
    ++failed_;
    if (study_.execution.failure_policy == FailurePolicy::abort) {
      aborted_by_policy_ = true;
      abort_ = true;
    }
  }
  changed_.notify_all();
}

void StudyRun::worker(std::size_t slot) {
  // The supervisor waits for every worker to leave (check_halt meanwhile): however it leaves.
  struct Leave {
    StudyRun& run;
    ~Leave() {
      std::lock_guard guard(run.mutex_);
      --run.active_workers_;
      run.changed_.notify_all();
    }
  } leave{*this};
  FieldValues fields;
  while (true) {
    std::size_t k = 0;
    {
      std::unique_lock guard(mutex_);
      changed_.wait(guard, [&] { return stop_requested() || next_ < gate_->limit() || next_ >= pending_.size(); });
      if (stop_requested() || next_ >= pending_.size()) break;
      k = next_++;
    }
    const unsigned sample_threads = parallel_.threads_per_sample(gate_->limit() - k);
    SampleRecord record;
    record.index = pending_[k];
    unsigned started = 0;
    try {
      attempt_sample(record, slot, fields, sample_threads, started);
    } catch (...) {  // the journal could not be written: nothing more can be recorded safely
      std::lock_guard guard(mutex_);
      if (!fatal_) fatal_ = std::current_exception();
      abort_ = true;
      changed_.notify_all();
      return;
    }
    if (record.status == SampleStatus::pending) break;  // halted: the run is stopping
    record_finished(std::move(record), started);
  }
}

void StudyRun::write_checkpoint(std::unique_lock<std::mutex>& guard) {
  std::vector<SampleRecord> snapshot = records_;
  guard.unlock();
  StudyResults checkpoint = make_results(study_, std::move(snapshot));
  checkpoint.series_store = &*series_store_;
  write_results_h5(dir_ / "results.h5", checkpoint);
  guard.lock();
}

void StudyRun::check_halt() {
  if (halt_.load()) return;
  const bool deadline = options_.deadline && std::chrono::steady_clock::now() >= *options_.deadline;
  if ((options_.stop_now != nullptr && options_.stop_now->load()) || deadline) {
    if (deadline && options_.progress != ProgressMode::none) {
      std::fprintf(stderr, "\nrdea: the --max-wall deadline is reached: stopping the samples in flight (they stay "
                           "pending; --resume runs them)\n");
    }
    halt_ = true;
  }
}

void StudyRun::tick(std::unique_lock<std::mutex>& guard) {
  if (!options_.on_tick) return;
  const std::size_t finished = finished_, failed = failed_;
  guard.unlock();  // the callback may wait for a lock a worker holds while it needs ours (Python's GIL)
  options_.on_tick(finished, failed, n_);
  guard.lock();
}

void StudyRun::supervise() {
  Progress progress(n_, finished_, options_.progress);
  auto last_checkpoint = std::chrono::steady_clock::now();
  {
    check_halt();  // a deadline already past, a second Ctrl-C during the set-up
    std::vector<std::jthread> threads;
    {
      std::lock_guard lock(mutex_);
      active_workers_ = pending_.empty() ? 0 : n_threads_;
    }
    for (std::size_t t = 0; t < n_threads_ && !pending_.empty(); ++t) threads.emplace_back([this, t] { worker(t); });
    std::unique_lock guard(mutex_);
    while (evaluated_ < pending_.size() && !stop_requested()) {
      changed_.wait_for(guard, std::chrono::milliseconds(100));
      check_halt();
      progress.update(finished_, failed_, boards_.front().line());
      tick(guard);
      if (gate_->enabled() && evaluated_ == gate_->limit()) {  // every sample below the boundary is in
        const bool over = gate_->check(study_, records_, evaluated_);
        changed_.notify_all();
        if (over) break;
      }
      const auto now = std::chrono::steady_clock::now();
      if (std::chrono::duration<double>(now - last_checkpoint).count() >= study_.output.checkpoint_s) {
        write_checkpoint(guard);
        last_checkpoint = now;
      }
    }
    if (gate_->enabled()) next_ = pending_.size();  // release waiting workers: the study is over
    changed_.notify_all();
    // After a first stop the samples in flight finish: a second signal or the deadline must still
    // reach them (it once did only within the 100 ms before the loop above saw the first).
    while (active_workers_ > 0) {
      changed_.wait_for(guard, std::chrono::milliseconds(100));
      tick(guard);
      check_halt();
    }
    guard.unlock();
  }  // workers finish their current sample and join here
  progress.finish(finished_, failed_);
}

StudyResults StudyRun::final_results() {
  StudyResults results = make_results(study_, records_);
  results.series_store = &*series_store_;
  json& s = results.summary;
  if (!field_setup_.empty()) s["field_setup"] = field_setup_;
  if (!study_.warnings.empty()) s["warnings"] = study_.warnings;
  s["failure_policy"] = study_.resolved["execution"]["failure_policy"];
  if (gate_->enabled()) s["convergence"] = gate_->summary();
  if (aborted_by_policy_) s["aborted"] = "failure_policy 'abort': stopped after the first failed sample";
  s["wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  s["execution"] = {{"parallelism", parallel_text_}, {"cores", parallel_.cores},
                    {"samples_at_once", n_threads_}, {"peak_rss_mb", peak_rss_mb()}};
  if (json compared = compare_with_estimate(dir_, evaluated_, s["wall_time_s"].get<double>(), peak_rss_mb());
      !compared.is_null()) {
    s["estimate"] = std::move(compared);
  }
  return results;
}

RunResult StudyRun::result(json summary) const {
  RunResult result;
  result.dir = dir_;
  result.parallelism = parallel_text_;
  result.n_samples = n_;
  result.n_failed = failed_;
  result.n_done = finished_ - failed_;
  result.n_pending = n_ - finished_;
  result.evaluated = evaluated_;
  result.aborted = aborted_by_policy_.load();
  result.converged = gate_->converged();
  result.interrupted = result.n_pending > 0 && !result.aborted && !result.converged &&
                       !(options_.only && records_[*options_.only].status != SampleStatus::pending);
  result.wall_s = summary["wall_time_s"].get<double>();
  result.summary = std::move(summary);
  return result;
}

RunResult StudyRun::execute() {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) throw std::runtime_error("cannot create output directory '" + dir_.string() + "': " + ec.message());
  DirectoryLock lock(dir_);
  std::optional<JournalContents> previous = check_output_dir(study_, dir_, options_.resume);
  field_setup_ = prepare_study(study_);
  open_records(std::move(previous));
  list_pending();
  gate_.emplace(study_, pending_);
  parallel_ = choose_parallelism(study_, pending_.size(), available_cores());
  attempts_ = study_.execution.failure_policy == FailurePolicy::retry ? 1 + study_.execution.retries : 1;
  boards_ = std::vector<SampleProgress>(std::max<std::size_t>(1, parallel_.samples_at_once));
  for (auto& board : boards_) board.set_halt_flag(&halt_);
  n_threads_ = options_.remote ? std::max<std::size_t>(1, std::min(options_.remote_workers, pending_.size()))
                               : parallel_.samples_at_once;
  parallel_text_ = options_.remote ? std::to_string(n_threads_) + " samples at once on MPI ranks"
                                   : parallel_.describe(pending_.size());
  if (options_.progress != ProgressMode::none && !pending_.empty()) std::fprintf(stderr, "rdea: %s\n", parallel_text_.c_str());
  supervise();
  StudyResults results = final_results();
  if (fatal_) {
    // Keep what is known, then report the failure that stopped the study.
    try {
      write_results_h5(dir_ / "results.h5", results);
    } catch (...) {
    }
    std::rethrow_exception(fatal_);
  }
  series_store_->sync();
  journal_->sync();
  write_results_h5(dir_ / "results.h5", results);
  write_summary_json(dir_ / "summary.json", results.summary);
  return result(std::move(results.summary));
}

}  // namespace

RunResult run_study(Study& study, const RunOptions& options) { return StudyRun(study, options).execute(); }
}  // namespace rdea::uq
