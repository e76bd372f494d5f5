#pragma once
/// `rdea export DIR --csv`: a study's results.h5 as CSV files for spreadsheets, pandas or R —
/// samples.csv (one row per sample: index, status, seed, wall time, the inputs, the scalar outputs
/// and the diagnostics, SI units in the headers, the error last) and series/NAME.csv per curve in
/// long form (index, k, the curve's axis where it has one — e.g. the axial strain k × strain_step —
/// and the value). A sweep's directory exports each design point into its own csv/.

#include <filesystem>
#include <vector>

namespace rdea::app {

/// Writes the CSV files of the study (or sweep) in `dir` under `out` (default DIR/csv; a sweep:
/// each point's under POINT/csv) and returns the directories written.
std::vector<std::filesystem::path> export_csv(const std::filesystem::path& dir, const std::filesystem::path& out = {});

}  // namespace rdea::app
