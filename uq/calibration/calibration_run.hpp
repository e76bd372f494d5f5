#pragma once
/// The pieces of one calibration run (internal to uq; run_calibration is the interface):
/// the journal of evaluations, the evaluator that runs or replays a study per evaluation, the
/// NLopt search, the uncertainty at the optimum and the files written at the end.

#include <chrono>
#include <exception>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "uq/calibration/calibration.hpp"
#include "uq/store/journal.hpp"

namespace rdea::uq {

/// One finished evaluation, as journaled.
struct EvaluationRecord {
  std::size_t index = 0;
  std::string phase;          ///< search, jacobian or replicate
  std::vector<double> z;      ///< scaled parameters in [0, 1]
  std::vector<double> x;      ///< parameter values
  nlohmann::json changes;     ///< replicate: pointer -> value set besides the parameters
  std::vector<double> y;      ///< the targets' statistics (NaN where the output had none)
  /// Per target: the noise of its mean (standard error; NaN where not estimated) and its degrees
  /// of freedom (calibration_pool.hpp); empty in journals written before the noise was kept.
  std::vector<double> se, dof;
  /// Per target: the 95 % prediction interval [lo, hi] of one more pool member's mean (null without).
  std::vector<nlohmann::json> prediction;
  /// Per target: the pool members' means (empty without a pool, or where the journal predates them).
  std::vector<std::vector<double>> members;
  /// Per target: the samples its statistic was computed on (done) and those its run evaluated
  /// (done + failed); empty in journals written before they were recorded (taken as all used).
  std::vector<std::size_t> used, evaluated;
  double objective = 0;       ///< Σ w (relative error / tolerance)²
  bool ok = false;            ///< every target statistic was finite
  std::string error;          ///< why not
  double wall_s = 0;
};

/// DIR/calibration.jsonl: a header naming the study, then one JSON line per finished evaluation,
/// checksummed and written by the sample journal's writer (uq/store/journal.hpp: one write() per
/// line, here fdatasync'ed after each). A torn last line (a kill mid-write) is cut off. Only the
/// reading differs from the sample journal's: evaluations are replayed in order, so the first
/// damaged line ends what is used.
class CalibrationJournal {
 public:
  /// Opens (resume) or creates the journal; `previous` gets the records already there.
  CalibrationJournal(const std::filesystem::path& path, const nlohmann::json& header, bool resume,
                     std::vector<EvaluationRecord>& previous);
  void append(const EvaluationRecord& record);

 private:
  /// Reads the records of an earlier run into `previous` (the header must be `header`) and returns
  /// the bytes to keep: up to the first torn, unparseable or checksum-failing line.
  static std::size_t read_previous(const std::filesystem::path& path, const nlohmann::json& header,
                                   std::vector<EvaluationRecord>& previous);
  std::optional<Journal> journal_;
};

nlohmann::json evaluation_to_json(const EvaluationRecord& r);
EvaluationRecord evaluation_from_json(const nlohmann::json& j);

class CalibrationRun {
 public:
  CalibrationRun(const Study& study, const Registry& registry, const CalibrationOptions& options);
  CalibrationResult execute();

