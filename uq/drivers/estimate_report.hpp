#pragma once
/// The report of `rdea run --estimate` over one study or each design point of a sweep: the
/// prediction per part, the total, a warning when the peak memory nears the machine's, and each
/// prediction kept in its directory's estimate.json for the comparison after the real run.

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "uq/run/estimate.hpp"

namespace rdea::uq {

/// A study's output directory and its estimate.
using EstimatePart = std::pair<std::string, StudyEstimate>;

/// Prints the parts and their total and keeps each in DIR/estimate.json (the sweep's total in
/// sweep_dir/estimate.json when given); returns exit code 0.
int report_estimates(const std::vector<EstimatePart>& parts, const std::optional<std::string>& sweep_dir);

}  // namespace rdea::uq
