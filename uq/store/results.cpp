#include "uq/store/results.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <iomanip>
#include <map>
#include <new>
#include <stdexcept>

#include "rdea_version.hpp"
#include "uq/store/hdf5_file.hpp"
#include "uq/store/safe_file.hpp"
#include "uq/statistics/descriptive.hpp"

namespace rdea::uq {

using nlohmann::json;

namespace {

constexpr std::size_t kMaxListedFailures = 100;

/// 0 or the errno of opening or syncing `path` (a disk that fills while the kernel writes back
/// the file reports it here, ENOSPC or EIO).
int fsync_path(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) return errno;
  const int failed = ::fsync(fd) != 0 ? errno : 0;
  ::close(fd);
  return failed;
}

/// Renames the finished temporary over `path`, only once its bytes are on disk.
void commit(const std::filesystem::path& tmp, const std::filesystem::path& path) {
  if (const int failed = fsync_path(tmp); failed != 0) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw std::runtime_error("cannot write '" + tmp.string() + "': " + std::strerror(failed));
  }
  commit_file(tmp, path);
}

/// The counts of done, failed and pending samples, with the first failures and every reason.
void add_counts(json& summary, const std::vector<SampleRecord>& records) {
  std::size_t done = 0, failed = 0;
  json failures = json::array();
  std::map<std::string, std::size_t> reasons;
  for (const auto& r : records) {
    if (r.status == SampleStatus::done) ++done;
    if (r.status == SampleStatus::failed) {
      ++failed;
      ++reasons[r.error];
      if (failures.size() < kMaxListedFailures) failures.push_back({{"index", r.index}, {"error", r.error}});
    }
  }
  summary["n_samples"] = records.size();
  summary["n_done"] = done;
  summary["n_failed"] = failed;
  summary["n_pending"] = records.size() - done - failed;
  summary["complete"] = done + failed == records.size();
  summary["failures"] = failures;
  summary["failure_reasons"] = reasons;
}

/// `pick` of every done sample, in order.
template <class Pick>
std::vector<double> done_values(const std::vector<SampleRecord>& records, Pick&& pick) {
  std::vector<double> values;
  for (const auto& r : records) {
    if (r.status == SampleStatus::done) values.push_back(pick(r));
  }
  return values;
}

/// `pick` of every sample by index, NaN where it is not done.
template <class Pick>
std::vector<double> by_sample(const std::vector<SampleRecord>& records, Pick&& pick) {
  std::vector<double> c(records.size(), std::nan(""));
  for (std::size_t i = 0; i < records.size(); ++i) {
    if (records[i].status == SampleStatus::done) c[i] = pick(records[i]);
  }
  return c;
}

/// Scalar output k's description with the per-output statistics merged in.
json output_entry(const OutputSpec& spec, std::size_t k, const std::vector<SampleRecord>& records,
                  const std::vector<const Statistic*>& statistics, const std::vector<double>& levels) {
  const std::vector<double> values = done_values(records, [k](const SampleRecord& r) { return r.scalars[k]; });
  json entry = describe(values, levels);
  entry["unit"] = spec.unit;
  const std::vector<double> samples = by_sample(records, [k](const SampleRecord& r) { return r.scalars[k]; });
  for (const Statistic* stat : statistics) {
    if (!stat->per_output()) continue;
    json blocks = stat->compute_samples(samples);  // kept alive: items() refers into it
    for (auto& [key, block] : blocks.items()) {
      json& slot = entry[key];
      if (slot.is_object() && block.is_object()) {
        slot.update(block);  // e.g. requested percentiles join the base 5/50/95
      } else {
        slot = std::move(block);
      }
    }
  }
  return entry;
}

/// Statistics relating several variables see every scalar output and parameter by sample.
json relations_of(const std::vector<std::string>& parameter_names, const std::vector<OutputSpec>& outputs,
                  const std::vector<SampleRecord>& records, const std::vector<const Statistic*>& statistics) {
  std::vector<std::pair<std::string, std::vector<double>>> columns;
  std::size_t index = 0;
  for (const auto& spec : outputs) {
    if (spec.kind != OutputKind::scalar) continue;
    const std::size_t k = index++;
    columns.emplace_back(spec.name, by_sample(records, [k](const SampleRecord& r) { return r.scalars[k]; }));
  }
  for (std::size_t k = 0; k < parameter_names.size(); ++k) {
    columns.emplace_back(parameter_names[k], by_sample(records, [k](const SampleRecord& r) { return r.inputs[k]; }));
  }
  json relations = json::object();
  for (const Statistic* stat : statistics) {
    if (!stat->per_output()) relations[stat->relation_key()] = stat->compute_variables(columns);
  }
  return relations;
}

