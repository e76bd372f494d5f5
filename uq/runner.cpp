#include "uq/runner.hpp"

#include <fcntl.h>
#include <sched.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <unistd.h>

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
#include "uq/convergence.hpp"
#include "uq/estimate.hpp"
#include "uq/journal.hpp"
#include "uq/results.hpp"
#include "uq/series_store.hpp"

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

std::string describe_differences(const json& before, const json& now) {
  std::string text;
  std::size_t shown = 0;
  for (const auto& op : json::diff(before, now)) {
    if (shown++ == 10) {
      text += "\n  ...";
      break;
    }
    const std::string path = op["path"].get<std::string>();
    text += "\n  " + path + ": " + (before.contains(json::json_pointer(path))
                                        ? describe_value(before[json::json_pointer(path)])
                                        : std::string("(absent)")) +
            " -> " + (now.contains(json::json_pointer(path)) ? describe_value(now[json::json_pointer(path)])
                                                              : std::string("(absent)"));
  }
  return text;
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

unsigned available_cores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) == 0) return static_cast<unsigned>(std::max(1, CPU_COUNT(&set)));
  return std::max(1U, std::thread::hardware_concurrency());
}

unsigned Parallelism::threads_per_sample(std::size_t remaining) const {
  if (!automatic || !model_splits) return 1;
  const std::size_t running = std::max<std::size_t>(1, std::min(samples_at_once, remaining));
  return std::max(1U, static_cast<unsigned>(cores / running));
}

std::string Parallelism::describe(std::size_t samples) const {
  std::string text = std::to_string(samples_at_once) + (samples_at_once == 1 ? " sample" : " samples") +
                     " at once on " + std::to_string(cores) + (cores == 1 ? " core" : " cores") + ", " +
                     std::to_string(threads_per_sample(samples)) + " thread(s) per sample";
  if (!automatic) return text + " (execution.threads " + std::to_string(samples_at_once) + ")";
  text += " (automatic: samples side by side";
  if (model_splits) text += "; a sample takes the cores other samples leave idle";
  return text + ")";
}

Parallelism choose_parallelism(const Study& study, std::size_t pending, unsigned cores) {
  Parallelism p;
  p.cores = std::max(1U, cores);
  p.automatic = study.execution.threads == 0;
  p.model_splits = study.model && study.model->splits_samples();
  const std::size_t wanted = p.automatic ? p.cores : study.execution.threads;
  p.samples_at_once = std::max<std::size_t>(1, std::min(wanted, pending));
  return p;
}

