#pragma once
/// Calibration (inverse UQ): free parameters of a study — JSON pointers into it, with bounds — are
/// chosen by a derivative-free bounded optimiser (NLopt) so that statistics of the model's outputs
/// (the mean of K realizations with common random numbers, or the one value of a deterministic
/// sample) meet targets within tolerances. Every evaluation is a whole study run by run_study in
/// DIR/eval_KKK (journaled, resumable); DIR/calibration.jsonl records each finished evaluation,
/// so `--resume` replays them bitwise and the deterministic optimiser retraces its path.
/// After the search: the parameters' uncertainty from replicates (e.g. other packing seeds) and a
/// finite-difference Jacobian at the optimum. docs/calibration.md.

#include <atomic>
#include <chrono>
#include <functional>
#include <optional>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "uq/core/params.hpp"
#include "uq/core/registry.hpp"
#include "uq/run/runner.hpp"
#include "uq/study/study.hpp"

namespace rdea::uq {

const ParamDecl& calibration_decl();
const ParamDecl& calibration_parameter_decl();
const ParamDecl& calibration_target_decl();
const ParamDecl& calibration_method_decl();
const ParamDecl& calibration_uncertainty_decl();

/// Resolves /calibration in place (defaults filled in) and checks it against the resolved study:
/// each pointer names a number of the study outside /calibration, /output, /execution and /sweep,
/// bounds are ordered (and positive for log scale), the start lies inside them, every target names
/// a scalar output of the model. Problems go to `diagnostics` with their JSON paths.
void resolve_calibration(nlohmann::json& resolved, const Registry& registry, const ResolveContext& context,
                         Diagnostics& diagnostics);

/// The value of the resolved study at `pointer` (a number unless `any_type`), or nullopt after an
/// error at `path`: the pointer must be valid, name a value, and lie outside /calibration,
/// /bayesian, /output, /execution and /sweep.
std::optional<nlohmann::json> study_value_at(const nlohmann::json& resolved, const std::string& pointer,
                                             const std::string& path, Diagnostics& diagnostics, bool any_type = false);

/// One free parameter in the optimiser's unit cube: z ∈ [0, 1] maps linearly or logarithmically
/// onto [lower, upper].
struct FreeParameter {
  std::string pointer;
  double lower = 0, upper = 1;
  bool log = false;
  [[nodiscard]] double value(double z) const;   ///< x(z)
  [[nodiscard]] double scaled(double x) const;  ///< z(x)
  /// From a resolved {"pointer", "lower", "upper", "scale"} entry.
  static FreeParameter from_json(const nlohmann::json& entry);
};

/// The quantities a strength-envelope target (one with confining_stresses) can name.
inline constexpr const char* kEnvelopeOutputs[] = {"friction_angle", "cohesion", "sigma_c", "m_i"};
/// True for a resolved /calibration/targets entry with confining_stresses.
inline bool is_envelope_target(const nlohmann::json& target) {
  return target.contains("confining_stresses") && !target["confining_stresses"].is_null();
}

struct Target {
  std::string output;     ///< scalar output of the model, or an envelope quantity (kEnvelopeOutputs)
  std::string statistic;  ///< mean, std, cov, min, max or p50 of the evaluation's samples
  double value = 0;       ///< wanted
  double tolerance = 0;   ///< relative: |y - value| <= tolerance |value|
  double weight = 1;
  bool log_error = false;  ///< the miss is ln(y / value), not (y - value) / |value|
  /// Values this target's study run sets (JSON pointer → value), e.g. another test of the same
  /// specimen ({"/model/type": "dem.tension"}); targets with equal `with` share one run.
  nlohmann::json with = nlohmann::json::object();
};

struct CalibrationOptions {
  bool resume = false;
  const std::atomic<bool>* stop = nullptr;  ///< Ctrl-C: stop after the evaluation in flight
  const std::atomic<bool>* stop_now = nullptr;  ///< a second Ctrl-C: stop the evaluation's samples in flight
  std::optional<std::chrono::steady_clock::time_point> deadline;  ///< --max-wall: as stop_now when reached
  ProgressMode progress = ProgressMode::none;  ///< of each evaluation's study run
  /// RunOptions::on_tick of each evaluation's study run (an embedding's progress and interrupt check).
  std::function<void(std::size_t, std::size_t, std::size_t)> on_tick;
};

/// The command's run options as a calibration's (resume, Ctrl-C, --max-wall, progress).
CalibrationOptions calibration_options_of(const RunOptions& options);
/// The options of one study run inside a calibration: its Ctrl-C, deadline and progress.
RunOptions study_run_options(const CalibrationOptions& options, bool resume);

struct CalibrationResult {
  std::filesystem::path dir;
  nlohmann::json summary;  ///< what DIR/calibration.json holds
  bool converged = false;    ///< every target met at the best evaluation
  bool interrupted = false;  ///< stopped by options.stop; --resume continues
};

/// Runs the calibration of a study with a /calibration section (build_study checked it).
CalibrationResult run_calibration(const Study& study, const Registry& registry, const CalibrationOptions& options);

}  // namespace rdea::uq
