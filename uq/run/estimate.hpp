#pragma once
/// `rdea run --estimate`: the predicted wall time and memory of a study on this machine, from a
/// short cost probe (Model::measure_cost on the first samples, as many at once as the study would
/// run, so their contention for cores and memory is in the measurement). The prediction is kept
/// in DIR/estimate.json; a later run of the study compares it with what happened
/// (summary.json "estimate"). docs/accuracy-cost.md ("Cost model") states the model and its accuracy.

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "uq/run/estimate_record.hpp"
#include "uq/study/study.hpp"

namespace rdea::uq {

/// Calibrates the study (prepares its sampler and fields; evaluates nothing into its output).
StudyEstimate estimate_study(Study& study);

}  // namespace rdea::uq
