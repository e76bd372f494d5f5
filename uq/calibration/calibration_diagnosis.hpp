#pragma once
/// Why a calibration's targets were not met together, from the evaluations it already ran (no
/// further model runs): a local linear model of each target's scaled miss over the search
/// evaluations nearest the best, then the best the model can do within the parameters' bounds
/// for every target, outside the bounds, and for every target but one. It tells apart
///   - "reachable": the model meets every target together: the search stopped early;
///   - "bounds": only outside the bounds: which parameter to widen, and to about what;
///   - "conflict": not together under these free parameters; which target blocks the others (the
///     one without which they could be met), or that no single one does;
///   - "unknown": too few distinct evaluations for the model.
/// docs/calibration.md "When the targets cannot be met together".

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "uq/calibration/calibration.hpp"

namespace rdea::uq {

struct DiagnosisInput {
  std::vector<FreeParameter> parameters;
  std::vector<std::string> targets;  ///< display names ("ucs", "young_modulus.std")
  std::vector<double> tolerances;    ///< per target: its relative tolerance
  /// The search's successful evaluations: scaled points z ∈ [0,1]ⁿ and per target the miss over
  /// the tolerance (|miss| ≤ 1 is met), the miss relative or logarithmic as the objective takes it.
  std::vector<std::vector<double>> z, miss;
  std::size_t best = 0;  ///< index of the best evaluation in z
};

/// {kind, message, blocking: [target names], at: {pointer: value}, predicted: {target: relative
/// miss}, evaluations_used}. The message is one or two sentences for the terminal.
nlohmann::json diagnose_unmet_targets(const DiagnosisInput& in);

}  // namespace rdea::uq
