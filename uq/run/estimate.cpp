#include "uq/run/estimate.hpp"

#include "uq/run/runner.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include <unistd.h>

#include "uq/store/series_store.hpp"

namespace rdea::uq {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// A cheap model's sample costs the framework's per-sample work as much as the model's own: its
// inputs and fields, its two journal lines and its curves in series.bin. For such a study one
// probed sample says little (a cold first call; analytic.linear was predicted 5 x too slow),
// so the estimate runs pilot samples through the runner's own path into a scratch directory.
constexpr double kPilotBelow = 0.01;   // s per probed sample: below it, a pilot
constexpr double kPilotBudget = 0.5;   // s the pilot may take
constexpr std::size_t kPilotMax = 5000;

struct Pilot {
  std::size_t samples = 0;
  double seconds_per_sample = 0.0;
};

Pilot pilot(const Study& study, std::size_t first, std::size_t count) {
  const fs::path dir = fs::temp_directory_path() / ("rdea-estimate-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  struct Remove {
    fs::path dir;
    ~Remove() {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  } remove{dir};
  Pilot p;
  {
    Journal journal = Journal::create(dir / "journal.jsonl", json{{"estimate_pilot", study.name}}, study.output.fsync_always);
    SeriesStore series(dir / "series.bin", 0);
    FieldValues fields;
    const auto t0 = std::chrono::steady_clock::now();
    double elapsed = 0.0;
    for (std::size_t k = first; k < first + count && elapsed < kPilotBudget; ++k) {
      SampleRecord record;
      record.index = k;
      journal.started(k);
      evaluate_sample(study, record, fields, 1, nullptr);
      if (!record.series.empty()) {
        record.series_at = series.append(record.series);
        record.series = {};
      }
      journal.finished(record);
      ++p.samples;
      elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    journal.sync();
    p.seconds_per_sample = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() /
                           static_cast<double>(std::max<std::size_t>(p.samples, 1));
  }
  return p;
}

}  // namespace

StudyEstimate estimate_study(Study& study) {
  const auto start = std::chrono::steady_clock::now();
  (void)prepare_study(study);
  StudyEstimate e;
  e.name = study.name;
  e.samples = study.sampler->size();
  e.parallel = choose_parallelism(study, e.samples, available_cores());
  e.probed = std::min(e.samples, e.parallel.samples_at_once);
  std::vector<CostSample> costs(e.probed);
  std::vector<std::string> errors(e.probed);
  {
    // The first samples, as many at once as the run would have: contention is measured, not modelled.
    std::vector<std::jthread> workers;
    for (std::size_t k = 0; k < e.probed; ++k) {
      workers.emplace_back([&, k] {
        try {
          std::vector<double> inputs;
          FieldValues fields;
          FieldReport report;
          // The sample's inputs and fields are part of its cost (for a cheap model, most of it).
          const auto t0 = std::chrono::steady_clock::now();
          const SampleInput input =
              sample_input(study, k, inputs, fields, report, e.parallel.threads_per_sample(e.samples - k));
          const double setup = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          costs[k] = study.model->measure_cost(input);
          costs[k].seconds += setup;
          costs[k].detail.emplace_back("inputs_and_fields_s", setup);
        } catch (const std::exception& ex) {
          errors[k] = ex.what();
        }
      });
    }
  }
  for (std::size_t k = 0; k < e.probed; ++k) {
    if (!errors[k].empty()) throw std::runtime_error("estimate of '" + study.name + "': sample " + std::to_string(k) + ": " + errors[k]);
    e.seconds_per_sample += costs[k].seconds / static_cast<double>(e.probed);
    e.record_mb += costs[k].record_bytes / (1024.0 * 1024.0) / static_cast<double>(e.probed);
    e.largest_series_mb = std::max(e.largest_series_mb, costs[k].largest_series_bytes / (1024.0 * 1024.0));
  }
  if (e.probed > 0) {
    e.method = costs[0].method;
    for (const auto& [key, value] : costs[0].detail) e.detail[key] = value;
  }
  if (e.seconds_per_sample < kPilotBelow && e.samples > e.probed) {
    const Pilot p = pilot(study, e.probed, std::min(kPilotMax, e.samples - e.probed));
    // The journal takes one line at a time, so samples this cheap gain nothing from running side
    // by side (docs/accuracy-cost.md "Framework overhead"): a round of samples_at_once costs as
    // many pilot samples.
    e.seconds_per_sample = p.seconds_per_sample * static_cast<double>(std::max<std::size_t>(1, e.parallel.samples_at_once));
    e.method += "; then " + std::to_string(p.samples) + " pilot samples through the runner's path (inputs, model, journal, series)";
    e.detail["pilot_samples"] = p.samples;
    e.detail["pilot_seconds_per_sample"] = p.seconds_per_sample;
  }
  e.probe_rss_mb = peak_rss_mb();
  e.probe_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return e;
}

}  // namespace rdea::uq
