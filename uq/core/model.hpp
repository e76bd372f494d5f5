#pragma once
/// Models turn one sample (its parameters, fields and random stream) into named outputs.
/// As in MUQ's ModPiece: the public evaluate() is non-virtual and turns every per-sample
/// exception or non-finite output into a recorded failure; evaluate_impl() does the work.

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "uq/core/field.hpp"
#include "uq/core/sample_progress.hpp"
#include "uq/core/stream.hpp"

namespace rdea::uq {

enum class OutputKind { scalar, series };

/// A declared output. Scalars get statistics; series (curves) are stored per sample.
struct OutputSpec {
  OutputSpec() = default;
  OutputSpec(std::string name_, OutputKind kind_, std::string unit_, std::string doc_, std::string axis_ = {},
             std::string axis_step_ = {})
      : name(std::move(name_)), kind(kind_), unit(std::move(unit_)), doc(std::move(doc_)), axis(std::move(axis_)),
        axis_step(std::move(axis_step_)) {}
  std::string name;
  OutputKind kind = OutputKind::scalar;
  std::string unit;  ///< SI unit, "1" if dimensionless
  std::string doc;
  /// A series on a uniform grid: its k-th value lies at `axis` = k × the model parameter
  /// `axis_step` (e.g. "axial strain", "strain_step"); results.h5 keeps both as attributes and
  /// `rdea export` writes the axis beside the values. Empty: an event list or a per-point series.
  std::string axis, axis_step;
};

/// Everything a model may read for one sample.
struct SampleInput {
  std::size_t index = 0;
  std::uint64_t study_seed = 0;
  std::span<const double> parameters;  ///< values of the study's /parameters, in their order
  const FieldValues* fields = nullptr;  ///< the study's fields at field_points(), if any
  /// Cores the runner leaves to this sample: more than 1 only when the study's parallelism is
  /// automatic, the model splits_samples() and fewer samples than cores run at once.
  unsigned threads = 1;
  /// Where a long sample may say how far it is (the progress line shows it); null: nobody listens.
  SampleProgress* progress = nullptr;
  /// The sample's own stream for draws the model makes itself.
  [[nodiscard]] Stream model_stream() const {
    return Stream(study_seed, index, StreamPurpose::model);
  }
};

/// Per-sample numbers that are not outputs (solver steps, jitter used, ...): stored, no statistics.
using SampleDiagnostics = std::vector<std::pair<std::string, double>>;

/// What evaluate_impl() fills in. Each declared output must be set exactly once.
class Outputs {
 public:
  void set(std::string_view name, double value);
  void set_series(std::string_view name, std::vector<double> values);
  void diagnostic(std::string name, double value) { diagnostics_.emplace_back(std::move(name), value); }

 private:
  friend class Model;
  std::vector<std::pair<std::string, double>> scalars_;
  std::vector<std::pair<std::string, std::vector<double>>> series_;
  SampleDiagnostics diagnostics_;
};

/// The result of one sample: outputs in declared order, or the reason it failed.
struct Evaluation {
  bool ok = false;
  std::string error;                       ///< why it failed; empty if ok
  std::vector<double> scalars;             ///< declared scalar outputs, in order
  std::vector<std::vector<double>> series;  ///< declared series outputs, in order
  SampleDiagnostics diagnostics;
  double wall_s = 0.0;  ///< wall time of evaluate_impl [s]
};

/// Memory of one sample's record beyond its values (vectors, strings) [bytes].
inline constexpr double kRecordOverheadBytes = 512.0;

/// What a cost probe (`rdea run --estimate`) measured, scaled to one full sample.
struct CostSample {
  double seconds = 0.0;       ///< predicted wall time of one full evaluation [s]
  double record_bytes = 0.0;  ///< what the runner keeps per finished sample: scalars, diagnostics, bookkeeping [bytes]
  /// The longest output curve of the sample [bytes]: curves wait in series.bin and results.h5 is
  /// written one row at a time, so one is held.
  double largest_series_bytes = 0.0;
  std::string method;         ///< how it was measured, for the report
  SampleDiagnostics detail;   ///< the model's own predictions (dem.ucs: predicted_steps, ...)
};

class Model {
 public:
  explicit Model(std::vector<OutputSpec> outputs);
  virtual ~Model() = default;
  Model(const Model&) = delete;
  Model& operator=(const Model&) = delete;

  /// Runs the model on one sample. Never throws for a per-sample problem: the exception's message
  /// (or "output 'x' is NaN", "output 'x' was not set") becomes Evaluation::error.
  /// Must be safe to call from several threads at once: models keep no per-sample state.
  [[nodiscard]] Evaluation evaluate(const SampleInput& input) const;

  [[nodiscard]] const std::vector<OutputSpec>& outputs() const { return outputs_; }
  [[nodiscard]] std::vector<std::string> scalar_names() const;
  [[nodiscard]] std::vector<std::string> series_names() const;

  /// Points where the study's random fields are evaluated for this model (e.g. particle centres).
  /// Empty: the model takes no fields, and a study giving it some is rejected.
  [[nodiscard]] virtual std::span<const Point3> field_points() const { return {}; }

  /// True when one sample can use several threads (SampleInput::threads). The automatic choice
  /// then gives a sample the cores that other samples leave idle; otherwise samples run side by side.
  [[nodiscard]] virtual bool splits_samples() const { return false; }

  /// Measures what one full sample costs. Default: one full evaluation, timed. A model whose
  /// samples are long overrides it with a shorter run it can scale (dem.ucs: a faster loading).
  /// Throws when the probed sample fails.
  [[nodiscard]] virtual CostSample measure_cost(const SampleInput& input) const;

 protected:
  virtual void evaluate_impl(const SampleInput& input, Outputs& outputs) const = 0;

 private:
  std::vector<OutputSpec> outputs_;
};

}  // namespace rdea::uq