/// summarize() without its std::bad_alloc guard.
json summarize_unguarded(const std::string& study_name, const std::vector<std::string>& parameter_names,
                         const std::vector<OutputSpec>& outputs, const std::vector<SampleRecord>& records,
                         const std::vector<const Statistic*>& statistics) {
  json summary;
  summary["study"] = study_name;
  summary["rdea_version"] = RDEA_VERSION_STRING;
  add_counts(summary, records);

  const std::vector<double> levels = {5.0, 50.0, 95.0};
  json out = json::object();
  std::size_t scalar = 0;
  for (const auto& spec : outputs) {
    if (spec.kind != OutputKind::scalar) continue;
    const std::size_t k = scalar++;
    out[spec.name] = output_entry(spec, k, records, statistics, levels);
  }
  summary["outputs"] = out;

  json inputs = json::object();
  for (std::size_t k = 0; k < parameter_names.size(); ++k) {
    inputs[parameter_names[k]] = describe(done_values(records, [k](const SampleRecord& r) { return r.inputs[k]; }),
                                          levels);
  }
  summary["inputs"] = inputs;

  json relations = relations_of(parameter_names, outputs, records, statistics);
  if (!relations.empty()) summary["relations"] = relations;
  return summary;
}

}  // namespace

json summarize(const std::string& study_name, const std::vector<std::string>& parameter_names,
               const std::vector<OutputSpec>& outputs, const std::vector<SampleRecord>& records,
               const std::vector<const Statistic*>& statistics) {
  try {
    return summarize_unguarded(study_name, parameter_names, outputs, records, statistics);
  } catch (const std::bad_alloc&) {
    // Reached after every sample has run: say what is kept and what to do, not "std::bad_alloc".
    throw std::runtime_error("not enough memory for the summary statistics of study '" + study_name + "' (" +
                             std::to_string(records.size()) + " samples, " + std::to_string(statistics.size()) +
                             " statistics): the journal keeps every sample; remove statistics or name fewer "
                             "variables, or give it more memory, and run again with --resume");
  }
}

