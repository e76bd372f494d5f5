#pragma once
/// The study's results: summary statistics (summary.json) and the per-sample store (results.h5,
/// layout in docs/results-format.md). Both are written to a temporary file and renamed, so a
/// reader never sees a half-written file.

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "uq/store/journal.hpp"
#include "uq/core/model.hpp"
#include "uq/store/safe_file.hpp"  // write_file_atomically, for the callers
#include "uq/core/statistic.hpp"

namespace rdea::uq {

/// What both result files are made from.
struct StudyResults {
  nlohmann::json study;  ///< resolved study
  std::uint64_t seed = 0;
  std::vector<std::string> parameter_names;
  std::vector<OutputSpec> outputs;
  std::vector<SampleRecord> records;  ///< one per sample, by index
  const SeriesStore* series_store = nullptr;  ///< where records' series_at point (series.bin)
  nlohmann::json summary;
};

/// The summary: counts, failures, and for each scalar output the base statistics (mean, std,
/// cov, min, max, 5/50/95 percentiles) plus each requested statistic's block.
nlohmann::json summarize(const std::string& study_name, const std::vector<std::string>& parameter_names,
                         const std::vector<OutputSpec>& outputs, const std::vector<SampleRecord>& records,
                         const std::vector<const Statistic*>& statistics);

void write_results_h5(const std::filesystem::path& path, const StudyResults& results);
void write_summary_json(const std::filesystem::path& path, const nlohmann::json& summary);

/// Writes a finished HDF5 temporary `tmp` (closed with Hdf5File::close) to disk and renames it
/// over `path` (sweeps' and multi-fidelity studies' results.h5).
void commit_hdf5_file(const std::filesystem::path& tmp, const std::filesystem::path& path);

}  // namespace rdea::uq