double peak_rss_mb() {
  rusage usage{};
  if (getrusage(RUSAGE_SELF, &usage) != 0) return 0.0;
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

SampleInput sample_input(const Study& study, std::size_t index, std::vector<double>& inputs, FieldValues& fields,
                         FieldReport& report, unsigned threads) {
  const std::size_t dim = study.parameters.size();
  std::vector<double> u(dim);
  inputs.resize(dim);
  study.sampler->coordinates(study.seed, index, u);
  for (std::size_t j = 0; j < dim; ++j) {
    inputs[j] = study.parameters[j]->quantile(u[j]);
    if (!std::isfinite(inputs[j])) {
      throw std::runtime_error("parameter '" + study.parameter_names[j] + "' is " + std::to_string(inputs[j]) +
                               " at u = " + std::to_string(u[j]));
    }
  }
  SampleInput input;
  input.index = index;
  input.study_seed = study.seed;
  input.parameters = inputs;
  input.threads = std::max(1U, threads);
  if (!study.fields.empty()) {
    study.fields.realize(study.seed, index, fields, report);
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

json study_identity(const json& resolved) {
  json identity = resolved;
  identity.erase("execution");
  identity.erase("output");
  if (identity.contains("sampler") && identity["sampler"].is_object()) identity["sampler"].erase("samples");
  return identity;
}

RunResult run_study(Study& study, const RunOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const fs::path dir = study.output.dir;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create output directory '" + dir.string() + "': " + ec.message());
  DirectoryLock lock(dir);

  const fs::path journal_path = dir / "journal.jsonl";
  const std::size_t n = study.sampler->size();
  std::vector<SampleRecord> records(n);
  for (std::size_t i = 0; i < n; ++i) records[i].index = i;

  // Everything that can reject the study happens before the journal is created, so a study that
  // cannot start leaves the directory as it was.
  std::optional<JournalContents> previous;
  if (fs::exists(journal_path)) {
    if (!options.resume) {
      throw OutputDirError("'" + dir.string() + "' already holds a study (journal.jsonl); pass --resume "
                           "to continue it, or choose another --out");
    }
    previous = Journal::read(journal_path);
    for (const auto& [line, index] : previous->damaged) {
      std::fprintf(stderr, "rdea: line %zu of '%s' does not match its checksum (changed on disk) and is not used; "
                           "sample %s runs again unless an earlier line recorded it\n",
                   line, journal_path.c_str(), index == SIZE_MAX ? "(unreadable)" : std::to_string(index).c_str());
    }
    json old_study = previous->header.at("study");
    if (study.registry != nullptr) {
      // Resolved again by this version: keys added since, at their defaults, are then the same.
      Diagnostics again;
      json resolved = resolve_study(old_study, *study.registry, {}, again);
      if (again.empty()) old_study = std::move(resolved);
    }
    const json before = study_identity(old_study);
    const json now = study_identity(study.resolved);
    if (before != now) {
      throw OutputDirError("cannot resume: the study differs from the one in '" + dir.string() + "':" +
                           describe_differences(before, now));
    }
    const auto& old_sampler = previous->header["study"]["sampler"];
    if (old_sampler.contains("samples") && old_sampler["samples"].get<std::size_t>() != n &&
        !study.sampler->extensible()) {
      throw OutputDirError("cannot resume with " + std::to_string(n) + " samples: sampler '" +
                           old_sampler["type"].get<std::string>() + "' places samples by their count (" +
                           old_sampler["samples"].dump() + " before), so they would all change");
    }
    if (old_sampler.contains("samples") && old_sampler["samples"].get<std::size_t>() != n && study.fields.stratified()) {
      throw OutputDirError("cannot resume with " + std::to_string(n) + " samples: a field with \"germ\": \"lhs\" " +
                           "stratifies its normals by the sample count (" + old_sampler["samples"].dump() +
                           " before), so every realization would change");
    }
    // Fewer samples than the journal has finished would drop finished work from results.h5 without
    // a word (`--resume --samples 10` on 50 done, or a plain --resume after an extension).
    std::size_t beyond = 0, highest = 0;
    for (const auto& r : previous->records) {
      if (r.index >= n && r.status != SampleStatus::pending) {
        ++beyond;
        highest = std::max(highest, r.index + 1);
      }
    }
    if (beyond > 0) {
      throw OutputDirError("cannot resume with " + std::to_string(n) + " samples: the journal in '" + dir.string() +
                           "' holds " + std::to_string(beyond) + " finished samples beyond them (up to sample " +
                           std::to_string(highest) + "); resume with --samples " + std::to_string(highest) +
                           " or more to keep them, or choose another --out");
    }
  } else if (fs::exists(dir / "results.h5")) {
    throw OutputDirError("'" + dir.string() + "' already holds results.h5 but no journal; choose another --out");
  }

  const json field_setup = prepare_study(study);

  std::optional<Journal> journal;
  if (previous) {
    for (std::size_t i = 0; i < std::min(n, previous->records.size()); ++i) records[i] = std::move(previous->records[i]);
    journal.emplace(Journal::reopen(journal_path, previous->valid_bytes, study.output.fsync_always));
  } else {
    journal.emplace(Journal::create(journal_path, journal_header(study), study.output.fsync_always));
  }
  std::optional<SeriesStore> series_store;
  open_series_store(dir / "series.bin", records, series_store);

  std::vector<std::size_t> pending;
  std::size_t finished = 0, failed = 0;
  for (auto& r : records) {
    if (options.retry_failed && r.status == SampleStatus::failed) {
      r.status = SampleStatus::pending;
      r.error.clear();
    }
    if (r.status == SampleStatus::pending) {
      if (!options.only || *options.only == r.index) pending.push_back(r.index);
    } else {
      ++finished;
      if (r.status == SampleStatus::failed) ++failed;
    }
  }

  std::mutex mutex;
  std::condition_variable changed;
  std::size_t evaluated = 0;
  std::exception_ptr fatal;
  std::atomic<bool> abort{false};
  // Workers take pending samples in index order, up to `limit` of them: all of them normally; with
  // convergence control one batch at a time, so every check sees exactly the samples below its
  // boundary, whatever the threads.
  std::size_t next = 0;
  const ConvergenceSettings convergence = convergence_settings(study.resolved);
  std::size_t boundary = n;
  auto pending_below = [&](std::size_t b) {
    return static_cast<std::size_t>(std::lower_bound(pending.begin(), pending.end(), b) - pending.begin());
  };
  if (convergence.enabled()) boundary = std::min(n, std::max(convergence.min_samples, convergence.batch));
  std::size_t limit = pending_below(boundary);
  bool converged = false;
  json convergence_trace = json::array();
  const auto stop_requested = [&] { return abort.load() || (options.stop != nullptr && options.stop->load()); };

  const Parallelism parallel = choose_parallelism(study, pending.size(), available_cores());
  const unsigned attempts = study.execution.failure_policy == FailurePolicy::retry ? 1 + study.execution.retries : 1;
  std::atomic<bool> aborted_by_policy{false};
  // One board per worker: what the sample it runs says about itself (SampleProgress).
  std::vector<SampleProgress> boards(std::max<std::size_t>(1, parallel.samples_at_once));
  auto worker = [&](std::size_t thread_slot) {
    FieldValues fields;
    SampleProgress& board = boards[std::min(thread_slot, boards.size() - 1)];
    while (true) {
      std::size_t k = 0;
      {
        std::unique_lock guard(mutex);
        changed.wait(guard, [&] { return stop_requested() || next < limit || next >= pending.size(); });
        if (stop_requested() || next >= pending.size()) break;
        k = next++;
      }
      const unsigned sample_threads = parallel.threads_per_sample(limit - k);
      SampleRecord record;
      record.index = pending[k];
      unsigned started = 0;
      try {
        for (unsigned attempt = 0; attempt < attempts; ++attempt) {
          if (attempt > 0) {
            journal->finished(record);  // the failed attempt stays on record
            record = SampleRecord{};
            record.index = pending[k];
          }
          journal->started(record.index);
          ++started;
          if (options.remote) {
            options.remote(record, thread_slot);
          } else {
            board.start(record.index);
            evaluate_sample(study, record, fields, sample_threads, &board);
            board.start(record.index);  // finished: nothing more to say
          }
          if (record.status == SampleStatus::done) break;
        }
        if (!record.series.empty()) {
          // The curves go to series.bin before the journal line that names them.
          record.series_at = series_store->append(record.series);
          record.series = {};
          if (study.output.fsync_always) series_store->sync();
        }
        journal->finished(record);
      } catch (...) {  // the journal could not be written: nothing more can be recorded safely
        std::lock_guard guard(mutex);
        if (!fatal) fatal = std::current_exception();
        abort = true;
        changed.notify_all();
        return;
      }
      std::lock_guard guard(mutex);
      record.evaluations = records[record.index].evaluations + started;
      const bool sample_failed = record.status == SampleStatus::failed;
      records[record.index] = std::move(record);
      ++finished;
      ++evaluated;
      if (sample_failed) {
        ++failed;
        if (study.execution.failure_policy == FailurePolicy::abort) {
          aborted_by_policy = true;
          abort = true;
        }
      }
      changed.notify_all();
    }
  };

  const std::size_t n_threads =
      options.remote ? std::max<std::size_t>(1, std::min(options.remote_workers, pending.size())) : parallel.samples_at_once;
  const std::string parallel_text = options.remote ? std::to_string(n_threads) + " samples at once on MPI ranks"
                                                   : parallel.describe(pending.size());
  if (options.progress != ProgressMode::none && !pending.empty()) std::fprintf(stderr, "rdea: %s\n", parallel_text.c_str());
  Progress progress(n, finished, options.progress);
  auto last_checkpoint = std::chrono::steady_clock::now();
  {
    std::vector<std::jthread> threads;
    for (std::size_t t = 0; t < n_threads && !pending.empty(); ++t) threads.emplace_back(worker, t);
    std::unique_lock guard(mutex);
    while (evaluated < pending.size() && !stop_requested()) {
      changed.wait_for(guard, std::chrono::milliseconds(100));
      progress.update(finished, failed, boards.front().line());
      if (convergence.enabled() && evaluated == limit) {  // every sample below the boundary is in
        json entry = check_convergence(convergence, study.model->scalar_names(), records, boundary);
        const bool met = entry["met"].get<bool>();
        convergence_trace.push_back(std::move(entry));
        if (met || boundary >= n) {
          converged = met;
          limit = evaluated;  // take nothing more
          changed.notify_all();
          break;
        }
        boundary = std::min(n, boundary + convergence.batch);
        limit = pending_below(boundary);
        changed.notify_all();
      }
      const auto now = std::chrono::steady_clock::now();
      if (std::chrono::duration<double>(now - last_checkpoint).count() >= study.output.checkpoint_s) {
        std::vector<SampleRecord> snapshot = records;
        guard.unlock();
        StudyResults checkpoint = make_results(study, std::move(snapshot));
        checkpoint.series_store = &*series_store;
        write_results_h5(dir / "results.h5", checkpoint);
        guard.lock();
        last_checkpoint = now;
      }
    }
    if (convergence.enabled()) next = pending.size();  // release waiting workers: the study is over
    changed.notify_all();
    guard.unlock();
  }  // workers finish their current sample and join here
  progress.finish(finished, failed);

  StudyResults results = make_results(study, records);
  results.series_store = &*series_store;
  if (!field_setup.empty()) results.summary["field_setup"] = field_setup;
  results.summary["failure_policy"] = study.resolved["execution"]["failure_policy"];
  if (convergence.enabled()) {
    results.summary["convergence"] = {{"converged", converged}, {"samples_used", boundary}, {"budget", n},
                                      {"trace", convergence_trace}};
  }
  if (aborted_by_policy) results.summary["aborted"] = "failure_policy 'abort': stopped after the first failed sample";
  results.summary["wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  results.summary["execution"] = {{"parallelism", parallel_text}, {"cores", parallel.cores},
                                  {"samples_at_once", n_threads}, {"peak_rss_mb", peak_rss_mb()}};
  if (json compared = compare_with_estimate(dir, evaluated, results.summary["wall_time_s"].get<double>(), peak_rss_mb());
      !compared.is_null()) {
    results.summary["estimate"] = std::move(compared);
  }
  if (fatal) {
    // Keep what is known, then report the failure that stopped the study.
    try {
      write_results_h5(dir / "results.h5", results);
    } catch (...) {
    }
    std::rethrow_exception(fatal);
  }
  series_store->sync();
  journal->sync();
  write_results_h5(dir / "results.h5", results);
  write_summary_json(dir / "summary.json", results.summary);

  RunResult result;
  result.dir = dir;
  result.parallelism = parallel_text;
  result.n_samples = n;
  result.n_failed = failed;
  result.n_done = finished - failed;
  result.n_pending = n - finished;
  result.evaluated = evaluated;
  result.aborted = aborted_by_policy.load();
  result.converged = converged;
  result.interrupted = result.n_pending > 0 && !result.aborted && !result.converged &&
                       !(options.only && records[*options.only].status != SampleStatus::pending);
  result.wall_s = results.summary["wall_time_s"].get<double>();
  result.summary = std::move(results.summary);
  return result;
}

}  // namespace rdea::uq