namespace {

/// The study, its seed and its summary as root attributes.
void write_header(Hdf5File& file, const StudyResults& results) {
  file.set_attribute("/", "format", std::string("rdea-results"));
  file.set_attribute("/", "format_version", std::uint64_t{1});
  file.set_attribute("/", "rdea_version", std::string(RDEA_VERSION_STRING));
  file.set_attribute("/", "study", results.study.dump(2));
  file.set_attribute("/", "study_name", results.study.value("name", std::string()));
  file.set_attribute("/", "seed", results.seed);
  file.set_attribute("/", "n_samples", static_cast<std::uint64_t>(results.records.size()));
  file.set_attribute("/", "summary", results.summary.dump(2));
}

/// /samples: each sample's status, seed, attempts, error and wall time.
void write_samples(Hdf5File& file, const StudyResults& results) {
  const std::size_t n = results.records.size();
  std::vector<std::uint64_t> index(n), seeds(n);
  std::vector<std::int8_t> status(n);
  std::vector<std::uint32_t> evaluations(n);
  std::vector<std::string> errors(n);
  std::vector<double> wall(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& r = results.records[i];
    index[i] = i;
    seeds[i] = sample_seed(results.seed, i);
    status[i] = static_cast<std::int8_t>(r.status);
    evaluations[i] = r.evaluations;
    errors[i] = r.error;
    wall[i] = r.status == SampleStatus::pending ? std::nan("") : r.wall_s;
  }
  file.create_group("/samples");
  file.set_attribute("/samples", "doc",
                     std::string("status: 0 pending, 1 done, 2 failed; seed: sample_seed(study seed, "
                                 "index); evaluations: times started over all runs"));
  file.write("/samples/index", index);
  file.write("/samples/status", status);
  file.write("/samples/evaluations", evaluations);
  file.write("/samples/seed", seeds);
  file.write("/samples/error", errors);
  file.write("/samples/wall_time", wall);
  file.set_attribute("/samples/wall_time", "unit", std::string("s"));
}

/// `pick` of every sample that ran, NaN for pending ones.
template <class Pick>
std::vector<double> per_sample(const StudyResults& results, Pick&& pick) {
  const std::size_t n = results.records.size();
  std::vector<double> column(n, std::nan(""));
  for (std::size_t i = 0; i < n; ++i) {
    const auto& r = results.records[i];
    if (r.status != SampleStatus::pending) column[i] = pick(r);
  }
  return column;
}

/// /series/NAME of series output k: a matrix of curves padded to the longest, with their lengths.
void write_series(Hdf5File& file, const StudyResults& results, const OutputSpec& spec, std::size_t k) {
  const std::size_t n = results.records.size();
  // A curve is in the record (a test, an MPI message) or in series.bin; rows are written
  // one at a time from either, so the matrix is never whole in memory.
  const auto length_of = [&](const SampleRecord& r) -> std::size_t {
    if (r.status != SampleStatus::done) return 0;
    if (k < r.series.size()) return r.series[k].size();
    return k < r.series_at.size() ? r.series_at[k].length : 0;
  };
  std::size_t width = 0;
  std::vector<std::uint64_t> lengths(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    lengths[i] = length_of(results.records[i]);
    width = std::max<std::size_t>(width, lengths[i]);
  }
  const std::string group = "/series/" + spec.name;
  auto rows = file.create_rows(group + "/values", n, width);
  std::vector<double> buffer;
  for (std::size_t i = 0; i < n; ++i) {
    const auto& r = results.records[i];
    if (lengths[i] == 0) continue;
    if (k < r.series.size()) {
      rows.write(i, r.series[k]);
    } else {
      if (results.series_store == nullptr) throw std::logic_error("write_results_h5: series in series.bin but no store");
      results.series_store->read(r.series_at[k], buffer);
      rows.write(i, buffer);
    }
  }
  file.write(group + "/length", lengths);
  file.set_attribute(group + "/values", "unit", spec.unit);
  file.set_attribute(group + "/values", "doc", spec.doc);
  const json* model = results.study.contains("model") ? &results.study["model"] : nullptr;
  if (!spec.axis.empty() && model != nullptr && model->contains(spec.axis_step) && (*model)[spec.axis_step].is_number()) {
    file.set_attribute(group + "/values", "axis", spec.axis);
    file.set_attribute(group + "/values", "axis_step", (*model)[spec.axis_step].get<double>());
  }
}

/// /inputs, /outputs and /series: every parameter and output by sample.
void write_variables(Hdf5File& file, const StudyResults& results) {
  file.create_group("/inputs");
  for (std::size_t k = 0; k < results.parameter_names.size(); ++k) {
    file.write("/inputs/" + results.parameter_names[k], per_sample(results, [k](const SampleRecord& r) {
                 return k < r.inputs.size() ? r.inputs[k] : std::nan("");
               }));
  }
  file.create_group("/outputs");
  file.create_group("/series");
  std::size_t scalar = 0, series = 0;
  for (const auto& spec : results.outputs) {
    if (spec.kind == OutputKind::scalar) {
      const std::size_t k = scalar++;
      const std::string name = "/outputs/" + spec.name;
      file.write(name, per_sample(results, [k](const SampleRecord& r) {
                   return r.status == SampleStatus::done ? r.scalars[k] : std::nan("");
                 }));
      file.set_attribute(name, "unit", spec.unit);
      file.set_attribute(name, "doc", spec.doc);
    } else {
      write_series(file, results, spec, series++);
    }
  }
}

/// Diagnostics: one column per name seen in any sample, NaN where a sample has none.
void write_diagnostics(Hdf5File& file, const StudyResults& results) {
  const std::size_t n = results.records.size();
  file.create_group("/diagnostics");
  std::map<std::string, std::vector<double>> diagnostics;
  for (std::size_t i = 0; i < n; ++i) {
    for (const auto& [name, value] : results.records[i].diagnostics) {
      auto [it, inserted] = diagnostics.try_emplace(name, n, std::nan(""));
      it->second[i] = value;
    }
  }
  for (const auto& [name, column] : diagnostics) file.write("/diagnostics/" + name, column);
}

/// /statistics/NAME: each output's summary entry, its plain numbers also as attributes.
void write_statistics(Hdf5File& file, const StudyResults& results) {
  file.create_group("/statistics");
  if (results.summary.contains("outputs")) {
    for (const auto& [name, entry] : results.summary["outputs"].items()) {
      const std::string group = "/statistics/" + name;
      file.create_group(group);
      file.set_attribute(group, "json", entry.dump());
      for (const char* key : {"mean", "std", "cov", "min", "max"}) {
        if (entry.contains(key) && entry[key].is_number()) file.set_attribute(group, key, entry[key].get<double>());
      }
    }
  }
}

/// The whole of results.h5 written to `file_path`.
void write_results_file(const std::filesystem::path& file_path, const StudyResults& results) {
  Hdf5File file(file_path, Hdf5File::Mode::create_truncate);
  write_header(file, results);
  write_samples(file, results);
  write_variables(file, results);
  write_diagnostics(file, results);
  write_statistics(file, results);
  file.close();  // metadata is written here: a full disk shows up now, before the rename
}

}  // namespace

void write_results_h5(const std::filesystem::path& path, const StudyResults& results) {
  const auto tmp = temporary_beside(path);
  try {
    write_results_file(tmp, results);
  } catch (const std::exception& e) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw std::runtime_error("cannot write '" + path.string() + "' (the last complete one is kept): " + e.what());
  }
  commit(tmp, path);
}

void commit_hdf5_file(const std::filesystem::path& tmp, const std::filesystem::path& path) { commit(tmp, path); }

void write_summary_json(const std::filesystem::path& path, const json& summary) {
  // Streamed: a large summary is not held twice (the JSON and its text).
  AtomicFile file(path);
  file.stream() << std::setw(2) << summary << '\n';
  file.commit();
}

}  // namespace rdea::uq
