#pragma once
/// Multi-fidelity Monte Carlo studies (docs/theory.md "Multi-fidelity Monte Carlo"): a study
/// with a /multifidelity section runs its model at several levels (the same study with values of
/// /model changed, coarsest first, the last the one whose mean is wanted), every level seeing the
/// same random field for the same germ, and estimates the finest level's means by MFMC or MLMC
/// (uq/statistics/multifidelity_estimators.hpp) with sample counts chosen from a pilot.
///
/// Each run of a level's model is a complete study in DIR/NAME (resumable, with its own journal,
/// results.h5 and statistics). MFMC runs every level once on the study seed (level_K, nested
/// samples); MLMC runs level 0 on the study seed and each difference l ≥ 1 on seed + l, its fine
/// model in level_L and its coarse model in level_L_coarse. The pilot runs `pilot_samples` in every
/// run; the allocation chosen from it is kept in DIR/allocation.json (a resume keeps it); the
/// runs are then extended and DIR/summary.json and DIR/results.h5 written.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "uq/run/runner.hpp"
#include "uq/study/study.hpp"

namespace rdea::uq {

const ParamDecl& multifidelity_decl();
const ParamDecl& multifidelity_level_decl();
const ParamDecl& multifidelity_target_decl();

/// Resolves /multifidelity of a resolved study in place and checks it against the rest of the
/// study (no /sweep, /convergence or /calibration beside it, an 'mc' sampler, no stratified germ,
/// level values under /model); problems go to `diagnostics`.
void resolve_multifidelity(nlohmann::json& resolved, Diagnostics& diagnostics);

enum class MfEstimator { mfmc, mlmc };
enum class MfTargetKind { equivalent_samples, relative_half_width, budget_s };

struct MfTarget {
  std::string output;  ///< the scalar output the sample counts are chosen for
  MfTargetKind kind = MfTargetKind::equivalent_samples;
  double value = 0.0;
};

/// One run of a level's model on one seed: a whole study in DIR/name.
struct MfRun {
  std::size_t level = 0;
  std::string name;
  nlohmann::json document;  ///< its study; /sampler/samples is set per phase
};

struct Multifidelity {
  MfEstimator estimator = MfEstimator::mfmc;
  std::vector<nlohmann::json> sets;               ///< per level: JSON pointer → value
  std::vector<std::optional<double>> costs;       ///< per level: given cost per sample [s]
  std::vector<MfRun> runs;
  std::size_t pilot = 0, max_samples = 0;
  double max_failed_share = 0.05;  ///< an estimate over a run that lost more of its samples is refused
  MfTarget target;
  double level = 0.95;  ///< confidence of the intervals
  std::string dir, name;
  std::vector<std::string> outputs;  ///< scalar outputs every level declares
  std::vector<std::string> units;    ///< their units (the finest level's declarations)
  /// The union of every level's field points; rows[k]: level k's points in it (empty without fields).
  std::vector<Point3> points;
  std::vector<std::vector<std::uint32_t>> rows;
};

/// The runs of a resolved study with /multifidelity; builds every level's study (InputError naming
/// the level for a bad one) to check the target output and to collect the field points.
Multifidelity expand_multifidelity(const nlohmann::json& resolved, const Registry& registry,
                                   const StudyOverrides& overrides);

/// The study of run `run` with `samples` samples, its fields shared with the other levels.
Study build_run_study(const Multifidelity& mf, const MfRun& run, std::size_t samples, const Registry& registry);

struct MultifidelityResult {
  std::filesystem::path dir;
  nlohmann::json summary;
  bool interrupted = false;
};

/// Pilot, allocation, the runs to their counts, the estimates; resumes with options.resume.
MultifidelityResult run_multifidelity(const Multifidelity& mf, const Registry& registry, const RunOptions& options);

}  // namespace rdea::uq