 private:
  /// Runs (or replays from the journal) one evaluation at scaled point z.
  const EvaluationRecord& evaluate(const std::vector<double>& z, const std::string& phase,
                                   const nlohmann::json& changes = nlohmann::json::object());
  EvaluationRecord run_study_at(const std::vector<double>& z, const std::string& phase, const nlohmann::json& changes);
  /// What one group of targets' runs gave (an envelope group: over its confining stresses).
  struct GroupRun {
    nlohmann::json outputs;          ///< the summary's outputs (an envelope's: envelope_outputs)
    std::size_t used = 0, evaluated = 0;
    std::string failures;            ///< "K of N samples failed: ..." for the error messages
    std::string error;               ///< set when the run was aborted
    double wall_s = 0.0;
    std::vector<double> peaks;       ///< an envelope group's mean peak per confining stress
  };
  /// The study document of run group g at r's parameters, with the replicate's `changes`.
  [[nodiscard]] nlohmann::json group_document(const EvaluationRecord& r, std::size_t g, const nlohmann::json& changes) const;
  /// Runs `doc` in `dir` (resuming a run killed mid-way); `label` names it after the study's name.
  GroupRun run_one(nlohmann::json doc, const std::filesystem::path& dir, const std::string& label, std::size_t g,
                   std::size_t index) const;
  /// Runs group g once, or once per /calibration/pool member (in dir/pool_K) and pools them; every
  /// mean's entry gets its noise (noise_se, noise_dof).
  GroupRun run_group(const nlohmann::json& doc, const std::filesystem::path& dir, const std::string& label,
                     std::size_t g, std::size_t index) const;
  /// Runs an envelope group once per confining stress (in dir/s3_K) and fits the envelope.
  GroupRun run_envelope(const nlohmann::json& doc, const std::filesystem::path& dir, const std::string& label,
                        std::size_t g, std::size_t index) const;
  /// r.y, r.used, r.evaluated from each study run's summary outputs and counts (per distinct
  /// 'with'); r fails where a statistic is missing or computed on fewer than min_sample_share.
  void score_targets(EvaluationRecord& r, const std::vector<nlohmann::json>& outputs,
                     const std::vector<std::string>& failures, const std::vector<std::size_t>& used,
                     const std::vector<std::size_t>& evaluated) const;
  [[nodiscard]] bool all_met(const EvaluationRecord& r) const;
  /// Whether target i of `r` is met by /calibration/stop's rule (the samples' share aside).
  [[nodiscard]] bool target_met(const EvaluationRecord& r, std::size_t i) const;
  /// The 90 % margin t₀.₉₅ se of target i's mean in `r` (NaN where its noise is not estimated).
  [[nodiscard]] double margin(const EvaluationRecord& r, std::size_t i) const;
  /// Warns once per target whose tolerance is below its noise's margin (it cannot be confirmed).
  void flag_noise(const EvaluationRecord& r);
  /// Whether target i of `r` was computed on at least min_sample_share of its run's samples.
  [[nodiscard]] bool enough_samples(const EvaluationRecord& r, std::size_t i) const;
  [[nodiscard]] double objective(const std::vector<double>& y) const;
  [[nodiscard]] double failed_objective() const;  ///< of an evaluation without every target value
  /// The NLopt search; returns its stop reason (converged, budget, wall_time, xtol, interrupted, ...).
  std::string search();
  /// Jacobian and replicates at the best point; the parameters' standard deviations and intervals.
  nlohmann::json uncertainty();
  /// The outputs of `r` relative to their targets, y / |target| (targets of different units compare).
  [[nodiscard]] Eigen::VectorXd relative_outputs(const EvaluationRecord& r) const;
  /// d(relative outputs)/d(scaled parameters) at `base` by one forward step each (phase "jacobian");
  /// nullopt when a step's evaluation failed (out["error"] says which). Writes the steps into `out`.
  std::optional<Eigen::MatrixXd> jacobian_at(const EvaluationRecord& base, nlohmann::json& out);
  /// The replicates' output scatter at `base` mapped into parameter intervals through `pinv`
  /// (out["outputs"], out["parameters"]); without replicates the pool's intervals.
  void replicate_intervals(const EvaluationRecord& base, const Eigen::MatrixXd& pinv,
                           const std::vector<std::string>& unidentified, nlohmann::json& out);
  /// With a pool: the parameters' intervals from the K member means at `base` mapped through `pinv`
  /// (the pooled mean's, and one fresh member's own); null where the members do not allow it.
  [[nodiscard]] nlohmann::json pooled_intervals(const EvaluationRecord& base, const Eigen::MatrixXd& pinv,
                                                const std::vector<std::string>& unidentified) const;
  /// Per parameter: why the targets do not identify it at the Jacobian `jac` ("" where they do).
  [[nodiscard]] std::vector<std::string> identification(const Eigen::MatrixXd& jac) const;
  /// The parameters `identification` did not identify, pointer → why (also warned on stderr).
  [[nodiscard]] nlohmann::json report_unidentified(const std::vector<std::string>& unidentified) const;
  [[nodiscard]] const EvaluationRecord* best() const;
  nlohmann::json summary(const std::string& status, const nlohmann::json& uncertainty) const;
  /// Why the targets were not met together at `best` (calibration_diagnosis.hpp).
  [[nodiscard]] nlohmann::json diagnosis(const EvaluationRecord& best) const;
  void write_outputs(const nlohmann::json& summary) const;
  [[nodiscard]] nlohmann::json calibrated_document(nlohmann::json document) const;
  void print(const EvaluationRecord& r) const;

  const Study& study_;
  const Registry& registry_;
  CalibrationOptions options_;
  nlohmann::json spec_;      ///< the resolved /calibration
  nlohmann::json base_;      ///< the resolved study without /calibration
  std::filesystem::path dir_;
  std::vector<FreeParameter> parameters_;
  std::vector<double> start_, start_z_;  ///< start values and their scaled coordinates
  std::vector<Target> targets_;
  double min_share_ = 0.9;  ///< /calibration/min_sample_share
  nlohmann::json pool_;      ///< /calibration/pool: the members' changes (empty: one run per group)
  bool equivalence_ = true;  ///< /calibration/stop 'equivalence' (else 'point')
  std::vector<bool> flagged_;                       ///< per target: its noise flag was given
  nlohmann::json noise_flags_ = nlohmann::json::array();  ///< the flags, for calibration.json
  /// The targets' distinct run groups: {"with": ...} (one study run), or with "confining_stresses"
  /// and "peak" (one run per stress, the envelope fitted to their mean peaks).
  std::vector<nlohmann::json> runs_;
  std::vector<std::size_t> run_of_target_;  ///< index into runs_ per target
  std::vector<EvaluationRecord> previous_;  ///< from the journal, replayed in order
  std::vector<EvaluationRecord> records_;   ///< this calibration's evaluations so far
  std::optional<CalibrationJournal> journal_;
  bool interrupted_ = false;
  std::exception_ptr failure_;  ///< an error inside NLopt's callback, rethrown after it returns
};

}  // namespace rdea::uq
