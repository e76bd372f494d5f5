#pragma once
/// Reliability analysis as a study kind (docs/reliability-analysis.md): P(output below / above a
/// threshold) by subset simulation over every germ of the study (scalar parameters and random
/// fields), by FORM or SORM in the germ's standard-normal space (parameters and the fields'
/// normals), or by importance sampling
/// around a design point. Every batch of evaluations is a whole study in DIR/<batch> (its germs in
/// germs.json), so the analysis is journaled, resumable and parallel like any study; a resumed run
/// replays the algorithm, which is a deterministic function of the study and its g values.

#include <filesystem>
#include <nlohmann/json.hpp>

#include "uq/core/diagnostics.hpp"
#include "uq/core/params.hpp"

namespace rdea::uq {

struct RunOptions;
struct Study;

const ParamDecl& reliability_decl();

/// Resolves /reliability in place and checks it against the resolved study (mc sampler, random
/// germs, no other study-kind section; FORM, SORM and importance need parameters or fields, and
/// run_reliability refuses a germ above /reliability/max_dimension).
void resolve_reliability(nlohmann::json& resolved, Diagnostics& diagnostics);
/// /reliability/output must be one of the model's scalar outputs.
void check_reliability_output(const Study& study, Diagnostics& diagnostics);

struct ReliabilityResult {
  std::filesystem::path dir;
  nlohmann::json summary;  ///< what DIR/reliability.json holds
  bool interrupted = false;
};

ReliabilityResult run_reliability(const Study& study, const RunOptions& options);

}  // namespace rdea::uq
